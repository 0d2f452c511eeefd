#!/usr/bin/env python3
"""rostest checker of pose_estimation_node without a simulator: a synthetic Kinect cloud of a milk carton (in the
sensor's optical frame, world <- optical as a static tf) published like a lazy sensor (only while subscribed), and
the node driven through rovi_vision.ros_client.RemoteEstimator.

Checked: the node subscribes only while a request waits (and unsubscribes after); newer_than gives a frame stamped
at or after it; the pose matches the rendered truth; attempt k uses the k-th parameter set; the same seed gives the
same pose; the estimate's cloud is published in the world frame; unknown model / method and no input raise;
~identify lists the milk (and publishes the list on ~estimates)."""
import math
import sys
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from rovi_msgs.msg import PoseEstimate
from rovi_msgs.srv import EstimatePoseResponse
from sensor_msgs.msg import PointCloud2

from ros_utils import transforms as tf
from ros_utils.params import ConfigError
from ros_utils.sim_client import cloud_to_array
from rovi_vision import EstimatorInputError, UnknownModelError, estimators, yaw_error
from rovi_vision.depth import synthetic
from rovi_vision.ros_client import RemoteEstimator
from rovi_vision.ros_messages import cloud_msg

TRUTH = dict(x_m=0.42, y_m=1.05, yaw_rad=0.7)
OPTICAL_FRAME = "test_kinect_optical_frame"


class LazySensor:
    """Publishes a fixed cloud every period (wall clock) while someone subscribes, stamped with the time now."""

    def __init__(self, topic, points_optical, period_s=0.2):
        self.pub = rospy.Publisher(topic, PointCloud2, queue_size=1)
        self.points, self.period_s = points_optical, period_s
        self.published = 0
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        while not self.stop.is_set() and not rospy.is_shutdown():
            if self.pub.get_num_connections() > 0:
                self.pub.publish(cloud_msg(self.points, OPTICAL_FRAME, rospy.Time.now()))
                self.published += 1
            time.sleep(self.period_s)


def _wait_for(condition, timeout_s=30.0):
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.05)
    return True


class TestPoseEstimationNode(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("check_pose_estimation")
        cls.node = rospy.get_param("~node")
        milk = synthetic.SceneObject(synthetic.MILK, synthetic.object_pose(**TRUTH))
        cls.cloud_world = synthetic.render_depth_scene([milk]).astype(float)
        cls.finite_world = cls.cloud_world[np.all(np.isfinite(cls.cloud_world), axis=1)]
        world_T_optical = synthetic.kinect_world_T_optical()
        optical_T_world = tf.invert(world_T_optical)
        cls.broadcaster = tf2_ros.StaticTransformBroadcaster()
        cls.broadcaster.sendTransform(tf.to_transform_stamped(world_T_optical, "world", OPTICAL_FRAME))
        cloud_optical = cls.cloud_world @ optical_T_world[:3, :3].T + optical_T_world[:3, 3]
        cls.sensor = LazySensor(rospy.get_param("~cloud_topic"), cloud_optical)
        cls.estimator = RemoteEstimator(cls.node, timeout_wall_s=60.0)
        cls.estimates, cls.clouds = [], []
        rospy.Subscriber(f"{cls.node}/estimate", PoseEstimate, cls.estimates.append)
        rospy.Subscriber(f"{cls.node}/estimation_cloud", PointCloud2, cls.clouds.append, buff_size=2 ** 24)

    def _check_found(self, result):
        self.assertTrue(result.found, result.reason)
        self.assertEqual(result.status, estimators.EstimateStatus.found)
        T = result.world_T_obj
        self.assertLess(math.hypot(T[0, 3] - TRUTH["x_m"], T[1, 3] - TRUTH["y_m"]), 0.003)
        self.assertLess(abs(yaw_error(tf.yaw_of(T), TRUTH["yaw_rad"], 2)), math.radians(1.0))

    def test_1_lazy_fresh_frame_pose_and_cloud(self):
        # nobody subscribes to the sensor before a request (the node is up: its service answers)
        time.sleep(1.0)
        self.assertEqual(self.sensor.pub.get_num_connections(), 0, "the node subscribed before any request")
        self.assertEqual(self.sensor.published, 0)
        newer_than = rospy.Time.now()
        result = self.estimator.estimate("milk", "ransac", seed=3, attempt=0, newer_than_s=newer_than.to_sec())
        self._check_found(result)
        self.assertEqual(result.cloud_points, len(self.finite_world))
        self.assertGreaterEqual(result.raw.input_stamp, newer_than)
        self.assertEqual(result.raw.estimate.header.frame_id, "world")
        self.assertTrue(_wait_for(lambda: self.sensor.pub.get_num_connections() == 0),
                        "the node kept its sensor subscription after the request had its frame")
        self.assertTrue(_wait_for(lambda: any(m.found and m.model_name == "milk" for m in self.estimates)))
        self.assertTrue(_wait_for(lambda: len(self.clouds) > 0), "no ~estimation_cloud")
        cloud = self.clouds[-1]
        self.assertEqual(cloud.header.frame_id, "world")
        self.assertEqual(cloud.header.stamp, result.raw.input_stamp)
        np.testing.assert_allclose(cloud_to_array(cloud), self.finite_world, atol=1e-4)

    def test_2_attempts_use_their_parameter_sets_and_seeds_repeat(self):
        first = self.estimator.estimate("milk", "ransac", seed=5, attempt=0, newer_than_s=rospy.get_time())
        again = self.estimator.estimate("milk", "ransac", seed=5, attempt=0, newer_than_s=rospy.get_time())
        self._check_found(first)
        np.testing.assert_allclose(first.world_T_obj, again.world_T_obj, atol=1e-9)
        # retry set 1 (~vision_retry[0]) asks for a fitness no estimate reaches; later attempts use the last set
        for attempt in (1, 4):
            strict = self.estimator.estimate("milk", "ransac", seed=5, attempt=attempt)
            self.assertFalse(strict.found)
            self.assertEqual(strict.status, estimators.EstimateStatus.low_score, strict.reason)

    def test_3_errors(self):
        with self.assertRaises(UnknownModelError) as caught:
            self.estimator.estimate("teapot", "ransac", seed=0)
        self.assertIn("milk", caught.exception.known)
        with self.assertRaises(ConfigError):
            self.estimator.estimate("milk", "sift", seed=0)
        with self.assertRaises(EstimatorInputError) as caught:
            self.estimator.estimate("milk", "ransac", seed=0, newer_than_s=rospy.get_time() + 1000.0, timeout_s=1.0)
        self.assertEqual(caught.exception.code, EstimatePoseResponse.NO_INPUT)

    def test_4_malformed_requests_are_service_errors_naming_the_limit(self):
        """docs/CONTRACTS.md "Limits": refused before any wait, and the node still estimates afterwards."""
        from rovi_msgs.srv import EstimatePose
        call = rospy.ServiceProxy(f"{self.node}/estimate_pose", EstimatePose)
        for request, match in ((dict(timeout_s=1e9), "timeout_s"), (dict(timeout_s=float("nan")), "timeout_s"),
                               (dict(timeout_s=-1.0), "timeout_s"), (dict(attempt=-1), "attempt"),
                               (dict(model_name="m" * 100_000), "more than 64"), (dict(method="x" * 65), "method")):
            kwargs = dict(model_name="milk", method="ransac", seed=0)
            kwargs.update(request)
            with self.assertRaises(rospy.ServiceException) as caught:
                call(**kwargs)
            self.assertIn(match, str(caught.exception))
            self.assertLess(len(str(caught.exception)), 400)
        self._check_found(self.estimator.estimate("milk", "ransac", seed=3, newer_than_s=rospy.get_time()))

    def test_5_identify_lists_every_object(self):
        """~identify (beside ~estimate_pose): the one milk labelled among a library of two, on ~estimates too."""
        from rovi_msgs.msg import PoseEstimateArray
        from rovi_msgs.srv import Identify, IdentifyResponse
        lists = []
        rospy.Subscriber(f"{self.node}/estimates", PoseEstimateArray, lists.append)
        call = rospy.ServiceProxy(f"{self.node}/identify", Identify)
        res = call(method="ransac", library=["milk", "bottle"], newer_than=rospy.Time.now(), timeout_s=30.0)
        self.assertTrue(res.success, res.status_message)
        self.assertEqual([e.model_name for e in res.estimates.estimates], ["milk"])
        e = res.estimates.estimates[0]
        self.assertTrue(e.found)
        self.assertEqual(res.estimates.header.frame_id, "world")
        self.assertLess(math.hypot(e.x - TRUTH["x_m"], e.y - TRUTH["y_m"]), 0.005)
        self.assertTrue(_wait_for(lambda: any(len(m.estimates) == 1 for m in lists)), "no ~estimates")
        self.assertEqual(call(method="ransac", library=["teapot"]).error, IdentifyResponse.UNKNOWN_MODEL)
        with self.assertRaises(rospy.ServiceException) as caught:
            call(method="ransac", library=["milk"] * 33)
        self.assertIn("more than 32", str(caught.exception))


if __name__ == "__main__":
    rostest.rosrun("rovi_vision", "check_pose_estimation", TestPoseEstimationNode, sys.argv)
