"""Random layouts of the table (``--random-layout``): where the obstacles stand in one trial.

Pure (no pybullet, no ROS): ``random_layout(rng, scenario, config)`` draws the obstacles' poses in the world frame.
Every zone of the config names an obstacle (name, model) and the range of its origin (x, y) [m]; its yaw is
uniform. The layout holds every zone's obstacle, one extra obstacle of ``config.extras`` with probability
``config.extra_probability``, and the scenario's other obstacles (names without a zone) where the scenario puts
them (an extra whose name the scenario already uses is not drawn: e.g. the extra-mug scenario keeps its mug2). The draw is by rejection, one obstacle at a time in the config's order (the biggest first, as it is the
hardest to fit); an obstacle that finds no place in ``max_tries_per_obstacle`` restarts the layout. A drawn layout
keeps every footprint (rovi_system.footprint) on the table and ``scenario.CLEARANCE_M`` clear of the pick pad, the
place pad, the robot's base and each other, and clear of the arm at its home configuration
(rovi_system.home_clearance: the shoulder reaches 0.14 m past the base's cylinder), so it passes
``scenario.validate_scenario`` (checked on every draw) with any pick pose on the pad.
"""
from __future__ import annotations

import dataclasses
from typing import List, Optional, Tuple

import numpy as np

from ros_utils import transforms as tf
from ros_utils.params import check_name

from rovi_system.footprint import (ROBOT_BASE_RADIUS_M, Footprint, Placed, footprint_of, gap_m, margin_inside_m,
                                   yaw_of)
from rovi_system.home_clearance import HomeClearance
from rovi_system.pipeline.scene import ModelPose, scenario_obstacles
from rovi_system.scenario import (CLEARANCE_M, PICK_AREA_XY, PLACE_AREA_XY, TABLE_XY, Obstacle, Scenario,
                                  validate_scenario)


class LayoutError(ValueError):
    """Zones with no room for a layout, or a zone whose model has no footprint."""


@dataclasses.dataclass
class Zone:
    """Where one obstacle's origin may stand: x in ``x_m``, y in ``y_m`` [m, world frame]; any yaw."""
    name: str
    model: str
    x_m: Tuple[float, float]
    y_m: Tuple[float, float]

    def validate(self):
        check_name(self.name, "name", "zone")
        check_name(self.model, "model", f"zone {self.name}")
        if not (self.x_m[0] <= self.x_m[1] and self.y_m[0] <= self.y_m[1]):
            raise ValueError(f"zone {self.name}: x_m and y_m must be [min, max], got {list(self.x_m)}, "
                             f"{list(self.y_m)}")
        if not (TABLE_XY[0] <= self.x_m[0] and self.x_m[1] <= TABLE_XY[1] and TABLE_XY[2] <= self.y_m[0]
                and self.y_m[1] <= TABLE_XY[3]):
            raise ValueError(f"zone {self.name}: x_m {list(self.x_m)} x y_m {list(self.y_m)} is not on the table "
                             f"{list(TABLE_XY)}")


@dataclasses.dataclass
class LayoutConfig:
    zones: List[Zone] = dataclasses.field(default_factory=list)
    extras: List[Zone] = dataclasses.field(default_factory=list)    # one of them, equally likely, is added ...
    extra_probability: float = 0.0                                  # ... with this probability
    max_tries_per_obstacle: int = 200
    max_layouts: int = 200

    def validate(self):
        if not 0.0 <= self.extra_probability <= 1.0:
            raise ValueError(f"extra_probability must be in [0, 1], got {self.extra_probability}")
        if self.extra_probability > 0 and not self.extras:
            raise ValueError("extra_probability > 0 needs a list of extras")
        if self.max_tries_per_obstacle < 1 or self.max_layouts < 1:
            raise ValueError("max_tries_per_obstacle and max_layouts must be >= 1")
        names = [z.name for z in self.zones]
        if len(set(names)) != len(names):
            raise ValueError(f"zone names must differ, got {names}")
        clash = sorted({z.name for z in self.extras} & set(names))
        if clash:
            raise ValueError(f"extras {clash} share a name with a zone")


def check_models(config: LayoutConfig, where: str) -> None:
    """Every zone's model has a footprint (models/<model>/model.yaml); LayoutError naming the zone otherwise."""
    from rovi_system.footprint import FootprintError

    for zone in config.zones + config.extras:
        try:
            footprint_of(zone.model)
        except FootprintError as error:
            raise LayoutError(f"{where}: random_layout zone {zone.name}: {error}") from error


def table_top_z_m(world) -> float:
    """The table top's height in the world frame [m] (the table's pose plus its model's top_z_m)."""
    import rovi_models

    table = next(m for m in world.models if m.type == "table")
    return float(np.asarray(table.world_T_model)[2, 3]) + float(rovi_models.model_info("table")["dimensions"]
                                                                ["top_z_m"])


def _keep_outs(world) -> List[Placed]:
    """What every obstacle keeps CLEARANCE_M clear of: the pick pad, the place pad and the robot's base."""
    def pad(area):
        return Placed(Footprint(half_x_m=(area[1] - area[0]) / 2, half_y_m=(area[3] - area[2]) / 2),
                      (area[0] + area[1]) / 2, (area[2] + area[3]) / 2)

    base_T = np.asarray(world.robot.world_T_base, dtype=float)
    return [pad(PICK_AREA_XY), pad(PLACE_AREA_XY),
            Placed(Footprint(radius_m=ROBOT_BASE_RADIUS_M), float(base_T[0, 3]), float(base_T[1, 3]))]


def _fits(placed: Placed, others: List[Placed]) -> bool:
    return margin_inside_m(placed, TABLE_XY) >= 0.0 and all(gap_m(placed, o) >= CLEARANCE_M for o in others)


def _pose(zone: Zone, placed: Placed, z_m: float) -> ModelPose:
    return ModelPose(zone.name, zone.model, tf.make_transform((placed.x, placed.y, z_m), rpy=(0.0, 0.0, placed.yaw)))


def _draw_one(rng: np.random.Generator, zone: Zone, footprint: Footprint, others: List[Placed], tries: int,
              z_m: float, home: HomeClearance) -> Optional[Placed]:
    for _ in range(tries):
        placed = Placed(footprint, float(rng.uniform(*zone.x_m)), float(rng.uniform(*zone.y_m)),
                        float(rng.uniform(-np.pi, np.pi)))
        if _fits(placed, others) and not home.touching(zone.model, _pose(zone, placed, z_m).world_T_model):
            return placed
    return None


def random_layout(rng: np.random.Generator, scenario: Scenario, config: LayoutConfig, world=None) -> List[ModelPose]:
    """The obstacles of one random layout (world frame), drawn from ``rng``: the zones' obstacles, maybe one
    extra, the scenario's obstacles without a zone (these must be clear of the arm at home themselves: scenario
    validation checked them). LayoutError if ``config.max_layouts`` restarts found none."""
    if world is None:
        import rovi_models

        world = rovi_models.load_world()
    zone_names = {z.name for z in config.zones}
    fixed = [o for o in scenario_obstacles(scenario, world) if o.name not in zone_names]
    fixed_placed = [Placed(footprint_of(o.model), float(o.world_T_model[0, 3]), float(o.world_T_model[1, 3]),
                           yaw_of(o.world_T_model)) for o in fixed]
    extras = [z for z in config.extras if z.name not in {o.name for o in fixed}]    # a name the scenario has
    zones = list(config.zones)
    if extras and rng.random() < config.extra_probability:
        zones.append(extras[int(rng.integers(len(extras)))])
    footprints = [footprint_of(z.model) for z in zones]
    z_m, home = table_top_z_m(world), HomeClearance.of_world(world)
    keep_outs = _keep_outs(world) + fixed_placed
    for _ in range(config.max_layouts):
        drawn: List[Placed] = []
        for zone, footprint in zip(zones, footprints):
            placed = _draw_one(rng, zone, footprint, keep_outs + drawn, config.max_tries_per_obstacle, z_m, home)
            if placed is None:
                break
            drawn.append(placed)
        else:
            layout = [_pose(z, p, z_m) for z, p in zip(zones, drawn)] + fixed
            _check(scenario, layout, world, home)
            return layout
    raise LayoutError(f"random_layout: no layout of {[z.name for z in zones]} fits in {config.max_layouts} tries "
                      f"(zones too small or crowded for the clearances of {CLEARANCE_M} m)")


def _check(scenario: Scenario, layout: List[ModelPose], world, home: HomeClearance) -> None:
    """The scenario's own validation of the drawn layout, with the scenario's pick pose (the layout keeps the
    whole pad clear, so any random pick pose on it passes too)."""
    obstacles = [Obstacle(o.name, o.model, tuple(float(v) for v in o.world_T_model[:3, 3]),
                          tuple(float(v) for v in tf.matrix_to_rpy(o.world_T_model[:3, :3])))
                 for o in layout]
    validate_scenario(dataclasses.replace(scenario, obstacles=obstacles), "random_layout", world=world, home=home)


def describe_layout(layout: List[ModelPose]) -> List[dict]:
    """The layout as plain data (name, model, x, y, z [m], yaw [rad]) for --print-scene."""
    return [{"name": o.name, "model": o.model, "x": round(float(o.world_T_model[0, 3]), 6),
             "y": round(float(o.world_T_model[1, 3]), 6), "z": round(float(o.world_T_model[2, 3]), 6),
             "yaw": round(yaw_of(o.world_T_model), 6)} for o in layout]

