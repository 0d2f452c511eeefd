"""planning_sampling's summary: success rates with Wilson intervals, planning times, path lengths, durations at both
acceleration limits, limit / collision / torque checks and the sim execution, per planner mode and location; the
targets check and the table printed at the end. Rows are read back from trials.csv by field name."""
from __future__ import annotations

import csv
import importlib.util
from pathlib import Path
from typing import List

from rovi_system.stats import describe, wilson_interval

INT_FIELDS = ("trial", "location", "iteration", "attempts", "roadmap_vertices")
INT_PREFIXES = ("saturated_cycles", "obstacle_contacts", "table_contacts", "object_contacts")
STR_FIELDS = ("planner", "status", "method_a0", "method_a1", "contact_links_a0", "contact_links_a1")


def typed_row(row: dict) -> dict:
    """A trials.csv row (strings) with its values typed: bools, ints, strings, floats (empty: None)."""
    out = {}
    for key, value in row.items():
        if value in ("True", "False"):
            out[key] = value == "True"
        elif key in INT_FIELDS or key.split("_a")[0] in INT_PREFIXES:
            out[key] = int(float(value)) if value not in ("", None) else None
        elif key in STR_FIELDS:
            out[key] = value
        else:
            out[key] = float(value) if value not in ("", None) else None
    return out


def read_trials(path) -> list:
    """Typed rows of a trials.csv (e.g. of a run that was stopped early)."""
    with Path(path).open(newline="") as handle:
        return [typed_row(row) for row in csv.DictReader(handle)]


def group(rows, **match):
    return [r for r in rows if all(r[k] == v for k, v in match.items())]


def succeeded(row) -> bool:
    """An exact plan whose trajectories (both acceleration limits) passed the collision re-check."""
    return bool(row["success"] and row.get("collision_free_a0") and row.get("collision_free_a1"))


def _execution_stats(ok, i: int) -> dict:
    executed = [r for r in ok if r.get(f"executed_a{i}")]
    return {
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


def stats(rows) -> dict:
    ok = [r for r in rows if succeeded(r)]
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
        out[f"execution_a{i}"] = _execution_stats(ok, i)
        out[f"all_within_limits_a{i}"] = all(r.get(f"within_limits_a{i}") for r in ok)
        out[f"all_collision_free_a{i}"] = all(r.get(f"collision_free_a{i}") for r in ok)
        out[f"max_torque_ratio_a{i}"] = describe(r.get(f"max_torque_ratio_a{i}") for r in ok)["max"]
    return out


def _median_within(value, target) -> bool:
    return (value or 1e9) <= target


def _checks(config, s) -> dict:
    """One group's targets."""
    a0, a1 = config.acceleration_limits_rad_s2
    t = config.targets
    return {
        "success_100_percent": s["success_rate"] == t.get("success_rate", 1.0),
        "median_planning_time_s": s["planning_time_s"]["median"],
        "median_planning_time_within_target": _median_within(s["planning_time_s"]["median"],
                                                             t.get("median_planning_time_s", 0.02)),
        "median_query_time_s": s["query_time_s"]["median"],
        "median_query_time_within_target": _median_within(s["query_time_s"]["median"],
                                                          t.get("median_planning_time_s", 0.02)),
        f"median_duration_s_at_{a0}": s["duration_s_a0"]["median"],
        "median_duration_original_limits_within_target": _median_within(
            s["duration_s_a0"]["median"], t.get("median_duration_original_limits_s", 4.0)),
        f"median_duration_s_at_{a1}": s["duration_s_a1"]["median"],
        "median_duration_our_limits_within_target": _median_within(s["duration_s_a1"]["median"],
                                                                   t.get("median_duration_our_limits_s", 2.5)),
        "limits_respected": s["all_within_limits_a0"] and s["all_within_limits_a1"],
        f"max_torque_ratio_at_{a1}": s["max_torque_ratio_a1"],
        "torques_within_limits": (s["max_torque_ratio_a1"] or 0.0) <= 1.0,
        "trajectories_collision_free": s["all_collision_free_a0"] and s["all_collision_free_a1"],
        "executed": s["execution_a0"]["executed"] + s["execution_a1"]["executed"],
        "executed_obstacle_contacts": s["execution_a0"]["obstacle_contact_steps"]
        + s["execution_a1"]["obstacle_contact_steps"],
        "executed_without_saturation": s["execution_a0"]["saturated_cycles"] + s["execution_a1"]["saturated_cycles"]
        == 0}


def _groups(config, rows) -> dict:
    groups = {}
    for name in config.planners:
        for reuse in sorted({r["reuse"] for r in group(rows, planner=name)}):
            subset = group(rows, planner=name, reuse=reuse)
            groups[f"{name}{'_reuse' if reuse else ''}"] = {
                "all": stats(subset),
                "per_location": [stats(group(subset, location=k)) for k in range(len(config.pick_locations_m))]}
    return groups


NOTES = ("planning_time_s is the OMPL solve time (all attempts; with goal_approach_m > 0 it includes the lazily "
         "prepared approach states); goal_time_s the IK seeds before it; query_time_s their sum. Simplification "
         "(simplify_time_s) and post-processing (postprocess_time_s_a*: smooth candidates, TOPP-RA, limit and "
         "collision re-checks, per acceleration limit) are not included in them. lower_bound_s: max_j rest-to-rest "
         "time of |q_goal_j - q_home_j| for the chosen goal state. Trajectories are re-checked with the certified "
         "(exact) path check on their samples. SBL is not a roadmap planner, so it runs without reuse.")


def _execution_note(config) -> str:
    if config.execute_per_case <= 0:
        return "not done (execute_per_case = 0 / --no-execute)"
    return (f"the first {config.execute_per_case} queries of every (planner, mode, location), at both acceleration "
            "limits, run in bullet_sim (in-process, bullet_sim.TrajectoryRunner) on the arm controller with the "
            "table, the obstacles and the object (static) as in the planning scene; samples every "
            f"{config.execute_sample_dt_s} s; contacts = physics steps with a robot contact point (distance <= 0); "
            "tracking error = the controller's max |q_desired - q|; effort ratio = max |applied effort| / URDF limit")


def summarize(config, rows: List[dict], meta: dict) -> dict:
    """The summary fields from trials.csv rows (strings, by field name)."""
    rows = [typed_row(r) for r in rows]
    groups = _groups(config, rows)
    without_reuse = [r for r in rows if not r["reuse"]]
    a0, a1 = config.acceleration_limits_rad_s2
    have_dynamics = importlib.util.find_spec("ur5_dynamics") is not None
    out = {
        "queries": len(rows),
        "queries_without_reuse": len(without_reuse),
        "success_without_reuse": sum(r["success"] for r in without_reuse),
        "groups": groups,
        "targets": {key: _checks(config, g["all"]) for key, g in groups.items()},
        "reference_original": config.reference,
        "acceleration_limits_rad_s2": {"original": a0, "ours": a1},
        "torque_check": ("max |tau| / tau_max over every 10th sample, ur5_dynamics.inverse_dynamics (with the "
                         "gripper payload)") if have_dynamics else "not done: ur5_dynamics not importable",
        "sim_execution": _execution_note(config),
        "notes": NOTES,
    }
    args = meta.get("args")
    if getattr(args, "summarize_only", False):
        out["note_partial"] = f"recomputed from {len(rows)} logged trials (--summarize-only)"
    return out


def report(summary: dict) -> str:
    """One line of targets per planner mode."""
    return "\n".join(f"{key:16s} " + ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                                              for k, v in check.items())
                     for key, check in summary["targets"].items())
