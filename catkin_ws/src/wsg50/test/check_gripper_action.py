#!/usr/bin/env python3
"""rostest checker: control_msgs/GripperCommand and the WSG50 driver's move/grasp/release on a fake WSG50.

Waits are on conditions or sim time with generous wall-clock timeouts (the machine may be loaded).
"""
import threading
import time
import unittest

import actionlib
import rospy
from actionlib import CommState
import rostest
from actionlib_msgs.msg import GoalStatus
from control_msgs.msg import GripperCommand, GripperCommandAction, GripperCommandGoal
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from wsg_50_common.srv import Move

import wsg50

WAIT_S = 60.0
PART_M = 0.060


class GripperAction(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("check_gripper_action")
        cls.joint_states = []
        rospy.Subscriber("/joint_states", JointState, cls.joint_states.append, queue_size=1000)
        part_topic = rospy.get_param("~part_topic")
        cls.part = rospy.Publisher(part_topic, Float64, queue_size=1, latch=True)
        cls.part_applied = []
        rospy.Subscriber(part_topic.rsplit("/", 1)[0] + "/part_width_applied_m", Float64,
                         lambda m: cls.part_applied.append(m.data), queue_size=10)
        cls.client = actionlib.SimpleActionClient(rospy.get_param("~action"), GripperCommandAction)
        assert cls.client.wait_for_server(rospy.Duration(WAIT_S)), "no gripper_cmd server"
        cls.raw = actionlib.ActionClient(rospy.get_param("~action"), GripperCommandAction)
        assert cls.raw.wait_for_server(rospy.Duration(WAIT_S)), "no gripper_cmd server"
        driver = rospy.get_param("~driver")
        for name in ("move", "grasp", "release"):
            rospy.wait_for_service(f"{driver}/{name}", WAIT_S)
            setattr(cls, name, rospy.ServiceProxy(f"{driver}/{name}", Move))

    def gap_m(self):
        deadline = rospy.get_time() + 1.0
        first = len(self.joint_states)
        while len(self.joint_states) == first and rospy.get_time() < deadline:
            rospy.sleep(0.01)                      # a state from after the command
        js = self.joint_states[-1]
        return wsg50.jaw_gap_m(*[js.position[js.name.index(n)] for n in wsg50.FINGER_JOINT_NAMES])

    def set_part(self, width_m):
        """Publish the part and wait until the fake node echoes it (a condition: the checker may be starved)."""
        self.part_applied.clear()
        self.part.publish(Float64(width_m))
        deadline = time.monotonic() + WAIT_S                # wall: a bound on waiting, not a measurement
        while width_m not in self.part_applied:
            self.assertLess(time.monotonic(), deadline, "the fake gripper did not take the part width")
            time.sleep(0.01)

    def command(self, position_m, max_effort_n):
        self.client.send_goal(GripperCommandGoal(command=GripperCommand(position=position_m, max_effort=max_effort_n)))
        self.assertTrue(self.client.wait_for_result(rospy.Duration(WAIT_S)), "no result")
        return self.client.get_state(), self.client.get_result()

    def command_rejected(self, position_m, max_effort_n):
        """(status, result, status text) of a goal expected to be refused at once, through actionlib.ActionClient:
        SimpleActionClient drops a transition that arrives before its send_goal returns ("not tracking"), which an
        immediate rejection can be."""
        done = threading.Event()
        goal = GripperCommandGoal(command=GripperCommand(position=position_m, max_effort=max_effort_n))
        handle = self.raw.send_goal(goal, lambda gh: done.set() if gh.get_comm_state() == CommState.DONE else None)
        self.assertTrue(done.wait(WAIT_S), "no result")
        return handle.get_goal_status(), handle.get_result(), handle.get_goal_status_text()

    def test_1_action_reaches_a_gap(self):
        self.set_part(-1.0)
        state, result = self.command(0.080, 0.0)
        self.assertEqual(state, GoalStatus.SUCCEEDED)
        self.assertTrue(result.reached_goal and not result.stalled)
        self.assertAlmostEqual(result.position, 0.080, delta=0.001)
        self.assertAlmostEqual(self.gap_m(), 0.080, delta=0.0015)      # /joint_states says the same

    def test_2_action_stalls_on_a_part_with_the_max_effort(self):
        self.set_part(PART_M)
        state, result = self.command(0.0, 5.0)
        self.assertEqual(state, GoalStatus.SUCCEEDED)
        self.assertTrue(result.stalled and not result.reached_goal)
        self.assertAlmostEqual(result.position, PART_M, delta=0.001)
        self.assertAlmostEqual(result.effort, -5.0, delta=0.05)       # squeezing (negative closes)
        state, result = self.command(0.090, 0.0)
        self.assertEqual(state, GoalStatus.SUCCEEDED)
        self.assertTrue(result.reached_goal)

    def test_3_cancel_preempts_and_holds(self):
        self.set_part(-1.0)
        start = self.gap_m()
        self.client.send_goal(GripperCommandGoal(command=GripperCommand(position=0.0, max_effort=10.0)))
        # sim time: part way (a GripperCommand moves at the WSG50's max speed, 0.42 m/s after 0.21 s at 2 m/s²:
        # 10 mm in 0.1 s). The cancel's wall latency is not bounded in sim time (a starved checker sends it
        # late), so what is checked does not depend on it: the goal is preempted before the jaws closed, and they
        # hold where they were when it ended
        rospy.sleep(0.1)
        self.client.cancel_goal()
        self.assertTrue(self.client.wait_for_result(rospy.Duration(WAIT_S)))
        state, result = self.client.get_state(), self.client.get_result()
        if state == GoalStatus.SUCCEEDED:       # the checker was so late that the jaws closed first: nothing to test
            self.assertLess(result.position, wsg50.MIN_GAP_M + 0.002)
            return
        self.assertEqual(state, GoalStatus.PREEMPTED)
        held = self.gap_m()
        self.assertLess(held, start)              # it had started
        rospy.sleep(0.5)
        self.assertAlmostEqual(self.gap_m(), held, delta=0.003)

    def test_4_driver_services(self):
        self.set_part(-1.0)
        self.assertEqual(self.move(90.0, 100.0).error, 0)
        self.assertAlmostEqual(self.gap_m(), 0.090, delta=0.0015)
        self.assertEqual(self.grasp(60.0, 100.0).error, 255)             # no part there
        self.assertEqual(self.release(90.0, 0.0).error, 0)               # speed 0: the default
        self.set_part(PART_M)
        self.assertEqual(self.grasp(65.0, 100.0).error, 0)               # stalls on the 60 mm part
        self.assertAlmostEqual(self.gap_m(), PART_M, delta=0.002)     # the fake part gives 1 mm at 10 N
        self.assertEqual(self.release(90.0, 100.0).error, 0)
        self.assertEqual(self.move(30.0, 100.0).error, 255)              # blocked by the part
        self.assertEqual(self.move(200.0, 100.0).error, 255)             # beyond the stroke
        self.assertEqual(self.move(80.0, 5000.0).error, 255)             # too fast
        self.assertEqual(self.release(90.0, 100.0).error, 0)

    def test_6_commands_beyond_the_limits_are_refused_and_the_jaws_stay(self):
        """docs/CONTRACTS.md "Limits": the action's position in [0, max gap] and finite, max_effort at most the
        effort limit and finite (else REJECTED, as an invalid goal); the driver services' width in [0, max gap] mm
        and speed up to the max speed."""
        self.set_part(-1.0)
        state, _ = self.command(0.070, 0.0)
        self.assertEqual(state, GoalStatus.SUCCEEDED)
        gap = self.gap_m()
        for position, effort in ((0.2, 0.0), (-0.01, 0.0), (float("nan"), 0.0), (0.05, 1e6), (0.05, float("nan"))):
            state, result, text = self.command_rejected(position, effort)
            self.assertEqual(state, GoalStatus.REJECTED, (position, effort))
            self.assertIn("outside", text)
            self.assertFalse(result.reached_goal or result.stalled)
            self.assertAlmostEqual(result.position, gap, delta=0.0015)
            self.assertAlmostEqual(self.gap_m(), gap, delta=0.0015)
        for call, width_mm, speed_mm_s in ((self.move, float("nan"), 100.0), (self.move, -5.0, 100.0),
                                           (self.grasp, 500.0, 100.0), (self.release, 90.0, float("inf")),
                                           (self.release, 90.0, -10.0)):
            self.assertEqual(call(width_mm, speed_mm_s).error, 255, (call, width_mm, speed_mm_s))
            self.assertAlmostEqual(self.gap_m(), gap, delta=0.0015)

    def test_7_a_stopped_controller_rejects_goals(self):
        from controller_manager_msgs.srv import SwitchController, SwitchControllerRequest as S
        rospy.wait_for_service("/controller_manager/switch_controller", WAIT_S)
        switch = rospy.ServiceProxy("/controller_manager/switch_controller", SwitchController)
        self.assertTrue(switch(stop_controllers=["wsg50_joint_effort_controller"], strictness=S.STRICT).ok)
        try:
            state, _, text = self.command_rejected(0.050, 0.0)
            self.assertEqual(state, GoalStatus.REJECTED)
            self.assertIn("not running", text)
        finally:
            self.assertTrue(switch(start_controllers=["wsg50_joint_effort_controller"], strictness=S.STRICT).ok)
        state, result = self.command(0.050, 0.0)
        self.assertEqual(state, GoalStatus.SUCCEEDED)
        self.assertTrue(result.reached_goal)
        self.assertAlmostEqual(result.position, 0.050, delta=0.0015)

    def test_5_effort_topic_still_drives_the_jaws(self):
        self.set_part(-1.0)
        pub = rospy.Publisher("/wsg50_joint_effort_controller/command", Float64, queue_size=1, latch=True)
        pub.publish(Float64(-10.0))
        deadline = rospy.get_time() + 3.0
        while rospy.get_time() < deadline and self.gap_m() > wsg50.MIN_GAP_M + 0.001:
            rospy.sleep(0.05)
        self.assertLess(self.gap_m(), wsg50.MIN_GAP_M + 0.001)


if __name__ == "__main__":
    rostest.rosrun("wsg50", "gripper_action", GripperAction)
