"""Pick-and-place scenarios: which object, where it is, where it goes, what else is on the table.

A scenario is a YAML file (see ``scenarios/``)::

    name: pick_location_1          # optional
    object: milk                    # a graspable model of models/
    pick: {x: 0.15, y: 1.05, yaw: 0.0}     # world frame [m, rad], on the pick pad
    place: {x: 0.70, y: 0.10}              # world frame [m], on the place pad
    obstacles: standard             # or a list of {name, model, xyz, rpy}; [] for none
    noise: {kinect_depth_sigma_m: 0.0, kinect_dropout_ratio: 0.0, kinect_edge_sigma_m: 0.0, camera_intensity_sigma: 0.0}
    seed: 1

``load_scenario`` validates everything before anything starts and raises ``ScenarioError`` naming
the file and the field; the command-line tools turn that into exit code 2. The file is read by the safe loader
(``ros_utils.params.load_yaml_file``); the names (``name``, obstacle names and models) are plain names
(``check_name``: [A-Za-z0-9_], 1 to 64), the seed is in [0, 2**32), and the scene must be possible: footprints
(``rovi_system.footprint``, from the models' metadata) on their pads and the table, obstacles clear of the object,
the place target, the robot's base, the arm at home and each other, and named apart from the object and the world's fixed models.

Several objects on the pick pad (issue 16) replace ``object:`` + ``pick:`` by a list; ``target:`` (optional, default
the first graspable one) names the object the trial picks (``--object`` overrides it)::

    objects:
      - {name: milk1, model: milk, pick: {x: 0.20, y: 1.05, yaw: 0.0}}
      - {name: bottle1, model: bottle, pick: {x: 0.40, y: 1.05}}
      - {name: mug1, model: mug, pick: {x: 0.60, y: 1.05, yaw: 1.0}}
    target: bottle1

Every object's footprint lies on the pick pad, ``CLEARANCE_M`` clear of the others, of the obstacles and of the
place target; names are plain, distinct, and apart from the obstacles' and the world's. The old form means one
object named ``object_instance_name(model)``. After loading, ``Scenario.object`` and ``Scenario.pick`` are the
target's model and pose and ``Scenario.objects`` lists every object, the target included.
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import List, Optional, Tuple, Union

import numpy as np

from ros_utils import transforms as tf
from ros_utils.params import ConfigError, check_name, check_seed, load_config, load_yaml_file, short_repr, short_text

from rovi_system.footprint import (ROBOT_BASE_RADIUS_M, Footprint, FootprintError, Placed, footprint_of, gap_m,
                                   margin_inside_m, yaw_of)

# Workcell areas in the world frame (workcell-spec §1.2), as (x_min, x_max, y_min, y_max) [m].
PICK_AREA_XY = (0.0, 0.80, 0.9018, 1.20)
PLACE_AREA_XY = (0.6006, 0.80, 0.0, 0.2013)
TABLE_XY = (0.0, 0.80, 0.0, 1.20)
GRASPABLE_OBJECTS = ("milk", "bottle", "package", "can")
# Models that may stand on the pick pad beside the target (free bodies, not static): the graspable ones, and the
# mug and the coffee can (models the pipeline has no grasp for; seen by identification, never picked).
PAD_OBJECT_MODELS = GRASPABLE_OBJECTS + ("mug", "coffecan")
# More would not fit on the pick pad (0.8 m x 0.3 m); the pairwise checks are quadratic in the count.
MAX_OBJECTS = 16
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


# The ranges of a scenario's noise (bullet_sim's SensorSuite.set_scene_noise refuses the same): far above any real
# sensor's, so that a unit slip (millimetres for metres) is refused by name before anything starts.
NOISE_LIMITS = {"kinect_depth_sigma_m": 0.1, "kinect_dropout_ratio": 0.9, "kinect_edge_sigma_m": 0.1,
                "camera_intensity_sigma": 255.0}


@dataclasses.dataclass
class Noise:
    """A trial's sensor noise (bullet_sim.sensors.noise): Gaussian Kinect depth noise [m]; the fraction of valid
    Kinect depth pixels dropped (NaN in the cloud) at random; extra Gaussian depth noise [m] on the pixels at depth
    discontinuities (object edges, where real Kinects are worst); Gaussian top-camera noise [levels of 0..255]."""
    kinect_depth_sigma_m: float = 0.0
    kinect_dropout_ratio: float = 0.0
    kinect_edge_sigma_m: float = 0.0
    camera_intensity_sigma: float = 0.0

    def validate(self):
        for field, limit in NOISE_LIMITS.items():
            value = getattr(self, field)
            if not (math.isfinite(value) and 0.0 <= value <= limit):
                raise ValueError(f"field '{field}': must be in [0, {limit}], got {short_repr(value)}")


@dataclasses.dataclass
class SceneObject:
    """A free object on the pick pad: its instance name, its model and its pose."""
    name: str
    model: str
    pick: PickPose


@dataclasses.dataclass
class Scenario:
    place: PlaceTarget
    seed: int
    object: str = ""                  # the target's model (the old form names it; load_scenario fills it)
    pick: Optional[PickPose] = None   # the target's pose
    name: str = ""
    obstacles: Union[str, List[Obstacle]] = "standard"
    noise: Noise = dataclasses.field(default_factory=Noise)
    objects: List[SceneObject] = dataclasses.field(default_factory=list)   # every object, the target included
    target: str = ""                  # the target's instance name

    @property
    def others(self) -> List[SceneObject]:
        """The objects but the target."""
        return [o for o in self.objects if o.name != self.target]

    def with_target(self, name_or_model: str, where: str = "--object") -> "Scenario":
        """The same scene with another target: an object's name, or a model that exactly one object has;
        ScenarioError naming ``where`` otherwise (or if that object is not graspable)."""
        chosen = [o for o in self.objects if o.name == name_or_model]
        if not chosen:
            chosen = [o for o in self.objects if o.model == name_or_model]
        if len(chosen) != 1:
            what = "no object" if not chosen else f"{len(chosen)} objects ({[o.name for o in chosen]})"
            raise ScenarioError(f"{where}: {what} of scenario {self.name or '?'} is named or of model "
                                f"{short_repr(name_or_model)}; its objects: "
                                f"{[(o.name, o.model) for o in self.objects]}")
        target = chosen[0]
        if target.model not in GRASPABLE_OBJECTS:
            raise ScenarioError(f"{where}: {target.name} is a {target.model}, not a graspable object "
                                f"({list(GRASPABLE_OBJECTS)})")
        return dataclasses.replace(self, object=target.model, pick=target.pick, target=target.name)


# More would not fit on the table; the pairwise checks are quadratic in the count.
MAX_OBSTACLES = 64
# Between obstacle footprints, and between an obstacle and the object, the place target or the robot's base [m].
CLEARANCE_M = 0.005
# bullet_sim's name for its floor (loading.py); the other fixed names come from the world file
GROUND_PLANE_NAME = "ground_plane"


def object_instance_name(model: str) -> str:
    """The name the graspable object is spawned as (pipeline.scene, the orchestrator's ground truth)."""
    return f"{model}1"


def _inside(x: float, y: float, area) -> bool:
    x_min, x_max, y_min, y_max = area
    return x_min <= x <= x_max and y_min <= y <= y_max


def _area_text(area) -> str:
    return f"x [{area[0]}, {area[1]}] × y [{area[2]}, {area[3]}]"


def footprint_radius_m(model: str) -> float:
    """The radius of the circle that holds the model's footprint at any yaw [m], from its metadata (models/<model>/
    model.yaml's dimensions); FootprintError (a ValueError) if the metadata give none."""
    return footprint_of(model).bounding_radius_m


def reserved_names(world) -> set:
    """Names an obstacle must not take: every graspable object's instance, and the world's fixed models (the table),
    the robot, the sensors and the simulator's floor. The standard obstacles' names stay free: a scenario's own
    obstacle list replaces them."""
    names = {object_instance_name(model) for model in GRASPABLE_OBJECTS}
    names |= {m.name for m in world.models if m.name not in STANDARD_OBSTACLES}
    names |= {world.robot.name, GROUND_PLANE_NAME} | {sensor.name for sensor in world.sensors}
    return names


def _fail(where: str, field: str, message: str):
    raise ScenarioError(f"{where}: field '{field}': {message}")


def _footprint(model: str, where: str, field: str) -> Footprint:
    try:
        return footprint_of(model)
    except FootprintError as error:
        _fail(where, field, str(error))


def _check_clear(where: str, field: str, name: str, placed: Placed, other: Placed, what: str):
    gap = gap_m(placed, other)
    if gap < CLEARANCE_M:
        centres = math.hypot(placed.x - other.x, placed.y - other.y)
        _fail(where, field, f"{name} overlaps {what} (gap {gap:+.3f} m between the footprints, need >= "
                            f"{CLEARANCE_M} m; centres {centres:.3f} m apart)")


def _check_names_and_seed(scenario: Scenario, where: str):
    try:
        check_seed(scenario.seed, "seed", where)
        if scenario.name:
            check_name(scenario.name, "name", where)
        for index, obj in enumerate(scenario.objects):
            check_name(obj.name, f"objects[{index}].name", where)
            check_name(obj.model, f"objects[{index}].model", where)
        if isinstance(scenario.obstacles, list):
            for index, obstacle in enumerate(scenario.obstacles):
                check_name(obstacle.name, f"obstacles[{index}].name", where)
                check_name(obstacle.model, f"obstacles[{index}].model", where)
    except ConfigError as error:
        raise ScenarioError(str(error)) from error


def _obstacles(scenario: Scenario, where: str, world, known_models):
    """(field, name, model, x, y, yaw, z, rpy) of each obstacle; the standard ones from the world file."""
    if isinstance(scenario.obstacles, str):
        if scenario.obstacles != "standard":
            _fail(where, "obstacles", f"expected 'standard' or a list, got {short_repr(scenario.obstacles)}")
        by_name = {m.name: m for m in world.models}
        missing = [n for n in STANDARD_OBSTACLES if n not in by_name]
        if missing:
            _fail(where, "obstacles", f"'standard', but the world {short_text(world.path)} lacks {missing}")
        return [(f"obstacles (standard {n})", n, by_name[n].type, float(by_name[n].world_T_model[0][3]),
                 float(by_name[n].world_T_model[1][3]), yaw_of(by_name[n].world_T_model),
                 float(by_name[n].world_T_model[2][3]), tuple(tf.matrix_to_rpy(
                     np.asarray(by_name[n].world_T_model, dtype=float)[:3, :3]))) for n in STANDARD_OBSTACLES]
    reserved, names, out = reserved_names(world), set(), []
    for index, obstacle in enumerate(scenario.obstacles):
        field = f"obstacles[{index}]"
        if known_models is not None and obstacle.model not in known_models:
            _fail(where, f"{field}.model", f"unknown model {short_repr(obstacle.model)}; known: {sorted(known_models)}")
        if obstacle.name in names:
            _fail(where, f"{field}.name", f"duplicate name {short_repr(obstacle.name)}")
        if obstacle.name in reserved or obstacle.name in {o.name for o in scenario.objects}:
            _fail(where, f"{field}.name", f"{short_repr(obstacle.name)} is taken (the object's instance or a fixed "
                                          f"model of the world); taken names: "
                                          f"{sorted(reserved | {o.name for o in scenario.objects})}")
        names.add(obstacle.name)
        world_T = tf.make_transform(obstacle.xyz, rpy=obstacle.rpy)
        out.append((f"{field}.xyz", obstacle.name, obstacle.model, obstacle.xyz[0], obstacle.xyz[1], yaw_of(world_T),
                    obstacle.xyz[2], tuple(obstacle.rpy)))
    return out


def _normalise_objects(scenario: Scenario, where: str) -> bool:
    """The old form (``object`` + ``pick``) as a list of one object (True: it was the old form); the target named
    and its model and pose in ``object`` and ``pick``."""
    if not scenario.objects:
        if not scenario.object:
            _fail(where, "object", "required (or list the scene's objects under 'objects')")
        if scenario.pick is None:
            _fail(where, "pick", "required with 'object' (or list the scene's objects under 'objects')")
        scenario.objects = [SceneObject(object_instance_name(scenario.object), scenario.object, scenario.pick)]
        scenario.target = scenario.objects[0].name
        return True
    if len(scenario.objects) > MAX_OBJECTS:
        _fail(where, "objects", f"{len(scenario.objects)} objects, more than {MAX_OBJECTS}")
    seen = set()
    for index, obj in enumerate(scenario.objects):
        if obj.name in seen:
            _fail(where, f"objects[{index}].name", f"duplicate name {short_repr(obj.name)}")
        seen.add(obj.name)
        if obj.model not in PAD_OBJECT_MODELS:
            _fail(where, f"objects[{index}].model", f"unknown object model {short_repr(obj.model)}; known: "
                                                    f"{list(PAD_OBJECT_MODELS)}")
    if not scenario.target:
        graspable = [o for o in scenario.objects if o.model in GRASPABLE_OBJECTS]
        if not graspable:
            _fail(where, "objects", f"none is a graspable object ({list(GRASPABLE_OBJECTS)}): nothing to pick")
        scenario.target = graspable[0].name
    try:
        target = scenario.with_target(scenario.target, f"{where}: field 'target'")
    except ScenarioError as error:
        raise ScenarioError(str(error)) from None
    scenario.object, scenario.pick = target.object, target.pick
    return False


def _check_objects(scenario: Scenario, where: str, world, known_models,
                   old_form: bool) -> List[Tuple[str, str, Placed]]:
    """(field, name, placed footprint) of every object: plain distinct names apart from the world's, pad models,
    finite poses, footprints on the pick pad and clear of each other."""
    taken = reserved_names(world) - {object_instance_name(m) for m in GRASPABLE_OBJECTS}
    names, placed = set(), []
    for index, obj in enumerate(scenario.objects):
        field = "object" if old_form else f"objects[{index}]"
        model_field = "object" if old_form else f"{field}.model"
        if obj.model not in PAD_OBJECT_MODELS or (known_models is not None and obj.model not in known_models):
            _fail(where, model_field,
                  f"unknown object model {short_repr(obj.model)}; known: {list(PAD_OBJECT_MODELS)}")
        if obj.name in names:
            _fail(where, f"{field}.name", f"duplicate name {short_repr(obj.name)}")
        if obj.name in taken:
            _fail(where, f"{field}.name", f"{short_repr(obj.name)} is taken (a fixed model of the world, the robot "
                                          f"or a sensor); taken names: {sorted(taken)}")
        names.add(obj.name)
        pick_field = "pick" if old_form else f"{field}.pick"
        if not (math.isfinite(obj.pick.x) and math.isfinite(obj.pick.y)):
            _fail(where, pick_field, "must be finite")
        if not math.isfinite(obj.pick.yaw):
            _fail(where, f"{pick_field}.yaw", "must be finite")
        footprint = _footprint(obj.model, where, model_field)
        here = Placed(footprint, obj.pick.x, obj.pick.y, obj.pick.yaw)
        if not _inside(here.x, here.y, TABLE_XY):
            _fail(where, pick_field, f"({here.x}, {here.y}) is off the table ({_area_text(TABLE_XY)})")
        if margin_inside_m(here, PICK_AREA_XY) < 0.0:
            _fail(where, pick_field, f"({here.x}, {here.y}) at yaw {here.yaw:.3f} rad puts the {obj.model}'s "
                                     f"footprint ({footprint.describe()}) {-margin_inside_m(here, PICK_AREA_XY):.3f} m "
                                     f"over the edge of the pick area {_area_text(PICK_AREA_XY)}")
        for other_field, other_name, other in placed:
            _check_clear(where, pick_field, obj.name, here, other, f"object {other_name} ({other_field})")
        placed.append((field, obj.name, here))
    return placed


def validate_scenario(scenario: Scenario, where: str, known_models=None, world=None, home=None) -> Scenario:
    """Check the scenario's semantics before anything starts; raise ScenarioError naming ``where`` and the field.

    Every object's footprint (its metadata) lies on the pick pad at its pick pose, ``CLEARANCE_M`` clear of the
    other objects and of the place target; the target's lies on the place pad at the place target (any yaw there);
    each obstacle's footprint lies on the table, ``CLEARANCE_M`` clear of every object, of the place target, of the
    robot's base and of the other obstacles, and clear of the arm at its home configuration
    (rovi_system.home_clearance). ``world`` defaults to rovi_models.load_world() (the standard obstacles, the
    robot's base, the reserved names); ``home`` (a home_clearance.HomeClearance of that world) is built when needed
    unless given. The old form is turned into a list of one object first (``Scenario.objects``)."""
    _check_names_and_seed(scenario, where)
    if scenario.object and not scenario.objects and scenario.object not in GRASPABLE_OBJECTS:
        _fail(where, "object", f"unknown graspable object {short_repr(scenario.object)}; known: {list(GRASPABLE_OBJECTS)}")
    old_form = _normalise_objects(scenario, where)
    if world is None:
        import rovi_models

        world = rovi_models.load_world()
    objects = _check_objects(scenario, where, world, known_models, old_form)
    footprint = _footprint(scenario.object, where, "object")
    place = Placed(Footprint(radius_m=footprint.bounding_radius_m), scenario.place.x, scenario.place.y)
    if margin_inside_m(place, PLACE_AREA_XY) < 0.0:
        _fail(where, "place", f"({place.x}, {place.y}) is outside the place area {_area_text(PLACE_AREA_XY)} less the "
                              f"{scenario.object}'s footprint radius {footprint.bounding_radius_m:.3f} m")
    for field, name, placed in objects:
        _check_clear(where, "place", "the place target", place, placed, f"object {name} ({field})")
    base_T = np.asarray(world.robot.world_T_base, dtype=float)
    base = Placed(Footprint(radius_m=ROBOT_BASE_RADIUS_M), float(base_T[0, 3]), float(base_T[1, 3]))
    placed_obstacles = []
    for field, name, model, x, y, yaw, z, rpy in _obstacles(scenario, where, world, known_models):
        obstacle = Placed(_footprint(model, where, field.replace(".xyz", ".model")), x, y, yaw)
        if margin_inside_m(obstacle, TABLE_XY) < 0.0:
            _fail(where, field, f"{name} at ({x:.3f}, {y:.3f}) is off the table: its footprint "
                                f"({obstacle.footprint.describe()}) sticks out {-margin_inside_m(obstacle, TABLE_XY):.3f} "
                                f"m over {_area_text(TABLE_XY)}")
        for obj_field, obj_name, obj in objects:
            what = (f"the {scenario.object} at the pick pose" if len(objects) == 1
                    else f"object {obj_name} at its pick pose")
            _check_clear(where, field, name, obstacle, obj, what)
        _check_clear(where, field, name, obstacle, place, "the place target")
        _check_clear(where, field, name, obstacle, base, "the robot's base")
        for other_name, other in placed_obstacles:
            _check_clear(where, field, name, obstacle, other, f"obstacle {other_name}")
        placed_obstacles.append((name, obstacle))
        if home is None:
            from rovi_system.home_clearance import HomeClearance

            home = HomeClearance.of_world(world)
        touching = home.touching(model, tf.make_transform((x, y, z), rpy=rpy))
        if touching:
            _fail(where, field, f"{name} at ({x:.3f}, {y:.3f}) touches the arm at its home configuration, where every "
                                f"trial starts: {[link for link, _ in touching]} (ur5_planner's collision geometry, "
                                f"padded)")
    names = {n for _, n, _ in objects}
    clash = [o[1] for o in _obstacles(scenario, where, world, None) if o[1] in names]
    if clash:
        _fail(where, "objects", f"{clash} also name obstacles")
    return scenario


def random_pick_sweep(footprint: Footprint, area, margin_m: float, origin_area=None):
    """The box (x_min, x_max, y_min, y_max) [m] that holds every footprint of the random pick poses
    (pipeline.scene.random_pose_on_area): ``area`` less ``margin_m``, cut to ``origin_area`` grown by the footprint's
    bounding radius."""
    x0, x1, y0, y1 = (float(v) for v in area)
    box = [x0 + margin_m, x1 - margin_m, y0 + margin_m, y1 - margin_m]
    if origin_area is not None:
        r = footprint.bounding_radius_m
        ox0, ox1, oy0, oy1 = (float(v) for v in origin_area)
        box = [max(box[0], ox0 - r), min(box[1], ox1 + r), max(box[2], oy0 - r), min(box[3], oy1 + r)]
    return tuple(box)


def validate_random_pick_area(scenario: Scenario, area, margin_m: float, where: str, world=None,
                              origin_area=None) -> None:
    """Check that every random pick pose (as pipeline.scene.random_pose_on_area draws them: the object's footprint
    fully inside ``area`` (x_min, x_max, y_min, y_max) less ``margin_m``, any yaw, the origin in ``origin_area`` if
    given) is a possible scene for ``scenario``: the area lies on the pick pad, the footprint fits in it, and every
    obstacle is ``CLEARANCE_M`` clear of it. ScenarioError naming ``where`` and the field otherwise."""
    x0, x1, y0, y1 = (float(v) for v in area)
    m0, m1, n0, n1 = x0 + margin_m, x1 - margin_m, y0 + margin_m, y1 - margin_m
    if not (m0 <= m1 and n0 <= n1):
        _fail(where, "random_pick_area_m", f"empty once the margin {margin_m} m is taken off: {list(area)}")
    footprint = _footprint(scenario.object, where, "object")
    outside = max(PICK_AREA_XY[0] - m0, m1 - PICK_AREA_XY[1], PICK_AREA_XY[2] - n0, n1 - PICK_AREA_XY[3])
    if outside > 1e-9:
        _fail(where, "random_pick_area_m", f"{[m0, m1, n0, n1]} reaches {outside:.4f} m over the edge of the pick "
                                           f"area {_area_text(PICK_AREA_XY)}")
    inner_m = footprint.radius_m if footprint.is_circle else min(footprint.half_x_m, footprint.half_y_m)
    if 2 * inner_m > min(m1 - m0, n1 - n0):
        _fail(where, "random_pick_area_m", f"{[m0, m1, n0, n1]} has no room for the {scenario.object}'s footprint "
                                           f"({footprint.describe()})")
    sweep = random_pick_sweep(footprint, area, margin_m, origin_area)
    if not (sweep[0] < sweep[1] and sweep[2] < sweep[3]):
        _fail(where, "random_pick_origin_m", f"{list(origin_area)} does not meet the area {[m0, m1, n0, n1]}")
    sweep_placed = Placed(Footprint(half_x_m=(sweep[1] - sweep[0]) / 2.0, half_y_m=(sweep[3] - sweep[2]) / 2.0),
                          (sweep[0] + sweep[1]) / 2.0, (sweep[2] + sweep[3]) / 2.0)
    if world is None:
        import rovi_models

        world = rovi_models.load_world()
    for field, name, model, x, y, yaw, _, _ in _obstacles(scenario, where, world, None):
        obstacle = Placed(_footprint(model, where, field.replace(".xyz", ".model")), x, y, yaw)
        gap = gap_m(obstacle, sweep_placed)
        if gap < CLEARANCE_M:
            _fail(where, field, f"scenario {scenario.name or '?'}'s {name} is in the way of random pick poses over "
                                f"{[round(v, 4) for v in sweep]} (gap {gap:+.3f} m to the {scenario.object}'s "
                                f"footprint at some pose, need >= {CLEARANCE_M} m)")


def _typed_list(items: list, cls, limit: int, where: str, field: str) -> list:
    """A scenario's list field, each entry loaded as ``cls``, at most ``limit`` of them; ScenarioError naming
    ``where`` and the entry otherwise."""
    if len(items) > limit:
        raise ScenarioError(f"{where}: field '{field}': {len(items)} {field}, more than {limit}")
    try:
        return [load_config(cls, item, f"{where}: field '{field}[{i}]'") for i, item in enumerate(items)]
    except ConfigError as error:
        raise ScenarioError(str(error)) from error


def scenario_from_dict(data, where: str = "scenario", known_models=None, world=None) -> Scenario:
    """A validated Scenario from a mapping (a scenario file's content); ScenarioError naming ``where`` and the field."""
    if not isinstance(data, dict):
        raise ScenarioError(f"{where}: expected a mapping at the top level, got {type(data).__name__}")
    obstacles = data.get("obstacles", "standard")
    if isinstance(obstacles, list):
        data = dict(data, obstacles=_typed_list(obstacles, Obstacle, MAX_OBSTACLES, where, "obstacles"))
    objects = data.get("objects")
    if objects is not None:
        if "object" in data or "pick" in data:
            raise ScenarioError(f"{where}: field 'objects': give either 'objects' or 'object' + 'pick', not both")
        if not isinstance(objects, list) or not objects:
            raise ScenarioError(f"{where}: field 'objects': expected a non-empty list of {{name, model, pick}}, got "
                                f"{short_repr(objects)}")
        data = dict(data, objects=_typed_list(objects, SceneObject, MAX_OBJECTS, where, "objects"))
    elif "target" in data:
        raise ScenarioError(f"{where}: field 'target': only with a list of 'objects'")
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
    return validate_scenario(scenario, where, known_models, world)


def load_scenario(path) -> Scenario:
    """Load and validate a scenario YAML file (read by the safe loader); raises ScenarioError (never starts anything)."""
    path = Path(path)
    where = short_text(path)
    try:
        data = load_yaml_file(path, what="scenario file")
    except ConfigError as error:
        raise ScenarioError(str(error)) from error
    scenario = scenario_from_dict(data, where)
    if not scenario.name:
        try:
            scenario.name = check_name(path.stem, "name", where)
        except ConfigError as error:
            raise ScenarioError(f"{error} (the file's stem, as the scenario has no 'name:')") from error
    return scenario
