"""Scenarios of several objects on the pick pad (issue 16, item 1): the list form loads and is validated (on the
pad, clear of each other, of the obstacles and of the place target, plain distinct names), the old form means one
object, and the scene spawns every object with the target first."""
from pathlib import Path

import numpy as np
import pytest

from rovi_system.pipeline.scene import scene_from_scenario
from rovi_system.scenario import ScenarioError, load_scenario, scenario_from_dict

PACKAGE = Path(__file__).resolve().parents[1]
THREE = PACKAGE / "scenarios" / "three_objects.yaml"
PLACE = {"x": 0.7, "y": 0.1}


def obj(name, model, x, y=1.05, yaw=0.0):
    return {"name": name, "model": model, "pick": {"x": x, "y": y, "yaw": yaw}}


def scene(*objects, **extra):
    return dict({"objects": list(objects), "place": PLACE, "seed": 1}, **extra)


def refused(data, words, where="s.yaml") -> str:
    with pytest.raises(ScenarioError) as error:
        scenario_from_dict(data, where)
    message = str(error.value)
    assert message.startswith(f"{where}: field '") and len(message) < 1024, message
    for word in words:
        assert word in message, message
    return message


def test_the_three_object_scenario_loads_with_the_bottle_as_its_target():
    scenario = load_scenario(THREE)
    assert [(o.name, o.model) for o in scenario.objects] == [("milk1", "milk"), ("bottle1", "bottle"),
                                                             ("mug_pad", "mug")]
    assert (scenario.target, scenario.object, scenario.pick.x) == ("bottle1", "bottle", 0.40)
    assert [o.name for o in scenario.others] == ["milk1", "mug_pad"]


def test_the_old_form_is_a_list_of_one_object():
    scenario = load_scenario(PACKAGE / "scenarios" / "pick_location_1.yaml")
    assert [(o.name, o.model, o.pick.x, o.pick.y) for o in scenario.objects] == [("milk1", "milk", 0.4, 1.05)]
    assert scenario.target == "milk1" and scenario.others == []
    built = scene_from_scenario(scenario)
    assert built.object_name == "milk1" and built.others == []


def test_the_target_defaults_to_the_first_graspable_object():
    scenario = scenario_from_dict(scene(obj("mug_a", "mug", 0.15), obj("b", "bottle", 0.4), obj("m", "milk", 0.65)))
    assert scenario.target == "b" and scenario.object == "bottle"


def test_with_target_picks_by_name_or_model_and_refuses_the_rest():
    scenario = load_scenario(THREE)
    assert scenario.with_target("milk").target == "milk1"
    assert scenario.with_target("milk1").pick.x == 0.15
    with pytest.raises(ScenarioError, match="not a graspable object"):
        scenario.with_target("mug")
    with pytest.raises(ScenarioError, match="no object"):
        scenario.with_target("crate")
    two_milks = scenario_from_dict(scene(obj("m1", "milk", 0.15), obj("m2", "milk", 0.6)))
    with pytest.raises(ScenarioError, match="2 objects"):
        two_milks.with_target("milk")


def test_the_scene_spawns_every_object_the_target_first():
    built = scene_from_scenario(load_scenario(THREE).with_target("milk"))
    assert [o.name for o in built.free_objects()] == ["milk1", "bottle1", "mug_pad"]
    assert built.object_name == "milk1" and [o.model for o in built.others] == ["bottle", "mug"]
    np.testing.assert_allclose(built.others[0].world_T_model[:3, 3], [0.40, 1.05, 0.75])


@pytest.mark.parametrize("data, words", [
    (scene(obj("a", "milk", 0.30), obj("b", "bottle", 0.37)), ["objects[1].pick", "overlaps object a"]),
    (scene(obj("a", "milk", 0.30), obj("a", "bottle", 0.60)), ["objects[1].name", "duplicate name"]),
    (scene(obj("a", "milk", 0.30, y=0.80)), ["objects[0].pick", "over the edge of the pick area"]),
    (scene(obj("a", "milk", 0.79)), ["objects[0].pick", "over the edge"]),
    (scene(obj("a", "milk", 1.5)), ["objects[0].pick", "off the table"]),
    (scene(obj("a", "spaceship", 0.3)), ["objects[0].model", "unknown object model"]),
    (scene(obj("a", "crate", 0.3)), ["objects[0].model", "unknown object model"]),
    (scene(obj("a", "mug", 0.3)), ["objects", "nothing to pick"]),
    (scene(obj("a", "milk", 0.3), target="b"), ["target", "no object"]),
    (scene(obj("a", "milk", 0.3), obj("u", "mug", 0.6), target="u"), ["target", "not a graspable"]),
    (scene(obj("a b", "milk", 0.3)), ["objects[0].name", "not a valid name"]),
    (scene(obj("table", "milk", 0.3)), ["objects[0].name", "is taken"]),
    (scene(obj("mug1", "milk", 0.3)), ["objects", "also name obstacles"]),      # a standard obstacle's name
    (scene(obj("a", "milk", 0.3), obstacles=[{"name": "a", "model": "mug", "xyz": [0.3, 0.3, 0.74]}]),
     ["obstacles[0].name", "is taken"]),
    (scene(obj("a", "milk", 0.3), obstacles=[{"name": "can", "model": "coffecan", "xyz": [0.3, 0.95, 0.74]}]),
     ["obstacles[0].xyz", "overlaps the milk at the pick pose"]),
    (dict(scene(obj("a", "milk", 0.3)), object="milk"), ["objects", "not both"]),
    ({"object": "milk", "pick": {"x": 0.4, "y": 1.05}, "place": PLACE, "seed": 1, "target": "milk1"},
     ["target", "only with a list"]),
    (scene(), ["objects", "non-empty list"]),
    (scene(*[obj(f"m{i}", "bottle", 0.05 + 0.045 * i) for i in range(17)]), ["objects", "more than 16"]),
], ids=["overlap", "duplicate_name", "off_the_pad", "over_the_pad_edge", "off_the_table", "unknown_model",
        "static_model", "nothing_graspable", "unknown_target", "target_not_graspable", "bad_name", "reserved_name",
        "standard_obstacle_name", "obstacle_named_like_an_object", "obstacle_on_an_object", "both_forms",
        "target_without_objects", "empty_list", "too_many"])
def test_impossible_scenes_of_several_objects_are_refused_naming_the_field(data, words):
    refused(data, words)


def test_objects_just_clear_of_each_other_pass():
    # the milk's footprint is 0.07 x 0.07 (half 0.035), the bottle's a circle of 0.04: centres 0.085 apart -> 10 mm
    scenario_from_dict(scene(obj("a", "milk", 0.30), obj("b", "bottle", 0.385)))


@pytest.fixture(scope="module")
def workcell():
    from rovi_system.pipeline.sim_workcell import SimWorkcell
    cell = SimWorkcell()
    yield cell
    cell.close()


def test_the_in_process_workcell_spawns_every_object_free_and_the_next_scene_removes_them(workcell):
    scenario = load_scenario(THREE)
    built = scene_from_scenario(scenario)
    workcell.reset(built)
    workcell.wait(0.5)
    for o in built.free_objects():
        world_T = workcell.ground_truth(o.name)
        assert world_T is not None, o.name
        # they rest where they stand: on the pad, not moved by the settle
        assert np.linalg.norm(world_T[:3, 3] - o.world_T_model[:3, 3]) < 1e-3, o.name
    assert "mug_pad" not in workcell._static_names()
    workcell.reset(scene_from_scenario(load_scenario(PACKAGE / "scenarios" / "pick_location_1.yaml")))
    assert workcell.ground_truth("mug_pad") is None and workcell.ground_truth("bottle1") is None
    assert workcell.ground_truth("milk1") is not None
