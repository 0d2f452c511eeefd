"""--random-objects N (issue 16, item 1): N objects of distinct models, the target first, on the pick pad and clear
of each other; the same (seed, scenario, trial) draws the same scene, and switching it on leaves the other streams
of the trial (pose, layout, noise) where they were."""
from pathlib import Path

import numpy as np
import pytest

from rovi_system.experiments import pick_and_place as pp
from rovi_system.footprint import Placed, footprint_of, gap_m, margin_inside_m
from rovi_system.random_objects import (RandomObjectsConfig, RandomObjectsError, check_request, random_objects)
from rovi_system.scenario import PICK_AREA_XY, load_scenario

PACKAGE = Path(__file__).resolve().parents[1]
SCENARIO = load_scenario(PACKAGE / "scenarios" / "pick_location_1.yaml")


def scene_of(trial, seed=7, count=3, scenario=SCENARIO, **kwargs):
    return pp.trial_scene(scenario, trial, seed, False, None, 0.0, random_objects=count,
                          objects_config=RandomObjectsConfig(), **kwargs)


def described(scene):
    return pp.describe_scene("s", 0, scene)


def test_the_same_trial_draws_the_same_scene_and_other_trials_differ():
    first = [described(scene_of(k)) for k in range(5)]
    again = [described(scene_of(k)) for k in range(5)]
    assert first == again
    assert len({repr(d["others"]) for d in first}) == 5
    assert described(scene_of(0, seed=8)) != first[0]


@pytest.mark.parametrize("trial", range(40))
def test_a_drawn_scene_has_distinct_models_on_the_pad_clear_of_each_other(trial):
    scene = scene_of(trial, count=3)
    objects = scene.free_objects()
    assert [o.name for o in objects][0] == "milk1" and scene.object_model == "milk"
    assert len({o.model for o in objects}) == 3
    placed = [Placed(footprint_of(o.model), o.world_T_model[0, 3], o.world_T_model[1, 3],
                     np.arctan2(o.world_T_model[1, 0], o.world_T_model[0, 0])) for o in objects]
    for i, a in enumerate(placed):
        assert margin_inside_m(a, PICK_AREA_XY) >= 0.0
        for b in placed[i + 1:]:
            assert gap_m(a, b) >= RandomObjectsConfig().min_gap_m - 1e-9


def test_switching_random_objects_on_leaves_the_noise_and_the_layout_streams():
    from rovi_system.layout import LayoutConfig
    from ros_utils.params import load_config, load_yaml_file
    data = load_yaml_file(PACKAGE / "config" / "experiments" / "pick_and_place.yaml")
    layout = load_config(LayoutConfig, data["random_layout"], "random_layout")
    plain = pp.trial_scene(SCENARIO, 3, 7, False, None, 0.0, layout=layout)
    drawn = scene_of(3, layout=layout)
    assert plain.noise_seed == drawn.noise_seed
    assert pp.describe_scene("s", 3, plain)["obstacles"] == pp.describe_scene("s", 3, drawn)["obstacles"]
    assert plain.others == [] and len(drawn.others) == 2


def test_one_object_is_the_target_alone_at_a_random_pose():
    scene = scene_of(0, count=1)
    assert scene.others == [] and scene.object_name == "milk1"


def test_impossible_requests_are_refused():
    config = RandomObjectsConfig()
    with pytest.raises(RandomObjectsError, match="between 1 and 5"):     # five distinct models to draw from
        check_request("milk", 6, config, "x.yaml")
    with pytest.raises(RandomObjectsError, match="not a graspable"):
        check_request("mug", 2, config, "x.yaml")
    crowded = RandomObjectsConfig(min_gap_m=0.5, max_layouts=3, max_tries_per_object=5)
    with pytest.raises(RandomObjectsError, match="no layout"):
        random_objects(np.random.default_rng(0), SCENARIO, 3, crowded)


def test_the_experiment_refuses_bad_flags_before_anything_starts():
    from rovi_system.experiments import runner
    base = ["--out", "-", "--scenario", "scenarios/pick_location_1.yaml"]
    for extra, words in [(["--random-objects", "6"], "between 1 and 5"),
                         (["--random-objects", "3", "--random-poses"], "drop --random-poses"),
                         (["--random-objects", "3", "--object", "mug"], "graspable model"),
                         (["--object", "bottle"], "no object"),
                         (["--random-objects", "-1"], ">= 0")]:
        args = runner.build_parser(pp.EXPERIMENT).parse_args(base + extra)
        with pytest.raises(ValueError, match=words):
            runner._prepare(pp.EXPERIMENT, args)


def test_print_scene_lists_the_others(capsys):
    import yaml
    code = pp.main(["--scenario", "scenarios/pick_location_1.yaml", "--random-objects", "3", "--object", "bottle",
                    "--trial", "2", "--print-scene", "--seed", "5"])
    assert code == 0
    [printed] = yaml.safe_load(capsys.readouterr().out)
    assert printed["object"]["model"] == "bottle" and len(printed["others"]) == 2
