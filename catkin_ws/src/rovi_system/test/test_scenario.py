"""Scenario files: the shipped ones load; malformed ones name the field."""
from pathlib import Path

import pytest
import yaml

from rovi_system.scenario import ScenarioError, load_scenario, scenario_from_dict

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
GOOD = {"object": "milk", "pick": {"x": 0.4, "y": 1.05, "yaw": 0.3}, "place": {"x": 0.7, "y": 0.1}, "seed": 3}


@pytest.mark.parametrize("index, x", [(0, 0.15), (1, 0.40), (2, 0.65)])
def test_shipped_scenarios_are_the_originals_pick_locations(index, x):
    scenario = load_scenario(SCENARIOS / f"pick_location_{index}.yaml")
    assert scenario.object == "milk" and scenario.obstacles == "standard"
    assert (scenario.pick.x, scenario.pick.y) == (x, 1.05)
    assert (scenario.place.x, scenario.place.y) == (0.70, 0.10)


def test_good_dict_loads_with_defaults():
    scenario = scenario_from_dict(GOOD, known_models={"milk", "crate"})
    assert scenario.noise.kinect_depth_sigma_m == 0.0 and scenario.obstacles == "standard"


@pytest.mark.parametrize("change, field", [
    ({"object": None}, "'object'"),                       # missing
    ({"object": "banana"}, "'object'"),                   # unknown object
    ({"pick": {"x": 0.4, "y": 0.5}}, "'pick'"),           # on the table, not in the pick area
    ({"pick": {"x": 1.4, "y": 1.05}}, "off the table"),
    ({"place": {"x": 0.2, "y": 0.1}}, "'place'"),
    ({"seed": None}, "'seed'"),
    ({"obstacles": [{"name": "c", "model": "spaceship", "xyz": [0.3, 0.3, 0.74]}]}, "obstacles[0].model"),
    ({"obstacles": [{"name": "c", "xyz": [0.3, 0.3, 0.74]}]}, "obstacles[0]"),
    ({"colour": "red"}, "unknown key"),
    ({"pick": {"x": "left", "y": 1.05}}, "'x'"),
])
def test_malformed_scenarios_name_the_field(change, field):
    data = dict(GOOD)
    for key, value in change.items():
        if value is None:
            data.pop(key)
        else:
            data[key] = value
    with pytest.raises(ScenarioError) as error:
        scenario_from_dict(data, "test.yaml", known_models={"milk", "crate"})
    assert field in str(error.value) and "test.yaml" in str(error.value)


def test_bad_files(tmp_path):
    with pytest.raises(ScenarioError, match="no such scenario"):
        load_scenario(tmp_path / "missing.yaml")
    (tmp_path / "broken.yaml").write_text("object: [milk\n")
    with pytest.raises(ScenarioError, match="invalid YAML"):
        load_scenario(tmp_path / "broken.yaml")
    (tmp_path / "list.yaml").write_text(yaml.safe_dump([1, 2]))
    with pytest.raises(ScenarioError, match="mapping"):
        load_scenario(tmp_path / "list.yaml")
