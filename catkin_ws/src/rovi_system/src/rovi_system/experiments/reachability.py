"""reachability: the original's reachability study (report §3.1, eq. 10; workcell-spec §6.5) on ur5_planner.

For every base position of a 0.1 m grid over the table (z 0.74, yaw 0), the grasp (side T_side or top T_top of
spec §4.1) is turned about the bottle's z in 181 steps of 2° (both ends included, as the original), every analytic
IK solution within the joint limits is checked against the collision scene (table + bottle, gripper open) and the
collision-free ones are counted. Writes grid_<grasp>.csv, heatmap_<grasp>.png and summary.json (ours beside the
original's maxima).
"""
from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import sys
import time
from pathlib import Path
from typing import Dict, List

import numpy as np

from ros_utils.params import ConfigError, load_yaml_config, to_dict
from ros_utils.transforms import make_transform
from rovi_system.experiments.common import finite_or_none, software_version


@dataclasses.dataclass
class ReachabilityConfig:
    grid_x_m: List[float]
    grid_y_m: List[float]
    base_z_m: float
    yaw_samples: int
    object_model: str
    object_xyz_m: List[float]
    finger_opening_m: float
    padding_m: float
    obstacles: List[str]
    grasps: List[str]
    reference: Dict[str, Dict[str, float]] = dataclasses.field(default_factory=dict)

    def validate(self):
        for name in ("grid_x_m", "grid_y_m"):
            start, stop, step = getattr(self, name)
            if step <= 0 or stop < start:
                raise ValueError(f"{name} must be [start, stop >= start, step > 0], got {getattr(self, name)}")
        if self.yaw_samples < 1:
            raise ValueError("yaw_samples must be >= 1")
        import ur5_planner
        unknown = [g for g in self.grasps if g not in ur5_planner.GRASPS]
        if unknown:
            raise ValueError(f"unknown grasps {unknown}; valid: {sorted(ur5_planner.GRASPS)}")


def default_config_path() -> Path:
    return Path(__file__).resolve().parents[3] / "config" / "experiments" / "reachability.yaml"


def load_config(path=None) -> ReachabilityConfig:
    return load_yaml_config(ReachabilityConfig, path or default_config_path())


def axis(spec) -> np.ndarray:
    start, stop, step = spec
    return np.round(start + step * np.arange(int(np.floor((stop - start) / step + 1e-9)) + 1), 6)


def run(config: ReachabilityConfig, out_dir, seed: int, *, with_plots: bool = True) -> dict:
    import rovi_models
    import ur5_planner as up

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    world = rovi_models.load_world()
    scene = up.PlanningScene(config=up.SceneConfig(padding_m=config.padding_m,
                                                   finger_opening_m=config.finger_opening_m))
    keep = {"table", *config.obstacles}
    scene.add_models((m.name, m.type, m.world_T_model) for m in world.models if m.name in keep)
    world_T_obj = make_transform(config.object_xyz_m)
    scene.add_model("object", config.object_model, world_T_obj)
    planner = up.MotionPlanner(scene, up.PlannerConfig(seed=seed, log_level="error"))
    xs, ys = axis(config.grid_x_m), axis(config.grid_y_m)
    results = {}
    for grasp in config.grasps:
        scores, totals = up.reachability_grid(planner, world_T_obj, up.GRASPS[grasp], xs, ys, config.base_z_m,
                                              config.yaw_samples)
        with (out / f"grid_{grasp}.csv").open("w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(["base_x_m", "base_y_m", "collision_free_solutions", "ik_solutions"])
            for iy, y in enumerate(ys):
                for ix, x in enumerate(xs):
                    writer.writerow([x, y, int(scores[iy, ix]), int(totals[iy, ix])])
        best = scores.max()
        at = [[float(xs[j]), float(ys[i])] for i, j in zip(*np.where(scores == best))]

        def value(x, y):
            return int(scores[int(np.argmin(np.abs(ys - y))), int(np.argmin(np.abs(xs - x)))])

        results[grasp] = {"max": int(best), "max_at_base_xy_m": at, "centre": value(0.4, 0.6),
                          "at_0.4_0.5": value(0.4, 0.5), "nonzero_cells": int((scores > 0).sum()),
                          "cells": int(scores.size), "upper_bound": 8 * config.yaw_samples,
                          "max_ik_solutions": int(totals.max()), "original": config.reference.get(grasp, {})}
        if with_plots:
            _heatmap(out / f"heatmap_{grasp}.png", xs, ys, scores, grasp, config)
    summary = {"experiment": "reachability", "seed": seed, "software_version": software_version(),
               "config": to_dict(config), "wall_time_s": time.time() - t0, "results": results,
               "scene": sorted(scene.object_names()),
               "note": "deterministic: analytic IK and collision checks only (the seed is unused)"}
    (out / "summary.json").write_text(json.dumps(finite_or_none(summary), indent=2, allow_nan=False))
    return summary


def _heatmap(path: Path, xs, ys, scores, grasp: str, config) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.2, 6.2))
    step = xs[1] - xs[0] if len(xs) > 1 else 0.1
    image = ax.imshow(scores, origin="lower", cmap="viridis",
                      extent=(xs[0] - step / 2, xs[-1] + step / 2, ys[0] - step / 2, ys[-1] + step / 2))
    for iy, y in enumerate(ys):
        for ix, x in enumerate(xs):
            ax.text(x, y, str(scores[iy, ix]), ha="center", va="center", fontsize=6,
                    color="white" if scores[iy, ix] < scores.max() / 2 else "black")
    ax.plot(*config.object_xyz_m[:2], "r*", markersize=12, label="bottle")
    ax.set_xlabel("base x [m] (world)")
    ax.set_ylabel("base y [m] (world)")
    ax.set_title(f"reachability, {grasp} grasp (max {scores.max()})")
    ax.legend(loc="lower left", fontsize=7)
    fig.colorbar(image, ax=ax, label="collision-free IK solutions")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="reachability", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True, type=Path, help="output folder (created if missing)")
    parser.add_argument("--seed", type=int, default=0, help="recorded only: the study is deterministic")
    parser.add_argument("--config", type=Path, default=None, help=f"experiment YAML (default {default_config_path()})")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG heatmaps")
    args = parser.parse_args(argv)
    try:
        config = load_config(args.config)
        config.validate()
    except (ConfigError, ValueError) as error:
        print(f"reachability: {error}", file=sys.stderr)
        return 2
    summary = run(config, args.out, args.seed, with_plots=not args.no_plots)
    for grasp, r in summary["results"].items():
        ref = r["original"]
        print(f"{grasp:5s} max {r['max']} (original {ref.get('max')}), centre {r['centre']} "
              f"(original {ref.get('centre')}), non-zero cells {r['nonzero_cells']} (original {ref.get('nonzero_cells')})")
    print(f"results in {args.out}")
    return 0
