#!/usr/bin/env python3
"""rostest checker of pose_estimation_node with the headless simulator: the empty pick pad gives found false with a
reason, an unknown model success false listing the known ones, and a spawned milk its pose within ~tolerance_m of
the simulator's ground truth (get_model_state), published on the node's ~estimate too."""
import math
import sys
import unittest

import rospy
import rostest
from rovi_msgs.msg import PoseEstimate
from rovi_msgs.srv import EstimatePose

from ros_utils import transforms as tf
from ros_utils.sim_client import Sim


class TestPoseEstimationNode(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("check_pose_estimation")
        cls.node = rospy.get_param("~node", "pose_estimation")
        cls.tolerance_m = rospy.get_param("~tolerance_m", 0.005)
        rospy.wait_for_service(f"{cls.node}/estimate_pose", timeout=60.0)
        cls.call = rospy.ServiceProxy(f"{cls.node}/estimate_pose", EstimatePose)
        cls.published = []
        rospy.Subscriber(f"{cls.node}/estimate", PoseEstimate, cls.published.append)
        cls.sim = Sim()

    def _call_when_a_cloud_is_in(self, model, method="ransac", timeout_s=60.0):
        deadline = rospy.Time.now() + rospy.Duration(timeout_s)
        while True:
            res = self.call(model, method)
            if not (res.success and not res.estimate.found and "no cloud" in res.estimate.reason):
                return res
            if rospy.Time.now() > deadline:
                self.fail(f"no cloud reached the node within {timeout_s} s")
            rospy.sleep(0.2)

    def _settle(self, sim_s):
        start = rospy.Time.now()
        while rospy.Time.now() - start < rospy.Duration(sim_s):
            rospy.sleep(0.05)

    def test_1_empty_pad_unknown_model_then_milk(self):
        res = self._call_when_a_cloud_is_in("milk")
        self.assertTrue(res.success, res.status_message)
        self.assertFalse(res.estimate.found)
        self.assertTrue(res.estimate.reason)
        res = self.call("teapot", "ransac")
        self.assertFalse(res.success)
        self.assertIn("milk", res.status_message)
        self.assertIn("teapot", res.status_message)

        self.sim.spawn("milk1", "milk", tf.make_transform((0.42, 1.05, 0.75), rpy=(0.0, 0.0, 0.7)))
        self._settle(1.5)  # let it settle and let a newer cloud arrive
        truth = self.sim.get_pose("milk1")
        res = self.call("milk", "ransac")
        self.assertTrue(res.success, res.status_message)
        self.assertTrue(res.estimate.found, res.estimate.reason)
        est = tf.from_pose_msg(res.estimate.pose)
        error_m = float(((est[:3, 3] - truth[:3, 3]) ** 2).sum() ** 0.5)
        self.assertLess(error_m, self.tolerance_m, f"estimate {est[:3, 3]} truth {truth[:3, 3]}")
        yaw_err = (tf.yaw_of(est) - tf.yaw_of(truth) + math.pi / 2) % math.pi - math.pi / 2
        self.assertLess(abs(math.degrees(yaw_err)), 3.0)
        self.assertEqual(res.estimate.header.frame_id, "world")
        deadline = rospy.Time.now() + rospy.Duration(5.0)
        while not any(m.found for m in self.published) and rospy.Time.now() < deadline:
            rospy.sleep(0.05)
        self.assertTrue(any(m.found and m.model_name == "milk" for m in self.published))


if __name__ == "__main__":
    rostest.rosrun("rovi_vision", "check_pose_estimation", TestPoseEstimationNode, sys.argv)
