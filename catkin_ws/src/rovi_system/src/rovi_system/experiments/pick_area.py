"""pick_area: where on the pick pad the pipeline's side grasp is reachable at every yaw (planning only, no physics).

For every object position of a grid over the pick pad and every yaw of a grid over one symmetry period of the
object (90 deg for the milk carton), the pipeline's own grasp selection runs on the true pose in the standard
workcell: the grasps of the lookup table (one per face), each reachable when its pre-pick pose has a collision-free
IK solution from which the straight slide-in to the grasp is feasible and collision-free, at one of the
table's pre-pick distances (``PickAndPlace.reachable_grasp``, as ``compute_grasp`` does). A position is
"reachable" when every yaw has a reachable grasp. The ``--random-poses`` campaign draws its poses uniformly over
``random_pick_area_m`` (config/experiments/pick_and_place.yaml) with a random yaw, so that area should lie inside
the reachable positions; this computation is what it is based on.

One trial per x of the grid (experiments/runner.py): trials.csv gets a row per (x, y, yaw) with the number of
reachable grasps and the reasons of the unreachable ones; summary.json holds, per x, the share of (y, yaw) with a
reachable grasp and the largest x up to which every grid point is reachable. --quick: 0.1 m x 0.09 m x 30 deg.

    rosrun rovi_system pick_area --out results/pick_area [--scenario FILE] [--x MIN MAX STEP] [--y ...]
"""
from __future__ import annotations

import argparse
import dataclasses
import math
from pathlib import Path
from typing import List, Tuple

import numpy as np

from rovi_system.experiments import runner

FIELDS = ["trial", "x_m", "y_m", "yaw_deg", "reachable_grasps", "reasons"]


@dataclasses.dataclass
class PickAreaConfig:
    scenario: str = "scenarios/pick_location_1.yaml"          # the object and the obstacles
    x_grid_m: Tuple[float, float, float] = (0.10, 0.70, 0.025)   # min, max (inclusive), step
    y_grid_m: Tuple[float, float, float] = (0.96, 1.14, 0.06)
    yaw_step_deg: float = 10.0                                  # over one symmetry period of the object

    def validate(self):
        for name in ("x_grid_m", "y_grid_m"):
            lo, hi, step = getattr(self, name)
            if step <= 0 or hi < lo:
                raise ValueError(f"{name} must be [min, max >= min, step > 0], got {list(getattr(self, name))}")
        if self.yaw_step_deg <= 0:
            raise ValueError(f"yaw_step_deg must be > 0, got {self.yaw_step_deg}")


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


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenario", type=str, default=None,
                        help="scenario giving the object and the obstacles (default: pick_location_1)")
    parser.add_argument("--x", type=float, nargs=3, default=None, metavar=("MIN", "MAX", "STEP"),
                        help="object x grid [m] (default 0.10 0.70 0.025)")
    parser.add_argument("--y", type=float, nargs=3, default=None, metavar=("MIN", "MAX", "STEP"),
                        help="object y grid [m] (default 0.96 1.14 0.06)")
    parser.add_argument("--yaw-step-deg", type=float, default=None, help="yaw grid step over one symmetry period")


def configure(config: PickAreaConfig, args: argparse.Namespace) -> PickAreaConfig:
    if args.quick:
        config.x_grid_m, config.y_grid_m, config.yaw_step_deg = (0.10, 0.70, 0.10), (0.96, 1.14, 0.09), 30.0
    for flag, field in (("scenario", "scenario"), ("x", "x_grid_m"), ("y", "y_grid_m"),
                        ("yaw_step_deg", "yaw_step_deg")):
        if getattr(args, flag) is not None:
            setattr(config, field, tuple(getattr(args, flag)) if flag in ("x", "y") else getattr(args, flag))
    return config


def _grid(spec) -> np.ndarray:
    return np.arange(spec[0], spec[1] + 1e-9, spec[2])


def _load(config: PickAreaConfig):
    from rovi_system.experiments.pick_and_place import resolve_scenario_path
    from rovi_system.pipeline.config import load_pipeline_config
    from rovi_system.scenario import load_scenario
    scenario = load_scenario(resolve_scenario_path(config.scenario))
    pipeline_config = load_pipeline_config()
    return scenario, pipeline_config, pipeline_config.grasp(scenario.object)


def _yaw_period_deg(spec) -> float:
    return 360.0 / spec.symmetry_order if spec.symmetry_order > 0 else 360.0


def plan(config: PickAreaConfig, args: argparse.Namespace) -> List[dict]:
    _load(config)       # a bad scenario or object fails here, before anything starts
    return [{"trial": i, "x_m": round(float(x), 4)} for i, x in enumerate(_grid(config.x_grid_m))]


class Context:
    """The standard workcell with the scenario's obstacles and the pipeline's planning scene, built once."""

    def __init__(self, config: PickAreaConfig):
        from rovi_system.pipeline.pick_and_place import PickAndPlace
        from rovi_system.pipeline.scene import scene_from_scenario
        from rovi_system.pipeline.sim_workcell import SimWorkcell
        scenario, pipeline_config, spec = _load(config)
        self.scenario, self.spec = scenario, spec
        self.workcell = SimWorkcell()
        self.pipeline = PickAndPlace(self.workcell, pipeline_config)
        self.scene = scene_from_scenario(scenario)
        self.workcell.reset(self.scene)
        self.pipeline.motion.set_layout(self.scene)

    def close(self) -> None:
        self.workcell.close()


def setup(config: PickAreaConfig, args: argparse.Namespace, out_dir: Path) -> Context:
    return Context(config)


def trial(context: Context, config: PickAreaConfig, key: dict) -> List[dict]:
    """Every (y, yaw) of one x: the number of reachable grasps and why the others are not."""
    rows = []
    for y in _grid(config.y_grid_m):
        for yaw in np.arange(0.0, _yaw_period_deg(context.spec) - 1e-9, config.yaw_step_deg):
            count, reasons = reachable_grasps(context.pipeline, context.scene, math.radians(yaw), key["x_m"],
                                              float(y))
            rows.append({"trial": key["trial"], "x_m": key["x_m"], "y_m": round(float(y), 4),
                         "yaw_deg": float(yaw), "reachable_grasps": count, "reasons": "; ".join(reasons)[:400]})
    return rows


def summarize(config: PickAreaConfig, rows: List[dict], meta: dict) -> dict:
    scenario, _, spec = _load(config)
    per_x = {}
    for x in _grid(config.x_grid_m):
        group = [r for r in rows if runner.number(r, "x_m") == round(float(x), 4)]
        if group:
            per_x[f"{x:.3f}"] = sum(runner.number(r, "reachable_grasps") > 0 for r in group) / len(group)
    all_ok_up_to = None
    for x in _grid(config.x_grid_m):
        if per_x.get(f"{x:.3f}", 0.0) < 1.0:
            break
        all_ok_up_to = round(float(x), 4)
    return {"scenario": scenario.name, "object": scenario.object, "x_grid_m": list(config.x_grid_m),
            "y_grid_m": list(config.y_grid_m), "yaw_step_deg": config.yaw_step_deg,
            "yaw_period_deg": _yaw_period_deg(spec), "points": len(rows),
            "share_with_a_reachable_grasp_per_x": per_x, "every_point_reachable_up_to_x_m": all_ok_up_to}


def report(summary: dict) -> str:
    lines = [f"x = {key} m: {100 * share:5.1f} % of (y, yaw) have a reachable grasp"
             for key, share in summary["share_with_a_reachable_grasp_per_x"].items()]
    lines.append(f"every grid point reachable up to x = {summary['every_point_reachable_up_to_x_m']} m")
    return "\n".join(lines)


EXPERIMENT = runner.Experiment(
    name="pick_area", description=__doc__, config_type=PickAreaConfig, config_path=None, fieldnames=FIELDS,
    plan=plan, setup=setup, trial=trial, summarize=summarize, add_arguments=add_arguments, configure=configure,
    report=report)


def main(argv=None) -> int:
    return runner.main(EXPERIMENT, argv)
