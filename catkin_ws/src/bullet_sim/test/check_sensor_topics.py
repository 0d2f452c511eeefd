#!/usr/bin/env python3
"""rostest checker of the sensor topics as standard ROS tools read them (see sensor_topics.test, issue 14):

- stereo: stereo_image_proc runs on stereo/{left,right}/{image_raw,camera_info}; its disparity cloud
  (stereo/points2) finds the milk carton's top within 5 mm, and image_geometry's StereoCameraModel, built from the
  two camera_infos, projects into the right camera where that camera (at its own tf pose) sees the point;
- Kinect: kinect/depth_registered/points is an organised XYZRGB cloud with the OpenNI driver's fields, registered to
  kinect/color/image_raw, and the plain kinect/depth/points stays.

The scene is paused while it is measured (frames come from ~capture), so the carton's pose is the one rendered.
Wall-clock limits are bounds on waiting only; nothing measured is a wall-clock rate."""
import sys
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from image_geometry import StereoCameraModel
from sensor_msgs.msg import CameraInfo, Image, PointCloud2
from std_srvs.srv import SetBool
from stereo_msgs.msg import DisparityImage

import rovi_models
from ros_utils import transforms as tf
from ros_utils.sim_client import Sim, SimClientError, image_to_array

WALL_TIMEOUT_S = 240.0         # only a bound on waiting for a condition, never a measurement
POKE_EVERY_S = 20.0            # a capture renders slowly on a loaded machine: one at a time, not a queue of them
SETTLE_SIM_S = 1.0             # the spawned carton comes to rest on the pad well within this
TOP_TOLERANCE_M = 0.005        # issue 14: the carton's top within 5 mm
EDGE_MARGIN_M = 0.006          # block matching blurs the top's outline (and the ridge is sharp): judge the inside


class _Latest:
    """The newest message of a topic, with a wait for one that arrives after a mark."""

    def __init__(self, topic, msg_class):
        self._msg, self._count, self._cond = None, 0, threading.Condition()
        self._sub = rospy.Subscriber(topic, msg_class, self._cb, queue_size=2, buff_size=2 ** 25, tcp_nodelay=True)

    def _cb(self, msg):
        with self._cond:
            self._msg, self._count = msg, self._count + 1
            self._cond.notify_all()

    def count(self):
        with self._cond:
            return self._count

    def wait_after(self, count, what, poke=None):
        """The first message after ``count`` were seen; ``poke()`` (a capture) is called every POKE_EVERY_S until
        it comes."""
        end, poked = time.monotonic() + WALL_TIMEOUT_S, -float("inf")
        while True:
            with self._cond:
                self._cond.wait_for(lambda: self._count > count or rospy.is_shutdown(), timeout=1.0)
                if self._count > count:
                    return self._msg
            if poke is not None and time.monotonic() - poked > POKE_EVERY_S:
                poke()
                poked = time.monotonic()
            if time.monotonic() > end or rospy.is_shutdown():
                raise AssertionError(f"{what}: no message within {WALL_TIMEOUT_S} s (wall)")


def carton_surface_z(points_milk, dims):
    """Height of the gable top (ridge along y) above the carton's base at each point's x in the carton frame."""
    a = dims["width_x_m"] / 2.0
    rise = dims["ridge_height_m"] - dims["body_height_m"]
    return dims["body_height_m"] + rise * (1.0 - np.abs(points_milk[:, 0]) / a)


class SensorTopics(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("check_sensor_topics")
        cls.sim = Sim(timeout_s=WALL_TIMEOUT_S)
        cls.tf_buffer = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf_buffer)
        cls.dims = rovi_models.model_info("milk")["dimensions"]
        # the carton under the stereo pair (left camera at (0.4, 1.0, 1.7) looking down), a little turned
        cls.sim.spawn("milk", "milk", tf.make_transform((0.42, 0.98, 0.75), rpy=(0.0, 0.0, 0.4)))
        # the projector's dots give the carton's plain faces texture for the block matcher
        rospy.wait_for_service("/bullet_sim/set_projector", timeout=WALL_TIMEOUT_S)
        assert rospy.ServiceProxy("/bullet_sim/set_projector", SetBool)(True).success
        end = time.monotonic() + WALL_TIMEOUT_S
        while rospy.get_time() < SETTLE_SIM_S:
            if time.monotonic() > end:
                raise AssertionError(f"sim time did not reach {SETTLE_SIM_S} s within {WALL_TIMEOUT_S} s (wall)")
            time.sleep(0.05)
        cls.sim.pause()
        cls.world_T_milk = cls.sim.get_pose("milk")

    def lookup(self, target, source):
        msg = self.tf_buffer.lookup_transform(target, source, rospy.Time(0), rospy.Duration(WALL_TIMEOUT_S))
        return tf.from_transform_msg(msg.transform)

    def capture(self, sensor):
        """~capture; the frames are published even when the service gives up waiting for the physics thread (a
        slow render on a loaded machine), so that is no error here: the topic waits decide."""
        try:
            self.sim.capture(sensor)
        except SimClientError as error:
            rospy.logwarn(f"capture {sensor}: {error}")

    def capture_stereo(self):
        self.capture("stereo")

    def capture_kinect(self):
        self.capture("kinect")

    def test_stereo_image_proc_cloud_finds_the_carton_top(self):
        points = _Latest("/stereo/points2", PointCloud2)
        disparity = _Latest("/stereo/disparity", DisparityImage)
        infos = {side: _Latest(f"/stereo/{side}/camera_info", CameraInfo) for side in ("left", "right")}
        # stereo_image_proc subscribes to the images once its outputs are watched: capture until a cloud comes
        cloud = points.wait_after(0, "/stereo/points2", poke=self.capture_stereo)
        disp = disparity.wait_after(0, "/stereo/disparity", poke=self.capture_stereo)
        left, right = (infos[s].wait_after(0, f"/stereo/{s}/camera_info", poke=self.capture_stereo)
                       for s in ("left", "right"))
        self.assertEqual(cloud.header.frame_id, "stereo_left_optical_frame")
        world_T_cloud = self.lookup("world", cloud.header.frame_id)
        xyz = np.frombuffer(cloud.data, np.uint8).reshape(-1, cloud.point_step)[:, :12].copy().view("<f4")
        offsets = {f.name: f.offset for f in cloud.fields}
        self.assertEqual((offsets["x"], offsets["y"], offsets["z"]), (0, 4, 8))
        xyz = xyz[np.isfinite(xyz).all(axis=1)].astype(np.float64)
        points_world = xyz @ world_T_cloud[:3, :3].T + world_T_cloud[:3, 3]
        milk_T_world = np.linalg.inv(self.world_T_milk)
        p = points_world @ milk_T_world[:3, :3].T + milk_T_world[:3, 3]
        a, b = self.dims["width_x_m"] / 2.0, self.dims["depth_y_m"] / 2.0
        top = ((np.abs(p[:, 0]) < a - EDGE_MARGIN_M) & (np.abs(p[:, 1]) < b - EDGE_MARGIN_M)
               & (p[:, 2] > self.dims["body_height_m"] / 2))
        residual_m = p[top, 2] - carton_surface_z(p[top], self.dims)
        # how many of the top's pixels the matcher filled: the footprint over one pixel's area at its depth
        depth_m = float(np.median(xyz[top, 2])) if top.any() else 1.0
        pixels = (2 * (a - EDGE_MARGIN_M)) * (2 * (b - EDGE_MARGIN_M)) * (left.K[0] / depth_m) ** 2
        median_mm = 1000 * float(np.median(residual_m)) if top.any() else float("nan")
        rospy.loginfo(f"stereo: {int(top.sum())} points on the carton's top (of ~{pixels:.0f} pixels), residual "
                      f"median {median_mm:+.2f} mm, |.| 90th percentile "
                      f"{1000 * float(np.percentile(np.abs(residual_m), 90)) if top.any() else float('nan'):.2f} mm")
        self.assertGreater(top.sum(), 0.3 * pixels, "the disparity cloud covers too little of the carton's top")
        self.assertLess(abs(median_mm), 1000 * TOP_TOLERANCE_M, "carton top height from stereo_image_proc")
        self.assertLess(np.percentile(np.abs(residual_m), 75), TOP_TOLERANCE_M)

        # image_geometry: one frame, the baseline, and the right projection where the right camera sees it
        model = StereoCameraModel()
        model.fromCameraInfo(left, right)
        # the C++ StereoCameraModel asserts one frame (stereo_image_proc aborted on two); the Python one does not
        self.assertEqual([model.tfFrame(), model.right.tfFrame()], ["stereo_left_optical_frame"] * 2)
        self.assertAlmostEqual(1.0 / model.Q[3, 2], 0.08, places=9)  # the baseline
        ridge_world = self.world_T_milk @ np.array([0.0, 0.0, self.dims["ridge_height_m"], 1.0])
        p_left = (np.linalg.inv(self.lookup("world", model.tfFrame())) @ ridge_world)[:3]
        p_right = (np.linalg.inv(self.lookup("world", "stereo_right_optical_frame")) @ ridge_world)[:3]
        (ul, vl), (ur, vr) = model.project3dToPixel(tuple(p_left))
        k = np.array(right.K).reshape(3, 3)
        uv_right_own = (k @ p_right)[:2] / p_right[2]
        np.testing.assert_allclose((ur, vr), uv_right_own, atol=0.01)
        # the disparity image at the ridge's pixel gives its depth back (the ridge line, +-2 px along it)
        d = np.frombuffer(disp.image.data, "<f4").reshape(disp.image.height, disp.image.width)
        u, v = int(round(ul)), int(round(vl))
        window = d[v - 2:v + 3, u - 2:u + 3]
        window = window[window >= disp.min_disparity]
        self.assertGreater(window.size, 0, "no disparity at the ridge's pixel")
        z_m = model.getZ(float(np.median(window)))
        self.assertLess(abs(z_m - p_left[2]), TOP_TOLERANCE_M, f"ridge depth {z_m:.4f} m, true {p_left[2]:.4f} m")

    def test_kinect_coloured_cloud_beside_the_plain_one(self):
        coloured = _Latest("/kinect/depth_registered/points", PointCloud2)
        plain = _Latest("/kinect/depth/points", PointCloud2)
        colour = _Latest("/kinect/color/image_raw", Image)
        colour_info = _Latest("/kinect/color/camera_info", CameraInfo)
        # paused: every capture renders the same scene at the same stamp
        cloud, plain_cloud, image = (t.wait_after(0, name, poke=self.capture_kinect)
                                     for t, name in ((coloured, "depth_registered/points"), (plain, "depth/points"),
                                                     (colour, "color/image_raw")))
        info = colour_info.wait_after(0, "color/camera_info", poke=self.capture_kinect)
        self.assertEqual(len({m.header.stamp for m in (cloud, plain_cloud, image, info)}), 1)
        self.assertEqual([(f.name, f.offset, f.datatype, f.count) for f in cloud.fields],
                         [("x", 0, 7, 1), ("y", 4, 7, 1), ("z", 8, 7, 1), ("rgb", 16, 7, 1)])
        self.assertEqual((cloud.height, cloud.width, cloud.point_step), (480, 640, 32))
        self.assertEqual(cloud.header.frame_id, "kinect_optical_frame")
        self.assertEqual([f.name for f in plain_cloud.fields], ["x", "y", "z"])
        raw = np.frombuffer(cloud.data, np.uint8).reshape(480, 640, 32)
        xyz = raw[..., :12].copy().view("<f4").reshape(480, 640, 3)
        packed = raw[..., 16:20].copy().view("<u4").reshape(480, 640)
        rgb = np.stack([packed >> 16 & 255, packed >> 8 & 255, packed & 255], axis=-1).astype(np.uint8)
        np.testing.assert_array_equal(rgb, image_to_array(image))
        np.testing.assert_array_equal(xyz.reshape(-1, 3), np.frombuffer(plain_cloud.data, "<f4").reshape(-1, 3))
        # a known pixel: where the carton's ridge projects, its point lies on the ridge
        world_T_optical = self.lookup("world", "kinect_optical_frame")
        ridge_world = self.world_T_milk @ np.array([0.0, 0.0, self.dims["ridge_height_m"] - 0.002, 1.0])
        p = (np.linalg.inv(world_T_optical) @ ridge_world)[:3]
        uv = (np.array(info.K).reshape(3, 3) @ p)[:2] / p[2]
        u, v = int(round(uv[0])), int(round(uv[1]))
        point_world = world_T_optical[:3, :3] @ xyz[v, u] + world_T_optical[:3, 3]
        self.assertLess(np.linalg.norm(point_world - ridge_world[:3]), 0.01, (point_world, ridge_world))


if __name__ == "__main__":
    rostest.rosrun("bullet_sim", "check_sensor_topics", SensorTopics, sys.argv)
