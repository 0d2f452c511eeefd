"""Motion generation for the pipeline: OMPL plans through ur5_planner and straight TCP lines through
rovi_planner (KDL traj_lin + the analytic IK), every state checked against the same collision scene."""
from __future__ import annotations

import dataclasses
from typing import Optional, Sequence

import numpy as np

from ros_utils import transforms as tf

from .config import MotionConfig
from .scene import SceneSetup
from .workcell import JointTrajectorySamples


@dataclasses.dataclass
class MotionResult:
    """A motion for the arm, or why there is none. ``planning_time_s`` is wall time."""
    success: bool
    message: str
    trajectory: Optional[JointTrajectorySamples]
    planning_time_s: float
    method: str


class MotionGenerator:
    """Owns the planning scene (table, obstacles and the object as estimated) and makes arm motions in it."""

    def __init__(self, planner_config: Optional[dict], motion: MotionConfig, world_T_base: np.ndarray):
        import ur5_dynamics
        import ur5_planner
        from ros_utils.params import load_config

        self._up = ur5_planner
        self._kin = ur5_dynamics
        self.motion = motion
        self.scene = ur5_planner.PlanningScene(world_T_base=world_T_base)
        self.planner = ur5_planner.MotionPlanner(self.scene, load_config(ur5_planner.PlannerConfig,
                                                                         dict(planner_config or {}), "planner"))
        self.base_T_world = tf.invert(self.scene.world_T_base)
        self._layout = None

    # --- scene ---------------------------------------------------------------------------------------------------
    def set_layout(self, scene: SceneSetup) -> None:
        """The fixed layout of a trial: the table and the obstacles (the object is added from its estimate)."""
        key = [("table", "table")] + [(o.name, o.model, tuple(np.round(o.world_T_model, 9).ravel()))
                                      for o in scene.obstacles]
        for name in self.scene.attached_objects():
            self.scene.detach(name, self._kin.HOME_Q)
        if key != self._layout:
            for name in self.scene.object_names():
                self.scene.remove_object(name)
            import rovi_models
            table = next(m for m in rovi_models.load_world().models if m.type == "table")
            self.scene.add_model("table", "table", table.world_T_model)
            for o in scene.obstacles:
                self.scene.add_model(o.name, o.model, o.world_T_model)
            self._layout = key
        else:
            for name in set(self.scene.object_names()) - {k[0] for k in key}:
                self.scene.remove_object(name)

    def add_object(self, name: str, model: str, world_T_obj: np.ndarray) -> None:
        if name in self.scene.object_names():
            self.scene.remove_object(name)
        self.scene.add_model(name, model, world_T_obj)
        self.scene.allow_collision(name, "table")     # it stands on the table, is lifted off it and put back

    def attach(self, name: str, q_rad) -> None:
        self.scene.attach(name, q_rad)

    def detach(self, name: str, q_rad) -> np.ndarray:
        return self.scene.detach(name, q_rad)

    # --- motions -------------------------------------------------------------------------------------------------
    def base_T_tcp(self, world_T_tcp: np.ndarray) -> np.ndarray:
        return self.base_T_world @ world_T_tcp

    def plan_to_pose(self, q_start, world_T_tcp: np.ndarray, position_tolerance_m: Sequence[float],
                     orientation_tolerance_rad: Sequence[float]) -> MotionResult:
        goal = self._up.PoseGoal(self.base_T_tcp(world_T_tcp), tuple(position_tolerance_m),
                                 tuple(orientation_tolerance_rad))
        return self._plan(q_start, goal)

    def plan_to_joints(self, q_start, q_goal, holding: bool = False) -> MotionResult:
        """An OMPL plan to joint goal ``q_goal``; ``holding`` re-times it within the holding limits (so a held
        object does not slip) and re-checks it."""
        return self._plan(q_start, self._up.JointGoal(np.asarray(q_goal, dtype=float)), holding)

    def _plan(self, q_start, goal, holding: bool = False) -> MotionResult:
        import time
        t0 = time.perf_counter()
        result = self.planner.plan(np.asarray(q_start, dtype=float), goal)
        trajectory = result.trajectory
        if result.success and trajectory is not None and holding:
            m = self.motion
            trajectory = self._up.time_parameterize(result.path_q_rad, m.holding_max_velocity_rad_s,
                                                    m.holding_max_acceleration_rad_s2, self.planner.config.dt_s)
            if not self.planner.trajectory_is_valid(trajectory):
                trajectory = self._up.linear_trajectory(result.path_q_rad, m.holding_max_velocity_rad_s,
                                                        m.holding_max_acceleration_rad_s2, self.planner.config.dt_s)
        elapsed = time.perf_counter() - t0
        if not result.success or trajectory is None:
            return MotionResult(False, f"{result.status.name}: {result.message}", None, elapsed, result.planner)
        return MotionResult(True, result.message, self._resample(trajectory), elapsed, result.planner)

    def _resample(self, trajectory) -> JointTrajectorySamples:
        """Every k-th sample of the planner's 1 kHz trajectory (the controller interpolates quintically), the
        t = 0 sample dropped (the controller starts from its current state) and the last one kept."""
        t = np.asarray(trajectory.t_s)
        step = max(1, int(round(self.motion.trajectory_dt_s / max(t[1] - t[0], 1e-9)))) if len(t) > 1 else 1
        index = np.arange(step, len(t), step)
        if len(index) == 0 or index[-1] != len(t) - 1:
            index = np.append(index, len(t) - 1)
        return JointTrajectorySamples(t[index], np.asarray(trajectory.q_rad)[index],
                                      np.asarray(trajectory.qd_rad_s)[index], np.asarray(trajectory.qdd_rad_s2)[index])

    def line(self, q_start, world_T_tcp_goal: np.ndarray, check_collisions: bool = True) -> MotionResult:
        """A straight TCP line from the TCP at ``q_start`` to ``world_T_tcp_goal`` (KDL trapezoidal profile, IK at
        every sample, nearest solution), checked for joint-velocity limits and against the collision scene."""
        import time
        import rovi_planner

        t0 = time.perf_counter()
        q_start = np.asarray(q_start, dtype=float)
        ee_T_tcp = np.asarray(self._kin.EE_T_TCP, dtype=float)
        base_T_ee_start = np.asarray(self._kin.fwd_kin(q_start))
        base_T_ee_goal = self.base_T_tcp(world_T_tcp_goal) @ tf.invert(ee_T_tcp)
        m = self.motion
        try:
            traj = rovi_planner.traj_lin(np.array([base_T_ee_start, base_T_ee_goal]), m.cartesian_speed_m_s,
                                         m.cartesian_acceleration_m_s2)
        except ValueError as error:
            return MotionResult(False, f"no line: {error}", None, time.perf_counter() - t0, "line")
        joints = rovi_planner.to_joint_trajectory(traj, m.cartesian_dt_s, q_start, kinematics=self._kin)
        if not joints.ok:
            return MotionResult(False, f"{joints.status.name}: {joints.message}", None, time.perf_counter() - t0,
                                "line")
        Q = np.asarray(joints.q_rad)
        if np.abs(Q[0] - q_start).max() > 1e-3:
            return MotionResult(False, f"the line's IK starts {np.abs(Q[0] - q_start).max():.3f} rad away from the arm "
                                "(another IK branch)", None, time.perf_counter() - t0, "line")
        if check_collisions:
            from ur5_planner.timing import densify
            states = densify(Q, self.planner.config.motion_resolution_rad)
            valid = self.scene.check_batch(states)
            if not np.all(valid):
                contacts = self.scene.contacts(states[int(np.argmin(valid))])
                return MotionResult(False, f"the line collides: {contacts}", None, time.perf_counter() - t0, "line")
        t = np.asarray(joints.times_s)
        keep = t > 0
        qd = np.asarray(joints.qd_rad_s)
        qd[-1] = 0.0
        samples = JointTrajectorySamples(t[keep], Q[keep], qd[keep])
        return MotionResult(True, joints.message, samples, time.perf_counter() - t0, "line")

    def select_start(self, candidates, q_reference) -> tuple:
        """The first candidate whose start pose has a collision-free IK solution from which every straight line
        of the candidate is feasible.

        ``candidates``: a list of ``(world_T_tcp_start, [world_T_tcp_line_goal, ...])``. IK solutions are tried
        nearest ``q_reference`` first. Returns ``(index, q_start_rad, tried)``, index None when none is feasible;
        ``tried`` says why each candidate was rejected.
        """
        q_reference = np.asarray(q_reference, dtype=float)
        tried = []
        for index, (start, goals) in enumerate(candidates):
            solutions = self.planner.ik(self.base_T_tcp(start))
            solutions = sorted(solutions, key=lambda q: float(np.linalg.norm(q - q_reference)))
            valid = [q for q in solutions if self.scene.is_valid(q)]
            if not valid:
                tried.append(f"#{index}: {len(solutions)} IK solutions, none collision-free")
                continue
            for q in valid:
                q_now, reason = q, ""
                for goal in goals:
                    line = self.line(q_now, goal)
                    if not line.success:
                        reason = line.message
                        break
                    q_now = line.trajectory.q_rad[-1]
                if not reason:
                    return index, q, tried
            tried.append(f"#{index}: {reason}")
        return None, None, tried
