"""Grasps generated from a model's shape, as the pipeline uses them: a ``SynthesizedGraspSpec`` per movable model
that the grasp table does not name, its candidates the best antipodal grasp of each approach bin
(``ur5_planner.grasp_synthesis``), each with its own jaw gap and its approach yaw in the object frame.

A synthesis is deterministic (seeded) and the same for every trial, so it is made once per model and settings.
"""
from __future__ import annotations

import dataclasses
import functools
from typing import Optional, Tuple

from .config import GraspSpec, GraspSynthesisConfig


@dataclasses.dataclass
class SynthesizedGraspSpec(GraspSpec):
    """A ``GraspSpec`` whose approaches come from the shape: ``candidates`` (``AntipodalGrasp``, model frame, best
    first) replace ``tcp_offset_m`` and the approaches of ``symmetry_order`` (here the model's symmetry, for the
    estimate's yaw error only); ``width_m`` is the best candidate's (each candidate's jaw
    gap is its own ``width_m``). Built in code, never read from YAML."""
    candidates: Tuple = ()
    quality_tier: float = 0.05

    def validate(self):
        super().validate()
        if not self.candidates:
            raise ValueError("a synthesized grasp needs at least one candidate")


@functools.lru_cache(maxsize=32)
def _synthesize(model: str, settings: Tuple, grip_force_n: float):
    import rovi_models
    from ur5_planner import grasp_synthesis as gs
    config = GraspSynthesisConfig(*settings)
    info = rovi_models.model_info(model)        # UnknownModelError (a ValueError) for a bad name
    if info.get("kind") != "object" or info.get("static", True):
        return None, f"{model!r} is {'a static model' if info.get('kind') == 'object' else 'not an object model'}"
    found = gs.synthesize_grasps(model, gs.SynthesisConfig(samples=config.samples, seed=config.seed,
                                                          grip_force_n=grip_force_n))
    if not found.grasps:
        return None, found.reason
    candidates = tuple(gs.best_per_approach(found.grasps, config.approach_bin_rad))
    best = candidates[0]
    symmetry = info.get("symmetry", {})
    order = 0 if symmetry.get("type") == "continuous" else int(symmetry.get("order", 1))
    spec = SynthesizedGraspSpec(tcp_offset_m=best.center_m, symmetry_order=order, width_m=best.width_m,
                                width_tolerance_m=config.width_tolerance_m,
                                pre_pick_distance_m=config.pre_pick_distance_m,
                                pre_pick_alternatives_m=list(config.pre_pick_alternatives_m),
                                candidates=candidates, quality_tier=config.quality_tier)
    spec.validate()
    return spec, ""


def synthesized_spec(model: str, config: GraspSynthesisConfig,
                     grip_force_n: float) -> Tuple[Optional[SynthesizedGraspSpec], str]:
    """``(spec, "")`` for a movable model with grasps from its shape held at ``grip_force_n`` per jaw, else
    ``(None, why)``."""
    settings = tuple(tuple(v) if isinstance(v, list) else v for v in dataclasses.astuple(config))
    return _synthesize(model, settings, float(grip_force_n))


__all__ = ["SynthesizedGraspSpec", "synthesized_spec"]
