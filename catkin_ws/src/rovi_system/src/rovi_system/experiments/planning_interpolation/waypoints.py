"""The spec's 7 flange waypoints per pick location, the start poses, the two interpolation methods and the IK
branches of a pose (workcell-spec §4.3)."""
from __future__ import annotations

import numpy as np

from ros_utils.transforms import check_rigid, invert, make_transform, rot_z


def home_base_T_ee(config, kinematics) -> np.ndarray:
    """The flange at the home joints, by the project's FK."""
    return np.asarray(kinematics.fwd_kin(np.asarray(config.home_q_rad, dtype=float)), dtype=float)


def world_T_base(config) -> np.ndarray:
    return make_transform(config.robot_base_xyz_m) @ rot_z(config.robot_base_yaw_rad)


def waypoints_base_T_ee(config, pick_index: int, start_base_T_ee) -> np.ndarray:
    """The 7 flange waypoints (7, 4, 4) in the robot base: the start, the 4 TCP via points, pre-pick and pick.

    Every TCP target has the identity orientation in the world (the side grasp); the flange pose follows as
    base_T_ee = base_T_world @ world_T_tcp @ tcp_T_ee (the original's get_ee_given_pose_at_tcp).
    """
    if not 0 <= pick_index < len(config.pick_locations_m):
        raise ValueError(f"pick_index must be in [0, {len(config.pick_locations_m)}), got {pick_index}")
    base_T_world = invert(world_T_base(config))
    tcp_T_ee = invert(make_transform(config.ee_T_tcp_xyz_m))
    world_T_obj = make_transform(config.pick_locations_m[pick_index])
    world_T_tcps = [make_transform(p) for p in config.via_points_tcp_m]
    world_T_tcps += [world_T_obj @ make_transform(config.pre_pick_offset_m),
                     world_T_obj @ make_transform(config.pick_offset_m)]
    rows = [check_rigid(np.asarray(start_base_T_ee, dtype=float), "start_base_T_ee", tol=1e-5)]
    rows += [base_T_world @ world_T_tcp @ tcp_T_ee for world_T_tcp in world_T_tcps]
    return np.array(rows)


def start_pose(config, start: str, pick_index: int, home_T) -> np.ndarray:
    """Waypoint row 0: the home flange pose, or the original's logged start of that pick location."""
    if start == "home":
        return home_T
    pose = config.original_start_base_T_ee[pick_index]
    return make_transform(pose.xyz, R=pose.R)


def plan(rp, method: str, waypoints, config):
    """The rovi_planner trajectory through the waypoints: "lin" stops at every one, "par" rounds the corners."""
    if method == "lin":
        return rp.traj_lin(waypoints, config.v_max_m_s, config.a_max_m_s2, config.eq_radius_m)
    return rp.traj_par(waypoints, config.v_max_m_s, config.a_max_m_s2, config.corner_radius_m, config.eq_radius_m)


def start_candidates(kinematics, base_T_ee) -> np.ndarray:
    """Every IK solution of a pose, each joint at +-pi also in its other representation (within [-pi, pi])."""
    solutions, counts = kinematics.inv_kin_batch(np.asarray(base_T_ee, dtype=float)[None])
    out = []
    for q in np.asarray(solutions)[0][: int(np.asarray(counts)[0])]:
        variants = [np.array(q, dtype=float)]
        for j in np.flatnonzero(np.abs(np.abs(q) - np.pi) <= 1e-6):
            variants += [np.where(np.arange(6) == j, -v[j], v) for v in variants]
        out.extend(variants)
    return np.array(out)


def wrist_centre_radius_m(poses_base_T_ee, d6_m: float) -> np.ndarray:
    """Distance of the wrist centre (flange minus d6 along the flange +y approach axis, the joint-6 axis) from the
    base z axis, per pose. The UR5's analytic IK has no solution where it is below d4 (shoulder singularity)."""
    P = np.asarray(poses_base_T_ee, dtype=float)
    wc = P[:, :3, 3] - d6_m * P[:, :3, 1]
    return np.hypot(wc[:, 0], wc[:, 1])
