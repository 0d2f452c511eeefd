"""End to end: a Kinect cloud rendered by bullet_sim's sensors (the standard workcell with its obstacles, the real
rovi_models milk on the pick pad) gives the milk's pose within 5 mm and a few degrees (modulo 180 deg)."""
import math

import numpy as np
import pytest

import rovi_vision as rv

rovi_models = pytest.importorskip("rovi_models")
sensors = pytest.importorskip("bullet_sim.sensors")
simulator = pytest.importorskip("bullet_sim.simulator")
from ros_utils import transforms as tf  # noqa: E402

PAD_TOP_Z_M = 0.75
# A general view and a face-on one (yaw ~ 0: one face squarely toward the Kinect, the hardest case).
POSES = [(0.42, 1.05, 0.7), (0.30, 1.02, -2.2), (0.55, 1.08, 0.02)]


@pytest.fixture(scope="module")
def rendered():
    world = rovi_models.load_world()
    sim = simulator.Simulator({"obstacles": True, "objects": False}, None, None, world=world)
    suite = sensors.SensorSuite(sim.client_id, sensors.SensorRigConfig.from_world(world))
    sim.spawn_model("milk1", "milk", tf.make_transform(POSES[0][:2] + (PAD_TOP_Z_M,)), static=True)
    clouds = []
    for x, y, yaw in POSES:
        sim.set_model_state("milk1", tf.make_transform((x, y, PAD_TOP_Z_M), rpy=(0.0, 0.0, yaw)))
        truth = sim.get_model_state("milk1")[0]
        optical = suite.render_kinect().points_optical.reshape(-1, 3).astype(np.float64)
        clouds.append((truth, sensors.transform_points(suite.kinect.world_T_optical, optical)))
    sim.delete_model("milk1")
    optical = suite.render_kinect().points_optical.reshape(-1, 3).astype(np.float64)
    empty = sensors.transform_points(suite.kinect.world_T_optical, optical)
    sim.close()
    return clouds, empty


@pytest.fixture(scope="module")
def estimator():
    return rv.PoseEstimator(rv.DepthPoseParams())


def test_the_real_milk_cloud_is_z_up_with_the_origin_at_the_bottom_centre():
    cloud = np.asarray(rovi_models.model_cloud("milk"))
    lo, hi = cloud.min(axis=0), cloud.max(axis=0)
    np.testing.assert_allclose(lo, (-0.0355, -0.0355, 0.0), atol=5e-4)
    np.testing.assert_allclose(hi, (0.0355, 0.0355, 0.2205), atol=5e-4)
    ridge = cloud[cloud[:, 2] > 0.215]  # the gable ridge runs along y: narrow in x, full width in y
    assert np.ptp(ridge[:, 0]) < 0.02 and np.ptp(ridge[:, 1]) > 0.06


@pytest.mark.parametrize("index", range(len(POSES)))
def test_sim_kinect_cloud_gives_the_pose_within_5_mm(rendered, estimator, index):
    truth, cloud = rendered[0][index]
    est = estimator.estimate(cloud, "milk")
    assert est.found, est.reason
    assert np.linalg.norm(est.world_T_obj[:3, 3] - truth[:3, 3]) < 0.005
    assert abs(math.degrees(rv.yaw_error(est.yaw_rad, tf.yaw_of(truth), 2))) < 3.0
    assert math.degrees(est.tilt_rad) < 1.0
    assert est.noise_sigma_m < 0.002  # a clean cloud


def test_gaussian_noise_is_estimated_and_the_pose_stays_graspable(rendered, estimator):
    truth, cloud = rendered[0][0]
    noisy = cloud + np.random.default_rng(3).normal(0.0, 0.008, cloud.shape)
    est = estimator.estimate(noisy, "milk")
    assert est.found, est.reason
    assert est.noise_sigma_m == pytest.approx(0.008, rel=0.25)
    assert math.hypot(est.x_m - truth[0, 3], est.y_m - truth[1, 3]) < 0.015


def test_the_empty_workcell_gives_no_pose(rendered, estimator):
    est = estimator.estimate(rendered[1], "milk")
    assert not est.found and est.reason
