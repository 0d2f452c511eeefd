"""Kinematic feasibility (no dynamics): could any joint trajectory through the spec's waypoints be executed?

Every IK solution of the start pose as q0 of the nearest-solution rule, each conversion's status and its contacts
with the table and each obstacle, the wrist centre's distance from the base axis against d4 (the shoulder
singularity, where the IK has no solution), the waypoints inside an obstacle, and the labelled joint_move_to_orient
variant.
"""
from __future__ import annotations

from typing import Dict, List, Tuple

import numpy as np

from rovi_system.experiments.planning_interpolation.config import METHODS
from rovi_system.experiments.planning_interpolation.scene import SweepScene, sweep, waypoint_obstacle_report
from rovi_system.experiments.planning_interpolation.waypoints import plan, start_candidates, wrist_centre_radius_m

FEASIBILITY_FIELDS = ["pick_index", "method", "branch", "is_home_joints", "status", "unreachable_samples",
                      "max_qd_ratio", "model", "contact_samples", "checked_samples", "first_contact_s",
                      "min_distance_m", "min_link", "contact_links"]


def _obstacles_free(hits, config) -> bool:
    return hits is not None and all(hits[m]["contact_samples"] == 0 for m in config.feasibility_obstacles)


def _branch_entry(rp, config, kinematics, scene, traj, b, q0) -> dict:
    """One IK branch of the start as q0: its conversion and its kinematic contacts."""
    result = rp.to_joint_trajectory(traj, config.joint_dt_s, q0, kinematics=kinematics)
    hits = sweep(scene, result.times_s, result.q_rad, config.feasibility_stride)
    table_free = hits["table"]["contact_samples"] == 0
    return {
        "branch": b, "q0_rad": [round(float(v), 4) for v in q0],
        "is_home_joints": bool(np.allclose(q0, np.asarray(config.home_q_rad, dtype=float), atol=1e-3)),
        "status": result.status.name, "unreachable_samples": int(len(result.unreachable_indices)),
        "max_qd_ratio": float(np.nanmax(result.max_abs_qd_rad_s / result.qd_limit_rad_s)),
        "end_q_rad": [round(float(v), 4) for v in result.q_rad[-1]],
        "contacts": hits,
        "feasible_original_scene": bool(result.ok and table_free),
        "feasible_with_obstacles": bool(result.ok and table_free and _obstacles_free(hits, config)),
    }


def _csv_rows(pick, method, entry) -> List[dict]:
    """feasibility.csv: one row per (branch, model)."""
    return [{"pick_index": pick, "method": method, "branch": entry["branch"],
             "is_home_joints": int(entry["is_home_joints"]), "status": entry["status"],
             "unreachable_samples": entry["unreachable_samples"], "max_qd_ratio": f"{entry['max_qd_ratio']:.4g}",
             "model": m, "contact_samples": h["contact_samples"], "checked_samples": h["checked_samples"],
             "first_contact_s": "" if h["first_contact_s"] is None else f"{h['first_contact_s']:.2f}",
             "min_distance_m": "" if h["min_distance_m"] is None else f"{h['min_distance_m']:.4f}",
             "min_link": h["min_link"] or "", "contact_links": " ".join(h["contact_links"])}
            for m, h in entry["contacts"].items()]


def _trajectory_entry(rp, config, kinematics, scene, W, pick, method, rows) -> Tuple[dict, object]:
    """One home-start trajectory: every start branch, the shoulder singularity, the variant; CSV rows appended."""
    d4, d6 = float(kinematics.DH["d4"]), float(kinematics.DH["d6"])
    traj = plan(rp, method, W, config)
    _, poses = traj.sample(config.joint_dt_s)
    radius = wrist_centre_radius_m(poses, d6)
    branches = []
    for b, q0 in enumerate(start_candidates(kinematics, W[0])):
        branches.append(_branch_entry(rp, config, kinematics, scene, traj, b, q0))
        rows.extend(_csv_rows(pick, method, branches[-1]))
    entry = {
        "pick_index": pick, "method": method,
        "min_wrist_centre_radius_m": float(radius.min()),
        "min_wrist_centre_radius_at_s": float(config.joint_dt_s * int(np.argmin(radius))),
        "d4_m": d4, "samples_inside_shoulder_singularity": int((radius < d4).sum()),
        "branches": branches,
        "any_branch_feasible_original_scene": any(e["feasible_original_scene"] for e in branches),
        "any_branch_feasible_with_obstacles": any(e["feasible_with_obstacles"] for e in branches),
    }
    samples = None
    if config.variant:
        entry["variant"], samples = joint_move_variant(rp, config, kinematics, scene, W, method)
    return entry, samples


def feasibility_study(rp, config, kinematics, waypoints, pick_indices,
                      scene: SweepScene) -> Tuple[dict, List[dict], Dict[tuple, tuple]]:
    """For every home-start trajectory: the IK branches of the start pose as q0 of the nearest rule, each one's
    conversion status, joint-velocity ratio and kinematic contacts with the table and each obstacle; the shoulder
    singularity along the Cartesian path; the waypoints inside obstacles; with ``variant`` the joint_move_to_orient
    variant. Returns (summary, feasibility.csv rows, {(pick, method): variant joint samples (t, q, qd)})."""
    scene = scene.with_models(config.feasibility_obstacles)
    rows, per_trajectory, in_obstacles, variant_samples = [], [], {}, {}
    for pick in pick_indices:
        W = waypoints[(pick, "home")]
        in_obstacles[pick] = waypoint_obstacle_report(config, W, scene)
        for method in METHODS:
            entry, samples = _trajectory_entry(rp, config, kinematics, scene, W, pick, method, rows)
            per_trajectory.append(entry)
            if samples is not None:
                variant_samples[(pick, method)] = samples
    summary = {
        "method": ("kinematic (no dynamics): each IK solution of the start pose (joints at +-pi in both "
                   "representations) as q0 of the nearest-solution rule, "
                   f"joints set in the sim every {config.feasibility_stride} samples ({config.joint_dt_s} s grid), "
                   "bullet_sim Simulator.closest_points robot-model (robot base link skipped); contact = distance "
                   "<= 0"),
        "waypoints_inside_obstacles": {str(k): v for k, v in in_obstacles.items()},
        "trajectories": per_trajectory,
        "any_trajectory_feasible_original_scene": any(t["any_branch_feasible_original_scene"] for t in per_trajectory),
        "any_trajectory_feasible_with_obstacles": any(t["any_branch_feasible_with_obstacles"] for t in per_trajectory),
    }
    return summary, rows, variant_samples


def _variant_candidate(rp, config, kinematics, scene, traj, q_s) -> Tuple[dict, tuple]:
    """One start candidate of the variant: its summary entry and its joint samples (t, q, qd)."""
    import ur5_planner as up  # pylint: disable=import-outside-toplevel

    home = np.asarray(config.home_q_rad, dtype=float)
    conv = rp.to_joint_trajectory(traj, config.joint_dt_s, q_s, kinematics=kinematics)
    move = up.linear_trajectory(np.array([home, q_s]), config.variant_qd_max_rad_s,
                                config.variant_qdd_max_rad_s2, config.joint_dt_s)
    t = np.concatenate([move.t_s, move.duration_s + conv.times_s[1:]])
    q = np.concatenate([move.q_rad, conv.q_rad[1:]])
    qd = np.concatenate([move.qd_rad_s, conv.qd_rad_s[1:]])
    hits = sweep(scene, t, q, config.feasibility_stride) if conv.ok else None
    entry = {"q_start_rad": [round(float(v), 4) for v in q_s], "status": conv.status.name,
             "max_qd_ratio": float(np.nanmax(conv.max_abs_qd_rad_s / conv.qd_limit_rad_s)),
             "joint_move_s": float(move.duration_s), "distance_from_home_rad": float(np.linalg.norm(q_s - home)),
             "contacts": hits,
             "table_free": bool(hits is not None and hits["table"]["contact_samples"] == 0),
             "obstacles_free": _obstacles_free(hits, config)}
    return entry, (t, q, qd)


def joint_move_variant(rp, config, kinematics, scene: SweepScene, W, method) -> Tuple[dict, object]:
    """The "joint_move_to_orient" variant for one pick/method: (summary entry, samples (t, q, qd) or None).

    Every start candidate at waypoint variant_from_row is converted with the nearest rule; the joint move from home
    and the converted Cartesian part are swept through the kinematic scene; the chosen candidate is the one with an
    OK conversion, no table contact over the whole motion and the smallest joint distance from home."""
    row = config.variant_from_row
    traj = plan(rp, method, W[row:], config)
    candidates, chosen = [], None
    for q_s in start_candidates(kinematics, W[row]):
        entry, samples = _variant_candidate(rp, config, kinematics, scene, traj, q_s)
        candidates.append(entry)
        if entry["table_free"] and (chosen is None or entry["distance_from_home_rad"]
                                    < chosen[0]["distance_from_home_rad"]):
            chosen = (entry, samples)
    summary = {
        "label": "variant joint_move_to_orient: NOT the spec's trajectory (home -> orient is a joint move)",
        "from_row": row, "cartesian_duration_s": float(traj.duration_s), "candidates": candidates,
        "chosen": None if chosen is None else candidates.index(chosen[0]),
    }
    if chosen is None:
        summary["reason"] = "no start candidate gives an OK conversion without kinematic table contact"
        return summary, None
    entry, samples = chosen
    summary.update(total_duration_s=float(samples[0][-1]), q_start_rad=entry["q_start_rad"],
                   joint_move_s=entry["joint_move_s"], obstacles_free=entry["obstacles_free"],
                   max_qd_ratio=entry["max_qd_ratio"])
    return summary, samples
