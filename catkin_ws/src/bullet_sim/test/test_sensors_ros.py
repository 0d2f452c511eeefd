"""Tests of the ROS adapter bullet_sim.sensors.ros_io (messages, tf, SensorRig with fake publishers; no master)."""

import math

import numpy as np
import pybullet
import pytest
from scipy.spatial.transform import Rotation
from sensor_msgs import point_cloud2

from bullet_sim.sensors import SensorRigConfig, UnknownSensorError, scene
from bullet_sim.sensors import ros_io


class FakePublisher:
    def __init__(self, topic, msg_class, queue_size=None):
        self.topic, self.msg_class, self.connections, self.sent = topic, msg_class, 0, []

    def get_num_connections(self):
        return self.connections

    def publish(self, msg):
        assert isinstance(msg, self.msg_class), f"{self.topic}: {type(msg)}"
        self.sent.append(msg)


class FakeBroadcaster:
    def __init__(self):
        self.sent = []

    def sendTransform(self, transforms):
        self.sent.extend(transforms)


@pytest.fixture
def client():
    cid = pybullet.connect(pybullet.DIRECT)
    scene.load_primitive_workcell(cid)
    yield cid
    pybullet.disconnect(cid)


def make_rig(client, config=None):
    pubs = {}

    def factory(topic, cls, queue_size=None):
        pubs[topic] = FakePublisher(topic, cls, queue_size)
        return pubs[topic]
    tf = FakeBroadcaster()
    rig = ros_io.SensorRig(client, config, publisher_factory=factory, tf_broadcaster=tf)
    return rig, pubs, tf


# --- messages ----------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("shape", [(7, 5, 3), (11, 3)])
def test_pointcloud2_round_trip_is_exact(shape):
    rng = np.random.default_rng(0)
    pts = rng.normal(size=shape).astype(np.float32)
    pts.reshape(-1, 3)[::4] = np.nan  # organised clouds carry NaN points
    msg = ros_io.pointcloud2_msg(pts, ros_io.make_header(1.5, "kinect_optical_frame"))
    assert [f.name for f in msg.fields] == ["x", "y", "z"] and msg.point_step == 12 and not msg.is_dense
    assert (msg.height, msg.width) == ((shape[0], shape[1]) if len(shape) == 3 else (1, shape[0]))
    back = np.array(list(point_cloud2.read_points(msg, field_names=("x", "y", "z"))), dtype=np.float32)
    np.testing.assert_array_equal(back, pts.reshape(-1, 3))  # NaN == NaN for assert_array_equal
    dense = ros_io.pointcloud2_msg(pts.reshape(-1, 3)[1:4], msg.header)
    assert dense.is_dense
    back = np.array(list(point_cloud2.read_points(dense, skip_nans=True)), dtype=np.float32)
    np.testing.assert_array_equal(back, pts.reshape(-1, 3)[1:4])
    with pytest.raises(ValueError, match="pointcloud2_msg"):
        ros_io.pointcloud2_msg(np.zeros((4, 2)), msg.header)


def test_image_messages_round_trip():
    header = ros_io.make_header(0.25, "camera_optical_frame")
    rgb = np.random.default_rng(1).integers(0, 255, size=(4, 6, 3), dtype=np.uint8)
    msg = ros_io.image_msg(rgb, header)
    assert (msg.encoding, msg.step, msg.height, msg.width) == ("rgb8", 18, 4, 6)
    np.testing.assert_array_equal(np.frombuffer(msg.data, np.uint8).reshape(4, 6, 3), rgb)
    depth = np.array([[0.5, np.nan], [1.25, 3.0]], dtype=np.float32)
    msg = ros_io.image_msg(depth, header)
    assert (msg.encoding, msg.step, msg.is_bigendian) == ("32FC1", 8, 0)
    np.testing.assert_array_equal(np.frombuffer(msg.data, "<f4").reshape(2, 2), depth)
    assert msg.header.stamp.to_sec() == 0.25 and msg.header.frame_id == "camera_optical_frame"
    with pytest.raises(ValueError, match="image_msg"):
        ros_io.image_msg(np.zeros((2, 2), np.float64), header)


def test_camera_info_focal_lengths_and_stereo_baseline(client):
    rig, pubs, _ = make_rig(client)
    rig.capture("kinect")
    rig.capture("camera")
    rig.capture("stereo")
    kinect = pubs["kinect/depth/camera_info"].sent[-1]
    assert kinect == pubs["kinect/color/camera_info"].sent[-1]
    camera = pubs["camera/camera_info"].sent[-1]
    for info, f in ((kinect, 554.26), (camera, 467.74)):
        assert (info.width, info.height) == (640, 480)
        assert info.K[0] == pytest.approx(f, abs=0.01) and info.K[4] == pytest.approx(f, abs=0.01)
        assert (info.K[2], info.K[5]) == (319.5, 239.5)
        assert info.P[0] == info.K[0] and info.P[3] == 0.0 and list(info.D) == [0.0] * 5
    assert kinect.header.frame_id == "kinect_optical_frame" and camera.header.frame_id == "camera_optical_frame"
    left, right = pubs["stereo/left/camera_info"].sent[-1], pubs["stereo/right/camera_info"].sent[-1]
    assert left.P[3] == 0.0 and left.K[0] == pytest.approx(732.2, abs=0.05)
    assert right.P[3] == pytest.approx(-right.P[0] * 0.08)
    assert -right.P[3] / right.P[0] == pytest.approx(0.08)  # baseline recovered as ROS stereo_image_proc does
    assert right.header.frame_id == "stereo_right_optical_frame"


def test_static_tf_chain():
    tfs = {t.child_frame_id: t for t in ros_io.static_transforms(SensorRigConfig())}
    for sensor in ("camera", "kinect"):
        assert tfs[f"{sensor}_link"].header.frame_id == "world"
        assert tfs[f"{sensor}_optical_frame"].header.frame_id == f"{sensor}_link"
    assert tfs["stereo_left_optical_frame"].header.frame_id == "stereo_link"
    assert tfs["stereo_right_link"].transform.translation.y == pytest.approx(-0.08)
    r = tfs["kinect_link"].transform.rotation
    np.testing.assert_allclose(np.sign(r.w) * np.array([r.w, r.x, r.y, r.z]),
                               (0.663876, 0.243946, 0.234656, -0.666855), atol=1e-5)
    q = tfs["kinect_optical_frame"].transform.rotation
    L = Rotation.from_quat([q.x, q.y, q.z, q.w]).as_matrix()
    np.testing.assert_allclose(L, [[0, 0, 1], [-1, 0, 0], [0, -1, 0]], atol=1e-12)


# --- SensorRig -------------------------------------------------------------------------------------------------
def test_rig_renders_nothing_without_subscribers_and_is_cheap(client):
    rig, pubs, tf = make_rig(client)
    assert len(tf.sent) == 10
    calls = {"n": 0}
    for pub in pubs.values():
        def count(pub=pub):
            calls["n"] += 1
            return 0
        pub.get_num_connections = count
    for i in range(2000):  # 2 s of sim time at 1 kHz
        assert rig.update(i * 1e-3) == []
    assert all(not p.sent for p in pubs.values())
    # Connections are counted once per rate slot (camera 60, kinect 10, stereo 60 slots), not every step.
    assert calls["n"] == 60 * 2 + 10 * 5 + 60 * 4


def test_rig_rates_in_sim_time_and_cloud_only_when_watched(client):
    cfg = SensorRigConfig.from_dict({"kinect": {"rate_hz": 5.0}, "camera": {"rate_hz": 10.0}})
    rig, pubs, _ = make_rig(client, cfg)
    pubs["kinect/depth/image_raw"].connections = 1
    pubs["camera/image_raw"].connections = 1
    rendered = {"kinect": [], "camera": []}
    for i in range(0, 500, 2):  # 0.5 s of sim time at a 2 ms step
        t = i * 1e-3
        for name in rig.update(t):
            rendered[name].append(round(t, 6))
    assert rendered["kinect"] == [0.0, 0.2, 0.4]
    assert rendered["camera"] == [0.0, 0.1, 0.2, 0.3, 0.4]
    assert len(pubs["kinect/color/image_raw"].sent) == 3 and len(pubs["kinect/depth/camera_info"].sent) == 3
    assert pubs["kinect/depth/points"].sent == []  # nobody asked for the cloud
    assert not pubs["stereo/left/image_raw"].sent
    depth = pubs["kinect/depth/image_raw"].sent[1]
    assert depth.encoding == "32FC1" and depth.header.stamp.to_sec() == pytest.approx(0.2)
    pubs["kinect/depth/points"].connections = 1
    rig.update(0.6)
    cloud = pubs["kinect/depth/points"].sent[-1]
    assert cloud.header.frame_id == "kinect_optical_frame" and (cloud.height, cloud.width) == (480, 640)


def test_rig_capture_and_projector(client):
    rig, pubs, _ = make_rig(client)
    rig.update(1.25)
    header = rig.capture("kinect")
    assert header.frame_id == "kinect_optical_frame" and header.stamp.to_sec() == 1.25
    assert len(pubs["kinect/depth/points"].sent) == 1  # a capture publishes everything, cloud included
    pts = np.frombuffer(pubs["kinect/depth/points"].sent[0].data, "<f4").reshape(480, 640, 3)
    depth = np.frombuffer(pubs["kinect/depth/image_raw"].sent[0].data, "<f4").reshape(480, 640)
    np.testing.assert_array_equal(pts[..., 2], depth)
    with pytest.raises(UnknownSensorError, match="lidar"):
        rig.capture("lidar")
    assert pubs["camera/image_raw"].sent == []
    rig.capture("camera")
    assert not rig.projector_on
    rig.set_projector(True)
    rig.capture("camera")
    rig.set_projector(False)
    rig.capture("camera")
    off1, on, off2 = (m.data for m in pubs["camera/image_raw"].sent)
    assert off1 != on and off1 == off2
    assert math.isclose(pubs["camera/camera_info"].sent[0].K[0], 467.7427, abs_tol=1e-3)


def test_rig_scene_noise_is_the_in_process_noise(client):
    """set_scene_noise: the camera frame is the noise-free one plus add_image_noise(sigma / 255) from seed + 1 (as
    the in-process SimWorkcell draws it), the same seed gives the same frame, and the Kinect depth noise is on."""
    from bullet_sim.sensors import add_image_noise
    from bullet_sim.sensors.errors import SensorError
    rig, pubs, _ = make_rig(client)
    frames = []
    for sigma, seed in ((0.0, 3), (20.0, 3), (20.0, 3)):
        rig.set_scene_noise(0.002 if sigma else 0.0, sigma, seed)
        rig.capture("camera")
        rig.capture("kinect")
        frames.append(ros_io_image(pubs["camera/image_raw"].sent[-1]))
    clean, noisy, again = frames
    np.testing.assert_array_equal(noisy, again)
    np.testing.assert_array_equal(noisy, add_image_noise(clean, 0.0, 20.0 / 255.0, np.random.default_rng(4)))
    depths = [np.frombuffer(m.data, "<f4") for m in pubs["kinect/depth/image_raw"].sent]
    assert not np.array_equal(depths[0], depths[1], equal_nan=True)
    np.testing.assert_array_equal(depths[1], depths[2])
    for bad in ((-0.1, 0.0, 0), (0.0, math.nan, 0), (0.0, 1.0, -1)):
        with pytest.raises(SensorError, match="set_scene_noise"):
            rig.set_scene_noise(*bad)


def ros_io_image(msg):
    return np.frombuffer(msg.data, np.uint8).reshape(msg.height, msg.width, 3)


_LIVE_CHECK = r'''
import json, sys, time
import numpy as np, pybullet, rospy, tf2_ros
from sensor_msgs.msg import Image, PointCloud2
from ros_utils import transforms
from bullet_sim.sensors import PinholeCamera, SensorRigConfig, scene
from bullet_sim.sensors.ros_io import SensorRig
rospy.init_node("sensor_rig_check")
cid = pybullet.connect(pybullet.DIRECT)
scene.load_primitive_workcell(cid)
rig = SensorRig(cid, SensorRigConfig())
got = {}
rospy.Subscriber("/kinect/depth/points", PointCloud2, lambda m: got.setdefault("points", m))
rospy.Subscriber("/camera/image_raw", Image, lambda m: got.setdefault("camera", m))
tf_buffer = tf2_ros.Buffer()
tf2_ros.TransformListener(tf_buffer)
t_s, deadline = 0.0, time.time() + 60.0     # a bound on waiting, not a measurement
while len(got) < 2 and time.time() < deadline:
    rig.update(t_s)
    t_s += 0.01
    time.sleep(0.01)
tf = tf_buffer.lookup_transform("world", "kinect_optical_frame", rospy.Time(0), rospy.Duration(5.0))
expected = PinholeCamera.from_config(SensorRigConfig().kinect).world_T_optical
err = float(np.abs(transforms.from_transform_msg(tf.transform) - expected).max())
pts = got["points"]
print(json.dumps({"topics": sorted(got), "frame": pts.header.frame_id, "size": [pts.height, pts.width],
                  "camera_encoding": got["camera"].encoding, "tf_error": err}))
'''


def test_rig_publishes_on_a_live_master():
    """Real rospy publishers and tf2 (in a subprocess, so this test process never calls init_node)."""
    import json
    import subprocess
    import sys
    testing = pytest.importorskip("ros_utils.testing")
    with testing.LoopbackRoscore():
        child = subprocess.Popen([sys.executable, "-c", _LIVE_CHECK], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                 text=True, start_new_session=True)
        try:
            stdout, stderr = child.communicate(timeout=300)    # ends on the child's exit; a bound, not a measurement
        finally:
            testing.stop_process_tree(child)
    assert child.returncode == 0, stderr[-2000:]
    result = json.loads(stdout.strip().splitlines()[-1])
    assert result["topics"] == ["camera", "points"]
    assert result["frame"] == "kinect_optical_frame" and result["size"] == [480, 640]
    assert result["camera_encoding"] == "rgb8" and result["tf_error"] < 1e-6
