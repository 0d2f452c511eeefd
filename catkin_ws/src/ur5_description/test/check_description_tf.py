#!/usr/bin/env python3
"""rostest checker: publish the home joint state and read world -> tcp from robot_state_publisher's TF."""
import unittest

import rospy
import rostest
import tf2_ros
from sensor_msgs.msg import JointState

import ur5_description
import wsg50

HOME_TCP_WORLD = (0.2909, 0.8482, 1.0211)  # workcell-spec 1.3


class DescriptionTf(unittest.TestCase):
    def test_home_tcp(self):
        rospy.init_node("check_description_tf")
        publisher = rospy.Publisher("joint_states", JointState, queue_size=1)
        buffer = tf2_ros.Buffer()
        tf2_ros.TransformListener(buffer)
        half_open_m = [0.5 * wsg50.STROKE_M] * len(wsg50.FINGER_JOINT_NAMES)
        state = JointState(name=list(ur5_description.ARM_JOINT_NAMES + wsg50.FINGER_JOINT_NAMES),
                           position=list(ur5_description.HOME_Q_RAD) + half_open_m)
        deadline = rospy.Time.now() + rospy.Duration(30.0)
        transform = None
        while not rospy.is_shutdown() and rospy.Time.now() < deadline:
            state.header.stamp = rospy.Time.now()
            publisher.publish(state)
            try:
                transform = buffer.lookup_transform("world", ur5_description.TCP_LINK, rospy.Time(0), rospy.Duration(0.1))
                break
            except (tf2_ros.LookupException, tf2_ros.ExtrapolationException, tf2_ros.ConnectivityException):
                continue
        self.assertIsNotNone(transform, "no TF world -> tcp from robot_state_publisher within 30 s")
        t = transform.transform.translation
        for got, want in zip((t.x, t.y, t.z), HOME_TCP_WORLD):
            self.assertAlmostEqual(got, want, delta=2e-4)


if __name__ == "__main__":
    rostest.rosrun("ur5_description", "description_tf", DescriptionTf)
