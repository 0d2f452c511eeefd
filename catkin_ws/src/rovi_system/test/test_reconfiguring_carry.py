"""A reconfiguring carry (s = q2 + q3 + q4 and q6 both turn by pi: the over-the-shoulder place) swings the held
carton. Held at -20 N, the carton turned 48 deg in the jaws at the carry's start and fell at the release: milk at
(0.648, 0.993, 0.068 rad) behind the crate, the estimate 0.6 deg off in yaw, which picks face 1 and a
reconfiguring carry. Held at the swinging carries' effort (-35 N) it arrives standing. SimWorkcell in process."""
import math

import pytest

from ros_utils import transforms as tf
from rovi_system.pipeline.config import load_pipeline_config, package_dir
from rovi_system.pipeline.perception import GroundTruthEstimator
from rovi_system.pipeline.pick_and_place import PickAndPlace
from rovi_system.pipeline.scene import scene_from_scenario
from rovi_system.scenario import load_scenario

POSE = (0.648, 0.993, 0.0676)
YAW_ERROR_RAD = 0.0108


class YawOffEstimator(GroundTruthEstimator):
    """The true pose with the yaw off by ``YAW_ERROR_RAD`` (what LineMod or RANSAC under noise may give)."""

    def estimate(self, workcell, model_name, seed, attempt=0):
        estimate = super().estimate(workcell, model_name, seed, attempt)
        T = estimate.world_T_obj
        estimate.world_T_obj = tf.make_transform(T[:3, 3]) @ tf.rot_z(tf.yaw_of(T) + YAW_ERROR_RAD)
        return estimate


@pytest.fixture(scope="module")
def result():
    from rovi_system.pipeline.sim_workcell import SimWorkcell
    workcell = SimWorkcell()
    try:
        scene = scene_from_scenario(load_scenario(package_dir() / "scenarios" / "pick_location_1.yaml"), POSE)
        pipeline = PickAndPlace(workcell, load_pipeline_config(), estimator=YawOffEstimator())
        yield pipeline.run_trial(0, scene), pipeline.config.motion
    finally:
        workcell.close()


def test_a_reconfiguring_carry_holds_the_carton_harder(result):
    trial, motion = result
    carry = next(r for r in trial.phases if r.phase == "plan_place")
    assert "reconfiguring" in carry.message, carry.message
    grasp = next(r for r in trial.phases if r.phase == "grasp")
    assert f"at {motion.grasp_effort_roll_over_n:.0f} N" in grasp.message, grasp.message


def test_the_carton_arrives_upright(result):
    """It stands at the place, within the benchmark's 5 mm. The jaws first close on the misaligned face at one edge
    (jaw gap 71.5 mm, not 71.0); the grasp is squared (turned 0.26 deg, then closed again at 71.1 mm), and the
    carton lands 2.0 mm off (measured). Before the squaring it turned about 3 deg in the jaws during the carry and
    landed 5-41 mm off, depending on the plan seed."""
    trial, _ = result
    assert trial.success, f"{trial.failed_phase}: {trial.message}"
    assert trial.tilt_rad < math.radians(5.0) and trial.xy_error_m <= 0.005
