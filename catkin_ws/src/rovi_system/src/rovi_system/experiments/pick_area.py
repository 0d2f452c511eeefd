"""pick_area: where on the pick pad the pipeline's side grasp is reachable at every yaw (planning only, no physics).

For every object position of a grid over the pick pad and every yaw of a grid over one symmetry period of the
object (90 deg for the milk carton), the pipeline's own grasp selection runs on the true pose in the standard
workcell: the grasps of the lookup table (one per face), each reachable when its pre-pick pose has a collision-free
IK solution from which the straight slide-in to the grasp is feasible and collision-free, at one of the
table's pre-pick distances (``PickAndPlace.reachable_grasp``, as ``compute_grasp`` does). A position is
"reachable" when every yaw has a reachable grasp. The ``--random-poses`` campaign draws its poses uniformly over ``random_pick_area_m`` (config/experiments/
pick_and_place.yaml) with a random yaw, so that area should lie inside the reachable positions; this computation
is what it is based on.

Writes grid.csv (x, y, yaw, reachable grasps, the reasons of the unreachable ones) and summary.json (per x: the
share of (y, yaw) with a reachable grasp; the largest x up to which every grid point is reachable).

    rosrun rovi_system pick_area --out results/pick_area
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from pathlib import Path

import numpy as np


def reachable_grasps(pipeline, scene, yaw_rad: float, x: float, y: float):
    """(number of reachable grasps, reasons of the others) for the object at (x, y, yaw)."""
    from ros_utils import transforms as tf
    from rovi_system.pipeline.grasp import grasp_candidates
    world_T_obj = tf.make_transform((x, y, 0.75)) @ tf.rot_z(yaw_rad)
    pipeline.motion.add_object(scene.object_name, scene.object_model, world_T_obj)
    spec = pipeline.config.grasp(scene.object_model)
    grasps = grasp_candidates(world_T_obj, spec, pipeline.config.motion, pipeline.workcell.world_T_base())
    count, reasons = 0, []
    for g in grasps:
        _, q_pre_pick, why = pipeline.reachable_grasp(g, scene.object_model, pipeline.workcell.joint_positions())
        if q_pre_pick is None:
            reasons.append(why)
        else:
            count += 1
    return count, reasons


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="pick_area", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    parser.add_argument("--scenario", type=str, default="scenarios/pick_location_1.yaml",
                        help="scenario giving the object and the obstacles (default: pick_location_1)")
    parser.add_argument("--x", type=float, nargs=3, default=(0.10, 0.70, 0.025), metavar=("MIN", "MAX", "STEP"),
                        help="object x grid [m] (default 0.10 0.70 0.025)")
    parser.add_argument("--y", type=float, nargs=3, default=(0.96, 1.14, 0.06), metavar=("MIN", "MAX", "STEP"),
                        help="object y grid [m] (default 0.96 1.14 0.06)")
    parser.add_argument("--yaw-step-deg", type=float, default=10.0, help="yaw grid step over one symmetry period")
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    from rovi_system.experiments.common import software_version
    from rovi_system.experiments.pick_and_place import _resolve_scenario_path
    from rovi_system.pipeline.config import load_pipeline_config
    from rovi_system.pipeline.pick_and_place import PickAndPlace
    from rovi_system.pipeline.scene import scene_from_scenario
    from rovi_system.pipeline.sim_workcell import SimWorkcell
    from rovi_system.scenario import ScenarioError, load_scenario
    try:
        scenario = load_scenario(_resolve_scenario_path(args.scenario))
        config = load_pipeline_config()
        spec = config.grasp(scenario.object)
    except (ScenarioError, ValueError) as error:
        print(f"pick_area: {error}", file=sys.stderr)
        return 2
    if min(args.x[2], args.y[2], args.yaw_step_deg) <= 0:
        print("pick_area: grid steps must be > 0", file=sys.stderr)
        return 2
    period = 360.0 / spec.symmetry_order if spec.symmetry_order > 0 else 360.0
    xs = np.arange(args.x[0], args.x[1] + 1e-9, args.x[2])
    ys = np.arange(args.y[0], args.y[1] + 1e-9, args.y[2])
    yaws = np.arange(0.0, period - 1e-9, args.yaw_step_deg)
    args.out.mkdir(parents=True, exist_ok=True)
    workcell = SimWorkcell()
    t0 = time.perf_counter()
    rows = []
    try:
        pipeline = PickAndPlace(workcell, config)
        scene = scene_from_scenario(scenario)
        workcell.reset(scene)
        pipeline.motion.set_layout(scene)
        for x in xs:
            for y in ys:
                for yaw in yaws:
                    count, reasons = reachable_grasps(pipeline, scene, math.radians(yaw), float(x), float(y))
                    rows.append({"x_m": round(float(x), 4), "y_m": round(float(y), 4), "yaw_deg": float(yaw),
                                 "reachable_grasps": count, "reasons": "; ".join(reasons)[:400]})
    finally:
        workcell.close()
    with open(args.out / "grid.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    per_x = {}
    for x in xs:
        group = [r for r in rows if r["x_m"] == round(float(x), 4)]
        per_x[f"{x:.3f}"] = sum(r["reachable_grasps"] > 0 for r in group) / len(group)
    all_ok_up_to = None
    for x in xs:
        if per_x[f"{x:.3f}"] < 1.0:
            break
        all_ok_up_to = round(float(x), 4)
    summary = {"experiment": "pick_area", "scenario": scenario.name, "object": scenario.object,
               "x_grid_m": list(args.x), "y_grid_m": list(args.y), "yaw_step_deg": args.yaw_step_deg,
               "yaw_period_deg": period, "points": len(rows),
               "share_with_a_reachable_grasp_per_x": per_x,
               "every_point_reachable_up_to_x_m": all_ok_up_to,
               "wall_s": time.perf_counter() - t0, "software_version": software_version()}
    (args.out / "summary.json").write_text(json.dumps(summary, indent=2))
    for key, share in per_x.items():
        print(f"x = {key} m: {100 * share:5.1f} % of (y, yaw) have a reachable grasp")
    print(f"every grid point reachable up to x = {all_ok_up_to} m; results in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
