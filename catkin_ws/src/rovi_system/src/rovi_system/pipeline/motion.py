"""Motion generation for the pipeline: OMPL plans through ur5_planner and straight TCP lines through
rovi_planner (KDL traj_lin + the analytic IK), every state checked against the same collision scene."""
from __future__ import annotations

import dataclasses
import enum
from typing import Optional, Sequence

import numpy as np

from ros_utils import transforms as tf
from ros_utils.wall_profile import charging

from .config import MotionConfig
from .scene import SceneSetup
from .status import FEASIBLE, Feasibility, MotionStatus, Verdict
from .workcell import JointTrajectorySamples


@dataclasses.dataclass
class MotionResult:
    """A motion for the arm, or why there is none. ``planning_time_s`` is wall time.

    ``status``: the planner's ``ur5_planner.PlanStatus`` for OMPL plans, ``rovi_planner.ConversionStatus`` when a
    TCP line's IK fails, else ``status.MotionStatus``; all in KDL's convention (0 success, < 0 failure): branch on
    it, ``message`` is for people."""
    status: enum.IntEnum
    message: str
    trajectory: Optional[JointTrajectorySamples]
    planning_time_s: float
    method: str

    @property
    def success(self) -> bool:
        return int(self.status) == 0 and self.trajectory is not None


@dataclasses.dataclass(frozen=True)
class Rejection:
    """Why candidate ``index`` of a selection was rejected (``note``: e.g. " (roll-over)")."""
    index: int
    verdict: Verdict
    note: str = ""

    def __str__(self) -> str:
        return f"#{self.index}{self.note}: {self.verdict.message}"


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
        # What makes the OMPL plans: this planner (in-process) or a client of the planner node with the same
        # ``plan(q_start, goal)`` (rovi_system.pipeline.ros_pipeline); straight lines and checks stay here.
        self.plan_backend = self.planner

    # --- scene ---------------------------------------------------------------------------------------------------
    def start_trial(self, plan_seed: int) -> None:
        """A trial starts: its plans are seeded from ``plan_seed`` (``MotionPlanner.seed_plans``: no roadmap or OMPL
        stream of an earlier trial is re-used) and the next ``set_layout`` builds the planning scene anew, so the
        trial's motions depend on the trial alone, not on the trials this process ran before."""
        self.planner.seed_plans(int(plan_seed))
        self._layout = None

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

    def add_cylinder(self, name: str, world_T_stand: np.ndarray, radius_m: float, height_m: float) -> None:
        """A vertical cylinder standing on the table at ``world_T_stand`` (its bottom centre): what the planner
        keeps clear of an object it knows no model of (issue 16: an unknown detection)."""
        if name in self.scene.object_names():
            self.scene.remove_object(name)
        centre = np.asarray(world_T_stand, dtype=float) @ tf.make_transform((0.0, 0.0, height_m / 2.0))
        self.scene.add_cylinder(name, centre, radius_m, height_m)
        self.scene.allow_collision(name, "table")

    def attach(self, name: str, q_rad) -> None:
        self.scene.attach(name, q_rad)

    def detach(self, name: str, q_rad) -> np.ndarray:
        return self.scene.detach(name, q_rad)

    # --- motions -------------------------------------------------------------------------------------------------
    def base_T_tcp(self, world_T_tcp: np.ndarray) -> np.ndarray:
        return self.base_T_world @ world_T_tcp

    @charging("planning")

    def plan_to_pose(self, q_start, world_T_tcp: np.ndarray, position_tolerance_m: Sequence[float],
                     orientation_tolerance_rad: Sequence[float]) -> MotionResult:
        goal = self._up.PoseGoal(self.base_T_tcp(world_T_tcp), tuple(position_tolerance_m),
                                 tuple(orientation_tolerance_rad))
        return self._plan(q_start, goal)

    @charging("planning")

    def plan_to_joints(self, q_start, q_goal, holding: bool = False) -> MotionResult:
        """The straight joint-space line to ``q_goal`` when it is free and nothing is held (``direct``), else an
        OMPL plan; ``holding`` re-times it within the holding limits (so a held object does not slip) and
        re-checks it."""
        if not holding and self.motion.direct_first:
            result = self.direct(q_start, q_goal)
            if result.success:
                return result
        return self._plan(q_start, self._up.JointGoal(np.asarray(q_goal, dtype=float)), holding)

    @charging("planning")

    def direct(self, q_start, q_goal) -> MotionResult:
        """The straight joint-space line from ``q_start`` to ``q_goal`` if it is collision-free (certified),
        timed within the planner's limits (TOPP-RA); shorter and quicker to find than an OMPL plan."""
        import time
        t0 = time.perf_counter()
        path = np.array([np.asarray(q_start, dtype=float), np.asarray(q_goal, dtype=float)])
        if not self.planner.check_path(path):
            return MotionResult(MotionStatus.COLLIDES, "the straight joint-space line collides", None,
                                time.perf_counter() - t0, "direct")
        c = self.planner.config
        trajectory = self._up.time_parameterize(path, c.max_velocity_rad_s, c.max_acceleration_rad_s2, c.dt_s)
        return MotionResult(MotionStatus.OK, "straight joint-space line", self._resample(trajectory),
                            time.perf_counter() - t0, "direct")

    def _plan(self, q_start, goal, holding: bool = False) -> MotionResult:
        import time
        t0 = time.perf_counter()
        result = self.plan_backend.plan(np.asarray(q_start, dtype=float), goal)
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
            status = result.status if not result.success else MotionStatus.NO_TRAJECTORY
            return MotionResult(status, f"{result.status.name}: {result.message}", None, elapsed, result.planner)
        return MotionResult(result.status, result.message, self._resample(trajectory), elapsed, result.planner)

    def _resample(self, trajectory) -> JointTrajectorySamples:
        """The samples of the planner's 1 kHz trajectory that the controller gets (ur5_controllers' one rule)."""
        from ur5_controllers.trajectory import resample_for_controller  # pylint: disable=import-outside-toplevel
        return JointTrajectorySamples(*resample_for_controller(trajectory.t_s, trajectory.q_rad, trajectory.qd_rad_s,
                                                               trajectory.qdd_rad_s2, self.motion.trajectory_dt_s))

    @charging("planning")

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
            return MotionResult(MotionStatus.NO_LINE, f"no line: {error}", None, time.perf_counter() - t0, "line")
        joints = rovi_planner.to_joint_trajectory(traj, m.cartesian_dt_s, q_start, kinematics=self._kin)
        if not joints.ok:
            return MotionResult(joints.status, f"{joints.status.name}: {joints.message}", None,
                                time.perf_counter() - t0, "line")
        Q = np.asarray(joints.q_rad)
        if np.abs(Q[0] - q_start).max() > 1e-3:
            return MotionResult(MotionStatus.IK_BRANCH, f"the line's IK starts {np.abs(Q[0] - q_start).max():.3f} rad "
                                "away from the arm (another IK branch)", None, time.perf_counter() - t0, "line")
        if check_collisions:
            from ur5_planner.timing import densify
            states = densify(Q, self.planner.config.motion_resolution_rad)
            valid = self.scene.check_batch(states)
            if not np.all(valid):
                contacts = self.scene.contacts(states[int(np.argmin(valid))])
                return MotionResult(MotionStatus.COLLIDES, f"the line collides: {contacts}", None,
                                    time.perf_counter() - t0, "line")
        t = np.asarray(joints.times_s)
        keep = t > 0
        qd = np.asarray(joints.qd_rad_s)
        qd[-1] = 0.0
        samples = JointTrajectorySamples(t[keep], Q[keep], qd[keep])
        return MotionResult(joints.status, joints.message, samples, time.perf_counter() - t0, "line")

    @staticmethod
    def offset_trajectory(trajectory: JointTrajectorySamples, offset_rad, ramp_fraction: float
                          ) -> JointTrajectorySamples:
        """``trajectory`` with ``offset_rad`` (6,) added, phased in by a smoothstep over the first
        ``ramp_fraction`` of its duration (velocities and accelerations include the ramp's)."""
        offset = np.asarray(offset_rad, dtype=float).reshape(6)
        if not np.any(offset):
            return trajectory
        t = np.asarray(trajectory.t_s, dtype=float)
        T = max(ramp_fraction * float(t[-1]), 1e-9)
        u = np.clip(t / T, 0.0, 1.0)
        s = u * u * (3.0 - 2.0 * u)
        ds = np.where(u < 1.0, 6.0 * u * (1.0 - u) / T, 0.0)
        dds = np.where(u < 1.0, (6.0 - 12.0 * u) / T ** 2, 0.0)
        qdd = None if trajectory.qdd_rad_s2 is None else np.asarray(trajectory.qdd_rad_s2) + dds[:, None] * offset
        return JointTrajectorySamples(t, np.asarray(trajectory.q_rad) + s[:, None] * offset,
                                      np.asarray(trajectory.qd_rad_s) + ds[:, None] * offset, qdd)

    # --- the carry -----------------------------------------------------------------------------------------------
    # Two pads hold a box firmly against every rotation but one: about the jaw axis (TCP x) only the pads' friction
    # resists, at the few contact points the simulator keeps, and an unconstrained joint-space plan that swings
    # the gripper about that axis (and turns it over) lets the box turn in the jaws (measured: 14 to 48 deg, the
    # main cause of the failed places). The UR5's joints 2, 3 and 4 turn about parallel axes, so the tool's
    # orientation depends on q1, s = q2 + q3 + q4, q5 and q6 only; a side grasp holds the object upright when s
    # and q6 are multiples of pi (joint 5 then turns about the vertical), and joint 6 turns about the approach
    # axis. Hence the carries, all in joint space:
    #   - upright: the ends have the same s and q6. A straight line (or a spline through states with that s and
    #     q6) keeps the object exactly upright, turning it about the vertical only;
    #   - reconfiguring: s and q6 differ by multiples of pi. Joint 5 first turns the approach axis parallel to the
    #     joint-2 axis (about the vertical), then q2, q3, q4 and q6 move together: the first three roll the tool
    #     about an axis parallel to its approach axis, q6 rolls it about the approach axis itself; where the two
    #     cancel the object stays upright all the way, otherwise (a roll-over) it turns over about the approach
    #     axis, held by the pads' normal forces, not their friction. Then q1 and q5 go to the goal (about the
    #     vertical again). The place pad is reachable only with the arm reaching back over its shoulder, which
    #     changes s by pi or 2 pi from the pick (joint 4 cannot take that up within its limits).
    @charging("planning")
    def upright_carry(self, q_start, world_T_tcp_goal: np.ndarray, q_goal=None, accept_end=None,
                      allow_roll_over: Optional[bool] = None, only_roll_over: bool = False) -> MotionResult:
        """A carry of the held object from ``q_start`` to the TCP pose ``world_T_tcp_goal`` that never turns it
        about the jaw axis (see above) and ends with it upright.

        Goal states: ``q_goal``, or every IK solution of the goal pose whose s and q6 differ from the start's by
        multiples of pi; ``accept_end(q_rad) -> Verdict`` may veto one (``status.Verdict``: feasible or why not).
        Paths: for an upright pair the straight line, then two-segment paths through via states (the midpoint moved
        by ``carry_via_offsets_rad`` in q2, q3, with q4 keeping s); otherwise the reconfiguring path. Those that keep
        the object within ``carry_max_tilt_rad`` of upright come first (roll-overs only if ``allow_roll_over``,
        default ``carry_allow_roll_over``; ``only_roll_over``: no others, where the upright ones were tried already),
        each kind shortest in joint space first. The first collision-free path
        (the object attached) is timed within the carry limits (straight segments, trapezoidal) and re-checked:
        collision-free, upright as its kind says, turning the TCP about its jaw axis by at most
        ``carry_max_jaw_rotation_rad`` in all.
        """
        import time
        from ur5_planner.timing import densify
        t0 = time.perf_counter()
        q_start = np.asarray(q_start, dtype=float)
        m = self.motion
        allow_roll_over = m.carry_allow_roll_over if allow_roll_over is None else allow_roll_over
        goals = [np.asarray(q_goal, dtype=float)] if q_goal is not None else \
            self.carry_goal_states(q_start, world_T_tcp_goal)
        candidates = []
        q_min, q_max = self.planner.q_min_rad, self.planner.q_max_rad
        for q_end in goals:
            for path in self._carry_paths(q_start, q_end):
                if np.any(path < q_min - 1e-6) or np.any(path > q_max + 1e-6):
                    continue
                path = np.clip(path, q_min, q_max)      # IK solutions on a limit (q6 = pi) by rounding
                upright = self.max_tilt_rad(densify(path, 0.05)) <= m.carry_max_tilt_rad
                if (upright and not only_roll_over) or (allow_roll_over and not upright):
                    length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
                    candidates.append((0 if upright else 1, length, len(candidates), path, upright))
        candidates.sort(key=lambda c: c[:3])
        reasons = [] if candidates else ["no goal state is reachable without turning the object"]
        vetted = {}
        for _, _, _, path, upright in candidates:
            key = tuple(np.round(path[-1], 9))
            if accept_end is not None:
                if key not in vetted:
                    vetted[key] = accept_end(path[-1])
                if not vetted[key].ok:
                    reasons.append(vetted[key].message)
                    continue
            if not self.planner.check_path(path):
                reasons.append("collides")
                continue
            # exact path following (at rest at each via state): a spline would cut the corners, leaving the
            # hyperplanes and overshooting joint limits the goal states may sit on (q6 = pi)
            trajectory = self._up.linear_trajectory(path, m.carry_max_velocity_rad_s, m.carry_max_acceleration_rad_s2,
                                                    self.planner.config.dt_s)
            turn = self.jaw_axis_rotation_rad(trajectory.q_rad)
            tilt = self.max_tilt_rad(trajectory.q_rad)
            if turn > m.carry_max_jaw_rotation_rad:
                reasons.append(f"timed path turns {np.degrees(turn):.1f} deg about the jaw axis")
                continue
            if upright and tilt > m.carry_max_tilt_rad:
                reasons.append(f"timed path tilts {np.degrees(tilt):.1f} deg")
                continue
            if not self.planner.trajectory_is_valid(trajectory):
                reasons.append("timed path collides")
                continue
            kind = ("upright" if len(path) <= 3 else "reconfiguring") if upright else "roll-over"
            return MotionResult(MotionStatus.OK, f"{kind} carry ({len(path) - 2} via states), tilt <= "
                                f"{np.degrees(tilt):.1f} deg, {np.degrees(turn):.2f} deg about the jaw axis",
                                self._resample(trajectory), time.perf_counter() - t0, f"{kind}_carry")
        return MotionResult(MotionStatus.NO_CARRY, "no carry: " + "; ".join(sorted(set(reasons))), None,
                            time.perf_counter() - t0, "carry")

    @charging("planning")

    def carry_goal_states(self, q_start, world_T_tcp_goal: np.ndarray) -> list:
        """Collision-free IK solutions of ``world_T_tcp_goal`` whose s = q2 + q3 + q4 and q6 differ from those of
        ``q_start`` by multiples of pi (within ``carry_family_tolerance_rad``)."""
        q_start = np.asarray(q_start, dtype=float)
        tol = self.motion.carry_family_tolerance_rad
        out = []
        for q in self.planner.ik(self.base_T_tcp(tf.check_rigid(world_T_tcp_goal, "world_T_tcp_goal"))):
            ds, d6 = q[1:4].sum() - q_start[1:4].sum(), q[5] - q_start[5]
            off = [abs(v - np.pi * round(v / np.pi)) for v in (ds, d6)]
            if max(off) <= tol and self.scene.is_valid(q):
                out.append(q)
        return out

    def _carry_paths(self, q_start: np.ndarray, q_end: np.ndarray):
        """Joint paths (rows: states) from ``q_start`` to ``q_end`` (see upright_carry)."""
        tol = self.motion.carry_family_tolerance_rad
        if abs(q_end[1:4].sum() - q_start[1:4].sum()) <= tol and abs(q_end[5] - q_start[5]) <= tol:
            yield np.array([q_start, q_end])
            mid = 0.5 * (q_start + q_end)
            for d2, d3 in self.motion.carry_via_offsets_rad:
                via = mid.copy()
                via[1] += d2
                via[2] += d3
                via[3] -= d2 + d3            # s unchanged
                yield np.array([q_start, via, q_end])
            return
        for q5 in self._roll_q5(q_start):
            a = q_start.copy()
            a[4] = q5
            b = a.copy()
            b[1:4] = q_end[1:4]
            b[5] = q_end[5]
            yield np.array([q_start, a, b, q_end])

    def _roll_q5(self, q_rad: np.ndarray) -> list:
        """The q5 values (within the limits, nearest first) that turn the approach axis (TCP +y) parallel to the
        joint-2 axis at ``q_rad``, so that moving q2, q3, q4 rolls the tool about an axis parallel to its approach
        axis."""
        def approach(q):
            return (np.asarray(self._kin.fwd_kin(q))[:3, :3] @ np.asarray(self._kin.EE_T_TCP)[:3, :3])[:, 1]

        def rotation_axis(q, joint, eps=1e-4):
            dq = np.zeros(6)
            dq[joint] = eps
            R0 = np.asarray(self._kin.fwd_kin(q))[:3, :3]
            R1 = np.asarray(self._kin.fwd_kin(q + dq))[:3, :3]
            W = R1 @ R0.T
            return np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]]) / (2.0 * eps)

        axis2 = rotation_axis(q_rad, 1)
        axis5 = rotation_axis(q_rad, 4)
        a = approach(q_rad)
        # the approach turns about axis5 with q5: find the angle that brings it onto +-axis2 (both in the plane
        # normal to axis5 for an upright grasp)
        n = axis5 / np.linalg.norm(axis5)
        a_p = a - n * (n @ a)
        t_p = axis2 - n * (n @ axis2)
        angle = float(np.arctan2(n @ np.cross(a_p, t_p), a_p @ t_p))
        out = []
        for delta in (angle, angle + np.pi, angle - np.pi, angle + 2 * np.pi, angle - 2 * np.pi):
            q5 = q_rad[4] + delta
            if self.planner.q_min_rad[4] <= q5 <= self.planner.q_max_rad[4]:
                out.append(q5)
        return sorted(set(out), key=lambda v: abs(v - q_rad[4]))

    def jaw_axis_rotation_rad(self, Q) -> float:
        """The tool's total rotation about its own jaw axis (TCP x) along the joint states Q (N, 6) [rad]."""
        Q = np.atleast_2d(np.asarray(Q, dtype=float))
        if len(Q) < 2:
            return 0.0
        R = np.asarray(self._kin.fwd_kin_batch(Q))[:, :3, :3] @ np.asarray(self._kin.EE_T_TCP)[:3, :3]
        D = np.einsum("nji,njk->nik", R[:-1], R[1:])          # R_k^T R_{k+1}: the step in the tool frame
        return float(np.abs(0.5 * (D[:, 2, 1] - D[:, 1, 2])).sum())

    def max_tilt_rad(self, Q) -> float:
        """The largest angle between the TCP's z axis and the world's -z over the joint states Q (N, 6): how far
        a held, upright-grasped object is turned from upright."""
        Q = np.atleast_2d(np.asarray(Q, dtype=float))
        world_T_base = self.scene.world_T_base
        ee_T_tcp = np.asarray(self._kin.EE_T_TCP, dtype=float)
        z = (world_T_base[:3, :3] @ np.asarray(self._kin.fwd_kin_batch(Q))[:, :3, :3] @ ee_T_tcp[:3, :3])[:, :, 2]
        return float(np.arccos(np.clip(-z[:, 2], -1.0, 1.0)).max())

    @charging("planning")

    def select_carry(self, candidates, q_start, allow_roll_over: Optional[bool] = None) -> tuple:
        """The first candidate reached by an upright carry from ``q_start`` from whose end every straight line
        of the candidate is feasible.

        ``candidates``: as for ``select_start``. Carries that keep the object upright are tried at every candidate
        first, then (``allow_roll_over``, default ``carry_allow_roll_over``) roll-overs. Returns
        ``(index, carry MotionResult, tried)``, index None when no candidate has one (``tried``: a ``Rejection``
        per candidate and pass); the carry's last state is where the lines start.
        """
        tried = []
        allow_roll_over = self.motion.carry_allow_roll_over if allow_roll_over is None else allow_roll_over
        passes = (False, True) if allow_roll_over else (False,)
        for roll_over in passes:               # a carry that keeps the object upright at any candidate first
            for index, (start, goals) in enumerate(candidates):
                result = self.upright_carry(q_start, start, accept_end=lambda q, goals=goals: self._lines_from(q, goals),
                                            allow_roll_over=roll_over)
                if result.success:
                    return index, result, tried
                tried.append(Rejection(index, Verdict(Feasibility.NO_CARRY, result.message),
                                       " (roll-over)" if roll_over else ""))
        return None, None, tried

    def _lines_from(self, q_rad, goals) -> Verdict:
        """Feasible if the straight lines through ``goals`` are feasible one after another from ``q_rad`` and keep
        ``line_limit_margin_rad`` from the joint limits (the arm will start them a little off ``q_rad``), else why
        not (LINE_FAILED, NEAR_JOINT_LIMIT)."""
        q_now = np.asarray(q_rad, dtype=float)
        margin = self.motion.line_limit_margin_rad
        for goal in goals:
            line = self.line(q_now, goal)
            if not line.success:
                return Verdict(Feasibility.LINE_FAILED, line.message)
            Q = line.trajectory.q_rad
            if np.any(Q < self.planner.q_min_rad + margin) or np.any(Q > self.planner.q_max_rad - margin):
                return Verdict(Feasibility.NEAR_JOINT_LIMIT, f"a line passes within {margin} rad of a joint limit")
            q_now = Q[-1]
        return FEASIBLE

    @charging("planning")

    def select_start(self, candidates, q_reference) -> tuple:
        """The first candidate whose start pose has a collision-free IK solution from which every straight line
        of the candidate is feasible.

        ``candidates``: a list of ``(world_T_tcp_start, [world_T_tcp_line_goal, ...])``. IK solutions are tried
        nearest ``q_reference`` first. Returns ``(index, q_start_rad, tried)``, index None when none is feasible;
        ``tried``: a ``Rejection`` (code and message) per rejected candidate.
        """
        q_reference = np.asarray(q_reference, dtype=float)
        tried = []
        for index, (start, goals) in enumerate(candidates):
            solutions = self.planner.ik(self.base_T_tcp(start))
            solutions = sorted(solutions, key=lambda q: float(np.linalg.norm(q - q_reference)))
            valid = [q for q in solutions if self.scene.is_valid(q)]
            if not valid:
                tried.append(Rejection(index, Verdict(Feasibility.NO_FREE_IK,
                                                      f"{len(solutions)} IK solutions, none collision-free")))
                continue
            for q in valid:
                q_now, verdict = q, FEASIBLE
                for goal in goals:
                    line = self.line(q_now, goal)
                    if not line.success:
                        verdict = Verdict(Feasibility.LINE_FAILED, line.message)
                        break
                    q_now = line.trajectory.q_rad[-1]
                if verdict.ok:
                    return index, q, tried
            tried.append(Rejection(index, verdict))
        return None, None, tried
