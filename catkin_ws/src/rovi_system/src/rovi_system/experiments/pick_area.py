"""pick_area: where on the pick pad the pipeline has a way to pick and place each object (planning only, no physics).

For each graspable object (the pipeline's grasp table, or ``--object``), every pose of a grid over the whole pick
pad (``scenario.PICK_AREA_XY``) whose footprint stands fully on the pad at that yaw (``rovi_system.footprint``),
with the yaws of one symmetry period of the object (one for a continuous symmetry), gets the pipeline's own task
plan on the true pose in the scenario's layout: ``PickAndPlace.plan_task``, which checks every step from the
pre-pick to the retreat and falls back (other grasp faces and place yaws, a higher lift, other carries) where the
first choice is infeasible. A point is feasible when a plan exists; its row names the fallbacks used, the carry
and the planning wall time, or the code (``status.Feasibility``) and the reasons why there is none.

One trial per (object, x) of the grid (experiments/runner.py): trials.csv gets a row per (y, yaw). summary.json
holds, per object, the share of feasible points, the share of the feasible points using each fallback, the
infeasible points by code, the share feasible per x, and the points that are infeasible (pose, code, reason);
summary_<object>.json holds the same for one object and pick_area_<object>.png maps it over the pad.
--quick: a coarse grid (3 x values at the pad's middle y, yaw 0).

    rosrun rovi_system pick_area --out DIR [--object milk --object bottle] [--scenario FILE] [--step-m 0.05]
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np

from rovi_system.experiments import runner

FIELDS = ["trial", "object", "x_m", "y_m", "yaw_deg", "feasible", "code", "fallback", "carry_kind",
          "planning_wall_s", "reason"]
REASON_CHARS = 400          # a row's reason is cut there (the task plan's rejections, shortened)
LISTED_INFEASIBLE = 200     # infeasible points listed per object in summary.json


@dataclasses.dataclass
class PickAreaConfig:
    scenario: str = "scenarios/pick_location_1.yaml"   # the layout (obstacles) and the place target
    objects: List[str] = dataclasses.field(default_factory=list)   # [] = every object of the grasp table
    step_m: Tuple[float, float] = (0.05, 0.05)          # x, y grid step over the pad [m]
    yaw_step_deg: float = 22.5                         # over one symmetry period of the object
    quick: bool = False                                # 3 x values at the pad's middle y, yaw 0

    def validate(self):
        if len(self.step_m) != 2 or min(self.step_m) <= 0:
            raise ValueError(f"step_m must be [x step > 0, y step > 0], got {list(self.step_m)}")
        if not 0 < self.yaw_step_deg <= 360:
            raise ValueError(f"yaw_step_deg must be in (0, 360], got {self.yaw_step_deg}")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenario", type=str, default=None,
                        help="scenario giving the layout and the place target (default: pick_location_1)")
    parser.add_argument("--object", action="append", default=None, dest="objects",
                        help="an object to map (repeat; default: every object of the pipeline's grasp table)")
    parser.add_argument("--step-m", type=float, nargs=2, default=None, metavar=("X", "Y"),
                        help="grid step over the pad [m] (default 0.05 0.05)")
    parser.add_argument("--yaw-step-deg", type=float, default=None,
                        help="yaw step over one symmetry period of the object (default 22.5)")


def configure(config: PickAreaConfig, args: argparse.Namespace) -> PickAreaConfig:
    config.quick = bool(args.quick)
    for flag, field in (("scenario", "scenario"), ("objects", "objects"), ("step_m", "step_m"),
                        ("yaw_step_deg", "yaw_step_deg")):
        if getattr(args, flag) is not None:
            setattr(config, field, tuple(args.step_m) if flag == "step_m" else getattr(args, flag))
    return config


def _load(config: PickAreaConfig):
    from rovi_system.experiments.pick_and_place import resolve_scenario_path
    from rovi_system.pipeline.config import load_pipeline_config
    from rovi_system.scenario import load_scenario
    scenario = load_scenario(resolve_scenario_path(config.scenario))
    pipeline_config = load_pipeline_config()
    objects = list(config.objects) or sorted(pipeline_config.grasps)
    for name in objects:
        pipeline_config.grasp(name)     # ValueError naming the known objects
    return scenario, pipeline_config, objects


def yaws_deg(spec, config: PickAreaConfig) -> np.ndarray:
    """The yaws of one symmetry period of the object (one yaw for a continuous symmetry, and with --quick)."""
    if config.quick or spec.symmetry_order == 0:
        return np.array([0.0])
    return np.arange(0.0, 360.0 / spec.symmetry_order - 1e-9, config.yaw_step_deg)


def grid_xy(config: PickAreaConfig, model: str) -> Tuple[np.ndarray, np.ndarray]:
    """The x and y values for ``model``: where its centre can be with its footprint on the pad (the pad less the
    footprint's smallest half-width), at the configured steps, centred (--quick: 3 x at the middle y)."""
    from rovi_system.footprint import footprint_of
    from rovi_system.scenario import PICK_AREA_XY
    fp = footprint_of(model)
    inset = fp.radius_m if fp.is_circle else min(fp.half_x_m, fp.half_y_m)
    x0, x1, y0, y1 = PICK_AREA_XY[0] + inset, PICK_AREA_XY[1] - inset, PICK_AREA_XY[2] + inset, PICK_AREA_XY[3] - inset
    if config.quick:
        return np.round(np.linspace(x0, x1, 5)[1:4], 4), np.array([round(0.5 * (y0 + y1), 4)])

    def axis(lo, hi, step):
        n = int(math.floor((hi - lo) / step + 1e-9))
        start = lo + 0.5 * ((hi - lo) - n * step)
        return np.round(start + step * np.arange(n + 1), 4)
    return axis(x0, x1, config.step_m[0]), axis(y0, y1, config.step_m[1])


def on_pad(model: str, x: float, y: float, yaw_rad: float) -> bool:
    """Whether the object's footprint stands fully on the pick pad at (x, y, yaw)."""
    from rovi_system.footprint import Placed, footprint_of, margin_inside_m
    from rovi_system.scenario import PICK_AREA_XY
    return margin_inside_m(Placed(footprint_of(model), x, y, yaw_rad), PICK_AREA_XY) >= 0.0


def plan(config: PickAreaConfig, args: argparse.Namespace) -> List[dict]:
    _, _, objects = _load(config)       # a bad scenario or object fails here, before anything starts
    keys = [(name, float(x)) for name in objects for x in grid_xy(config, name)[0]]
    return [{"trial": i, "object": name, "x_m": x} for i, (name, x) in enumerate(keys)]


class _PlanningWorkcell:
    """All the task plan asks of a Workcell: the robot's base pose and the arm's joints (home). No simulator."""

    def __init__(self, world_T_base: np.ndarray, q_home_rad):
        self._world_T_base = np.asarray(world_T_base, dtype=float)
        self._q_rad = np.asarray(q_home_rad, dtype=float)

    def world_T_base(self) -> np.ndarray:
        return self._world_T_base.copy()

    def joint_positions(self) -> np.ndarray:
        return self._q_rad.copy()


class Context:
    """The pipeline's planner over the scenario's layout, built once; one scene per object."""

    def __init__(self, config: PickAreaConfig):
        import rovi_models
        from rovi_system.pipeline.pick_and_place import PickAndPlace
        from rovi_system.pipeline.scene import scene_from_scenario
        scenario, pipeline_config, objects = _load(config)
        self.config = pipeline_config
        self.q_home_rad = np.asarray(pipeline_config.motion.home_q_rad, dtype=float)
        world = rovi_models.load_world()
        self.pipeline = PickAndPlace(_PlanningWorkcell(world.robot.world_T_base, self.q_home_rad), pipeline_config)
        self.scenes = {name: scene_from_scenario(dataclasses.replace(scenario, object=name), world=world)
                       for name in objects}

    def plan_point(self, model: str, x: float, y: float, yaw_rad: float):
        from ros_utils import transforms as tf
        from rovi_system.pipeline.scene import PAD_TOP_Z_M
        world_T_obj = tf.make_transform((x, y, PAD_TOP_Z_M)) @ tf.rot_z(yaw_rad)
        return self.pipeline.plan_task(self.scenes[model], world_T_obj, self.q_home_rad)

    def close(self) -> None:
        pass


def setup(config: PickAreaConfig, args: argparse.Namespace, out_dir: Path) -> Context:
    return Context(config)


def trial(context: Context, config: PickAreaConfig, key: dict) -> List[dict]:
    """Every (y, yaw) of one (object, x) where the object stands on the pad: its task plan's verdict."""
    model, x = key["object"], key["x_m"]
    spec = context.config.grasp(model)
    _, ys = grid_xy(config, model)
    rows = []
    for y in ys:
        for yaw in yaws_deg(spec, config):
            if not on_pad(model, x, float(y), math.radians(yaw)):
                continue
            task = context.plan_point(model, x, float(y), math.radians(yaw))
            rows.append({"trial": key["trial"], "object": model, "x_m": x, "y_m": float(y), "yaw_deg": float(yaw),
                         "feasible": int(task.feasible), "code": task.code.name, "fallback": task.fallback,
                         "carry_kind": task.carry_kind if task.feasible else "",
                         "planning_wall_s": f"{task.planning_wall_s:.3f}",
                         "reason": "" if task.feasible else task.reason.replace("\n", " ")[:REASON_CHARS]})
    return rows


def summarize_object(rows: List[dict]) -> dict:
    """One object's points: the share feasible, the share of the feasible ones per fallback ("none": the first
    choice), infeasible points by code, the share feasible per x, and the infeasible points themselves."""
    n = len(rows)
    feasible = [r for r in rows if r["feasible"] == "1"]
    infeasible = [r for r in rows if r["feasible"] != "1"]
    fallbacks: Dict[str, int] = {}
    for r in feasible:
        for name in [f for f in r["fallback"].split(";") if f] or ["none"]:
            fallbacks[name] = fallbacks.get(name, 0) + 1
    codes: Dict[str, int] = {}
    for r in infeasible:
        codes[r["code"]] = codes.get(r["code"], 0) + 1
    per_x: Dict[str, float] = {}
    for x in sorted({runner.number(r, "x_m") for r in rows}):
        group = [r for r in rows if runner.number(r, "x_m") == x]
        per_x[f"{x:.3f}"] = sum(r["feasible"] == "1" for r in group) / len(group)
    wall = [runner.number(r, "planning_wall_s") for r in rows]
    return {"points": n, "feasible": len(feasible), "share_feasible": len(feasible) / n if n else None,
            "share_of_feasible_per_fallback": {k: v / len(feasible) for k, v in sorted(fallbacks.items())},
            "feasible_per_fallback": dict(sorted(fallbacks.items())),
            "infeasible_by_code": dict(sorted(codes.items())), "share_feasible_per_x": per_x,
            "planning_wall_s": {"mean": float(np.mean(wall)) if wall else None,
                                "max": float(np.max(wall)) if wall else None},
            "infeasible_points": [{"x_m": runner.number(r, "x_m"), "y_m": runner.number(r, "y_m"),
                                   "yaw_deg": runner.number(r, "yaw_deg"), "code": r["code"], "reason": r["reason"]}
                                  for r in infeasible[:LISTED_INFEASIBLE]]}


def summarize(config: PickAreaConfig, rows: List[dict], meta: dict) -> dict:
    scenario, _, objects = _load(config)
    per_object = {}
    for name in objects:
        xs, ys = grid_xy(config, name)
        per_object[name] = dict(summarize_object([r for r in rows if r["object"] == name]), x_grid_m=xs.tolist(),
                                y_grid_m=ys.tolist())
    return {"scenario": scenario.name, "objects": objects, "pick_area_xy_m": list(_pick_area()),
            "yaw_step_deg": config.yaw_step_deg, "points": len(rows), "per_object": per_object}


def _pick_area():
    from rovi_system.scenario import PICK_AREA_XY
    return PICK_AREA_XY


def finish(context: Context, config: PickAreaConfig, rows: List[dict], out_dir: Path) -> dict:
    """summary_<object>.json: one object's part of summary.json."""
    from rovi_system.experiments.common import write_text_atomic
    for name in context.scenes:
        part = summarize_object([r for r in rows if r["object"] == name])
        write_text_atomic(Path(out_dir) / f"summary_{name}.json", json.dumps(dict(part, object=name), indent=1))
    return {}


def plots(config: PickAreaConfig, rows: List[dict], out: Path) -> None:
    """pick_area_<object>.png per object (``plot_object``)."""
    _, _, objects = _load(config)
    for name in objects:
        group = [r for r in rows if r["object"] == name]
        if group:
            plot_object(name, group, Path(out) / f"pick_area_{name}.png")


def _cell_strategy(group: List[dict]) -> str:
    """The strategy most yaws of one (x, y) use: "none" (first choice), a fallback's name, or "infeasible"."""
    names = [("infeasible" if r["feasible"] != "1" else (r["fallback"].split(";")[-1] or "none")) for r in group]
    return max(sorted(set(names)), key=names.count)


def plot_object(model: str, rows: List[dict], path: Path) -> None:
    """Left: each (x, y) of the pad coloured by the share of its yaws with a plan. Right: the strategy most of
    its yaws use (the last fallback of their plans; "none": the first choice). The pad's outline on both."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    x0, x1, y0, y1 = _pick_area()
    cells: Dict[Tuple[float, float], List[dict]] = {}
    for r in rows:
        cells.setdefault((runner.number(r, "x_m"), runner.number(r, "y_m")), []).append(r)
    xy = np.array(sorted(cells))
    share = np.array([np.mean([r["feasible"] == "1" for r in cells[tuple(p)]]) for p in xy])
    strategy = [_cell_strategy(cells[tuple(p)]) for p in xy]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2), sharey=True)
    outline = ([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0])
    sc = axes[0].scatter(xy[:, 0], xy[:, 1], c=share, cmap="RdYlGn", vmin=0, vmax=1, s=90, marker="s")
    fig.colorbar(sc, ax=axes[0], label="share of yaws with a plan")
    names = sorted(set(strategy), key=lambda n: (n == "infeasible", n != "none", n))
    palette = [c for i, c in enumerate(plt.get_cmap("tab10").colors) if i not in (2, 3)]   # green, red: below
    colours = dict(zip([n for n in names if n not in ("none", "infeasible")], palette))
    colours.update({"none": "tab:green", "infeasible": "tab:red"})
    for name in names:
        pts = xy[[s == name for s in strategy]]
        axes[1].scatter(pts[:, 0], pts[:, 1], s=90, marker="s", color=colours[name], label=name)
    axes[1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    for ax, title in zip(axes, ("feasible", "strategy of most yaws")):
        ax.plot(*outline, "k-", lw=1)
        ax.set_aspect("equal"), ax.set_xlabel("object x [m]"), ax.set_title(f"{model}: {title}")
    axes[0].set_ylabel("object y [m]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def report(summary: dict) -> str:
    lines = []
    for name, s in summary["per_object"].items():
        share = "-" if s["share_feasible"] is None else f"{100 * s['share_feasible']:.1f} %"
        lines.append(f"{name}: {s['feasible']}/{s['points']} points feasible ({share}); fallbacks "
                     f"{s['feasible_per_fallback']}; infeasible {s['infeasible_by_code'] or 0}")
    return "\n".join(lines)


EXPERIMENT = runner.Experiment(
    name="pick_area", description=__doc__, config_type=PickAreaConfig, config_path=None, fieldnames=FIELDS,
    plan=plan, setup=setup, trial=trial, summarize=summarize, plots=plots, add_arguments=add_arguments,
    configure=configure, report=report, finish=finish)


def main(argv: Optional[list] = None) -> int:
    return runner.main(EXPERIMENT, argv)
