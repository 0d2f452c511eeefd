#!/usr/bin/env python3
"""Checker of workcell_contract.test: the Workcell contract (workcell_contract.py, the same checks and tolerances
as test_workcell_contract.py runs on SimWorkcell) against RosWorkcell in a running graph (workcell.launch with
objects:=false obstacles:=false). Leftover models are looked for through gazebo_msgs/GetWorldProperties under
~gazebo_namespace. Finally: this process never imported pybullet or bullet_sim (ROS only)."""
import sys
import unittest

import rospy
import rostest

import workcell_contract as contract


class CheckRosWorkcellContract(contract.WorkcellContractTests, unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        from rovi_system.pipeline.ros_workcell import RosWorkcell
        cls.workcell = RosWorkcell()

    @classmethod
    def tearDownClass(cls):
        rospy.loginfo("workcell contract, ROS backend, measured: %s", cls.measured)
        cls.workcell.close()

    def world_models(self):
        from gazebo_msgs.srv import GetWorldProperties
        name = rospy.get_param("~gazebo_namespace", "/gazebo").rstrip("/") + "/get_world_properties"
        rospy.wait_for_service(name, timeout=60.0)
        return set(rospy.ServiceProxy(name, GetWorldProperties)().model_names)

    def test_zz_no_simulator_in_this_process(self):    # named to run last: after every lazy import
        imported = sorted(m for m in ("pybullet", "bullet_sim") if m in sys.modules)
        self.assertEqual(imported, [], "the ROS backend imported the simulator")


if __name__ == "__main__":
    if "-h" in sys.argv or "--help" in sys.argv:
        print(__doc__)
        sys.exit(0)
    rospy.init_node("check_workcell_contract")
    rostest.rosrun("rovi_system", "check_workcell_contract", CheckRosWorkcellContract, sys.argv)
