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


# --- issue 12: names, seeds and files are refused before anything starts, briefly -------------------------------
MESSAGE_LIMIT = 1024


def refused(data, where="s.yaml") -> str:
    with pytest.raises(ScenarioError) as error:
        scenario_from_dict(data, where)
    message = str(error.value)
    assert message.startswith(where) and len(message) < MESSAGE_LIMIT, message[:2000]
    return message


def test_a_200_kB_scenario_name_is_refused_briefly():
    message = refused(dict(GOOD, name="x" * 200_000))
    assert "field 'name'" in message and "not a valid name" in message and "200000 characters" in message


@pytest.mark.parametrize("name", ["pick location", "../x", "a,b", "é"])
def test_scenario_names_are_plain(name):
    assert "field 'name'" in refused(dict(GOOD, name=name))


@pytest.mark.parametrize("seed", [-1, 2 ** 32, 1.5, True, "1"], ids=["minus_1", "2_pow_32", "float", "bool", "str"])
def test_out_of_range_seeds_are_refused(seed):
    assert "'seed'" in refused(dict(GOOD, seed=seed))


def test_seed_range_ends_pass():
    for seed in (0, 2 ** 32 - 1):
        assert scenario_from_dict(dict(GOOD, seed=seed)).seed == seed


@pytest.mark.parametrize("name, field", [("../../etc/passwd", "obstacles[0].name"), ("mug/2", "obstacles[0].name"),
                                         ("x" * 65, "obstacles[0].name")])
def test_obstacle_names_are_plain(name, field):
    obstacles = [{"name": name, "model": "mug", "xyz": [0.3, 0.2, 0.74]}]
    message = refused(dict(GOOD, obstacles=obstacles))
    assert f"field '{field}'" in message and "not a valid name" in message


def test_obstacle_model_names_are_plain():
    obstacles = [{"name": "mug2", "model": "../mug", "xyz": [0.3, 0.2, 0.74]}]
    assert "field 'obstacles[0].model'" in refused(dict(GOOD, obstacles=obstacles))


def test_a_directory_as_the_scenario_is_refused(tmp_path):
    folder = tmp_path / "scenario.yaml"
    folder.mkdir()
    with pytest.raises(ScenarioError, match="scenario file is a directory, not a regular file"):
        load_scenario(folder)


def test_hostile_scenario_files_are_refused(tmp_path):
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text('a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n' + "".join(
        f"{b}: &{b} [{', '.join([f'*{a}'] * 10)}]\n" for a, b in zip("abcdefgh", "bcdefghi")))
    with pytest.raises(ScenarioError, match="aliases expand") as error:
        load_scenario(bomb)
    assert len(str(error.value)) < MESSAGE_LIMIT
    big = tmp_path / "big.yaml"
    with big.open("w") as handle:
        handle.truncate(50 * 2 ** 20)
    with pytest.raises(ScenarioError, match="more than the limit"):
        load_scenario(big)


def test_a_file_stem_that_is_no_name_is_refused_when_the_scenario_has_none(tmp_path):
    path = tmp_path / "pick-location.yaml"
    path.write_text(yaml.safe_dump(GOOD))
    with pytest.raises(ScenarioError, match=r"field 'name'.*the file's stem"):
        load_scenario(path)
    path.write_text(yaml.safe_dump(dict(GOOD, name="pick_location")))
    assert load_scenario(path).name == "pick_location"


def test_noise_fields_load_and_reach_the_scene():
    from rovi_system.pipeline.scene import scene_from_scenario
    noise = {"kinect_depth_sigma_m": 0.008, "kinect_dropout_ratio": 0.05, "kinect_edge_sigma_m": 0.01,
             "camera_intensity_sigma": 3.0}
    scene = scene_from_scenario(scenario_from_dict(dict(GOOD, noise=noise)), noise_seed=4)
    assert (scene.kinect_depth_sigma_m, scene.kinect_dropout_ratio, scene.kinect_edge_sigma_m,
            scene.camera_intensity_sigma, scene.noise_seed) == (0.008, 0.05, 0.01, 3.0, 4)


@pytest.mark.parametrize("field, value", [("kinect_depth_sigma_m", -0.001), ("kinect_depth_sigma_m", 8.0),
                                          ("kinect_dropout_ratio", 1.0), ("kinect_dropout_ratio", -0.1),
                                          ("kinect_edge_sigma_m", 0.5), ("camera_intensity_sigma", 300.0),
                                          ("kinect_edge_sigma_m", float("nan"))])
def test_noise_out_of_range_is_refused_naming_the_field(field, value):
    with pytest.raises(ScenarioError, match=rf"test.yaml/noise: .*'{field}':? must be (in \[0, |finite)"):
        scenario_from_dict(dict(GOOD, noise={field: value}), "test.yaml")
