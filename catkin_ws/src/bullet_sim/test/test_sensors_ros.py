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
    # both in the left optical frame, as Gazebo's multicamera plugin (stereo_image_proc requires one frame)
    assert left.header.frame_id == right.header.frame_id == "stereo_left_optical_frame"
    images = pubs["stereo/left/image_raw"].sent[-1], pubs["stereo/right/image_raw"].sent[-1]
    assert [m.header.frame_id for m in images] == ["stereo_left_optical_frame"] * 2


def test_stereo_camera_model_projects_into_both_rendered_cameras(client):
    """image_geometry's StereoCameraModel from the published camera_infos: a point in the left optical frame lands
    where the right camera (at its own pose) sees it, and the disparity gives its depth back."""
    image_geometry = pytest.importorskip("image_geometry")
    rig, pubs, _ = make_rig(client)
    rig.capture("stereo")
    model = image_geometry.StereoCameraModel()
    model.fromCameraInfo(pubs["stereo/left/camera_info"].sent[-1], pubs["stereo/right/camera_info"].sent[-1])
    # the C++ StereoCameraModel (stereo_image_proc's) asserts one frame; the Python one does not check it
    assert model.tfFrame() == model.right.tfFrame() == "stereo_left_optical_frame"
    assert 1.0 / model.Q[3, 2] == pytest.approx(0.08)  # the baseline
    suite = rig.suite
    left_T_world = np.linalg.inv(suite.stereo_left.world_T_optical)
    # the milk's top and two pad corners, in the world
    world = np.array([[0.4, 1.0, scene.PAD_TOP_Z_M + scene.MILK_SIZE_M[2]], [0.1, 0.95, 0.75], [0.7, 1.1, 0.75]])
    for p_world in world:
        p_left = left_T_world[:3, :3] @ p_world + left_T_world[:3, 3]
        (ul, vl), (ur, vr) = model.project3dToPixel(tuple(p_left))
        u, v, _ = suite.stereo_left.project(p_world[None])
        np.testing.assert_allclose((ul, vl), (u[0], v[0]), atol=1e-6)
        u, v, _ = suite.stereo_right.project(p_world[None])
        np.testing.assert_allclose((ur, vr), (u[0], v[0]), atol=1e-6)  # was 66-70 px off in its own frame
        assert model.getZ(ul - ur) == pytest.approx(p_left[2], rel=1e-9)
        np.testing.assert_allclose(model.projectPixelTo3d((ul, vl), ul - ur), p_left, atol=1e-9)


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
    assert calls["n"] == 60 * 2 + 10 * 6 + 60 * 4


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
    assert pubs["kinect/depth_registered/points"].sent == []  # nor for the coloured one
    assert not pubs["stereo/left/image_raw"].sent
    depth = pubs["kinect/depth/image_raw"].sent[1]
    assert depth.encoding == "32FC1" and depth.header.stamp.to_sec() == pytest.approx(0.2)
    pubs["kinect/depth/points"].connections = 1
    rig.update(0.6)
    cloud = pubs["kinect/depth/points"].sent[-1]
    assert cloud.header.frame_id == "kinect_optical_frame" and (cloud.height, cloud.width) == (480, 640)


def test_xyzrgb_message_layout_is_openni_s():
    """Fields x y z rgb at 0 4 8 16, 32 bytes a point (depth_image_proc's PointCloud2Modifier "xyz", "rgb"), rgb the
    float32 of 0x00RRGGBB; NaN points keep their colour; sensor_msgs.point_cloud2 reads it back."""
    rng = np.random.default_rng(2)
    pts = rng.normal(size=(3, 4, 3)).astype(np.float32)
    pts[1, 2] = np.nan
    rgb = rng.integers(0, 256, size=(3, 4, 3), dtype=np.uint8)
    msg = ros_io.pointcloud2_xyzrgb_msg(pts, rgb, ros_io.make_header(0.5, "kinect_optical_frame"))
    assert [(f.name, f.offset, f.datatype, f.count) for f in msg.fields] == [
        ("x", 0, 7, 1), ("y", 4, 7, 1), ("z", 8, 7, 1), ("rgb", 16, 7, 1)]
    assert (msg.height, msg.width, msg.point_step, msg.row_step, msg.is_bigendian, msg.is_dense) == (
        3, 4, 32, 128, False, False)
    assert len(msg.data) == 3 * 4 * 32
    back = list(point_cloud2.read_points(msg, field_names=("x", "y", "z", "rgb")))
    xyz = np.array([b[:3] for b in back], dtype=np.float32)
    np.testing.assert_array_equal(xyz, pts.reshape(-1, 3))
    packed = np.array([b[3] for b in back], dtype=np.float32).view(np.uint32)
    np.testing.assert_array_equal(packed >> 16 & 255, rgb[..., 0].reshape(-1))
    np.testing.assert_array_equal(packed >> 8 & 255, rgb[..., 1].reshape(-1))
    np.testing.assert_array_equal(packed & 255, rgb[..., 2].reshape(-1))
    assert not np.any(packed >> 24)
    with pytest.raises(ValueError, match="pointcloud2_xyzrgb_msg"):
        ros_io.pointcloud2_xyzrgb_msg(pts, rgb[..., :2], msg.header)
    with pytest.raises(ValueError, match="pointcloud2_xyzrgb_msg"):
        ros_io.pointcloud2_xyzrgb_msg(pts.reshape(-1, 3), rgb.reshape(-1, 3), msg.header)


def xyzrgb_arrays(msg):
    """(H, W, 3) float32 points and (H, W, 3) uint8 rgb of an OpenNI-layout XYZRGB cloud."""
    raw = np.frombuffer(msg.data, np.uint8).reshape(msg.height, msg.width, msg.point_step)
    xyz = raw[..., :12].copy().view("<f4").reshape(msg.height, msg.width, 3)
    packed = raw[..., 16:20].copy().view("<u4").reshape(msg.height, msg.width)
    rgb = np.stack([packed >> 16 & 255, packed >> 8 & 255, packed & 255], axis=-1).astype(np.uint8)
    return xyz, rgb


@pytest.mark.parametrize("organised_plain_cloud", [True, False])
def test_coloured_kinect_cloud_only_when_watched_and_registered(client, organised_plain_cloud):
    """kinect/depth_registered/points: organised 640 x 480 XYZRGB in kinect_optical_frame, rendered only for its
    subscribers; its points are the plain cloud's, its colours the colour image's; the milk's top is near-white
    where it projects, the pick pad beige."""
    cfg = SensorRigConfig.from_dict({"kinect": {"organised_cloud": organised_plain_cloud}})
    rig, pubs, _ = make_rig(client, cfg)
    pubs["kinect/depth_registered/points"].connections = 1
    assert rig.update(0.0) == ["kinect"]
    assert pubs["kinect/depth/points"].sent == []  # the plain cloud is not built for the coloured one's subscribers
    msg = pubs["kinect/depth_registered/points"].sent[-1]
    assert msg.header.frame_id == "kinect_optical_frame" and (msg.height, msg.width) == (480, 640)
    xyz, rgb = xyzrgb_arrays(msg)
    colour = pubs["kinect/color/image_raw"].sent[-1]
    np.testing.assert_array_equal(rgb, ros_io_image(colour))
    depth = np.frombuffer(pubs["kinect/depth/image_raw"].sent[-1].data, "<f4").reshape(480, 640)
    np.testing.assert_array_equal(xyz[..., 2], depth)
    pubs["kinect/depth/points"].connections = 1
    rig.capture("kinect")
    plain = np.frombuffer(pubs["kinect/depth/points"].sent[-1].data, "<f4").reshape(-1, 3)
    xyz, rgb = xyzrgb_arrays(pubs["kinect/depth_registered/points"].sent[-1])
    valid = np.isfinite(xyz).all(axis=-1)
    np.testing.assert_array_equal(plain, xyz.reshape(-1, 3) if organised_plain_cloud else xyz[valid])
    kinect = rig.suite.kinect
    world_T_optical = kinect.world_T_optical
    for p_world, check in (((0.4, 1.0, scene.PAD_TOP_Z_M + scene.MILK_SIZE_M[2] - 0.001),
                            lambda c: c.min() > 150 and c[2] >= c[0]),               # the milk's near-white top
                           ((0.7, 1.1, scene.PAD_TOP_Z_M),
                            lambda c: c[0] > c[2] + 30 and c[1] > c[2] + 30)):      # the beige pick pad
        u, v, _ = kinect.project(np.array([p_world]))
        u, v = int(round(u[0])), int(round(v[0]))
        assert check(rgb[v, u].astype(int)), (p_world, rgb[v, u])
        point_world = world_T_optical[:3, :3] @ xyz[v, u] + world_T_optical[:3, 3]
        assert np.linalg.norm(point_world - p_world) < 0.01, (p_world, point_world)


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
