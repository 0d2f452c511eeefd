"""The Kinect noise model of issue 13 (item 3): dropout and edge noise, on synthetic depth and on a rendered
workcell frame through SensorSuite.set_scene_noise (the call both pipeline backends make per trial)."""
import math

import numpy as np
import pybullet
import pytest

from bullet_sim.sensors import KinectConfig, KinectNoise, KinectNoiseConfig, SensorError, SensorRigConfig, SensorSuite
from bullet_sim.sensors import scene
from bullet_sim.sensors.noise import depth_edges

FOCAL_PX = 554.26


def step_depth():
    """A 1.0 m plane with a 0.8 m box in its middle columns and a hole (nothing in range) in its corner."""
    depth = np.full((60, 80), 1.0, dtype=np.float32)
    depth[:, 30:50] = 0.8
    depth[:5, :5] = np.nan
    return depth


def test_depth_edges_are_both_sides_of_every_jump_and_next_to_holes():
    edges = depth_edges(step_depth(), 0.02)
    expected = np.zeros((60, 80), dtype=bool)
    expected[:, [29, 30, 49, 50]] = True
    expected[:5, 5] = expected[5, :5] = True       # valid pixels beside the hole
    np.testing.assert_array_equal(edges, expected)
    # a gentle slope (2 mm per pixel, an oblique table) is no edge
    slope = np.tile(np.linspace(1.0, 1.158, 80, dtype=np.float32), (60, 1))
    assert not depth_edges(slope, 0.02).any()
    with pytest.raises(SensorError, match="threshold_m > 0"):
        depth_edges(slope, 0.0)


def test_edge_noise_moves_only_edge_pixels_by_about_its_sigma():
    sigma = 0.01
    noise = KinectNoise(KinectNoiseConfig(enabled=True, depth_sigma_m=0.0, quantise=False, edge_sigma_m=sigma,
                                          seed=3), FOCAL_PX)
    clean = np.tile(step_depth(), (4, 4))          # 240 x 320, more edge pixels for the statistics
    noisy = noise.apply(clean)
    edges = depth_edges(clean, noise.config.edge_threshold_m)
    moved = ~(noisy == clean) & np.isfinite(clean)
    assert moved.any() and not (moved & ~edges).any()
    assert np.std(noisy[edges] - clean[edges]) == pytest.approx(sigma, rel=0.1)
    np.testing.assert_array_equal(np.isnan(noisy), np.isnan(clean))


@pytest.mark.parametrize("ratio", [0.05, 0.3])
def test_dropout_drops_about_the_set_ratio_of_the_valid_pixels_and_nothing_else(ratio):
    noise = KinectNoise(KinectNoiseConfig(enabled=True, depth_sigma_m=0.0, quantise=False, dropout_ratio=ratio,
                                          seed=5), FOCAL_PX)
    clean = np.tile(step_depth(), (4, 4))
    noisy = noise.apply(clean)
    valid = np.isfinite(clean)
    dropped = valid & np.isnan(noisy)
    n = valid.sum()
    assert abs(dropped.sum() / n - ratio) < 5 * math.sqrt(ratio * (1 - ratio) / n)
    np.testing.assert_array_equal(noisy[valid & ~dropped], clean[valid & ~dropped])    # the rest untouched
    assert np.isnan(noisy[~valid]).all()


def test_the_depth_noise_sequence_does_not_change_when_dropout_and_edges_are_added():
    base = KinectNoiseConfig(enabled=True, depth_sigma_m=0.004, quantise=False, seed=9)
    clean = step_depth()
    plain = KinectNoise(base, FOCAL_PX).apply(clean)
    both = KinectNoise(KinectNoiseConfig(enabled=True, depth_sigma_m=0.004, quantise=False, seed=9,
                                         dropout_ratio=0.2, edge_sigma_m=0.01), FOCAL_PX).apply(clean)
    kept = np.isfinite(both) & ~depth_edges(clean, base.edge_threshold_m)
    np.testing.assert_array_equal(both[kept], plain[kept])


@pytest.mark.parametrize("field, value", [("dropout_ratio", 1.0), ("dropout_ratio", -0.1), ("edge_sigma_m", -1e-3),
                                          ("edge_sigma_m", math.inf), ("edge_threshold_m", 0.0)])
def test_bad_noise_config_is_refused_by_name(field, value):
    with pytest.raises(SensorError, match=f"kinect.noise.{field}"):
        KinectNoiseConfig(**{field: value})


@pytest.fixture
def workcell_suite():
    """The primitive workcell (table, carton, obstacles) seen by the default Kinect, without quantisation so that
    only the noise under test changes a pixel."""
    cid = pybullet.connect(pybullet.DIRECT)
    scene.load_primitive_workcell(cid)
    suite = SensorSuite(cid, SensorRigConfig(kinect=KinectConfig(noise=KinectNoiseConfig(quantise=False))))
    yield suite
    pybullet.disconnect(cid)


def test_set_scene_noise_dropout_and_edges_on_a_rendered_frame(workcell_suite):
    suite = workcell_suite
    clean = suite.render_kinect(with_cloud=False).depth_m
    valid = np.isfinite(clean)
    assert valid.mean() > 0.5
    suite.set_scene_noise(0.0, 0.0, 11, kinect_dropout_ratio=0.1)
    dropped = suite.render_kinect(with_cloud=False).depth_m
    ratio = (valid & np.isnan(dropped)).sum() / valid.sum()
    assert ratio == pytest.approx(0.1, abs=0.005)
    cloud = suite.kinect_cloud_world()                     # dropped pixels are missing from the cloud
    assert len(cloud) == pytest.approx(valid.sum() * 0.9, rel=0.01)
    suite.set_scene_noise(0.0, 0.0, 11, kinect_edge_sigma_m=0.01)
    edged = suite.render_kinect(with_cloud=False).depth_m
    moved = valid & ~(edged == clean)
    edges = depth_edges(clean, suite.kinect_noise.config.edge_threshold_m)
    assert moved.sum() > 100 and not (moved & ~edges).any()
    suite.set_scene_noise(0.0, 0.0, 11, kinect_edge_sigma_m=0.01)
    np.testing.assert_array_equal(suite.render_kinect(with_cloud=False).depth_m, edged)      # seeded
    suite.set_scene_noise(0.0, 0.0, 11)
    np.testing.assert_array_equal(suite.render_kinect(with_cloud=False).depth_m, clean)      # all off again


@pytest.mark.parametrize("kwargs, name", [({"kinect_dropout_ratio": 0.95}, "kinect_dropout_ratio"),
                                          ({"kinect_edge_sigma_m": -0.01}, "kinect_edge_sigma_m"),
                                          ({"kinect_edge_sigma_m": math.nan}, "kinect_edge_sigma_m")])
def test_set_scene_noise_refuses_bad_values_by_name(workcell_suite, kwargs, name):
    with pytest.raises(SensorError, match=f"got {name} = "):
        workcell_suite.set_scene_noise(0.0, 0.0, 1, **kwargs)


def test_the_ros_rig_publishes_the_same_dropout_and_edge_noise_as_the_in_process_suite(workcell_suite):
    """~set_sensor_noise's path (ros_io.SensorRig.set_scene_noise) and SimWorkcell's (SensorSuite) give the same
    depth frame for the same scene noise and seed."""
    from bullet_sim.sensors import ros_io
    depth_images = []

    class Publisher:            # only the Kinect depth image is kept; nothing is subscribed, capture publishes
        def __init__(self, topic, cls, queue_size=None):
            self.topic = topic

        def get_num_connections(self):
            return 0

        def publish(self, msg):
            if self.topic == "kinect/depth/image_raw":
                depth_images.append(msg)

    class Broadcaster:
        def sendTransform(self, transforms):
            pass

    rig = ros_io.SensorRig(workcell_suite.client_id, workcell_suite.config, publisher_factory=Publisher,
                           tf_broadcaster=Broadcaster())
    rig.set_scene_noise(0.002, 0.0, 17, 0.1, 0.01)
    rig.capture("kinect")
    published = np.frombuffer(depth_images[-1].data, "<f4")
    workcell_suite.set_scene_noise(0.002, 0.0, 17, kinect_dropout_ratio=0.1, kinect_edge_sigma_m=0.01)
    local = workcell_suite.render_kinect(with_cloud=False).depth_m.ravel()
    np.testing.assert_array_equal(published, local)
    assert 0.05 < np.isnan(local).mean() < 0.6
