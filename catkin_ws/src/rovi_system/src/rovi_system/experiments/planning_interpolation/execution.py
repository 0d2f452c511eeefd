"""Execution in bullet_sim of the home-start joint trajectories (and the labelled variant), after the pre-execution
collision check, in every configured sim scene: tracking error, effort ratio, saturation and robot contacts."""
from __future__ import annotations

from typing import Dict, List

from ros_utils.transforms import make_transform
from rovi_system.experiments.planning_interpolation.config import VARIANT_LABEL
from rovi_system.experiments.planning_interpolation.scene import pre_execution_check
from rovi_system.experiments.planning_sampling.execution import SimExecutor


def open_executors(config) -> Dict[str, object]:
    """One in-process simulator per sim scene, with its obstacles and a static object at pick 0."""
    return {name: SimExecutor(obstacles, config.sim_object_model, make_transform(config.pick_locations_m[0]),
                              config.joint_dt_s) for name, obstacles in config.sim_scenes.items()}


def execute_case(executor, checker, config, obstacles, joint_result, pick, start) -> dict:
    """Run one joint trajectory in the sim (home starts only) after the pre-execution collision check; its metrics,
    or why it did not run."""
    if start != "home":
        return {"status": "not_run", "reason": "only home starts run: the sim starts at the home joints"}
    if joint_result is None or joint_result.status.name != "OK":
        return {"status": "not_run", "reason": "no valid joint trajectory"}
    rejected = pre_execution_check(checker, config, joint_result.times_s, joint_result.q_rad)
    if rejected is not None and not config.execute_colliding:
        return rejected
    executor.move_object(make_transform(config.pick_locations_m[pick]))
    metrics = executor.execute_samples(joint_result.times_s, joint_result.q_rad, joint_result.qd_rad_s)
    out = metrics.to_dict()
    out.update(status="run", obstacle_contacts=metrics.contacts(obstacles), executed_despite_check=rejected is not None,
               table_contacts=metrics.contacts(["table"]), object_contacts=metrics.contacts(["object"]))
    return out


def execute_variants(executors, checkers, config, variant_samples) -> List[dict]:
    """The joint_move_to_orient variant's samples in every scene (labelled), after the same check."""
    runs = []
    for (pick, method), (t, q, qd) in sorted(variant_samples.items()):
        for name, executor in executors.items():
            e = pre_execution_check(checkers[name], config, t, q)
            if e is None or config.execute_colliding:
                executor.move_object(make_transform(config.pick_locations_m[pick]))
                metrics = executor.execute_samples(t, q, qd)
                e = dict(metrics.to_dict(), status="run", executed_despite_check=e is not None)
            e.update(pick_index=pick, method=method, scene=name, start="home", label=VARIANT_LABEL)
            runs.append(e)
    return runs


def execution_fields(config) -> List[str]:
    return ["pick_index", "start", "method", "scene", "scene_obstacles", "executed", "reason_or_message",
            "controller_ok", "executed_s", "max_tracking_error_rad", "contact_steps_table", "contact_steps_object",
            *[f"contact_steps_{m}" for m in config.feasibility_obstacles], "contact_links"]


def execution_rows(config, results, variant_runs) -> List[dict]:
    """execution.csv: one row per (trajectory, scene), executed or not."""
    runs = [(r, scene, e) for r in results for scene, e in
            (r["sim_execution"].items() if "status" not in r["sim_execution"] else ())]
    runs += [(dict(e, start=f"home/{VARIANT_LABEL}"), e["scene"], e) for e in variant_runs]
    models = ["table", "object", *config.feasibility_obstacles]
    rows = []
    for r, scene, e in runs:
        row = {"pick_index": r["pick_index"], "start": r["start"], "method": r["method"], "scene": scene,
               "scene_obstacles": " ".join(config.sim_scenes[scene]) or "-"}
        if e.get("status") != "run":
            rows.append(dict(row, executed="no", reason_or_message=e.get("reason", "")))
            continue
        row.update(executed="yes", reason_or_message=e["message"], controller_ok=int(bool(e.get("ok"))),
                   executed_s=f"{e['executed_s']:.3f}", max_tracking_error_rad=f"{e['max_tracking_error_rad']:.6g}",
                   contact_links=" ".join(f"{m}:{'/'.join(v)}" for m, v in e.get("contact_links", {}).items()))
        row.update({f"contact_steps_{m}": e["contact_steps"].get(m, 0) for m in models})
        rows.append(row)
    return rows


def execution_summary(scene, config, results) -> dict:
    """One scene's spec-trajectory runs, accumulated."""
    run_ = [r["sim_execution"][scene] for r in results if r["sim_execution"].get(scene, {}).get("status") == "run"]
    rejected = [f"pick {r['pick_index']} {r['method']}: {r['sim_execution'][scene]['reason']}" for r in results
                if r["sim_execution"].get(scene, {}).get("status") == "rejected"]
    if not run_:
        return {"status": "not_run", "reason": "no home start with a valid, collision-free joint trajectory",
                "rejected_by_pre_execution_check": rejected}
    return {
        "status": "run", "trajectories": len(run_), "controller_succeeded": sum(bool(e["ok"]) for e in run_),
        "rejected_by_pre_execution_check": rejected,
        "max_tracking_error_rad": max(e["max_tracking_error_rad"] for e in run_),
        "max_effort_ratio": max(e["max_effort_ratio"] for e in run_),
        "saturated_cycles": sum(e["saturated_cycles"] for e in run_),
        "obstacle_contact_steps": sum(e["obstacle_contacts"] for e in run_),
        "table_contact_steps": sum(e["table_contacts"] for e in run_),
        "object_contact_steps": sum(e["object_contacts"] for e in run_),
        "method": ("home-start joint trajectories (IK at every joint_dt_s sample) on the arm controller "
                   "in bullet_sim with the table, obstacles [" + ", ".join(config.sim_scenes[scene]) + "] and a static "
                   f"{config.sim_object_model} at the pick location; contacts = physics steps with a robot contact "
                   "point (distance <= 0)"),
    }


def _tally(runs) -> dict:
    out = {}
    for scene, e in runs:
        t = out.setdefault(scene, {"executed": 0, "contact_free": 0, "controller_ok": 0})
        t["executed"] += 1
        t["contact_free"] += int(sum(e["contact_steps"].values()) == 0)
        t["controller_ok"] += int(bool(e["ok"]))
    return out


def collision_target(results, variant_runs, feasibility) -> dict:
    """The planning target "every executed trajectory collision-free in the sim", per trajectory kind and scene:
    runs, runs without any robot contact (table, object, obstacles) and runs the controller finished."""
    spec = [(scene, e) for r in results if "status" not in r["sim_execution"]
            for scene, e in r["sim_execution"].items() if e.get("status") == "run"]
    not_run = [(r["pick_index"], r["method"], scene, e.get("reason", "")) for r in results if r["start"] == "home"
               for scene, e in r["sim_execution"].items() if isinstance(e, dict) and e.get("status") != "run"]
    return {
        "spec_trajectories": _tally(spec), "spec_trajectories_not_executed": not_run,
        VARIANT_LABEL: _tally([(e["scene"], e) for e in variant_runs if e.get("status") == "run"]),
        f"{VARIANT_LABEL}_not_executed": [(e["pick_index"], e["method"], e["scene"], e["reason"])
                                          for e in variant_runs if e.get("status") != "run"],
        "executed_despite_the_check": sum(bool(e.get("executed_despite_check")) for _, e in spec)
        + sum(bool(e.get("executed_despite_check")) for e in variant_runs),
        "spec_waypoints_kinematically_feasible_original_scene": feasibility.get(
            "any_trajectory_feasible_original_scene"),
        "spec_waypoints_kinematically_feasible_with_obstacles": feasibility.get(
            "any_trajectory_feasible_with_obstacles"),
    }
