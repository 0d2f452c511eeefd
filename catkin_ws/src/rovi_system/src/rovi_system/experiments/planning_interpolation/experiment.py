"""planning_interpolation on the experiment runner: one trial = the timing pass, every (pick, start, method)
repetition once in the seed's shuffled order (a row per call in trials.csv); ``finish`` adds the deterministic
tables, the kinematic feasibility study and the sim execution (plan.csv, waypoints.csv, samples.csv, joints.csv,
feasibility.csv, execution.csv and the summary fields)."""
from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path
from typing import List

import numpy as np

from rovi_system.experiments.planning_interpolation import cases as cs
from rovi_system.experiments.planning_interpolation import execution as ex
from rovi_system.experiments.planning_interpolation.config import STARTS, VARIANT_LABEL
from rovi_system.experiments.planning_interpolation.feasibility import FEASIBILITY_FIELDS, feasibility_study
from rovi_system.experiments.planning_interpolation.scene import load_scene
from rovi_system.experiments.planning_interpolation.waypoints import plan as plan_trajectory
from rovi_system.experiments.runner import number
from rovi_system.stats import describe

TRIAL_FIELDS = ["trial", *cs.PLAN_FIELDS]
NOT_RUN = {"status": "not_run", "reason": "execute is off, no home start, or no joint trajectories"}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--repetitions", type=int, default=None,
                        help="planning-time repetitions per case (default: the config's, 50)")
    parser.add_argument("--starts", nargs="+", choices=STARTS, default=None,
                        help="start poses (waypoint row 0) to run (default: the config's, home and original)")
    parser.add_argument("--execute-colliding", action="store_true",
                        help="also run the trajectories that the pre-execution collision check rejects (diagnosis: "
                             "shows that the simulator agrees with the check; such runs are labelled)")
    parser.add_argument("--no-execute", action="store_true",
                        help="do not run the home-start joint trajectories in bullet_sim (default: run them and "
                             "record tracking error, effort ratio and contacts)")


def configure(config, args):
    """The flags over the YAML; --quick: 3 repetitions, no feasibility study and no variant (seconds)."""
    if args.repetitions is not None:
        if args.repetitions < 1:
            raise ValueError(f"--repetitions must be >= 1, got {args.repetitions}")
        config = dataclasses.replace(config, repetitions=args.repetitions)
    if args.starts is not None:
        config = dataclasses.replace(config, starts=list(dict.fromkeys(args.starts)))
    if args.no_execute:
        config = dataclasses.replace(config, execute=False)
    if args.execute_colliding:
        config = dataclasses.replace(config, execute_colliding=True)
    if args.quick:
        config = dataclasses.replace(config, repetitions=min(config.repetitions, 3), feasibility_check=False,
                                     variant=False)
    return config


def plan(config, args) -> List[dict]:
    """One trial: the timing pass over every (case, method) repetition in the seed's order. The calls run back to
    back, as one benchmark loop, and their rows are logged after the pass: a disk write between two calls makes
    the next one time a cold cache (about ten times slower on the shared machine)."""
    return [{"trial": 0}]


def setup(config, args, out_dir: Path) -> cs.Cases:
    return cs.load_cases(config, seed=args.seed)


def trial(cases: cs.Cases, config, key: dict) -> List[dict]:
    """Build every trajectory of the run order once and time the Python call (the C++ core times itself)."""
    rows = []
    for call in cases.order:
        pick, start, method = call["pick_index"], call["start"], call["method"]
        t0 = time.perf_counter_ns()
        traj = plan_trajectory(cases.rp, method, cases.waypoints[(pick, start)], config)
        call_ms = (time.perf_counter_ns() - t0) * 1e-6
        rows.append({"trial": key["trial"], "pick_index": pick, "pick_x_m": config.pick_locations_m[pick][0],
                     "start": start, "method": method, "repetition": call["repetition"],
                     "run_position": call["run_position"], "planning_time_ms": f"{call_ms:.6f}",
                     "core_time_ms": f"{traj.build_time_s * 1e3:.6f}", "duration_s": f"{traj.duration_s:.9f}"})
    return rows


def summarize(config, rows: List[dict], meta: dict) -> dict:
    """Planning times over all rows per method, and the first call of the process (it pays the first-use costs)."""
    first = [r for r in rows if int(r["run_position"]) == 0]
    return {
        "planning_time_ms_all": {m: describe([number(r, "planning_time_ms") for r in rows if r["method"] == m])
                                 for m in sorted({r["method"] for r in rows})},
        "first_trial": None if not first else {
            "pick_index": int(first[0]["pick_index"]), "start": first[0]["start"], "method": first[0]["method"],
            "planning_time_ms": number(first[0], "planning_time_ms")},
    }


def _tables(cases: cs.Cases, config, rows, out: Path):
    """summary["results"] and joint conversions per case; writes plan, waypoints, samples and joints CSVs."""
    results, joint_results, samples, joints = [], {}, [], []
    for pick, start, method in cases.keys():
        traj = plan_trajectory(cases.rp, method, cases.waypoints[(pick, start)], config)
        t_s, P, V, _ = traj.sample_states(config.export_dt_s)
        speed = np.linalg.norm(V[:, :3], axis=1)
        samples += cs.sample_rows(pick, start, method, t_s, P, V, speed)
        entry = cs.result_entry(config, cases.rp, traj, P, speed, cs.case_rows(rows, pick, start, method),
                                pick, start, method)
        entry["joint"], result = cs.joint_conversion(cases, config, traj)
        joint_results[(pick, start, method)] = result
        if result is not None:
            joints += cs.joint_rows(pick, start, method, result)
        results.append(entry)
    cs.write_csv(out / "plan.csv", cs.PLAN_FIELDS, cs.plan_rows(rows))
    cs.write_csv(out / "waypoints.csv", cs.WAYPOINT_FIELDS, cs.waypoint_rows(cases))
    cs.write_csv(out / "samples.csv", cs.SAMPLE_FIELDS, samples)
    if joints:
        cs.write_csv(out / "joints.csv", cs.JOINT_FIELDS, joints)
    return results, joint_results


def _simulate(cases: cs.Cases, config, results, joint_results, out: Path) -> dict:
    """The feasibility study and the sim execution (one kinematic scene, one simulator per sim scene)."""
    home = cases.kinematics is not None and "home" in config.starts
    feasibility = {"status": "not_run", "reason": "feasibility_check is off, no home start, or no ur5_dynamics"}
    variant_samples, executors, scene = {}, {}, None
    if not (home and (config.feasibility_check or config.execute)):
        return {"feasibility": feasibility, "variant_runs": [], "scenes": []}
    try:
        scene = load_scene(config.feasibility_obstacles)
        if config.feasibility_check:
            feasibility, rows, variant_samples = feasibility_study(
                cases.rp, config, cases.kinematics, cases.waypoints, range(len(config.pick_locations_m)), scene)
            cs.write_csv(out / "feasibility.csv", FEASIBILITY_FIELDS, rows)
        executors = ex.open_executors(config) if config.execute else {}
        checkers = {name: scene.with_models(obstacles) for name, obstacles in config.sim_scenes.items()}
        for entry in results:
            key = (entry["pick_index"], entry["start"], entry["method"])
            entry["sim_execution"] = {
                name: ex.execute_case(executor, checkers[name], config, config.sim_scenes[name], joint_results[key],
                                      key[0], key[1]) for name, executor in executors.items()} or dict(NOT_RUN)
        variant_runs = ex.execute_variants(executors, checkers, config, variant_samples)
    finally:
        for executor in executors.values():
            executor.close()
        if scene is not None:
            scene.sim.close()
    return {"feasibility": feasibility, "variant_runs": variant_runs, "scenes": list(executors)}


def finish(cases: cs.Cases, config, rows: List[dict], out_dir: Path) -> dict:
    out = Path(out_dir)
    results, joint_results = _tables(cases, config, rows, out)
    for entry in results:
        entry["sim_execution"] = dict(NOT_RUN)
    sim = _simulate(cases, config, results, joint_results, out)
    variant_runs = sim["variant_runs"]
    cs.write_csv(out / "execution.csv", ex.execution_fields(config), ex.execution_rows(config, results, variant_runs))
    reproduced = [r for r in results if r["start"] == "original"]
    return {
        "home_start_source": cases.home_source,
        "home_start_base_T_ee": None if cases.home_T is None else cases.home_T.tolist(),
        "results": results,
        "table3_reproduced": bool(reproduced) and all(r["within_tolerance"] for r in reproduced),
        "feasibility": sim["feasibility"],
        "collision_free_target": ex.collision_target(results, variant_runs, sim["feasibility"]),
        "variant_execution": {"label": VARIANT_LABEL, "note": (
            "NOT the spec's trajectory: a joint-space move from the home joints to the wrist-up elbow-up IK solution "
            "of the orient via point, then the spec's Cartesian trajectory from the orient via point on"),
            "runs": variant_runs},
        "sim_execution": {name: ex.execution_summary(name, config, results) for name in sim["scenes"]} or {
            "status": "not_run", "reason": "execute is off, no home start, or no joint trajectories (ur5_dynamics)"},
    }
