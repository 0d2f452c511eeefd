"""The scene of one trial, derived from a scenario: which models stand where.

The same ``SceneSetup`` builds the simulated workcell (``Workcell.reset``) and the planner's collision scene, so
the planner knows the fixed layout (table and obstacles, as the original's MoveIt scene did) but learns the
object's pose only from the estimate.
"""
from __future__ import annotations

import dataclasses
import math
from typing import List, Optional, Tuple

import numpy as np

from ros_utils import transforms as tf

from rovi_system.footprint import Footprint, Placed, margin_inside_m
from rovi_system.scenario import PICK_AREA_XY, STANDARD_OBSTACLES, Scenario, SceneObject, object_instance_name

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
    kinect_dropout_ratio: float = 0.0      # scenario.Noise; after noise_seed, so positional callers keep working
    kinect_edge_sigma_m: float = 0.0
    # the other free objects on the pick pad (issue 16): spawned like the object, not static; the pipeline learns
    # of them only from identification, the evaluation measures that they stay where they are
    others: List[ModelPose] = dataclasses.field(default_factory=list)

    def free_objects(self) -> List[ModelPose]:
        """Every free object of the scene: the target (if present) first, then the others."""
        target = ([ModelPose(self.object_name, self.object_model, self.world_T_obj)]
                  if self.world_T_obj is not None else [])
        return target + list(self.others)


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


def scenario_obstacles(scenario: Scenario, world=None) -> List[ModelPose]:
    """The obstacles of ``scenario`` in the world frame: the standard three, or its own list."""
    if isinstance(scenario.obstacles, str):
        return standard_obstacles(world)
    return [ModelPose(o.name, o.model, tf.make_transform(o.xyz, rpy=o.rpy)) for o in scenario.obstacles]


def pad_pose(x: float, y: float, yaw: float) -> np.ndarray:
    """world_T_model of a model standing on the pick pad at (x, y) [m] turned by yaw [rad]."""
    return tf.make_transform((x, y, PAD_TOP_Z_M)) @ tf.rot_z(yaw)


def scene_from_scenario(scenario: Scenario, pick_xy_yaw=None, object_present: bool = True, noise_seed: int = 0,
                        world=None, obstacles: Optional[List[ModelPose]] = None,
                        objects: Optional[List[SceneObject]] = None) -> SceneSetup:
    """The scene of ``scenario``, optionally with another pick pose ``(x, y, yaw)`` (random-pose trials), other
    obstacles (random-layout trials: rovi_system.layout) and other objects (random-object trials: the target is
    ``scenario.target``, which must be one of them)."""
    objects = list(scenario.objects if objects is None else objects)
    target = next((o for o in objects if o.name == scenario.target), None) if objects else None
    if objects and target is None:
        raise ValueError(f"scene_from_scenario: the target {scenario.target!r} is none of the objects "
                         f"{[o.name for o in objects]}")
    name = target.name if target is not None else object_instance_name(scenario.object)
    pick = target.pick if target is not None else scenario.pick
    x, y, yaw = pick_xy_yaw if pick_xy_yaw is not None else (pick.x, pick.y, pick.yaw)
    if obstacles is None:
        obstacles = scenario_obstacles(scenario, world)
    world_T_obj = pad_pose(x, y, yaw) if object_present else None
    others = [ModelPose(o.name, o.model, pad_pose(o.pick.x, o.pick.y, o.pick.yaw)) for o in objects
              if o.name != name]
    noise = scenario.noise
    return SceneSetup(name, scenario.object, world_T_obj, list(obstacles),
                      (scenario.place.x, scenario.place.y), noise.kinect_depth_sigma_m,
                      noise.camera_intensity_sigma, noise_seed, noise.kinect_dropout_ratio, noise.kinect_edge_sigma_m,
                      others)


# --random-poses draws by rejection; the pad has room for the footprint at every yaw, so a draw is accepted with a
# probability of 0.89 (milk on the whole pad; 1 for the round bottle): this many failures mean (almost) no room
MAX_POSE_DRAWS = 10_000


def random_pose_on_area(rng: np.random.Generator, footprint: Footprint, area=None, margin_m: float = 0.0,
                        origin_area=None) -> Tuple[float, float, float]:
    """(x, y, yaw) [m, m, rad] uniform over every pose that puts ``footprint`` fully inside ``area`` (x_min, x_max,
    y_min, y_max; default the pick pad) less ``margin_m`` at every edge, yaw in [-pi, pi); with ``origin_area``,
    only poses whose origin lies in it (the old reachable strip). Rejection sampling: x, y, yaw drawn in that order
    from the box the origin can reach, so an ``origin_area`` that always fits draws exactly as random_pick_pose
    did. ValueError naming the area if no pose fits."""
    x0, x1, y0, y1 = (float(v) for v in (area if area is not None else PICK_AREA_XY))
    x0, x1, y0, y1 = x0 + margin_m, x1 - margin_m, y0 + margin_m, y1 - margin_m
    # the origin stays at least the footprint's smallest half extent (any yaw) inside the area
    inner_m = footprint.radius_m if footprint.is_circle else min(footprint.half_x_m, footprint.half_y_m)
    bx0, bx1, by0, by1 = x0 + inner_m, x1 - inner_m, y0 + inner_m, y1 - inner_m
    if origin_area is not None:
        ox0, ox1, oy0, oy1 = (float(v) for v in origin_area)
        bx0, bx1, by0, by1 = max(bx0, ox0), min(bx1, ox1), max(by0, oy0), min(by1, oy1)
    if not (bx0 <= bx1 and by0 <= by1):
        raise ValueError(f"random_pose_on_area: no room for {footprint.describe()} in {[x0, x1, y0, y1]}"
                         f"{'' if origin_area is None else f' with its origin in {list(origin_area)}'}")
    for _ in range(MAX_POSE_DRAWS):
        x, y, yaw = float(rng.uniform(bx0, bx1)), float(rng.uniform(by0, by1)), float(rng.uniform(-math.pi, math.pi))
        if margin_inside_m(Placed(footprint, x, y, yaw), (x0, x1, y0, y1)) >= 0.0:
            return x, y, yaw
    raise ValueError(f"random_pose_on_area: {MAX_POSE_DRAWS} draws and none puts {footprint.describe()} inside "
                     f"{[x0, x1, y0, y1]}")


def random_pick_pose(rng: np.random.Generator, area=None, margin_m: float = 0.06):
    """(x, y, yaw) uniform over the pick area less ``margin_m`` at every edge, yaw uniform in [-pi, pi)."""
    x0, x1, y0, y1 = area if area is not None else PICK_AREA_XY
    return (float(rng.uniform(x0 + margin_m, x1 - margin_m)), float(rng.uniform(y0 + margin_m, y1 - margin_m)),
            float(rng.uniform(-np.pi, np.pi)))
