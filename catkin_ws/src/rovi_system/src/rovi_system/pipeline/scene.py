"""The scene of one trial, derived from a scenario: which models stand where.

The same ``SceneSetup`` builds the simulated workcell (``Workcell.reset``) and the planner's collision scene, so
the planner knows the fixed layout (table and obstacles, as the original's MoveIt scene did) but learns the
object's pose only from the estimate.
"""
from __future__ import annotations

import dataclasses
from typing import List, Optional, Tuple

import numpy as np

from ros_utils import transforms as tf

from rovi_system.scenario import PICK_AREA_XY, STANDARD_OBSTACLES, Scenario, object_instance_name

PAD_TOP_Z_M = 0.75           # the pick and place pads (spec §1.2)


@dataclasses.dataclass
class ModelPose:
    name: str
    model: str
    world_T_model: np.ndarray


@dataclasses.dataclass
class SceneSetup:
    """One trial's scene: the graspable object (None when it is missing on purpose) and the obstacles."""
    object_name: str
    object_model: str
    world_T_obj: Optional[np.ndarray]
    obstacles: List[ModelPose]
    place_xy: Tuple[float, float]
    kinect_depth_sigma_m: float = 0.0
    camera_intensity_sigma: float = 0.0
    noise_seed: int = 0


def standard_obstacles(world=None) -> List[ModelPose]:
    """The three obstacles of spec §1.4 at their poses in models/worlds/workcell.world."""
    if world is None:
        import rovi_models
        world = rovi_models.load_world()
    by_name = {m.name: m for m in world.models}
    missing = [n for n in STANDARD_OBSTACLES if n not in by_name]
    if missing:
        raise ValueError(f"the workcell world lacks the standard obstacles {missing}")
    return [ModelPose(n, by_name[n].type, np.asarray(by_name[n].world_T_model, dtype=float))
            for n in STANDARD_OBSTACLES]


def scene_from_scenario(scenario: Scenario, pick_xy_yaw=None, object_present: bool = True, noise_seed: int = 0,
                        world=None) -> SceneSetup:
    """The scene of ``scenario``, optionally with another pick pose ``(x, y, yaw)`` (random-pose trials)."""
    x, y, yaw = pick_xy_yaw if pick_xy_yaw is not None else (scenario.pick.x, scenario.pick.y, scenario.pick.yaw)
    if isinstance(scenario.obstacles, str):
        obstacles = standard_obstacles(world)
    else:
        obstacles = [ModelPose(o.name, o.model, tf.make_transform(o.xyz, rpy=o.rpy)) for o in scenario.obstacles]
    world_T_obj = tf.make_transform((x, y, PAD_TOP_Z_M)) @ tf.rot_z(yaw) if object_present else None
    return SceneSetup(object_instance_name(scenario.object), scenario.object, world_T_obj, obstacles,
                      (scenario.place.x, scenario.place.y), scenario.noise.kinect_depth_sigma_m,
                      scenario.noise.camera_intensity_sigma, noise_seed)


def random_pick_pose(rng: np.random.Generator, area=None, margin_m: float = 0.06):
    """(x, y, yaw) uniform over the pick area less ``margin_m`` at every edge, yaw uniform in [-pi, pi)."""
    x0, x1, y0, y1 = area if area is not None else PICK_AREA_XY
    return (float(rng.uniform(x0 + margin_m, x1 - margin_m)), float(rng.uniform(y0 + margin_m, y1 - margin_m)),
            float(rng.uniform(-np.pi, np.pi)))
