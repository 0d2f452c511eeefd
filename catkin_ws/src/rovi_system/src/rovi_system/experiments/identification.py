"""identification: accuracy of rovi_vision.depth.identify with several objects on the pick pad (issue 16 benchmark).

Protocol. For each object count N (--objects) and scene (--scenes), N models are drawn (seeded, with replacement)
from ``models`` (default: the graspable ones) and laid out on the pick pad at random: x, y uniform in the pad shrunk
by each object's footprint radius, yaw uniform, rejected until every two footprint circles are at least min_gap_m
apart (non-overlapping; a small gap makes touching neighbours). The scene is rendered once (bullet_sim's Kinect, in
process, objects placed statically so the truth is exact); for each sigma (--sigma, mm) zero-mean isotropic Gaussian
noise is added to every point (pose_estimation's protocol) and the identifier runs on the cloud, its library being
``library`` (default: the drawn-from models).

Scoring. Each true object is matched to the detection nearest to it within match_xy_m; its outcome is that
detection's label ("missed" without one, each detection matched at most once). An object is right when the label is
its model, or "unknown" for a model left out of the library (--library); accuracy is the share of right objects per (N, sigma); a scene is right when all its objects are and no
detection is left over. Confusion matrices (true model x label) go to summary.json and confusion_*.csv; the run time
per scene (identify's wall and CPU time, the models prepared once beforehand) is summarised per (N, sigma).
"""
from __future__ import annotations

import argparse
import csv
import dataclasses
import math
import time
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np

from ros_utils import transforms as tf
from ros_utils.params import load_yaml_config
from rovi_system.experiments import runner

ROW_FIELDS = [
    "trial", "objects", "scene", "sigma", "object", "model", "x_m", "y_m", "yaw_rad", "label", "correct", "score",
    "e_xy_mm", "e_yaw_deg", "detections", "extra_detections", "scene_correct", "min_gap_mm", "wall_s", "cpu_s",
]
MISSED = "missed"
UNKNOWN = "unknown"   # rovi_vision.depth.identify.UNKNOWN: the right label of a model outside the library


@dataclasses.dataclass
class Targets:
    accuracy_pct: List[List[float]] = dataclasses.field(default_factory=lambda: [[0.0, 98.0], [8.0, 95.0]])


@dataclasses.dataclass
class IdentificationConfig:
    models: List[str] = dataclasses.field(default_factory=list)     # drawn from (empty: the graspable models)
    library: List[str] = dataclasses.field(default_factory=list)    # identified against (empty: models)
    objects: List[int] = dataclasses.field(default_factory=lambda: [2, 3, 4])
    sigmas: List[float] = dataclasses.field(default_factory=lambda: [0.0, 8.0])
    scenes: int = 100
    pad_xy_m: Tuple[float, float, float, float] = (0.0, 0.80, 0.9018, 1.20)   # x0, x1, y0, y1 (spec §1.2)
    edge_margin_m: float = 0.01
    z_m: float = 0.75
    min_gap_m: float = 0.005
    match_xy_m: float = 0.04
    with_robot: bool = True
    identify: dict = dataclasses.field(default_factory=dict)   # rovi_vision IdentifyParams overrides
    depth: dict = dataclasses.field(default_factory=dict)      # rovi_vision DepthPoseParams overrides
    targets: Targets = dataclasses.field(default_factory=Targets)

    def validate(self):
        if not self.objects or min(self.objects) < 1 or max(self.objects) > 8:
            raise ValueError(f"'objects' must list counts in [1, 8], got {self.objects}")
        if not self.sigmas or min(self.sigmas) < 0 or not all(math.isfinite(s) for s in self.sigmas):
            raise ValueError(f"'sigmas' must be finite and >= 0 [mm], got {self.sigmas}")
        if self.scenes < 1:
            raise ValueError(f"'scenes' must be >= 1, got {self.scenes}")
        x0, x1, y0, y1 = self.pad_xy_m
        if not (x0 < x1 and y0 < y1):
            raise ValueError(f"'pad_xy_m' must be x0 < x1, y0 < y1, got {self.pad_xy_m}")
        for name in ("edge_margin_m", "min_gap_m", "match_xy_m"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"'{name}' must be >= 0, got {getattr(self, name)}")


def default_config_path() -> Path:
    return Path(__file__).resolve().parents[3] / "config" / "experiments" / "identification.yaml"


def footprint_radius_m(model_xyz: np.ndarray) -> float:
    """The radius of the model's footprint about its z axis."""
    return float(np.max(np.hypot(model_xyz[:, 0], model_xyz[:, 1])))


def random_layout(rng: np.random.Generator, models: List[str], radius_m: Dict[str, float], count: int,
                  config: IdentificationConfig, max_tries: int = 10000) -> List[Tuple[str, float, float, float]]:
    """count (model, x, y, yaw) on the pad, footprint circles apart by min_gap_m (seeded by rng)."""
    x0, x1, y0, y1 = config.pad_xy_m
    for model in set(models):
        r = radius_m[model] + config.edge_margin_m
        if x1 - x0 < 2 * r or y1 - y0 < 2 * r:
            raise ValueError(f"no layout of {count} objects: {model!r} (footprint radius {radius_m[model]:.3f} m) "
                             f"does not fit on the pad {config.pad_xy_m}")
    for _ in range(100):
        chosen = [models[i] for i in rng.integers(len(models), size=count)]
        placed: List[Tuple[str, float, float, float]] = []
        for model in chosen:
            r = radius_m[model] + config.edge_margin_m
            for _ in range(max_tries // 100):
                x, y = rng.uniform(x0 + r, x1 - r), rng.uniform(y0 + r, y1 - r)
                if all(math.hypot(x - px, y - py) >= radius_m[model] + radius_m[pm] + config.min_gap_m
                       for pm, px, py, _ in placed):
                    placed.append((model, float(x), float(y), float(rng.uniform(-math.pi, math.pi))))
                    break
            else:
                break
        if len(placed) == count:
            return placed
    raise ValueError(f"no layout of {count} objects on the pad {config.pad_xy_m} with gaps >= {config.min_gap_m} m")


class Scene:
    """The standard workcell through bullet_sim (Simulator, DIRECT, and its SensorSuite), objects static."""

    def __init__(self, with_robot: bool):
        import rovi_models
        from bullet_sim.sensors import SensorRigConfig, SensorSuite
        from bullet_sim.simulator import Simulator, load_workcell

        world = rovi_models.load_world()
        physics = {"obstacles": True, "objects": False}
        self.sim = load_workcell(physics=physics, world=world) if with_robot else Simulator(physics, None, None,
                                                                                            world=world)
        self.suite = SensorSuite(self.sim.client_id, SensorRigConfig.from_world(world))
        self.names: List[str] = []

    def render(self, layout, z_m: float):
        """Place the layout (removing the last one); (true world_T_obj per object, the clean world-frame cloud)."""
        for name in self.names:
            self.sim.delete_model(name)
        self.names, truth = [], []
        for i, (model, x, y, yaw) in enumerate(layout):
            name = f"obj{i}_{model}"
            self.sim.spawn_model(name, model, tf.make_transform((x, y, z_m), rpy=(0.0, 0.0, yaw)), static=True)
            self.names.append(name)
            truth.append(self.sim.get_model_state(name)[0])
        return truth, self.suite.kinect_cloud_world(keep_invalid=True)

    def close(self):
        self.sim.close()


@dataclasses.dataclass
class Context:
    scene: Scene
    identifier: object
    models: List[str]
    radius_m: Dict[str, float]
    seed: int

    def close(self):
        self.scene.close()


def setup(config: IdentificationConfig, args: argparse.Namespace, out_dir: Path) -> Context:
    from rovi_vision.depth import identify as idf
    from rovi_vision.depth import models as vision_models
    from rovi_vision.depth.params import from_dict, DepthPoseParams
    from ros_utils.params import load_config

    source = vision_models.RoviModelsSource()
    models = list(config.models) or vision_models.graspable_models(source)
    library = list(config.library) or models
    params = load_config(idf.IdentifyParams, dict(config.identify), "identify")
    depth = from_dict(DepthPoseParams, dict(config.depth), "depth")
    identifier = idf.Identifier(library, params.validate(), depth, model_source=source)
    identifier.prepare()
    radius = {m: footprint_radius_m(np.asarray(source.model_cloud(m), float)) for m in models}
    return Context(Scene(config.with_robot), identifier, models, radius, args.seed)


def plan(config: IdentificationConfig, args: argparse.Namespace) -> List[dict]:
    """Scene-major (scene 0 of every count, then scene 1, ...): an interrupted run covers every count alike."""
    keys = []
    for s in range(config.scenes):
        for n in config.objects:
            keys.append({"trial": len(keys), "objects": n, "scene": s})
    return keys


def _match(truth, detections, match_xy_m: float):
    """Per true object, the index of its detection (greedy by distance, each detection once) or None."""
    pairs = sorted((math.hypot(*(d.world_T_obj[:2, 3] - T[:2, 3])), i, j)
                   for i, T in enumerate(truth) for j, d in enumerate(detections))
    out: List[Optional[int]] = [None] * len(truth)
    used = set()
    for dist, i, j in pairs:
        if dist <= match_xy_m and out[i] is None and j not in used:
            out[i] = j
            used.add(j)
    return out


def trial(ctx: Context, config: IdentificationConfig, key: dict) -> List[dict]:
    import rovi_vision
    from rovi_system.experiments.pose_estimation import noisy
    from rovi_vision.depth.models import SYMMETRY_ORDER

    n, s = int(key["objects"]), int(key["scene"])
    layout = random_layout(runner.trial_rng(ctx.seed, 0, n, s), ctx.models, ctx.radius_m, n, config)
    gaps = [math.hypot(a[1] - b[1], a[2] - b[2]) - ctx.radius_m[a[0]] - ctx.radius_m[b[0]]
            for i, a in enumerate(layout) for b in layout[i + 1:]]
    truth, clean = ctx.scene.render(layout, config.z_m)
    rows = []
    for k, sigma in enumerate(config.sigmas):
        cloud = noisy("ransac", clean, sigma, runner.trial_rng(ctx.seed, 1, n, s, k))
        wall0, cpu0 = time.perf_counter(), time.process_time()
        detections = ctx.identifier.identify(cloud)
        wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
        matched = _match(truth, detections, config.match_xy_m)
        labels = [detections[j].label if j is not None else MISSED for j in matched]
        expected = [m if m in ctx.identifier.library else UNKNOWN for m, *_ in layout]
        extra = len(detections) - sum(j is not None for j in matched)
        scene_ok = int(extra == 0 and labels == expected)
        for i, ((model, x, y, yaw), T, j) in enumerate(zip(layout, truth, matched)):
            row = {f: "" for f in ROW_FIELDS}
            row.update(trial=key["trial"], objects=n, scene=s, sigma=sigma, object=i, model=model, x_m=f"{x:.4f}",
                       y_m=f"{y:.4f}", yaw_rad=f"{yaw:.4f}", label=labels[i], correct=int(labels[i] == expected[i]),
                       detections=len(detections), extra_detections=extra, scene_correct=scene_ok,
                       min_gap_mm=f"{1000.0 * min(gaps):.1f}" if gaps else "", wall_s=f"{wall:.3f}",
                       cpu_s=f"{cpu:.3f}")
            if j is not None:
                d = detections[j]
                row.update(score=f"{d.score:.3f}",
                           e_xy_mm=f"{1000.0 * math.hypot(*(d.world_T_obj[:2, 3] - T[:2, 3])):.1f}")
                if d.label == model:
                    e = rovi_vision.yaw_error(tf.yaw_of(d.world_T_obj), tf.yaw_of(T), SYMMETRY_ORDER.get(model, 1))
                    row.update(e_yaw_deg=f"{math.degrees(e):.2f}")
            rows.append(row)
    return rows


def _confusion(rows: List[dict]) -> Dict[str, Dict[str, int]]:
    out: Dict[str, Dict[str, int]] = {}
    for r in rows:
        out.setdefault(r["model"], {}).setdefault(r["label"], 0)
        out[r["model"]][r["label"]] += 1
    return {m: dict(sorted(v.items())) for m, v in sorted(out.items())}


def summarize(config: IdentificationConfig, rows: List[dict], meta: dict) -> dict:
    table = []
    for n in config.objects:
        for sigma in config.sigmas:
            sel = [r for r in rows if int(r["objects"]) == n and float(r["sigma"]) == float(sigma)]
            if not sel:
                continue
            scenes = {}
            for r in sel:
                scenes[r["scene"]] = r
            walls = np.array([float(r["wall_s"]) for r in scenes.values()])
            cpus = np.array([float(r["cpu_s"]) for r in scenes.values()])
            correct = sum(int(r["correct"]) for r in sel)
            target = next((t for smax, t in sorted(config.targets.accuracy_pct) if float(sigma) <= smax), None)
            accuracy = 100.0 * correct / len(sel)
            table.append({
                "objects": n, "sigma_mm": float(sigma), "scenes": len(scenes), "object_trials": len(sel),
                "accuracy_pct": accuracy, "scene_accuracy_pct": 100.0 * np.mean([int(r["scene_correct"])
                                                                               for r in scenes.values()]),
                "missed": sum(r["label"] == MISSED for r in sel),
                "extra_detections": int(sum(int(r["extra_detections"]) for r in scenes.values())),
                "wall_s_median": float(np.median(walls)), "wall_s_mean": float(np.mean(walls)),
                "wall_s_max": float(np.max(walls)), "cpu_s_median": float(np.median(cpus)),
                "target_accuracy_pct": target, "target_met": None if target is None else bool(accuracy >= target),
                "confusion": _confusion(sel)})
    return {"table": table, "confusion_by_sigma": {str(s): _confusion([r for r in rows if float(r["sigma"]) == s])
                                                   for s in config.sigmas}}


def finish(ctx: Context, config: IdentificationConfig, rows: List[dict], out_dir: Path) -> dict:
    labels = sorted(set(ctx.identifier.library) | {"unknown", MISSED})
    for sigma in config.sigmas:
        confusion = _confusion([r for r in rows if float(r["sigma"]) == sigma])
        with (Path(out_dir) / f"confusion_sigma{sigma:g}mm.csv").open("w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(["true \\ label", *labels])
            for model, counts in confusion.items():
                writer.writerow([model, *(counts.get(lab, 0) for lab in labels)])
    return {"models": ctx.models, "library": list(ctx.identifier.library),
            "identify_params": dataclasses.asdict(ctx.identifier.params),
            "segment_params": dataclasses.asdict(ctx.identifier.segment_params)}


def report(summary: dict) -> str:
    lines = ["objects sigma_mm  accuracy%  scenes%  missed extra  wall_s(median/max)  target"]
    for t in summary.get("table", []):
        lines.append(f"{t['objects']:7d} {t['sigma_mm']:8g} {t['accuracy_pct']:9.1f} {t['scene_accuracy_pct']:8.1f} "
                     f"{t['missed']:7d} {t['extra_detections']:5d}  {t['wall_s_median']:.2f}/{t['wall_s_max']:.2f}"
                     f"  {t['target_accuracy_pct']} {'met' if t['target_met'] else 'MISSED'}")
    return "\n".join(lines)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--objects", type=int, nargs="+", default=None, help="object counts (default 2 3 4)")
    parser.add_argument("--sigma", type=float, nargs="+", default=None, help="depth noise sigmas [mm] (default 0 8)")
    parser.add_argument("--scenes", type=int, default=None, help="scenes per object count (default 100)")
    parser.add_argument("--models", nargs="+", default=None, help="models drawn from (default: the graspable ones)")
    parser.add_argument("--library", nargs="+", default=None, help="models identified against (default: --models)")


def configure(config: IdentificationConfig, args: argparse.Namespace) -> IdentificationConfig:
    changes = {}
    for name, field in (("objects", "objects"), ("sigma", "sigmas"), ("scenes", "scenes"), ("models", "models"),
                        ("library", "library")):
        if getattr(args, name) is not None:
            changes[field] = getattr(args, name)
    if args.quick:
        changes.setdefault("scenes", 3)
    return dataclasses.replace(config, **changes)


def load_experiment_config(path=None) -> IdentificationConfig:
    return load_yaml_config(IdentificationConfig, Path(path or default_config_path()))


EXPERIMENT = runner.Experiment(
    name="identification", description=__doc__, config_type=IdentificationConfig, config_path=default_config_path(),
    fieldnames=ROW_FIELDS, plan=plan, setup=setup, trial=trial, summarize=summarize, add_arguments=add_arguments,
    configure=configure, report=report, finish=finish)


def main(argv=None) -> int:
    return runner.main(EXPERIMENT, argv)
