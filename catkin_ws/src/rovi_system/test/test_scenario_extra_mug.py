"""Scenarios list any obstacles of the models (issue 13, item 2): the extra-mug scenario loads, and both the
simulator (SimWorkcell.reset) and the planner (MotionGenerator.set_layout) get every obstacle, the second mug too."""
from pathlib import Path

import numpy as np
import pytest

from ros_utils import transforms as tf
from rovi_system.footprint import footprint_of
from rovi_system.pipeline import MotionConfig
from rovi_system.pipeline.scene import ModelPose, scene_from_scenario
from rovi_system.scenario import ScenarioError, load_scenario, scenario_from_dict

PACKAGE = Path(__file__).resolve().parents[1]
EXTRA_MUG = PACKAGE / "scenarios" / "pick_location_1_extra_mug.yaml"
OBSTACLE_MODELS = ("coffecan", "crate", "mug")          # the models of models/ that are obstacles


def test_the_extra_mug_scenario_loads_with_its_four_obstacles():
    scenario = load_scenario(EXTRA_MUG)
    assert [o.name for o in scenario.obstacles] == ["coffecan1", "mug1", "crate1", "mug2"]
    mug2 = scenario.obstacles[3]
    assert mug2.model == "mug" and 0.55 < mug2.xyz[1] < 0.9 and abs(mug2.xyz[0] - 0.40) < 1e-9


def test_every_obstacle_model_has_a_footprint_and_may_appear_more_than_once():
    obstacles = [{"name": f"{model}{i}", "model": model, "xyz": [x, y, 0.74], "rpy": [0, 0, 0]}
                 for i, (model, (x, y)) in enumerate(zip(OBSTACLE_MODELS * 2, [(0.45, 0.30), (0.66, 0.45),
                                                                               (0.42, 0.10), (0.15, 0.75),
                                                                               (0.14, 0.25), (0.40, 0.80)]))]
    for model in OBSTACLE_MODELS:
        assert footprint_of(model).bounding_radius_m > 0
    scenario = scenario_from_dict({"object": "milk", "pick": {"x": 0.4, "y": 1.05}, "place": {"x": 0.7, "y": 0.1},
                                   "seed": 1, "obstacles": obstacles}, "six.yaml")
    assert [o.model for o in scenario.obstacles] == list(OBSTACLE_MODELS * 2)


@pytest.fixture(scope="module")
def workcell():
    from rovi_system.pipeline.sim_workcell import SimWorkcell
    cell = SimWorkcell()
    yield cell
    cell.close()


def test_the_simulator_and_the_planner_get_every_obstacle(workcell):
    from rovi_system.pipeline.motion import MotionGenerator
    scene = scene_from_scenario(load_scenario(EXTRA_MUG))
    workcell.reset(scene)
    for obstacle in scene.obstacles:
        world_T = workcell.ground_truth(obstacle.name)
        assert world_T is not None, obstacle.name
        assert np.allclose(world_T[:2, 3], obstacle.world_T_model[:2, 3], atol=1e-3), obstacle.name
    assert np.allclose(workcell.ground_truth("milk1")[:2, 3], [0.4, 1.05], atol=2e-3)
    motion = MotionGenerator({"seed": 1, "log_level": "error"}, MotionConfig(), workcell.world_T_base())
    motion.set_layout(scene)
    assert {"table", "coffecan1", "mug1", "crate1", "mug2"} <= set(motion.scene.object_names())
    # the next trial's scene without the extra mug removes it from both
    workcell.reset(scene_from_scenario(load_scenario(PACKAGE / "scenarios" / "pick_location_1.yaml")))
    assert workcell.ground_truth("mug2") is None and workcell.ground_truth("crate1") is not None
    # and a second can and a bottle (a graspable model as an obstacle), spawned as new models, stand where the
    # scene says, in the simulator and in the planner
    can2 = ModelPose("coffecan2", "coffecan", tf.make_transform((0.12, 0.40, 0.74)))
    bottle2 = ModelPose("bottle2", "bottle", tf.make_transform((0.45, 0.25, 0.74)))
    layout = scene_from_scenario(load_scenario(EXTRA_MUG), obstacles=scene.obstacles + [can2, bottle2])
    workcell.reset(layout)
    assert np.allclose(workcell.ground_truth("coffecan2")[:2, 3], [0.12, 0.40], atol=1e-3)
    assert np.allclose(workcell.ground_truth("bottle2")[:2, 3], [0.45, 0.25], atol=1e-3)
    motion.set_layout(layout)
    assert {"mug2", "coffecan2", "bottle2"} <= set(motion.scene.object_names())


def test_an_obstacle_that_the_arm_at_home_touches_is_refused():
    # clear of the base's cylinder (0.076 m) by 0.05 m, but under the shoulder (link2, 0.136 m off the base axis)
    crate = {"name": "crate1", "model": "crate", "xyz": [0.15, 0.75, 0.74], "rpy": [0, 0, 0]}
    with pytest.raises(ScenarioError, match=r"x.yaml: field 'obstacles\[0\].xyz': crate1 at \(0.150, 0.750\) touches "
                                            r"the arm at its home configuration.*link2"):
        scenario_from_dict({"object": "milk", "pick": {"x": 0.4, "y": 1.05}, "place": {"x": 0.7, "y": 0.1},
                            "seed": 1, "obstacles": [crate]}, "x.yaml")


def test_the_walled_off_scenario_is_a_valid_scene_with_a_wall_between_the_base_and_the_pad():
    scenario = load_scenario(PACKAGE / "scenarios" / "walled_off_pick_pad.yaml")
    crates = [o for o in scenario.obstacles if o.model == "crate"]
    assert len(crates) == 2
    # together the two crates span the table's width in x, between the base (y 0.55) and the pad (y 0.90)
    half_x = footprint_of("crate").half_y_m                 # turned 90 deg: the long side along x
    assert min(c.xyz[0] for c in crates) - half_x < 0.01 and max(c.xyz[0] for c in crates) + half_x > 0.79
    assert all(0.55 < c.xyz[1] < 0.90 for c in crates)
