#!/usr/bin/env python3
"""rostest checker: a control_msgs SimpleActionClient drives the arm controller (control_msgs semantics).

Every wait is on a condition or on sim time, with generous wall-clock timeouts (the machine may be loaded).
"""
import threading
import unittest

import actionlib
import numpy as np
from actionlib import CommState
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from control_msgs.msg import (FollowJointTrajectoryAction, FollowJointTrajectoryGoal, FollowJointTrajectoryResult,
                              JointTolerance, JointTrajectoryControllerState)
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

R = FollowJointTrajectoryResult
WAIT_S = 60.0                       # wall seconds: generous, for a loaded machine


class TrajectoryAction(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("check_trajectory_action")
        cls.states, cls.joint_states = [], []
        rospy.Subscriber(rospy.get_param("~state_topic"), JointTrajectoryControllerState, cls.states.append,
                         queue_size=1000)
        rospy.Subscriber("/joint_states", JointState, cls.joint_states.append, queue_size=1000)
        cls.client = actionlib.SimpleActionClient(rospy.get_param("~action"), FollowJointTrajectoryAction)
        assert cls.client.wait_for_server(rospy.Duration(WAIT_S)), "no follow_joint_trajectory server"
        # send() uses the plain ActionClient: SimpleActionClient drops a transition that arrives before its
        # send_goal returns ("not tracking"), which a goal REJECTED at once can be
        cls.raw = actionlib.ActionClient(rospy.get_param("~action"), FollowJointTrajectoryAction)
        assert cls.raw.wait_for_server(rospy.Duration(WAIT_S)), "no follow_joint_trajectory server"
        deadline = rospy.get_time() + WAIT_S
        while not cls.states and rospy.get_time() < deadline:
            rospy.sleep(0.05)
        assert cls.states, "no controller state"
        while rospy.get_time() < 2.0 and rospy.get_time() < deadline:    # sim time for an old stamp (test_2)
            rospy.sleep(0.05)
        cls.names = list(cls.states[-1].joint_names)

    def q_now(self, names):
        js = self.joint_states[-1]
        return np.array([js.position[js.name.index(n)] for n in names])

    def send(self, names, points, stamp=None, path_tol=(), goal_tol=(), goal_time_s=0.0, feedback=None):
        goal = FollowJointTrajectoryGoal(trajectory=JointTrajectory(joint_names=list(names)))
        if stamp is not None:
            goal.trajectory.header.stamp = stamp
        for t_s, q in points:
            goal.trajectory.points.append(JointTrajectoryPoint(positions=list(q), time_from_start=rospy.Duration(t_s)))
        goal.path_tolerance = list(path_tol)
        goal.goal_tolerance = list(goal_tol)
        goal.goal_time_tolerance = rospy.Duration(goal_time_s)
        done = threading.Event()
        handle = self.raw.send_goal(goal, lambda gh: done.set() if gh.get_comm_state() == CommState.DONE else None,
                                    None if feedback is None else lambda gh, fb: feedback(fb))
        self.assertTrue(done.wait(WAIT_S), "no result")
        return handle.get_goal_status(), handle.get_result()

    def test_1_joints_in_any_order_reach_the_goal_with_feedback(self):
        names = self.names[::-1]                     # the goal's order differs from the controller's
        q1 = self.q_now(names) + np.linspace(0.1, 0.3, len(names))
        feedback = []
        state, result = self.send(names, [(1.0, q1)], feedback=feedback.append)
        self.assertEqual((state, result.error_code), (GoalStatus.SUCCEEDED, R.SUCCESSFUL), result.error_string)
        np.testing.assert_allclose(self.q_now(names), q1, atol=0.01)
        self.assertTrue(feedback, "no feedback")
        fb = feedback[-1]
        self.assertEqual(list(fb.joint_names), self.names)
        self.assertEqual(len(fb.desired.positions), len(self.names))
        np.testing.assert_allclose(np.subtract(fb.desired.positions, fb.actual.positions), fb.error.positions,
                                   atol=1e-12)

    def test_2_invalid_goals_have_their_codes(self):
        q = self.q_now(self.names)
        state, result = self.send(self.names[:-1] + ["no_such_joint"], [(1.0, q)])
        self.assertEqual((state, result.error_code), (GoalStatus.REJECTED, R.INVALID_JOINTS))
        state, result = self.send(self.names, [(1.0, q), (0.5, q)])
        self.assertEqual((state, result.error_code), (GoalStatus.REJECTED, R.INVALID_GOAL))
        state, result = self.send(self.names, [(1.0, q + 10.0)])             # outside the joint limits
        self.assertEqual((state, result.error_code), (GoalStatus.REJECTED, R.INVALID_GOAL))
        old = rospy.Time.from_sec(0.5)                # a 1 s trajectory that started then has ended (now > 2 s)
        state, result = self.send(self.names, [(1.0, q)], stamp=old)
        self.assertEqual((state, result.error_code), (GoalStatus.REJECTED, R.OLD_HEADER_TIMESTAMP))
        tol = [JointTolerance(name="no_such_joint", position=0.1)]
        state, result = self.send(self.names, [(1.0, q)], path_tol=tol)
        self.assertEqual((state, result.error_code), (GoalStatus.REJECTED, R.INVALID_JOINTS))

    def test_3_tolerances(self):
        q = self.q_now(self.names)
        q1 = q + 0.5
        tight = [JointTolerance(name=n, position=1e-5) for n in self.names]
        state, result = self.send(self.names, [(0.5, q1)], path_tol=tight)
        self.assertEqual((state, result.error_code), (GoalStatus.ABORTED, R.PATH_TOLERANCE_VIOLATED))
        self.assertIn("path tolerance", result.error_string)
        # the same motion with the path check erased (-1) for every joint, but a goal tolerance nobody meets
        erased = [JointTolerance(name=n, position=-1.0) for n in self.names]
        exact = [JointTolerance(name=n, position=1e-12, velocity=-1.0) for n in self.names]
        state, result = self.send(self.names, [(0.5, q)], path_tol=erased, goal_tol=exact, goal_time_s=0.01)
        self.assertEqual((state, result.error_code), (GoalStatus.ABORTED, R.GOAL_TOLERANCE_VIOLATED))
        state, result = self.send(self.names, [(0.5, q)], path_tol=erased)   # defaults at the goal: succeeds
        self.assertEqual((state, result.error_code), (GoalStatus.SUCCEEDED, R.SUCCESSFUL), result.error_string)

    def test_4_header_stamp_is_the_start_time(self):
        q = self.q_now(self.names)
        start = rospy.Time.now() + rospy.Duration(1.0)
        first = len(self.joint_states)
        state, result = self.send(self.names, [(0.5, q + 0.2)], stamp=start)
        self.assertEqual((state, result.error_code), (GoalStatus.SUCCEEDED, R.SUCCESSFUL), result.error_string)
        before = [m for m in self.joint_states[first:] if m.header.stamp < start - rospy.Duration(0.01)]
        self.assertTrue(before, "no joint states before the start time")
        for m in before:       # the arm waited for the start time (it may still settle within the goal tolerance)
            np.testing.assert_allclose([m.position[m.name.index(n)] for n in self.names], q, atol=0.01)

    def test_5_cancel_preempts(self):
        q = self.q_now(self.names)
        goal = FollowJointTrajectoryGoal(trajectory=JointTrajectory(joint_names=self.names))
        goal.trajectory.points.append(JointTrajectoryPoint(positions=list(q - 0.3), time_from_start=rospy.Duration(5.0)))
        self.client.send_goal(goal)
        deadline = rospy.get_time() + 1.0              # sim time
        while rospy.get_time() < deadline and not rospy.is_shutdown():
            rospy.sleep(0.05)
        self.client.cancel_goal()
        self.assertTrue(self.client.wait_for_result(rospy.Duration(WAIT_S)))
        self.assertEqual(self.client.get_state(), GoalStatus.PREEMPTED)
        moved = np.abs(self.q_now(self.names) - q).max()
        self.assertTrue(0.0 < moved < 0.3 - 0.01, f"moved {moved} rad: neither started nor stopped early")

    def test_7_goals_beyond_the_limits_are_refused_and_the_arm_stays(self):
        """docs/CONTRACTS.md "Limits": at most 100000 points lasting at most 3600 s, starting within 3600 s, finite
        values and tolerances; each refusal names the limit or the first bad point, and nothing moves."""
        q = self.q_now(self.names)
        many = [(1e-3 * (k + 1), q) for k in range(100001)]
        nan_q = q.copy()
        nan_q[2] = float("nan")
        far = rospy.Time.now() + rospy.Duration(4000.0)
        nan_tol = [JointTolerance(name=self.names[0], position=float("nan"))]
        for points, kwargs, match in ((many, {}, "limit of 100000"), ([(3601.0, q)], {}, "limit of 3600 s"),
                                      ([(1.0, nan_q)], {}, "NaN or inf: point 0"),
                                      ([(1.0, q)], dict(stamp=far), "more than 3600 s after now"),
                                      ([(1.0, q)], dict(path_tol=nan_tol), "must be finite")):
            state, result = self.send(self.names, points, **kwargs)
            self.assertEqual((state, result.error_code), (GoalStatus.REJECTED, R.INVALID_GOAL), result.error_string)
            self.assertIn(match, result.error_string)
            self.assertLess(len(result.error_string), 400)
            np.testing.assert_allclose(self.q_now(self.names), q, atol=0.01)

    def test_8_a_newer_goal_preempts_the_running_one(self):
        q = self.q_now(self.names)
        other = actionlib.SimpleActionClient(rospy.get_param("~action"), FollowJointTrajectoryAction)
        self.assertTrue(other.wait_for_server(rospy.Duration(WAIT_S)))
        goal = FollowJointTrajectoryGoal(trajectory=JointTrajectory(joint_names=self.names))
        # 30 s: still running when the second goal comes, even if this checker is starved for a while
        goal.trajectory.points.append(JointTrajectoryPoint(positions=list(q - 0.3),
                                                           time_from_start=rospy.Duration(30.0)))
        other.send_goal(goal)
        deadline = rospy.get_time() + 0.5              # sim time
        while rospy.get_time() < deadline and not rospy.is_shutdown():
            rospy.sleep(0.05)
        state, result = self.send(self.names, [(1.0, q)])
        self.assertEqual((state, result.error_code), (GoalStatus.SUCCEEDED, R.SUCCESSFUL), result.error_string)
        self.assertTrue(other.wait_for_result(rospy.Duration(WAIT_S)))
        self.assertEqual(other.get_state(), GoalStatus.PREEMPTED)
        np.testing.assert_allclose(self.q_now(self.names), q, atol=0.01)

    def test_6_state_is_stamped_in_sim_time(self):
        stamps = [m.header.stamp.to_sec() for m in self.states[-50:]]
        self.assertTrue(np.all(np.diff(stamps) > 0))
        self.assertLess(abs(stamps[-1] - rospy.get_time()), 5.0)


if __name__ == "__main__":
    rostest.rosrun("ur5_controllers", "trajectory_action", TrajectoryAction)
