"""validate_scenario refuses impossible scenes before anything starts (issue 12, item 5), and every scene we ship or
draw still passes."""
import math
from pathlib import Path

import numpy as np
import pytest

import rovi_models
from ros_utils.params import load_yaml_file
from rovi_system.footprint import footprint_of
from rovi_system.pipeline.scene import random_pose_on_area, scene_from_scenario
from rovi_system.scenario import (GRASPABLE_OBJECTS, PICK_AREA_XY, ScenarioError, load_scenario,
                                  object_instance_name, reserved_names, scenario_from_dict,
                                  validate_random_pick_area)

PACKAGE = Path(__file__).resolve().parents[1]
GOOD = {"object": "milk", "pick": {"x": 0.4, "y": 1.05, "yaw": 0.0}, "place": {"x": 0.7, "y": 0.1}, "seed": 3}
FREE_XY = (0.30, 0.30)          # clear of the base (0.40, 0.55), the pads and each other at this spacing


def obstacle(name="mug2", model="mug", x=FREE_XY[0], y=FREE_XY[1], yaw=0.0):
    return {"name": name, "model": model, "xyz": [x, y, 0.74], "rpy": [0.0, 0.0, yaw]}


def refused(data, where="scene.yaml") -> str:
    with pytest.raises(ScenarioError) as error:
        scenario_from_dict(data, where)
    message = str(error.value)
    assert message.startswith(f"{where}: field '") and len(message) < 1024, message
    return message


@pytest.mark.parametrize("path", sorted((PACKAGE / "scenarios").glob("pick_location_[0-9].yaml")), ids=lambda p: p.stem)
def test_shipped_scenarios_with_the_standard_obstacles_pass(path):
    assert load_scenario(path).obstacles == "standard"


def test_every_experiment_scenario_loads():
    listed = []
    for config in sorted((PACKAGE / "config" / "experiments").glob("*.yaml")):
        data = load_yaml_file(config) or {}
        listed += [PACKAGE / p for p in data.get("scenarios", [])]
    assert listed, "no experiment lists scenarios"
    for path in listed:
        load_scenario(path)


@pytest.mark.parametrize("model", GRASPABLE_OBJECTS)
def test_every_random_pick_pose_of_the_experiment_is_a_valid_scene(model):
    data = load_yaml_file(PACKAGE / "config" / "experiments" / "pick_and_place.yaml")
    footprint, rng = footprint_of(model), np.random.default_rng(11)
    for _ in range(300):
        x, y, yaw = random_pose_on_area(rng, footprint, data["random_pick_area_m"], data["random_pick_margin_m"],
                                        data["random_pick_origin_m"])
        scenario_from_dict(dict(GOOD, object=model, pick={"x": x, "y": y, "yaw": yaw}))


@pytest.mark.parametrize("x, y", [(0.0, 1.05), (0.80, 1.05), (0.4, 1.20), (0.4, PICK_AREA_XY[2])],
                         ids=["x_min_edge", "x_max_edge", "y_max_edge", "y_min_pad_edge"])
def test_a_carton_centred_on_an_edge_is_refused(x, y):
    message = refused(dict(GOOD, pick={"x": x, "y": y}))
    assert "field 'pick'" in message and "over the edge of the pick area" in message


def test_the_carton_footprint_follows_its_yaw():
    # 40 mm from the pad's x_min edge: inside at yaw 0 (half width 35.5 mm), not at 45 deg (half diagonal 50.2 mm)
    scenario_from_dict(dict(GOOD, pick={"x": 0.04, "y": 1.05, "yaw": 0.0}))
    refused(dict(GOOD, pick={"x": 0.04, "y": 1.05, "yaw": math.pi / 4}))


def test_a_place_target_at_the_pad_edge_is_refused():
    assert "field 'place'" in refused(dict(GOOD, place={"x": 0.62, "y": 0.10}))


def test_a_free_custom_obstacle_passes():
    scenario = scenario_from_dict(dict(GOOD, obstacles=[obstacle(), obstacle("can2", "coffecan", 0.15, 0.30)]))
    assert [o.name for o in scenario.obstacles] == ["mug2", "can2"]


@pytest.mark.parametrize("case, obstacles, field, words", [
    ("on_the_pick_pose", [obstacle(x=0.42, y=1.06)], "obstacles[0].xyz", "mug2 overlaps the milk at the pick pose"),
    ("beside_the_pick_pose", [obstacle(x=0.4 + 0.0355 + 0.0707 + 0.003, y=1.05)], "obstacles[0].xyz",
     "overlaps the milk at the pick pose"),                      # 3 mm apart: less than the clearance
    ("on_the_place_pose", [obstacle(x=0.70, y=0.12)], "obstacles[0].xyz", "overlaps the place target"),
    ("on_another_obstacle", [obstacle(), obstacle("can2", "coffecan", FREE_XY[0] + 0.10, FREE_XY[1])],
     "obstacles[1].xyz", "can2 overlaps obstacle mug2"),
    ("on_the_robot_base", [obstacle(x=0.42, y=0.58)], "obstacles[0].xyz", "overlaps the robot's base"),
    ("crate_across_the_base", [obstacle("crate2", "crate", 0.58, 0.55)], "obstacles[0].xyz", "the robot's base"),
    ("half_off_the_table", [obstacle(x=0.78, y=0.30)], "obstacles[0].xyz", "is off the table"),
    ("centre_off_the_table", [obstacle(x=0.90, y=0.30)], "obstacles[0].xyz", "is off the table"),
    ("named_like_the_object", [obstacle(name=object_instance_name("milk"))], "obstacles[0].name", "is taken"),
    ("named_like_the_other_graspable", [obstacle(name="bottle1")], "obstacles[0].name", "is taken"),
    ("named_table", [obstacle(name="table")], "obstacles[0].name", "is taken"),
    ("named_like_the_robot", [obstacle(name="ur5")], "obstacles[0].name", "is taken"),
    ("named_like_a_sensor", [obstacle(name="kinect")], "obstacles[0].name", "is taken"),
    ("named_ground_plane", [obstacle(name="ground_plane")], "obstacles[0].name", "is taken"),
    ("named_twice", [obstacle(), obstacle(x=0.15)], "obstacles[1].name", "duplicate name"),
    ("a_model_without_footprint", [obstacle(model="kinect")], "obstacles[0].model", "has no footprint"),
    ("path_as_name", [obstacle(name="../../etc/passwd")], "obstacles[0].name", "not a valid name"),
])
def test_impossible_obstacles_are_refused(case, obstacles, field, words):
    message = refused(dict(GOOD, obstacles=obstacles))
    assert f"field '{field}'" in message and words in message, message


def test_the_overlap_message_gives_the_distances():
    message = refused(dict(GOOD, obstacles=[obstacle(x=0.42, y=1.06)]))
    assert "centres 0.022 m apart" in message and "need >= 0.005 m" in message


def test_too_many_obstacles_are_refused_before_they_are_checked():
    message = refused(dict(GOOD, obstacles=[obstacle(f"o{i}") for i in range(1000)]))
    assert "field 'obstacles'" in message and "more than 64" in message


def test_the_reserved_names_cover_the_world_and_the_object_instances():
    world = rovi_models.load_world()
    names = reserved_names(world)
    assert {"table", "ur5", "ground_plane", "kinect", "camera"} <= names
    assert {object_instance_name(m) for m in GRASPABLE_OBJECTS} <= names
    assert not {"coffecan1", "mug1", "crate1"} & names      # a scenario's own list replaces the standard obstacles


@pytest.mark.parametrize("model", GRASPABLE_OBJECTS)
def test_the_object_instance_name_is_the_one_the_scene_spawns(model):
    scenario = scenario_from_dict(dict(GOOD, object=model))
    assert scene_from_scenario(scenario).object_name == object_instance_name(model)


# --- the random pick poses of --random-poses -------------------------------------------------------------------
def experiment_area():
    data = load_yaml_file(PACKAGE / "config" / "experiments" / "pick_and_place.yaml")
    return data["random_pick_area_m"], data["random_pick_margin_m"]


@pytest.mark.parametrize("path", sorted((PACKAGE / "scenarios").glob("*.yaml")), ids=lambda p: p.stem)
def test_the_experiments_random_pick_area_is_possible_for_the_shipped_scenarios(path):
    area, margin_m = experiment_area()
    validate_random_pick_area(load_scenario(path), area, margin_m, str(path))


@pytest.mark.parametrize("area, margin_m, field, words", [
    ((0.0, 0.80, 0.90, 1.20), 0.0, "random_pick_area_m", "over the edge of the pick area"),
    ((0.0, 0.80, 0.95, 1.01), 0.0, "random_pick_area_m", "no room for the milk's footprint"),
    ((0.10, 0.525, 0.96, 1.14), 0.3, "random_pick_area_m", "empty once the margin"),
])
def test_an_impossible_random_pick_area_is_refused(area, margin_m, field, words):
    with pytest.raises(ScenarioError, match=rf"a.yaml: field '{field}': .*{words}"):
        validate_random_pick_area(scenario_from_dict(GOOD), area, margin_m, "a.yaml")


def test_an_obstacle_in_the_random_pick_area_is_refused():
    # clear of the scenario's own pick pose (0.4, 1.05), inside the area the random poses cover
    scenario = scenario_from_dict(dict(GOOD, name="crowded", obstacles=[obstacle("can2", "coffecan", 0.20, 1.05)]))
    area, margin_m = experiment_area()
    with pytest.raises(ScenarioError, match=r"a.yaml: field 'obstacles\[0\].xyz': scenario crowded's can2 is in the way "
                                            r"of random pick poses"):
        validate_random_pick_area(scenario, area, margin_m, "a.yaml")
