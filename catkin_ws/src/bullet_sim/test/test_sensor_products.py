"""SensorSuite's world-frame products: the Kinect cloud in the world frame and the top camera's RGB image."""
import numpy as np
import pytest

import rovi_models
from bullet_sim import Simulator
from bullet_sim.sensors import SensorRigConfig, SensorSuite, transform_points
from ros_utils import transforms as tf


@pytest.fixture(scope="module")
def scene():
    world = rovi_models.load_world()
    sim = Simulator({"obstacles": False, "objects": False}, None, None, world=world)
    sim.spawn_model("milk1", "milk", tf.make_transform((0.3, 1.05, 0.75)), static=True)
    suite = SensorSuite(sim.client_id, SensorRigConfig.from_world(world))
    yield sim, suite
    sim.close()


def test_kinect_cloud_world(scene):
    sim, suite = scene
    dense = suite.kinect_cloud_world()
    full = suite.kinect_cloud_world(keep_invalid=True)
    k = suite.kinect.intrinsics
    assert dense.dtype == full.dtype == np.float32 and dense.ndim == 2 and dense.shape[1] == 3
    assert full.shape == (k.height * k.width, 3)
    valid = np.isfinite(full).all(axis=1)
    assert np.isfinite(dense).all() and len(dense) == int(valid.sum()) > 0
    np.testing.assert_allclose(dense, full[valid], atol=1e-5)     # float32 vs float64 transform
    # the same as transforming the optical-frame cloud (noise is off in the default rig)
    optical = suite.render_kinect().points_optical.reshape(-1, 3)
    np.testing.assert_allclose(full, transform_points(suite.kinect.world_T_optical, optical.astype(np.float64)),
                               atol=1e-5)
    # the table top (z = 0.75) is seen, and the carton on it
    lo, hi = sim.aabb("milk1")
    on_carton = np.all((dense >= lo - 0.005) & (dense <= hi + 0.005), axis=1)
    assert on_carton.sum() > 50
    assert np.sum(np.abs(dense[:, 2] - 0.75) < 0.003) > 1000


def test_camera_rgb(scene):
    _, suite = scene
    rgb = suite.camera_rgb()
    k = suite.camera.intrinsics
    assert rgb.shape == (k.height, k.width, 3) and rgb.dtype == np.uint8
    np.testing.assert_array_equal(rgb, suite.render_camera().rgb)
