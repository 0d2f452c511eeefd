"""planning_sampling: the original's planning_moveit test (workcell-spec §6.1, report §3.3.2) on ur5_planner.

The bottle stands at each of the three pick locations among the three obstacles; from the home joints the planner
plans to the side grasp (TCP 0.1 above the object base, position box 1 mm, orientation (0.001, 0.001, 3.14) rad,
yaw free) with a 1 s limit. Every (planner, roadmap mode, location) runs ``iterations`` queries. For each query the
run records the status, the planning time, the joint and TCP path lengths and the duration of the time-optimal
trajectory at each acceleration limit, checks the limits on the sampled output, re-checks it for collisions and
computes the joint torques by inverse dynamics (ur5_dynamics). The first ``execute_per_case`` queries of every
case (--execute N, default 10) are run in bullet_sim on the joint position controller, with the same table,
obstacles and object: tracking error, effort ratio (saturation) and robot contacts per model. Writes trials.csv,
summary.json and plots.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np

from ros_utils.params import ConfigError, load_yaml_config, to_dict
from ros_utils.transforms import make_transform
from rovi_system.stats import describe, wilson_interval
from rovi_system.trial_log import TrialLog
from rovi_system.experiments.common import finite_or_none, software_version

FIELDS = ["trial", "location", "planner", "reuse", "iteration", "status", "success", "planning_time_s",
          "goal_time_s", "query_time_s", "simplify_time_s", "attempts", "roadmap_reused", "roadmap_vertices",
          "path_length_rad", "replanned", "tcp_path_length_m",
          "goal_position_error_m", "lower_bound_s_a0", "lower_bound_s_a1"] + [
              f"{k}_a{i}" for i in range(2) for k in
              ("duration_s", "within_limits", "collision_free", "max_torque_ratio", "method", "postprocess_time_s",
               "max_velocity_ratio", "max_acceleration_ratio", "executed", "exec_ok", "tracking_error_rad",
               "effort_ratio", "saturated_cycles", "obstacle_contacts", "table_contacts", "object_contacts",
               "contact_links")]


@dataclasses.dataclass
class PlanningSamplingConfig:
    iterations: int
    planners: List[str]
    roadmap_reuse: List[bool]
    max_planning_time_s: float
    planning_attempts: int
    motion_resolution_rad: float
    padding_m: float
    simplify_time_s: float
    robot_base_xyz_m: List[float]
    home_q_rad: List[float]
    object_model: str
    pick_locations_m: List[List[float]]
    grasp_offset_m: List[float]
    position_tolerance_m: List[float]
    orientation_tolerance_rad: List[float]
    obstacles: List[str]
    max_velocity_rad_s: float
    acceleration_limits_rad_s2: List[float]
    dt_s: float
    goal_approach_m: float = 0.0
    goal_approach_states: int = 8
    execute_per_case: int = 10           # sim execution: the first N queries of every (planner, mode, location)
    execute_sample_dt_s: float = 0.01    # trajectory samples sent to the controller (it interpolates quintically)
    motion_check: str = "clearance"
    reference: Dict[str, Dict[str, float]] = dataclasses.field(default_factory=dict)
    targets: Dict[str, float] = dataclasses.field(default_factory=dict)

    def validate(self):
        if self.iterations < 1:
            raise ValueError(f"iterations must be >= 1, got {self.iterations}")
        if self.execute_per_case < 0 or not self.execute_sample_dt_s > 0:
            raise ValueError("execute_per_case must be >= 0 and execute_sample_dt_s > 0")
        if len(self.acceleration_limits_rad_s2) != 2:
            raise ValueError("acceleration_limits_rad_s2 must hold two values (the original's and ours)")
        import ur5_planner
        unknown = [p for p in self.planners if p not in ur5_planner.planner_names()]
        if unknown:
            raise ValueError(f"unknown planners {unknown}; valid: {ur5_planner.planner_names()}")


def default_config_path() -> Path:
    return Path(__file__).resolve().parents[3] / "config" / "experiments" / "planning_sampling.yaml"


def load_config(path=None) -> PlanningSamplingConfig:
    return load_yaml_config(PlanningSamplingConfig, path or default_config_path())


def build(config: PlanningSamplingConfig, seed: int):
    """Scene (table, obstacles, the object) and planner."""
    import rovi_models
    import ur5_planner as up

    world = rovi_models.load_world()
    scene = up.PlanningScene(config=up.SceneConfig(padding_m=config.padding_m),
                             world_T_base=make_transform(config.robot_base_xyz_m))
    keep = {"table", *config.obstacles}
    scene.add_models((m.name, m.type, m.world_T_model) for m in world.models if m.name in keep)
    scene.add_model("object", config.object_model, make_transform(config.pick_locations_m[0]))
    planner = up.MotionPlanner(scene, up.PlannerConfig(
        max_planning_time_s=config.max_planning_time_s, planning_attempts=config.planning_attempts,
        motion_resolution_rad=config.motion_resolution_rad, simplify_time_s=config.simplify_time_s,
        time_parameterize=False, seed=seed, log_level="error", goal_approach_m=config.goal_approach_m,
        goal_approach_states=config.goal_approach_states, motion_check=config.motion_check,
        max_velocity_rad_s=config.max_velocity_rad_s, dt_s=config.dt_s))
    return scene, planner


def _torque_ratio(trajectory, dynamics, every: int = 10) -> float:
    if dynamics is None:
        return float("nan")
    tau_max = np.asarray(dynamics.TAU_MAX)
    worst = 0.0
    for i in range(0, len(trajectory.t_s), every):
        tau = dynamics.inverse_dynamics(trajectory.q_rad[i], trajectory.qd_rad_s[i], trajectory.qdd_rad_s2[i])
        worst = max(worst, float(np.max(np.abs(tau) / tau_max)))
    return worst


@dataclasses.dataclass
class ExecutionMetrics:
    """One trajectory run on bullet_sim's JointPositionController (in-process, physics stepped one step at a time)."""
    ok: bool                          # the controller finished the goal successfully
    error_code: int
    message: str
    executed_s: float                 # sim time from the command to the goal's end
    max_tracking_error_rad: float     # max over joints and cycles of |q_desired - q| (the controller's goal.max_error)
    max_effort_ratio: float           # max over joints and steps of |applied effort| / URDF effort limit
    saturated_cycles: int             # controller cycles with an effort clamped to its limit (any joint)
    contact_steps: Dict[str, int]     # per watched model: physics steps with a robot contact (distance <= 0)
    max_penetration_m: Dict[str, float]
    contact_links: Dict[str, List[str]] = dataclasses.field(default_factory=dict)   # robot links, per model

    def contacts(self, models) -> int:
        return int(sum(self.contact_steps.get(m, 0) for m in models))

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


class SimExecutor:
    """Runs joint trajectories in bullet_sim with the same static scene as the planning scene: the table and the
    given obstacles from the world file, the object (static, so every run sees the same scene), the robot at home.

    Each ``execute`` resets the world (robot at its initial joints = home, controllers restarted), sends the
    trajectory resampled every ``sample_dt_s`` (the controller interpolates quintically between samples, as the
    pipeline sends it) and records the tracking error, the effort ratio, effort saturation and robot contacts with
    every watched model measured with pybullet.getContactPoints after every physics step."""

    ARM_CONTROLLER = "ur5_joint_position_controller"

    def __init__(self, obstacles, object_model: Optional[str] = None, world_T_obj=None, sample_dt_s: float = 0.01):
        import pybullet
        from bullet_sim import load_workcell

        self._pb = pybullet
        self.sim = load_workcell(physics={"obstacles": True, "objects": False})
        self.sample_dt_s = float(sample_dt_s)
        known = set(self.sim.config.obstacle_models)
        missing = [o for o in obstacles if o not in self.sim.model_names()]
        if missing:
            raise ValueError(f"SimExecutor: obstacles {missing} are not in the sim's world (has {known})")
        for name in known - set(obstacles):
            if name in self.sim.model_names():
                self.sim.delete_model(name)
        self.watch = {name: self.sim.body_id(name) for name in ["table", *obstacles]}
        self._world_T_obj = None
        if object_model is not None:
            self._world_T_obj = np.asarray(world_T_obj if world_T_obj is not None else np.eye(4), dtype=float).copy()
            self.sim.spawn_model("object", object_model, self._world_T_obj, static=True)
            self.watch["object"] = self.sim.body_id("object")
        self.arm = self.sim.controller(self.ARM_CONTROLLER)
        hw = self.sim.hardware
        self._index = [hw.joint_names.index(n) for n in self.arm.joint_names]
        self._effort_limit = np.array([hw.handle(n).limits.effort for n in self.arm.joint_names])
        self._robot = self.sim.body_id(self.sim.config.robot_name)
        self._link_names = {index: name for name, index in self.sim.robot.links.items()}

    def world_T_base(self) -> np.ndarray:
        return self.sim.get_model_state(self.sim.config.robot_name)[0]

    def move_object(self, world_T_obj) -> None:
        """Put the object at world_T_obj for the next executions (reset_world would return it to its spawn pose)."""
        self._world_T_obj = np.asarray(world_T_obj, dtype=float).copy()
        self.sim.set_model_state("object", self._world_T_obj)

    def object_pose(self) -> Optional[np.ndarray]:
        """The object's pose in the sim now (None without an object)."""
        return self.sim.get_model_state("object")[0] if "object" in self.watch else None

    def execute(self, trajectory, timeout_margin_s: float = 3.0) -> ExecutionMetrics:
        """Run a ur5_planner.Trajectory (t_s, q_rad, qd_rad_s, qdd_rad_s2) from home."""
        return self.execute_samples(trajectory.t_s, trajectory.q_rad, trajectory.qd_rad_s, trajectory.qdd_rad_s2,
                                    timeout_margin_s)

    def execute_samples(self, t_s, q_rad, qd_rad_s, qdd_rad_s2=None, timeout_margin_s: float = 3.0) -> ExecutionMetrics:
        """Run joint samples (t_s from 0, the first at the home joints) from home: the world is reset first; the
        t = 0 sample is dropped (the controller starts from its current state), every k-th one sent so that they
        are about ``sample_dt_s`` apart, the last one always."""
        t = np.asarray(t_s, dtype=float)
        Q, V = np.asarray(q_rad, dtype=float), np.asarray(qd_rad_s, dtype=float)
        A = None if qdd_rad_s2 is None else np.asarray(qdd_rad_s2, dtype=float)
        step = max(1, int(round(self.sample_dt_s / max(t[1] - t[0], 1e-9)))) if len(t) > 1 else 1
        index = np.arange(step, len(t), step)
        if len(index) == 0 or index[-1] != len(t) - 1:
            index = np.append(index, len(t) - 1)
        self.sim.reset_world()                     # robot home, controllers restarted, models at their spawn poses
        if self._world_T_obj is not None:
            self.sim.set_model_state("object", self._world_T_obj)     # ... the object where move_object put it
        arm = self.arm
        saturation_before = int(np.sum(arm.saturation_count))
        goal = arm.make_goal(arm.validate_trajectory(arm.joint_names, t[index], Q[index], V[index],
                                                     () if A is None else A[index]))
        t0 = self.sim.time_s
        deadline = t0 + float(t[-1]) + arm.config.goal_time + timeout_margin_s
        steps = {name: 0 for name in self.watch}
        depth = {name: 0.0 for name in self.watch}
        effort_ratio = 0.0
        links: Dict[str, set] = {}
        arm.command_trajectory(goal)
        pb, c = self._pb, self.sim.client_id
        while not goal.done.is_set():
            if self.sim.time_s > deadline:
                goal.cancel()
                self.sim.step(1)
                break
            self.sim.step(1)
            effort = np.abs(np.asarray(self.sim.hardware.effort)[self._index])
            effort_ratio = max(effort_ratio, float(np.max(effort / self._effort_limit)))
            for name, body in self.watch.items():
                points = [p for p in pb.getContactPoints(bodyA=self._robot, bodyB=body, physicsClientId=c)
                          if p[8] <= 0.0]
                if points:
                    steps[name] += 1
                    depth[name] = max(depth[name], max(-p[8] for p in points))
                    links.setdefault(name, set()).update(self._link_names.get(p[3], str(p[3])) for p in points)
        code = int(goal.error_code) if goal.error_code is not None else -100
        return ExecutionMetrics(code == 0, code, goal.error_string or "", self.sim.time_s - t0,
                                float(goal.max_error), effort_ratio,
                                int(np.sum(arm.saturation_count)) - saturation_before, steps, depth,
                                {name: sorted(v) for name, v in links.items()})

    def close(self) -> None:
        self.sim.close()



def _plan_and_parameterize(planner, home, goal, name, reuse, acceleration_limits_rad_s2):
    """Plan, then time-parameterise the path at every acceleration limit: ``(result, [(trajectory or None,
    post-processing time [s])] per limit, replanned)``.

    As ``MotionPlanner.plan`` does for its own parameterisation, a path whose trajectory fails the certified
    re-check at some limit is planned once more in the time left (the planner's path passed its motion checks,
    but single-precision GJK can call a state 0.1 mm from an obstacle touching); the planning time then counts both
    plans."""
    result = planner.plan(home, goal, planner=name, reuse_roadmap=reuse)

    def parameterize_all(res):
        out = []
        for a_max in acceleration_limits_rad_s2:
            planner.config.max_acceleration_rad_s2 = a_max
            planner.parameterize(res, goal)
            out.append((res.trajectory, res.parameterization_time_s))
            res.trajectory = None
            res.status = type(res.status).EXACT      # parameterize marks a failed one INVALID_TRAJECTORY
        return out

    if not result.success:
        return result, [], False
    trajectories = parameterize_all(result)
    time_left_s = planner.config.max_planning_time_s - result.planning_time_s
    if any(t is None for t, _ in trajectories) and time_left_s > 0.0:
        retry = planner.plan(home, goal, planner=name, reuse_roadmap=reuse, max_planning_time_s=time_left_s)
        retry.planning_time_s += result.planning_time_s
        if not retry.success:
            return retry, [], True
        return retry, parameterize_all(retry), True
    return result, trajectories, False

def run(config: PlanningSamplingConfig, out_dir, seed: int, *, with_plots: bool = True) -> dict:
    import ur5_planner as up
    from ur5_planner.grasp import get_tcp_given_pose
    from ur5_planner.smoothing import time_lower_bound

    try:
        import ur5_dynamics as dynamics
    except Exception:  # pylint: disable=broad-except  (a stale build must not stop the planning study)
        dynamics = None
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    scene, planner = build(config, seed)
    executor = None
    if config.execute_per_case > 0:
        executor = SimExecutor(config.obstacles, config.object_model, make_transform(config.pick_locations_m[0]),
                               config.execute_sample_dt_s)
    log = TrialLog(out / "trials.csv", FIELDS)
    home = np.asarray(config.home_q_rad)
    rows, examples = [], {}
    trial = 0
    t_start = time.time()
    for location, pick in enumerate(config.pick_locations_m):
        world_T_obj = make_transform(pick)
        scene.move_object("object", world_T_obj)          # a scene change: roadmaps are dropped
        if executor is not None:
            executor.move_object(world_T_obj)
        base_T_tcp = get_tcp_given_pose(world_T_obj, make_transform(config.grasp_offset_m), scene.world_T_base)
        goal = up.PoseGoal(base_T_tcp, config.position_tolerance_m, config.orientation_tolerance_rad)
        for name in config.planners:
            modes = config.roadmap_reuse if name in ("PRM", "LazyPRM", "PRMstar", "LazyPRMstar") else [False]
            for reuse in modes:
                planner.clear_roadmaps()
                for iteration in range(config.iterations):
                    result, trajectories, replanned = _plan_and_parameterize(
                        planner, home, goal, name, reuse, config.acceleration_limits_rad_s2)
                    row = {"trial": trial, "location": location, "planner": name, "reuse": reuse,
                           "iteration": iteration, "status": result.status.name, "success": result.success,
                           "planning_time_s": result.planning_time_s, "goal_time_s": result.goal_time_s,
                           "query_time_s": result.query_time_s, "simplify_time_s": result.simplify_time_s,
                           "attempts": result.attempts, "roadmap_reused": result.roadmap_reused,
                           "roadmap_vertices": result.roadmap_vertices, "path_length_rad": result.path_length_rad,
                           "replanned": replanned}
                    if result.success:
                        for i, a_max in enumerate(config.acceleration_limits_rad_s2):
                            traj, postprocess_time_s = trajectories[i]
                            ok = traj is not None
                            row[f"postprocess_time_s_a{i}"] = postprocess_time_s
                            row[f"lower_bound_s_a{i}"] = time_lower_bound(
                                home, traj.q_rad[-1] if ok else result.path_q_rad[-1], config.max_velocity_rad_s,
                                a_max)
                            row[f"duration_s_a{i}"] = traj.duration_s if ok else float("nan")
                            row[f"within_limits_a{i}"] = ok and traj.within_limits(config.max_velocity_rad_s, a_max) \
                                and planner.within_joint_limits(traj.q_rad)
                            rv, ra = traj.limit_ratios(config.max_velocity_rad_s, a_max) if ok else (np.nan, np.nan)
                            row[f"max_velocity_ratio_a{i}"], row[f"max_acceleration_ratio_a{i}"] = rv, ra
                            row[f"collision_free_a{i}"] = ok and planner.trajectory_is_valid(traj)
                            row[f"max_torque_ratio_a{i}"] = _torque_ratio(traj, dynamics) if ok else float("nan")
                            row[f"method_a{i}"] = traj.method if ok else ""
                            row[f"executed_a{i}"] = False
                            if ok and executor is not None and iteration < config.execute_per_case:
                                m = executor.execute(traj)
                                row.update({f"executed_a{i}": True, f"exec_ok_a{i}": m.ok,
                                            f"tracking_error_rad_a{i}": m.max_tracking_error_rad,
                                            f"effort_ratio_a{i}": m.max_effort_ratio,
                                            f"saturated_cycles_a{i}": m.saturated_cycles,
                                            f"obstacle_contacts_a{i}": m.contacts(config.obstacles),
                                            f"table_contacts_a{i}": m.contacts(["table"]),
                                            f"object_contacts_a{i}": m.contacts(["object"]),
                                            f"contact_links_a{i}": ";".join(f"{k}:{'+'.join(v)}" for k, v in
                                                                            m.contact_links.items())})
                            if ok and i == 0:
                                dense = traj.q_rad[::20]
                                tcp = np.array([planner.base_T_tcp(q)[:3, 3] for q in np.vstack([dense,
                                                                                               traj.q_rad[-1:]])])
                                row["tcp_path_length_m"] = float(np.sum(np.linalg.norm(np.diff(tcp, axis=0), axis=1)))
                                row["goal_position_error_m"] = float(np.linalg.norm(tcp[-1] - base_T_tcp[:3, 3]))
                                if iteration == 0 and not reuse:
                                    examples[(name, location, 0)] = (traj, tcp + scene.world_T_base[:3, 3])
                    log.append(row)
                    rows.append(row)
                    trial += 1
    if executor is not None:
        executor.close()
    summary = summarize(config, rows, seed, time.time() - t_start, dynamics is not None)
    (out / "summary.json").write_text(json.dumps(finite_or_none(summary), indent=2, allow_nan=False))
    if with_plots:
        write_plots(out, config, rows, examples)
    return summary


def read_trials(path) -> list:
    """Typed rows of a trials.csv (e.g. of a run that was stopped early)."""
    import csv
    typed = []
    with Path(path).open(newline="") as handle:
        for row in csv.DictReader(handle):
            out = {}
            for key, value in row.items():
                if value in ("True", "False"):
                    out[key] = value == "True"
                elif key in ("trial", "location", "iteration", "attempts", "roadmap_vertices") or \
                        key.split("_a")[0] in ("saturated_cycles", "obstacle_contacts", "table_contacts",
                                               "object_contacts"):
                    out[key] = int(float(value)) if value not in ("", None) else None
                elif key in ("planner", "status", "method_a0", "method_a1", "contact_links_a0", "contact_links_a1"):
                    out[key] = value
                else:
                    out[key] = float(value) if value not in ("", None) else None
            typed.append(out)
    return typed


def _group(rows, **match):
    return [r for r in rows if all(r[k] == v for k, v in match.items())]


def _succeeded(row) -> bool:
    """An exact plan whose trajectories (both acceleration limits) passed the collision re-check."""
    return bool(row["success"] and row.get("collision_free_a0") and row.get("collision_free_a1"))


def _stats(rows, prefix=""):
    ok = [r for r in rows if _succeeded(r)]
    lo, hi = wilson_interval(len(ok), len(rows)) if rows else (None, None)
    out = {"queries": len(rows), "successes": len(ok), "success_rate": len(ok) / len(rows) if rows else None,
           "success_rate_95ci": [lo, hi], "planning_time_s": describe(r["planning_time_s"] for r in rows),
           "goal_time_s": describe(r.get("goal_time_s") for r in rows),
           "query_time_s": describe(r.get("query_time_s") for r in rows),
           "path_length_rad": describe(r["path_length_rad"] for r in ok),
           "tcp_path_length_m": describe(r.get("tcp_path_length_m") for r in ok)}
    for i in range(2):
        out[f"duration_s_a{i}"] = describe(r.get(f"duration_s_a{i}") for r in ok)
        out[f"lower_bound_s_a{i}"] = describe(r.get(f"lower_bound_s_a{i}") for r in ok)
        out[f"postprocess_time_s_a{i}"] = describe(r.get(f"postprocess_time_s_a{i}") for r in ok)
        out[f"max_velocity_ratio_a{i}"] = describe(r.get(f"max_velocity_ratio_a{i}") for r in ok)["max"]
        out[f"max_acceleration_ratio_a{i}"] = describe(r.get(f"max_acceleration_ratio_a{i}") for r in ok)["max"]
        executed = [r for r in ok if r.get(f"executed_a{i}")]
        out[f"execution_a{i}"] = {
            "executed": len(executed),
            "controller_succeeded": sum(bool(r.get(f"exec_ok_a{i}")) for r in executed),
            "tracking_error_rad": describe(r.get(f"tracking_error_rad_a{i}") for r in executed),
            "max_effort_ratio": describe(r.get(f"effort_ratio_a{i}") for r in executed)["max"],
            "saturated_cycles": int(sum(r.get(f"saturated_cycles_a{i}") or 0 for r in executed)),
            "obstacle_contact_steps": int(sum(r.get(f"obstacle_contacts_a{i}") or 0 for r in executed)),
            "table_contact_steps": int(sum(r.get(f"table_contacts_a{i}") or 0 for r in executed)),
            "object_contact_steps": int(sum(r.get(f"object_contacts_a{i}") or 0 for r in executed)),
            "trajectories_with_obstacle_contact": sum((r.get(f"obstacle_contacts_a{i}") or 0) > 0 for r in executed),
        }
        out[f"all_within_limits_a{i}"] = all(r.get(f"within_limits_a{i}") for r in ok)
        out[f"all_collision_free_a{i}"] = all(r.get(f"collision_free_a{i}") for r in ok)
        out[f"max_torque_ratio_a{i}"] = describe(r.get(f"max_torque_ratio_a{i}") for r in ok)["max"]
    return out


def summarize(config, rows, seed, wall_s, have_dynamics) -> dict:
    groups = {}
    for name in config.planners:
        for reuse in sorted({r["reuse"] for r in _group(rows, planner=name)}):
            key = f"{name}{'_reuse' if reuse else ''}"
            subset = _group(rows, planner=name, reuse=reuse)
            groups[key] = {"all": _stats(subset),
                           "per_location": [_stats(_group(subset, location=k))
                                            for k in range(len(config.pick_locations_m))]}
    without_reuse = [r for r in rows if not r["reuse"]]
    a0, a1 = config.acceleration_limits_rad_s2
    t = config.targets
    checks = {}
    for key, g in groups.items():
        s = g["all"]
        checks[key] = {
            "success_100_percent": s["success_rate"] == t.get("success_rate", 1.0),
            "median_planning_time_s": s["planning_time_s"]["median"],
            "median_planning_time_within_target": (s["planning_time_s"]["median"] or 1e9)
            <= t.get("median_planning_time_s", 0.02),
            "median_query_time_s": s["query_time_s"]["median"],
            "median_query_time_within_target": (s["query_time_s"]["median"] or 1e9)
            <= t.get("median_planning_time_s", 0.02),
            f"median_duration_s_at_{a0}": s["duration_s_a0"]["median"],
            "median_duration_original_limits_within_target": (s["duration_s_a0"]["median"] or 1e9)
            <= t.get("median_duration_original_limits_s", 4.0),
            f"median_duration_s_at_{a1}": s["duration_s_a1"]["median"],
            "median_duration_our_limits_within_target": (s["duration_s_a1"]["median"] or 1e9)
            <= t.get("median_duration_our_limits_s", 2.5),
            "limits_respected": s["all_within_limits_a0"] and s["all_within_limits_a1"],
            f"max_torque_ratio_at_{a1}": s["max_torque_ratio_a1"],
            "torques_within_limits": (s["max_torque_ratio_a1"] or 0.0) <= 1.0,
            "trajectories_collision_free": s["all_collision_free_a0"] and s["all_collision_free_a1"],
            "executed": s["execution_a0"]["executed"] + s["execution_a1"]["executed"],
            "executed_obstacle_contacts": s["execution_a0"]["obstacle_contact_steps"]
            + s["execution_a1"]["obstacle_contact_steps"],
            "executed_without_saturation": s["execution_a0"]["saturated_cycles"] + s["execution_a1"]["saturated_cycles"]
            == 0}
    return {
        "experiment": "planning_sampling",
        "seed": seed,
        "software_version": software_version(),
        "config": to_dict(config),
        "wall_time_s": wall_s,
        "queries": len(rows),
        "queries_without_reuse": len(without_reuse),
        "success_without_reuse": sum(r["success"] for r in without_reuse),
        "groups": groups,
        "targets": checks,
        "reference_original": config.reference,
        "acceleration_limits_rad_s2": {"original": a0, "ours": a1},
        "torque_check": ("max |tau| / tau_max over every 10th sample, ur5_dynamics.inverse_dynamics (with the "
                         "gripper payload)") if have_dynamics else "not done: ur5_dynamics not importable",
        "sim_execution": (f"the first {config.execute_per_case} queries of every (planner, mode, location), at both "
                          "acceleration limits, run in bullet_sim (in-process) on ur5_joint_position_controller with "
                          "the table, the obstacles and the object (static) as in the planning scene; samples every "
                          f"{config.execute_sample_dt_s} s; contacts = physics steps with a robot contact point "
                          "(pybullet.getContactPoints, distance <= 0); tracking error = the controller's max "
                          "|q_desired - q|; effort ratio = max |applied effort| / URDF limit")
        if config.execute_per_case > 0 else "not done (execute_per_case = 0 / --no-execute)",
        "notes": "planning_time_s is the OMPL solve time (all attempts; with goal_approach_m > 0 it includes the "
                 "lazily prepared approach states); goal_time_s the IK seeds before it; query_time_s their sum. "
                 "Simplification (simplify_time_s) and post-processing (postprocess_time_s_a*: smooth candidates, "
                 "TOPP-RA, limit and collision re-checks, per acceleration limit) are not included in them. "
                 "lower_bound_s: max_j rest-to-rest time of |q_goal_j - q_home_j| for the chosen goal state. "
                 "Trajectories are "
                 "re-checked with the certified (exact) path check on their samples. SBL is not a roadmap planner, "
                 "so it runs without reuse.",
    }


def write_plots(out: Path, config, rows, examples) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = [f"x = {p[0]:.2f}" for p in config.pick_locations_m]
    keys = sorted({(r["planner"], r["reuse"]) for r in rows})
    for name, reuse in keys:      # Figs. 14 / 15: per planner, per location
        subset = _group(rows, planner=name, reuse=reuse)
        fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
        ax3 = fig.add_subplot(1, 3, 1, projection="3d")
        axes[0].remove()
        for k in range(len(labels)):
            example = examples.get((name, k, 0))
            if example is not None:
                xyz = example[1]
                ax3.plot(xyz[:, 0], xyz[:, 1], xyz[:, 2], label=labels[k])
        ax3.set_xlabel("x [m]"), ax3.set_ylabel("y [m]"), ax3.set_zlabel("z [m]")
        ax3.set_title("TCP paths (first query)")
        ax3.legend(fontsize=7)
        axes[1].boxplot([[1000 * (r.get("query_time_s") or r["planning_time_s"]) for r in _group(subset, location=k)]
                         for k in range(3)], tick_labels=labels)
        axes[1].set_ylabel("planning time (goal + solve) [ms]")
        axes[1].set_title(f"{name}{' (roadmap reuse)' if reuse else ''}: planning time")
        for i, a in enumerate(config.acceleration_limits_rad_s2):
            axes[2].boxplot([[r[f"duration_s_a{i}"] for r in _group(subset, location=k) if _timed(r, i)]
                             for k in range(3)], positions=np.arange(3) * 3 + i + 1, widths=0.8,
                            tick_labels=[f"{lab}\na={a:g}" for lab in labels])
        axes[2].set_ylabel("trajectory duration [s]")
        axes[2].set_title("duration (a in rad/s², v = π rad/s)")
        axes[2].tick_params(axis="x", labelsize=7)
        fig.tight_layout()
        fig.savefig(out / f"fig_{name}{'_reuse' if reuse else ''}.png", dpi=120)
        plt.close(fig)
    write_comparison_plot(out, config, rows)


def _timed(row, i) -> bool:
    """The query succeeded and has a finite duration at acceleration limit i."""
    value = row.get(f"duration_s_a{i}")
    return bool(row["success"]) and value is not None and bool(np.isfinite(value))


def write_comparison_plot(out: Path, config, rows) -> None:
    """Fig. 16: planning time and durations of every planner, accumulated over the locations."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = sorted({(r["planner"], r["reuse"]) for r in rows})
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    names = [f"{n}{' reuse' if r else ''}" for n, r in keys]
    axes[0].boxplot([[1000 * (x.get("query_time_s") or x["planning_time_s"]) for x in _group(rows, planner=n, reuse=r)]
                     for n, r in keys], tick_labels=names)
    axes[0].set_yscale("log")
    axes[0].set_ylabel("planning time (goal + solve) [ms]")
    for i, a in enumerate(config.acceleration_limits_rad_s2):
        axes[1 + i].boxplot([[x[f"duration_s_a{i}"] for x in _group(rows, planner=n, reuse=r) if _timed(x, i)]
                             for n, r in keys], tick_labels=names)
        axes[1 + i].set_ylabel(f"duration [s] at a = {a:g} rad/s²")
    for ax in axes:
        ax.tick_params(axis="x", labelsize=8)
    fig.tight_layout()
    fig.savefig(out / "fig_comparison.png", dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="planning_sampling", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True, type=Path, help="output folder (created if missing)")
    parser.add_argument("--seed", type=int, default=0, help="OMPL seed (default 0)")
    parser.add_argument("--config", type=Path, default=None, help=f"experiment YAML (default {default_config_path()})")
    parser.add_argument("--iterations", type=int, default=None, help="queries per case (default: config, 50)")
    parser.add_argument("--planners", nargs="+", default=None, help="planner names (default: config, PRM SBL)")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    parser.add_argument("--execute", type=int, default=None, metavar="N",
                        help="run the first N queries of every (planner, mode, location) in bullet_sim at both "
                             "acceleration limits and record tracking error, effort ratio and contacts (default: "
                             "config execute_per_case, 10; 0 = off)")
    parser.add_argument("--no-execute", action="store_true", help="same as --execute 0")
    parser.add_argument("--summarize-only", action="store_true",
                        help="recompute summary.json and plots from an existing OUT/trials.csv (e.g. a stopped run)")
    args = parser.parse_args(argv)
    try:
        config = load_config(args.config)
        if args.iterations is not None:
            config = dataclasses.replace(config, iterations=args.iterations)
        if args.planners is not None:
            config = dataclasses.replace(config, planners=list(args.planners))
        if args.execute is not None or args.no_execute:
            config = dataclasses.replace(config, execute_per_case=0 if args.no_execute else args.execute)
        config.validate()
    except (ConfigError, ValueError) as error:
        print(f"planning_sampling: {error}", file=sys.stderr)
        return 2
    if args.summarize_only:
        rows = read_trials(args.out / "trials.csv")
        summary = summarize(config, rows, args.seed, float("nan"), True)
        summary["note_partial"] = f"recomputed from {len(rows)} logged trials (--summarize-only)"
        (args.out / "summary.json").write_text(json.dumps(finite_or_none(summary), indent=2, allow_nan=False))
        if not args.no_plots:
            write_plots(args.out, config, rows, {})
    else:
        summary = run(config, args.out, args.seed, with_plots=not args.no_plots)
    for key, check in summary["targets"].items():
        print(f"{key:16s} " + ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                                        for k, v in check.items()))
    print(f"results in {args.out}")
    return 0 if all(c["success_100_percent"] and c["limits_respected"] for c in summary["targets"].values()) else 1
