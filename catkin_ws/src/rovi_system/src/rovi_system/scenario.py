"""Pick-and-place scenarios: which object, where it is, where it goes, what else is on the table.

A scenario is a YAML file (see ``scenarios/``)::

    name: pick_location_1          # optional
    object: milk                    # a graspable model of models/
    pick: {x: 0.15, y: 1.05, yaw: 0.0}     # world frame [m, rad], on the pick pad
    place: {x: 0.70, y: 0.10}              # world frame [m], on the place pad
    obstacles: standard             # or a list of {name, model, xyz, rpy}; [] for none
    noise: {kinect_depth_sigma_m: 0.0, camera_intensity_sigma: 0.0}
    seed: 1

``load_scenario`` validates everything before anything starts and raises ``ScenarioError`` naming
the file and the field; the command-line tools turn that into exit code 2.
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import List, Tuple, Union

import yaml

from ros_utils.params import ConfigError, load_config

# Workcell areas in the world frame (workcell-spec §1.2), as (x_min, x_max, y_min, y_max) [m].
PICK_AREA_XY = (0.0, 0.80, 0.9018, 1.20)
PLACE_AREA_XY = (0.6006, 0.80, 0.0, 0.2013)
TABLE_XY = (0.0, 0.80, 0.0, 1.20)
GRASPABLE_OBJECTS = ("milk", "bottle")
# The three obstacles of every experiment in the original (workcell-spec §1.4), as in models/worlds/workcell.world.
STANDARD_OBSTACLES = ("coffecan1", "mug1", "crate1")


class ScenarioError(ValueError):
    """A malformed scenario: the message names the file and the field."""


@dataclasses.dataclass
class PickPose:
    x: float
    y: float
    yaw: float = 0.0


@dataclasses.dataclass
class PlaceTarget:
    x: float
    y: float


@dataclasses.dataclass
class Obstacle:
    name: str
    model: str
    xyz: Tuple[float, float, float]
    rpy: Tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclasses.dataclass
class Noise:
    kinect_depth_sigma_m: float = 0.0
    camera_intensity_sigma: float = 0.0

    def validate(self):
        if self.kinect_depth_sigma_m < 0 or self.camera_intensity_sigma < 0:
            raise ValueError("noise sigmas must be >= 0")


@dataclasses.dataclass
class Scenario:
    object: str
    pick: PickPose
    place: PlaceTarget
    seed: int
    name: str = ""
    obstacles: Union[str, List[Obstacle]] = "standard"
    noise: Noise = dataclasses.field(default_factory=Noise)


def _inside(x: float, y: float, area, margin: float = 0.0) -> bool:
    x_min, x_max, y_min, y_max = area
    return x_min + margin <= x <= x_max - margin and y_min + margin <= y <= y_max - margin


def footprint_radius_m(model: str) -> float:
    """Half the diagonal of the object's footprint, from its model metadata (0 if unknown)."""
    try:
        import rovi_models

        info = rovi_models.model_info(model)
    except Exception:  # metadata missing: check the centre only
        return 0.0
    dims = info.get("dimensions", {}) if isinstance(info, dict) else {}
    if "diameter" in dims:
        return float(dims["diameter"]) / 2.0
    if "x" in dims and "y" in dims:
        return math.hypot(float(dims["x"]), float(dims["y"])) / 2.0
    return 0.0


def validate_scenario(scenario: Scenario, where: str, known_models=None) -> Scenario:
    """Check the scenario's semantics; raise ScenarioError naming ``where`` and the field."""
    if scenario.object not in GRASPABLE_OBJECTS:
        raise ScenarioError(f"{where}: field 'object': unknown graspable object {scenario.object!r}; "
                            f"known: {list(GRASPABLE_OBJECTS)}")
    if not math.isfinite(scenario.pick.yaw):
        raise ScenarioError(f"{where}: field 'pick.yaw' must be finite")
    margin = footprint_radius_m(scenario.object)
    if not _inside(scenario.pick.x, scenario.pick.y, TABLE_XY):
        raise ScenarioError(f"{where}: field 'pick': ({scenario.pick.x}, {scenario.pick.y}) is off the table "
                            f"(x in [{TABLE_XY[0]}, {TABLE_XY[1]}], y in [{TABLE_XY[2]}, {TABLE_XY[3]}])")
    if not _inside(scenario.pick.x, scenario.pick.y, PICK_AREA_XY, margin):
        raise ScenarioError(f"{where}: field 'pick': ({scenario.pick.x}, {scenario.pick.y}) is outside the pick "
                            f"area x [{PICK_AREA_XY[0]}, {PICK_AREA_XY[1]}] × y [{PICK_AREA_XY[2]}, "
                            f"{PICK_AREA_XY[3]}] (less the object's footprint radius {margin:.3f} m)")
    if not _inside(scenario.place.x, scenario.place.y, PLACE_AREA_XY):
        raise ScenarioError(f"{where}: field 'place': ({scenario.place.x}, {scenario.place.y}) is outside the "
                            f"place area x [{PLACE_AREA_XY[0]}, {PLACE_AREA_XY[1]}] × y [{PLACE_AREA_XY[2]}, "
                            f"{PLACE_AREA_XY[3]}]")
    if isinstance(scenario.obstacles, str):
        if scenario.obstacles != "standard":
            raise ScenarioError(f"{where}: field 'obstacles': expected 'standard' or a list, got "
                                f"{scenario.obstacles!r}")
    else:
        names = set()
        for index, obstacle in enumerate(scenario.obstacles):
            if known_models is not None and obstacle.model not in known_models:
                raise ScenarioError(f"{where}: field 'obstacles[{index}].model': unknown model {obstacle.model!r}; "
                                    f"known: {sorted(known_models)}")
            if obstacle.name in names:
                raise ScenarioError(f"{where}: field 'obstacles[{index}].name': duplicate name {obstacle.name!r}")
            names.add(obstacle.name)
            if not _inside(obstacle.xyz[0], obstacle.xyz[1], TABLE_XY):
                raise ScenarioError(f"{where}: field 'obstacles[{index}].xyz': {list(obstacle.xyz)} is off the table")
    return scenario


def scenario_from_dict(data, where: str = "scenario", known_models=None) -> Scenario:
    if not isinstance(data, dict):
        raise ScenarioError(f"{where}: expected a mapping at the top level, got {type(data).__name__}")
    obstacles = data.get("obstacles", "standard")
    if isinstance(obstacles, list):
        try:
            data = dict(data, obstacles=[load_config(Obstacle, o, f"{where}: field 'obstacles[{i}]'")
                                         for i, o in enumerate(obstacles)])
        except ConfigError as error:
            raise ScenarioError(str(error)) from error
    try:
        scenario = load_config(Scenario, data, where)
    except ConfigError as error:
        raise ScenarioError(str(error).replace("required key", "required field")) from error
    if known_models is None:
        try:
            import rovi_models

            known_models = set(rovi_models.list_models())
        except ImportError:
            known_models = None
    return validate_scenario(scenario, where, known_models)


def load_scenario(path) -> Scenario:
    """Load and validate a scenario YAML file; raises ScenarioError (never starts anything)."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except FileNotFoundError as error:
        raise ScenarioError(f"{path}: no such scenario file") from error
    except yaml.YAMLError as error:
        raise ScenarioError(f"{path}: invalid YAML: {error}") from error
    scenario = scenario_from_dict(data, str(path))
    if not scenario.name:
        scenario.name = path.stem
    return scenario
