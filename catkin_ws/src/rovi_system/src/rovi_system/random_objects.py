"""Random scenes of several objects on the pick pad (``--random-objects N``, issue 16): which models, where.

Pure (no pybullet, no ROS): ``random_objects(rng, scenario, count, config, obstacles)`` draws ``count`` free objects
of distinct models: the scenario's target model first (the one the trial picks), then ``count - 1`` others drawn
without replacement from ``config.models`` (the graspable models and the pad-object models). Each stands at a
uniform pose (any yaw) with its whole footprint (rovi_system.footprint) on the pick pad less ``config.margin_m``,
``config.min_gap_m`` clear of the objects drawn before it and ``scenario.CLEARANCE_M`` clear of the obstacles; a
draw by rejection, one object at a time, that restarts when one finds no place in ``config.max_tries_per_object``.
The draw is checked by ``scenario.validate_scenario`` (so a drawn scene is a valid scenario) and depends on the rng
alone: the experiment seeds it from the campaign seed and the trial index.
"""
from __future__ import annotations

import dataclasses
from typing import List, Sequence

import numpy as np

from ros_utils.params import check_name

from rovi_system.footprint import Footprint, Placed, footprint_of, gap_m, yaw_of
from rovi_system.scenario import (CLEARANCE_M, GRASPABLE_OBJECTS, PAD_OBJECT_MODELS, PICK_AREA_XY, PickPose,
                                  Scenario, SceneObject, object_instance_name, validate_scenario)


class RandomObjectsError(ValueError):
    """No room for the objects asked for, or a pool that cannot give them."""


@dataclasses.dataclass
class RandomObjectsConfig:
    # the models drawn from (distinct models in a scene: identification's labels name models, so --object MODEL
    # names one object); the mug is outside identification's library
    models: List[str] = dataclasses.field(default_factory=lambda: ["milk", "bottle", "package", "can", "mug"])
    min_gap_m: float = 0.05          # between two objects' footprints: room for a jaw (18 mm) to slide in beside
    margin_m: float = 0.0            # the footprints stay this far inside the pick pad's edges
    max_tries_per_object: int = 500
    max_layouts: int = 200

    def validate(self):
        for model in self.models:
            check_name(model, "models[]", "random_objects")
            if model not in PAD_OBJECT_MODELS:
                raise ValueError(f"random_objects.models: {model!r} cannot stand on the pick pad; use "
                                 f"{list(PAD_OBJECT_MODELS)}")
        if len(set(self.models)) != len(self.models):
            raise ValueError(f"random_objects.models must differ, got {self.models}")
        if not self.min_gap_m >= CLEARANCE_M:
            raise ValueError(f"random_objects.min_gap_m must be >= {CLEARANCE_M} m, got {self.min_gap_m}")
        if not 0.0 <= self.margin_m < 0.1:
            raise ValueError(f"random_objects.margin_m must be in [0, 0.1) m, got {self.margin_m}")
        if self.max_tries_per_object < 1 or self.max_layouts < 1:
            raise ValueError("random_objects.max_tries_per_object and max_layouts must be >= 1")


def random_instance_name(model: str) -> str:
    """A drawn object's instance name: the single-object scene's for a graspable model (milk1, bottle1), else
    ``<model>_pad`` (the standard obstacles take mug1 and coffecan1)."""
    return object_instance_name(model) if model in GRASPABLE_OBJECTS else f"{model}_pad"


def check_request(target_model: str, count: int, config: RandomObjectsConfig, where: str) -> None:
    """RandomObjectsError naming ``where`` unless ``count`` objects of distinct models, ``target_model`` one of
    them, can be drawn from ``config.models``."""
    if target_model not in GRASPABLE_OBJECTS:
        raise RandomObjectsError(f"{where}: the target {target_model!r} is not a graspable object "
                                 f"({list(GRASPABLE_OBJECTS)})")
    pool = [m for m in config.models if m != target_model]
    if not 1 <= count <= len(pool) + 1:
        raise RandomObjectsError(f"{where}: --random-objects {count}: between 1 and {len(pool) + 1} (the target "
                                 f"{target_model} and the distinct models of random_objects.models {config.models})")


def _placed_obstacles(obstacles) -> List[Placed]:
    return [Placed(footprint_of(o.model), float(o.world_T_model[0, 3]), float(o.world_T_model[1, 3]),
                   yaw_of(o.world_T_model)) for o in obstacles]


def _draw_pose(rng: np.random.Generator, footprint: Footprint, margin_m: float):
    from rovi_system.pipeline.scene import random_pose_on_area
    return random_pose_on_area(rng, footprint, PICK_AREA_XY, margin_m)


def random_objects(rng: np.random.Generator, scenario: Scenario, count: int, config: RandomObjectsConfig,
                   obstacles: Sequence = (), world=None, home=None) -> List[SceneObject]:
    """``count`` objects (the target, of ``scenario.object``'s model, first), drawn from ``rng``; obstacles: the
    trial's (``scene.ModelPose``). RandomObjectsError if ``config.max_layouts`` restarts found no room."""
    target_model = scenario.object
    check_request(target_model, count, config, "random_objects")
    pool = [m for m in config.models if m != target_model]
    others = [pool[i] for i in rng.choice(len(pool), size=count - 1, replace=False)] if count > 1 else []
    models = [target_model] + others
    footprints = [footprint_of(m) for m in models]
    keep_outs = _placed_obstacles(obstacles)
    for _ in range(config.max_layouts):
        drawn: List[Placed] = []
        for footprint in footprints:
            for _ in range(config.max_tries_per_object):
                x, y, yaw = _draw_pose(rng, footprint, config.margin_m)
                here = Placed(footprint, x, y, yaw)
                if (all(gap_m(here, o) >= config.min_gap_m for o in drawn)
                        and all(gap_m(here, o) >= CLEARANCE_M for o in keep_outs)):
                    drawn.append(here)
                    break
            else:
                break
        else:
            objects = [SceneObject(random_instance_name(m), m, PickPose(p.x, p.y, p.yaw))
                       for m, p in zip(models, drawn)]
            _check(scenario, objects, obstacles, world, home)
            return objects
    raise RandomObjectsError(f"random_objects: no layout of {models} fits on the pick pad in {config.max_layouts} "
                             f"tries (min_gap_m {config.min_gap_m} m)")


def _check(scenario: Scenario, objects: List[SceneObject], obstacles, world, home) -> None:
    """The scenario's own validation of the drawn objects (with the trial's obstacles)."""
    from ros_utils import transforms as tf
    from rovi_system.scenario import Obstacle
    listed = [Obstacle(o.name, o.model, tuple(float(v) for v in o.world_T_model[:3, 3]),
                       tuple(float(v) for v in tf.matrix_to_rpy(o.world_T_model[:3, :3]))) for o in obstacles]
    validate_scenario(dataclasses.replace(scenario, objects=objects, target=objects[0].name, obstacles=listed),
                      "random_objects", world=world, home=home)
