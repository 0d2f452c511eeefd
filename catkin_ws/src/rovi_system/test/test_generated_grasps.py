"""Grasps generated from the shape in the pipeline (issue 16 item 4): an object the grasp table names keeps its
entry (the override), the package and the can get theirs from ur5_planner.grasp_synthesis, each candidate with its
own jaw gap and its approach yaw turned with the object; a static model gets none and says why. Then one trial of
each new model from its scenario file, in process (SimWorkcell, the pipeline's estimator, a fixed seed)."""
import math

import numpy as np
import pytest

from ros_utils import transforms as tf
from rovi_system.pipeline.config import GraspSpec, load_pipeline_config, package_dir
from rovi_system.pipeline.generated_grasps import SynthesizedGraspSpec
from rovi_system.pipeline.grasp import grasp_candidates
from rovi_system.scenario import GRASPABLE_OBJECTS, load_scenario

WORLD_T_BASE = tf.make_transform((0.0, 0.6, 0.74))


def test_the_table_is_the_override_and_the_new_models_are_generated():
    config = load_pipeline_config()
    for name in ("milk", "bottle"):
        assert type(config.grasp(name)) is GraspSpec and config.grasp(name) is config.grasps[name]
    assert {"package", "can"} <= set(GRASPABLE_OBJECTS) and not {"package", "can"} & set(config.grasps)
    package, can = config.grasp("package"), config.grasp("can")
    assert isinstance(package, SynthesizedGraspSpec) and isinstance(can, SynthesizedGraspSpec)
    assert sorted({round(c.width_m, 4) for c in package.candidates}) == [0.055, 0.085]
    assert len(package.candidates) == 4 and len(can.candidates) == 24
    assert {round(c.width_m, 4) for c in can.candidates} == {0.066}
    assert config.grasp("package") is package          # synthesised once per model and settings


def test_a_static_model_gets_no_grasp_and_the_message_says_why():
    with pytest.raises(ValueError, match="no grasp for object 'coffecan'.*static model"):
        load_pipeline_config().grasp("coffecan")


def test_candidates_turn_with_the_object_and_carry_their_own_widths():
    config = load_pipeline_config()
    spec = config.grasp("package")
    yaw = 0.3
    world_T_obj = tf.make_transform((0.4, 1.05, 0.75)) @ tf.rot_z(yaw)
    plans = grasp_candidates(world_T_obj, spec, config.motion, WORLD_T_BASE)
    assert len(plans) == len(spec.candidates)
    by_width = {}
    for plan in plans:
        candidate = min(spec.candidates, key=lambda c: abs(tf.wrap_angle(yaw + c.approach_yaw_rad
                                                                          - plan.approach_yaw_rad)))
        assert plan.width_m == candidate.width_m
        expected = world_T_obj @ np.append(candidate.center_m, 1.0)
        assert np.allclose(plan.grasp[:3, 3], expected[:3], atol=1e-9)
        # the jaws close across the pair: the TCP x axis is the candidate's axis turned with the object
        axis_world = tf.rot_z(yaw)[:3, :3] @ np.asarray(candidate.axis)
        assert abs(abs(plan.grasp[:3, 0] @ axis_world) - 1.0) < 1e-9
        by_width.setdefault(round(plan.width_m, 4), []).append(plan.approach_yaw_rad)
    # across x (55 mm) the approaches are along the object's y, across y (85 mm) along its x
    for width, approach_obj in ((0.055, math.pi / 2), (0.085, 0.0)):
        for approach in by_width[width]:
            assert abs(math.sin(approach - yaw - approach_obj)) < 1e-6
    # milk keeps the table: four faces at the table's width and TCP height
    milk = grasp_candidates(tf.make_transform((0.4, 1.05, 0.75)), config.grasp("milk"), config.motion, WORLD_T_BASE)
    assert len(milk) == 4 and all(p.width_m == 0.071 and p.grasp[2, 3] == pytest.approx(0.85) for p in milk)


@pytest.fixture(scope="module")
def workcell():
    from rovi_system.pipeline.sim_workcell import SimWorkcell
    cell = SimWorkcell()
    yield cell
    cell.close()


@pytest.mark.parametrize("scenario", ["package_1", "can_1"])
def test_a_trial_of_each_new_model_succeeds_with_generated_grasps(workcell, scenario):
    from rovi_system.pipeline.pick_and_place import PickAndPlace
    from rovi_system.pipeline.scene import scene_from_scenario
    config = load_pipeline_config()
    scene = scene_from_scenario(load_scenario(package_dir() / "scenarios" / f"{scenario}.yaml"))
    pipeline = PickAndPlace(workcell, config, vision_seed=3)
    result = pipeline.run_trial(0, scene)
    assert result.success, f"{result.failed_phase}: {result.message}"
    assert result.xy_error_m <= config.success.xy_tolerance_m and result.contact_count == 0
    widths = {round(c.width_m, 4) for c in config.grasp(scene.object_model).candidates}
    assert min(abs(result.grasp_width_m - w) for w in widths) <= 0.002      # the jaws closed on a candidate's width
