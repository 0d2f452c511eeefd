"""One planning_sampling query: plan from home to the side grasp, time-parameterise the path at both acceleration
limits, check limits, collisions and torques, and run the first queries of every case in bullet_sim.

The queries run in the plan's order in one process: the object moves when the location changes (a scene change
drops the roadmaps) and the roadmaps are cleared at the start of every (location, planner, mode) case, so a
roadmap planner with reuse keeps its roadmap across the case's iterations."""
from __future__ import annotations

import csv
import dataclasses
from pathlib import Path
from typing import Optional

import numpy as np

from ros_utils.transforms import make_transform
from rovi_system.experiments.planning_sampling.execution import SimExecutor


def build(config, seed: int):
    """Scene (table, obstacles, the object) and planner."""
    import rovi_models  # pylint: disable=import-outside-toplevel
    import ur5_planner as up  # pylint: disable=import-outside-toplevel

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


@dataclasses.dataclass
class Context:
    """What the queries share: the planning scene and planner, the sim, the dynamics, the case in progress."""
    scene: object
    planner: object
    executor: Optional[SimExecutor]
    dynamics: Optional[object]          # ur5_dynamics, or None (no torque check)
    out_dir: Path
    location: Optional[int] = None      # the object's location in the scenes now
    case: Optional[tuple] = None        # (location, planner, reuse) whose roadmap the planner holds
    goal: Optional[object] = None
    base_T_tcp: Optional[np.ndarray] = None

    def close(self) -> None:
        if self.executor is not None:
            self.executor.close()


def setup(config, args, out_dir) -> Context:
    try:
        import ur5_dynamics as dynamics  # pylint: disable=import-outside-toplevel
    except Exception:  # pylint: disable=broad-except  (a stale build must not stop the planning study)
        dynamics = None
    scene, planner = build(config, args.seed)
    executor = None
    if config.execute_per_case > 0 and not getattr(args, "summarize_only", False):
        executor = SimExecutor(config.obstacles, config.object_model, make_transform(config.pick_locations_m[0]),
                               config.execute_sample_dt_s)
    return Context(scene, planner, executor, dynamics, Path(out_dir))


def _move_to(ctx: Context, config, location: int) -> None:
    """The object at `location` in the planning scene and the sim, and the grasp goal there."""
    import ur5_planner as up  # pylint: disable=import-outside-toplevel
    from ur5_planner.grasp import get_tcp_given_pose  # pylint: disable=import-outside-toplevel

    world_T_obj = make_transform(config.pick_locations_m[location])
    ctx.scene.move_object("object", world_T_obj)          # a scene change: roadmaps are dropped
    if ctx.executor is not None:
        ctx.executor.move_object(world_T_obj)
    ctx.base_T_tcp = get_tcp_given_pose(world_T_obj, make_transform(config.grasp_offset_m), ctx.scene.world_T_base)
    ctx.goal = up.PoseGoal(ctx.base_T_tcp, config.position_tolerance_m, config.orientation_tolerance_rad)
    ctx.location = location


def torque_ratio(trajectory, dynamics, every: int = 10) -> float:
    """max |tau| / tau_max over every `every`-th sample by inverse dynamics (NaN without ur5_dynamics)."""
    if dynamics is None:
        return float("nan")
    tau_max = np.asarray(dynamics.TAU_MAX)
    worst = 0.0
    for i in range(0, len(trajectory.t_s), every):
        tau = dynamics.inverse_dynamics(trajectory.q_rad[i], trajectory.qd_rad_s[i], trajectory.qdd_rad_s2[i])
        worst = max(worst, float(np.max(np.abs(tau) / tau_max)))
    return worst


def plan_and_parameterize(planner, home, goal, name, reuse, acceleration_limits_rad_s2):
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


def _execution_fields(ctx: Context, config, traj, i: int) -> dict:
    m = ctx.executor.execute(traj)
    return {f"executed_a{i}": True, f"exec_ok_a{i}": m.ok, f"tracking_error_rad_a{i}": m.max_tracking_error_rad,
            f"effort_ratio_a{i}": m.max_effort_ratio, f"saturated_cycles_a{i}": m.saturated_cycles,
            f"obstacle_contacts_a{i}": m.contacts(config.obstacles), f"table_contacts_a{i}": m.contacts(["table"]),
            f"object_contacts_a{i}": m.contacts(["object"]),
            f"contact_links_a{i}": ";".join(f"{k}:{'+'.join(v)}" for k, v in m.contact_links.items())}


def _limit_fields(ctx: Context, config, result, traj, postprocess_time_s, i: int, a_max: float) -> dict:
    """The columns of one acceleration limit (the trajectory None: its parameterisation failed)."""
    from ur5_planner.smoothing import time_lower_bound  # pylint: disable=import-outside-toplevel

    ok = traj is not None
    home = np.asarray(config.home_q_rad)
    rv, ra = traj.limit_ratios(config.max_velocity_rad_s, a_max) if ok else (np.nan, np.nan)
    return {
        f"postprocess_time_s_a{i}": postprocess_time_s,
        f"lower_bound_s_a{i}": time_lower_bound(home, traj.q_rad[-1] if ok else result.path_q_rad[-1],
                                                config.max_velocity_rad_s, a_max),
        f"duration_s_a{i}": traj.duration_s if ok else float("nan"),
        f"within_limits_a{i}": ok and traj.within_limits(config.max_velocity_rad_s, a_max)
        and ctx.planner.within_joint_limits(traj.q_rad),
        f"max_velocity_ratio_a{i}": rv, f"max_acceleration_ratio_a{i}": ra,
        f"collision_free_a{i}": ok and ctx.planner.trajectory_is_valid(traj),
        f"max_torque_ratio_a{i}": torque_ratio(traj, ctx.dynamics) if ok else float("nan"),
        f"method_a{i}": traj.method if ok else "",
        f"executed_a{i}": False,
    }


def _tcp_fields(ctx: Context, traj) -> tuple:
    """TCP path length and goal position error of the trajectory (every 20th sample and the last), and the path."""
    dense = np.vstack([traj.q_rad[::20], traj.q_rad[-1:]])
    tcp = np.array([ctx.planner.base_T_tcp(q)[:3, 3] for q in dense])
    return {"tcp_path_length_m": float(np.sum(np.linalg.norm(np.diff(tcp, axis=0), axis=1))),
            "goal_position_error_m": float(np.linalg.norm(tcp[-1] - ctx.base_T_tcp[:3, 3]))}, tcp


def example_path_file(out_dir: Path, planner: str, location: int) -> Path:
    """The first query's TCP path (world frame) of a planner without reuse at a location, for the figures."""
    return Path(out_dir) / f"tcp_path_{planner}_loc{location}.csv"


def _write_example(ctx: Context, planner: str, location: int, tcp_base) -> None:
    world = tcp_base + ctx.scene.world_T_base[:3, 3]
    with example_path_file(ctx.out_dir, planner, location).open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["x_m", "y_m", "z_m"])
        writer.writerows([f"{v:.6f}" for v in p] for p in world)


def trial(ctx: Context, config, key: dict) -> dict:
    """One query of case (location, planner, reuse), iteration `iteration`."""
    location, name, reuse, iteration = key["location"], key["planner"], key["reuse"], key["iteration"]
    if ctx.location != location:
        _move_to(ctx, config, location)
    if ctx.case != (location, name, reuse):
        ctx.planner.clear_roadmaps()
        ctx.case = (location, name, reuse)
    result, trajectories, replanned = plan_and_parameterize(
        ctx.planner, np.asarray(config.home_q_rad), ctx.goal, name, reuse, config.acceleration_limits_rad_s2)
    row = dict(key, status=result.status.name, success=result.success, planning_time_s=result.planning_time_s,
               goal_time_s=result.goal_time_s, query_time_s=result.query_time_s,
               simplify_time_s=result.simplify_time_s, attempts=result.attempts,
               roadmap_reused=result.roadmap_reused, roadmap_vertices=result.roadmap_vertices,
               path_length_rad=result.path_length_rad, replanned=replanned)
    if not result.success:
        return row
    for i, a_max in enumerate(config.acceleration_limits_rad_s2):
        traj, postprocess_time_s = trajectories[i]
        row.update(_limit_fields(ctx, config, result, traj, postprocess_time_s, i, a_max))
        if traj is not None and ctx.executor is not None and iteration < config.execute_per_case:
            row.update(_execution_fields(ctx, config, traj, i))
        if traj is not None and i == 0:
            tcp_fields, tcp = _tcp_fields(ctx, traj)
            row.update(tcp_fields)
            if iteration == 0 and not reuse:
                _write_example(ctx, name, location, tcp)
    return row
