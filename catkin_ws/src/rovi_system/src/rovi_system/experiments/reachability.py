"""reachability: the original's reachability study (report §3.1, eq. 10; workcell-spec §6.5) on ur5_planner.

For every base position of a 0.1 m grid over the table (z 0.74, yaw 0), the grasp (side T_side or top T_top of
spec §4.1) is turned about the bottle's z in 181 steps of 2° (both ends included, as the original), every analytic
IK solution within the joint limits is checked against the collision scene (table + bottle, gripper open) and the
collision-free ones are counted. One trial per grasp (experiments/runner.py): writes grid_<grasp>.csv, a row of
trials.csv (maximum, centre, non-zero cells, ...), heatmap_<grasp>.png and summary.json (ours beside the original's
maxima). --quick: a 0.2 m grid and 19 yaw samples. Deterministic (analytic IK and collision checks; the seed is
recorded only).

    rosrun rovi_system reachability --out DIR [--config YAML] [--quick]
"""
from __future__ import annotations

import argparse
import csv
import dataclasses
import json
from pathlib import Path
from typing import Dict, List

import numpy as np

from ros_utils.params import load_yaml_config
from ros_utils.transforms import make_transform
from rovi_system.experiments import runner

FIELDS = ["trial", "grasp", "max", "max_at_base_xy_m", "centre", "at_0.4_0.5", "nonzero_cells", "cells",
          "upper_bound", "max_ik_solutions"]
INT_FIELDS = ("max", "centre", "at_0.4_0.5", "nonzero_cells", "cells", "upper_bound", "max_ik_solutions")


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


def configure(config: ReachabilityConfig, args: argparse.Namespace) -> ReachabilityConfig:
    if args.quick:      # a smoke-test protocol: every fourth cell, every tenth yaw
        config.grid_x_m = [config.grid_x_m[0], config.grid_x_m[1], 2 * config.grid_x_m[2]]
        config.grid_y_m = [config.grid_y_m[0], config.grid_y_m[1], 2 * config.grid_y_m[2]]
        config.yaw_samples = 1 + (config.yaw_samples - 1) // 10
    return config


def plan(config: ReachabilityConfig, args: argparse.Namespace) -> List[dict]:
    return [{"trial": i, "grasp": grasp} for i, grasp in enumerate(config.grasps)]


class Context:
    """The planning scene (table, the configured obstacles, the object) and the planner, built once."""

    def __init__(self, config: ReachabilityConfig, seed: int, out_dir: Path):
        import rovi_models
        import ur5_planner as up
        self.out_dir = out_dir
        world = rovi_models.load_world()
        self.scene = up.PlanningScene(config=up.SceneConfig(padding_m=config.padding_m,
                                                            finger_opening_m=config.finger_opening_m))
        keep = {"table", *config.obstacles}
        self.scene.add_models((m.name, m.type, m.world_T_model) for m in world.models if m.name in keep)
        self.world_T_obj = make_transform(config.object_xyz_m)
        self.scene.add_model("object", config.object_model, self.world_T_obj)
        self.planner = up.MotionPlanner(self.scene, up.PlannerConfig(seed=seed, log_level="error"))


def setup(config: ReachabilityConfig, args: argparse.Namespace, out_dir: Path) -> Context:
    return Context(config, args.seed, out_dir)


def _grid_path(out_dir: Path, grasp: str) -> Path:
    return out_dir / f"grid_{grasp}.csv"


def trial(context: Context, config: ReachabilityConfig, key: dict) -> dict:
    """The grid of one grasp: grid_<grasp>.csv and its row (maximum, where, centre, non-zero cells)."""
    import ur5_planner as up
    grasp = key["grasp"]
    xs, ys = axis(config.grid_x_m), axis(config.grid_y_m)
    scores, totals = up.reachability_grid(context.planner, context.world_T_obj, up.GRASPS[grasp], xs, ys,
                                          config.base_z_m, config.yaw_samples)
    with _grid_path(context.out_dir, grasp).open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["base_x_m", "base_y_m", "collision_free_solutions", "ik_solutions"])
        for iy, y in enumerate(ys):
            for ix, x in enumerate(xs):
                writer.writerow([x, y, int(scores[iy, ix]), int(totals[iy, ix])])
    best = scores.max()
    at = [[float(xs[j]), float(ys[i])] for i, j in zip(*np.where(scores == best))]

    def value(x, y):
        return int(scores[int(np.argmin(np.abs(ys - y))), int(np.argmin(np.abs(xs - x)))])

    return {"trial": key["trial"], "grasp": grasp, "max": int(best), "max_at_base_xy_m": json.dumps(at),
            "centre": value(0.4, 0.6), "at_0.4_0.5": value(0.4, 0.5), "nonzero_cells": int((scores > 0).sum()),
            "cells": int(scores.size), "upper_bound": 8 * config.yaw_samples, "max_ik_solutions": int(totals.max())}


def summarize(config: ReachabilityConfig, rows: List[dict], meta: dict) -> dict:
    results = {}
    for row in rows:
        result = {field: int(runner.number(row, field)) for field in INT_FIELDS}
        result["max_at_base_xy_m"] = json.loads(row["max_at_base_xy_m"])
        result["original"] = config.reference.get(row["grasp"], {})
        results[row["grasp"]] = result
    return {"results": results, "note": "deterministic: analytic IK and collision checks only (the seed is unused)"}


def finish(context: Context, config: ReachabilityConfig, rows: List[dict], out_dir: Path) -> dict:
    return {"scene": sorted(context.scene.object_names())}


def read_grid(path: Path):
    """(xs, ys, scores[iy, ix]) of a grid_<grasp>.csv."""
    rows = runner.read_rows(path)
    xs = np.array(sorted({runner.number(r, "base_x_m") for r in rows}))
    ys = np.array(sorted({runner.number(r, "base_y_m") for r in rows}))
    scores = np.zeros((len(ys), len(xs)), dtype=int)
    for r in rows:
        scores[np.searchsorted(ys, runner.number(r, "base_y_m")), np.searchsorted(xs, runner.number(r, "base_x_m"))] \
            = int(runner.number(r, "collision_free_solutions"))
    return xs, ys, scores


def plots(config: ReachabilityConfig, rows: List[dict], out_dir: Path) -> None:
    for row in rows:
        xs, ys, scores = read_grid(_grid_path(out_dir, row["grasp"]))
        _heatmap(out_dir / f"heatmap_{row['grasp']}.png", xs, ys, scores, row["grasp"], config)


def report(summary: dict) -> str:
    lines = []
    for grasp, r in summary["results"].items():
        ref = r["original"]
        lines.append(f"{grasp:5s} max {r['max']} (original {ref.get('max')}), centre {r['centre']} "
                     f"(original {ref.get('centre')}), non-zero cells {r['nonzero_cells']} "
                     f"(original {ref.get('nonzero_cells')})")
    return "\n".join(lines)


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


EXPERIMENT = runner.Experiment(
    name="reachability", description=__doc__, config_type=ReachabilityConfig, config_path=default_config_path(),
    fieldnames=FIELDS, plan=plan, setup=setup, trial=trial, summarize=summarize, plots=plots, configure=configure,
    report=report, finish=finish)


def main(argv=None) -> int:
    return runner.main(EXPERIMENT, argv)
