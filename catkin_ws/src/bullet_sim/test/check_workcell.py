#!/usr/bin/env python3
"""rostest checker of the headless workcell (see workcell.test)."""
import math
import sys
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import Point, Pose, Quaternion
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

import rovi_msgs.srv as rs
import ur5_description
import wsg50
from ros_utils import transforms as tf
from ros_utils.sim_client import Sim, SimClientError, Ur5, Wsg50

from bullet_sim import ARM_CONTROLLER, GRIPPER_CONTROLLER

TOPICS = ["/clock", "/joint_states", "/bullet_sim/model_states", "/tf_static", "/tf",
          "/ur5_joint_position_controller/state", "/ur5_joint_position_controller/follow_joint_trajectory/status",
          "/camera/image_raw", "/camera/camera_info", "/kinect/color/image_raw", "/kinect/depth/image_raw",
          "/kinect/depth/points", "/stereo/left/image_raw", "/stereo/right/camera_info"]
HOME = list(ur5_description.HOME_Q_RAD)


class CheckWorkcell(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("check_workcell")
        cls.sim = Sim()
        rospy.wait_for_service("/bullet_sim/step", timeout=60.0)

    def test_every_topic_is_advertised(self):
        deadline = rospy.Time.now() + rospy.Duration(20.0)
        while True:
            advertised = {t for t, _ in rospy.get_published_topics()}
            missing = [t for t in TOPICS if t not in advertised]
            if not missing or rospy.Time.now() > deadline:
                break
            rospy.sleep(0.1)
        self.assertEqual(missing, [])

    def test_clock_advances_and_joint_states_come_at_their_rate(self):
        c0 = rospy.wait_for_message("/clock", Clock, timeout=20.0).clock
        stamps = []
        sub = rospy.Subscriber("/joint_states", JointState, lambda m: stamps.append(m.header.stamp.to_sec()),
                               queue_size=1000)
        rospy.sleep(2.0)                                     # sim time
        sub.unregister()
        c1 = rospy.wait_for_message("/clock", Clock, timeout=20.0).clock
        self.assertGreater((c1 - c0).to_sec(), 1.9)
        rate = rospy.get_param("~joint_states_rate_hz")
        self.assertGreater(len(stamps), 1.5 * rate)
        np.testing.assert_allclose(np.median(np.diff(stamps)), 1.0 / rate, rtol=1e-3)

    def test_services_round_trip_and_fail_cleanly(self):
        T = tf.make_transform((0.3, 1.0, 0.76), rpy=(0.0, 0.0, 0.3))
        self.sim.pause()                                     # so nothing falls between the calls
        self.sim.spawn("milk1", "milk", T)
        np.testing.assert_allclose(self.sim.get_pose("milk1"), T, atol=1e-9)
        T2 = tf.make_transform((0.5, 1.0, 0.8))
        self.sim.set_pose("milk1", T2)
        np.testing.assert_allclose(self.sim.get_pose("milk1"), T2, atol=1e-9)
        t0 = self.sim.step(0)
        self.assertAlmostEqual(self.sim.step(10) - t0, 0.010, places=9)
        self.sim.unpause()
        self.assertIn("milk1", self.sim.model_names())
        self.assertEqual(self.sim.get_pose("ur5::link0")[:3, 3].round(6).tolist(), [0.4, 0.55, 0.74])
        self.sim.delete("milk1")
        self.assertNotIn("milk1", self.sim.model_names())
        for bad in (lambda: self.sim.delete("milk1"), lambda: self.sim.get_pose("nobody"),
                    lambda: self.sim.spawn("m", "no_such_model", T), lambda: self.sim.get_pose("ur5::nolink"),
                    lambda: self.sim.step(5)):                  # not paused
            with self.assertRaises(SimClientError) as e:
                bad()
            self.assertTrue(str(e.exception))
        spawn = rospy.ServiceProxy("/bullet_sim/spawn_model", rs.SpawnModel)
        for pose in (Pose(position=Point(math.nan, 0, 0), orientation=Quaternion(0, 0, 0, 1)),
                     Pose(position=Point(0.3, 1.0, 0.8), orientation=Quaternion(0, 0, 0, 2.0))):
            res = spawn("milk2", "milk", pose, "")
            self.assertFalse(res.success)
            self.assertTrue(res.status_message)
        self.assertNotIn("milk2", self.sim.model_names())

    def test_arm_trajectory_action_and_gripper(self):
        ur5 = Ur5(ur5_description.ARM_JOINT_NAMES, "/" + ARM_CONTROLLER)
        wsg = Wsg50(wsg50.FINGER_JOINT_NAMES, wsg50.jaw_gap_m, "/" + GRIPPER_CONTROLLER)
        traj = JointTrajectory(joint_names=list(ur5_description.ARM_JOINT_NAMES))
        q1 = list(np.add(HOME, [0.1, -0.1, 0.1, 0.0, 0.0, 0.2]))
        traj.points = [JointTrajectoryPoint(positions=q1, velocities=[0.0] * 6, time_from_start=rospy.Duration(1.0))]
        self.assertEqual(ur5.command_traj(traj).error_code, 0)
        np.testing.assert_allclose(ur5.q(), q1, atol=0.01)
        traj.joint_names[0] = "jointX"
        self.assertEqual(ur5.command_traj(traj).error_code, -2)      # INVALID_JOINTS
        ur5.command_setpoint(HOME, block=True)
        wsg.release(block=True)
        open_m = wsg.width()
        wsg.grasp(block=True)
        self.assertGreater(open_m, 0.09)
        self.assertLess(wsg.width(), 0.01)


if __name__ == "__main__":
    rostest.rosrun("bullet_sim", "check_workcell", CheckWorkcell, sys.argv)
