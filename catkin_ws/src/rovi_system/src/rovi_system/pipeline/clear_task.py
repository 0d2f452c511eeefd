"""``--task clear`` (issue 16, item 3): every graspable object on the pick pad to the place pad, one after another,
side by side.

The pipeline looks once (identification on a fresh cloud): the detections whose label has a grasp table entry are
the objects to move, nearest to the robot's base first. Their slots on the place pad come from their models'
footprints (``place_slots``: bounding circles in rows along x, ``gap_m`` apart). Each pick is a whole trial of the
pipeline (``PickAndPlace.run_trial`` without the reset) whose target is the next label in the order and whose place
is the next free slot; a pick the task plan finds infeasible (nothing moved) gives way to the next label, and the
infeasible one is tried again after it. Every object already placed stands in the planning scene as a cylinder of
its footprint's bounding radius at its slot, so no later plan touches it. The first pick that fails ends the task.

Evaluation only (ground truth): each pick's target is the scene's object of that model (the scenes draw distinct
models); the task succeeds when every graspable object ends within the success tolerance of its slot, upright,
and every other object moved at most ``SuccessConfig.max_disturbance_m``.
"""
from __future__ import annotations

import dataclasses
import math
import time
from typing import Dict, List, Optional, Tuple

import numpy as np

from ros_utils import transforms as tf

from .scene import PAD_TOP_Z_M, SceneSetup

PLACE_AREA_XY = (0.6006, 0.80, 0.0, 0.2013)     # scenario.PLACE_AREA_XY (spec §1.2)


class NoRoom(ValueError):
    """The objects' footprints do not fit side by side on the place pad."""


def place_slots(radii_m: List[float], area=PLACE_AREA_XY, gap_m: float = 0.012,
                along: str = "x") -> List[Tuple[float, float]]:
    """(x, y) [m] of one slot per bounding radius, in the order given: rows ``along`` x (default: from the pad's
    low-x edge, the next row further in y when one is full) or y, each row centred; NoRoom if they do not fit."""
    if along == "x":            # the same packing on the transposed pad
        x0, x1, y0, y1 = area
        return [(x, y) for y, x in place_slots(radii_m, (y0, y1, x0, x1), gap_m, along="y")]
    x0, x1, y0, y1 = area
    rows: List[List[int]] = [[]]
    width = y1 - y0
    used = 0.0
    for i, r in enumerate(radii_m):
        need = 2 * r + (gap_m if rows[-1] else 0.0)
        if used + need > width + 1e-9:
            rows.append([])
            used, need = 0.0, 2 * r
        rows[-1].append(i)
        used += need
    slots: Dict[int, Tuple[float, float]] = {}
    x = x0
    for row in rows:
        depth = 2 * max(radii_m[i] for i in row)
        span = sum(2 * radii_m[i] for i in row) + gap_m * (len(row) - 1)
        y = y0 + (width - span) / 2.0
        for i in row:
            slots[i] = (x + depth / 2.0, y + radii_m[i])
            y += 2 * radii_m[i] + gap_m
        x += depth + gap_m
    if x - gap_m > x1 + 1e-9:
        raise NoRoom(f"place_slots: footprints of radii {[round(r, 4) for r in radii_m]} m need "
                     f"{x - gap_m - x0:.3f} m in x, the place pad has {x1 - x0:.3f} m")
    return [slots[i] for i in range(len(radii_m))]


@dataclasses.dataclass
class ClearResult:
    """What ``--task clear`` did: every pick's trial result, in order, and the outcome."""
    trial: int
    picks: list                        # TrialResult of each pick tried (infeasible ones included)
    order: List[str]                   # the labels placed, in order
    planned: List[str]                 # the labels to move, nearest first (identification)
    graspable: int                     # EVALUATION: graspable objects in the scene (ground truth)
    placed: int                        # EVALUATION: of them, those within tolerance of their slot, upright
    others_max_disturbance_m: float    # EVALUATION: the most an object that is not graspable moved
    success: bool
    message: str
    wall_s: float


def run_clear(pipeline, trial: int, scene: SceneSetup) -> ClearResult:
    """Clear the pick pad of ``scene`` with ``pipeline`` (a PickAndPlace whose config has several_objects)."""
    cfg, wc = pipeline.config, pipeline.workcell
    t0 = time.perf_counter()
    free = scene.free_objects()
    wc.reset(scene)
    start = {o.name: wc.ground_truth(o.name) for o in free}          # evaluation only
    cloud = wc.kinect_cloud_world()
    detections = pipeline.estimator.identifier(pipeline.vision_seed).identify(cloud)
    base_xy = np.asarray(pipeline.workcell.world_T_base(), dtype=float)[:2, 3]
    movable = sorted((d for d in detections if d.label in cfg.grasps),
                     key=lambda d: float(np.hypot(*(np.asarray(d.world_T_obj)[:2, 3] - base_xy))))
    labels = list(dict.fromkeys(d.label for d in movable))      # one per model: the scenes draw distinct models
    from rovi_system.footprint import footprint_of
    radii = [footprint_of(label).bounding_radius_m for label in labels]
    picks, order, message = [], [], ""
    try:
        slots = place_slots(radii)
    except NoRoom as error:
        slots, message = [], str(error)
    remaining = list(labels)
    pipeline.placed = []
    while remaining and slots:
        slot = slots[len(order)]
        done = None
        for label in list(remaining):
            target = next((o for o in free if o.model == label), None)
            pick_scene = dataclasses.replace(
                scene, object_name=target.name if target else f"{label}_seen", object_model=label,
                world_T_obj=target.world_T_model if target else None, place_xy=slot,
                others=[o for o in free if target is None or o.name != target.name])
            result = pipeline.run_trial(trial, pick_scene, reset=False)      # reset above, once
            picks.append(result)
            if result.infeasible:
                continue
            done = (label, result)
            break
        if done is None:
            message = f"every remaining pick is infeasible: {remaining}"
            break
        label, result = done
        if not result.success:
            message = f"pick {len(order) + 1} ({label}) failed in {result.failed_phase}: {result.message}"
            break
        order.append(label)
        remaining.remove(label)
        radius = radii[labels.index(label)]
        pipeline.placed.append((f"placed_{len(order)}", tf.make_transform((slot[0], slot[1], PAD_TOP_Z_M)),
                                radius + 0.005, _height(label)))
    pipeline.placed = []
    wc.wait(cfg.success.settle_s)
    return _outcome(trial, scene, free, start, labels, order, slots, picks, message, cfg, wc, t0)


def _height(model: str) -> float:
    import rovi_models
    dims = rovi_models.model_info(model).get("dimensions", {})
    return float(dims.get("height_m") or dims.get("ridge_height_m") or dims.get("body_height_m") or 0.25) + 0.01


def _outcome(trial, scene, free, start, labels, order, slots, picks, message, cfg, wc, t0) -> ClearResult:
    """EVALUATION ONLY: which graspable objects ended on their slot, upright; how far the others moved."""
    graspable = [o for o in free if o.model in cfg.grasps]
    placed = 0
    for o in graspable:
        final = wc.ground_truth(o.name)
        if final is None or o.model not in order:
            continue
        slot = slots[order.index(o.model)]
        xy = math.hypot(final[0, 3] - slot[0], final[1, 3] - slot[1])
        tilt = math.acos(max(-1.0, min(1.0, final[2, 2])))
        placed += xy <= cfg.success.xy_tolerance_m and tilt <= cfg.success.max_tilt_rad
    moved = [float(np.linalg.norm(wc.ground_truth(o.name)[:3, 3] - start[o.name][:3, 3]))
             for o in free if o.model not in cfg.grasps and start.get(o.name) is not None
             and wc.ground_truth(o.name) is not None]
    worst = max(moved) if moved else math.nan
    success = (placed == len(graspable) and len(graspable) > 0
               and not (worst > cfg.success.max_disturbance_m))
    if success:
        message = f"placed {placed}/{len(graspable)} in the order {order}"
    elif not message:
        message = (f"placed {placed}/{len(graspable)}" + (f"; another object moved {1e3 * worst:.1f} mm"
                                                          if worst > cfg.success.max_disturbance_m else ""))
    return ClearResult(trial, picks, order, labels, len(graspable), placed, worst, success, message,
                       time.perf_counter() - t0)
