#!/usr/bin/env python3
"""rostest checker: the arm controller's ros_control surface, driven with the standard message types.

- ``command`` takes trajectory_msgs/JointTrajectory with joint_trajectory_controller's replace semantics; an empty
  one stops the arm; ``state`` is control_msgs/JointTrajectoryControllerState;
- invalid FollowJointTrajectory goals are REJECTED with control_msgs' codes; an empty goal stops and succeeds;
- controller_manager's services (controller_manager_msgs): list, list types, load, switch, unload, reload.

Every wait is on a condition or on sim time, with generous wall-clock bounds (the machine may be loaded).
"""
import threading
import time
import unittest

import actionlib
import numpy as np
from actionlib import CommState
import rosgraph
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from control_msgs.msg import (FollowJointTrajectoryAction, FollowJointTrajectoryGoal, FollowJointTrajectoryResult,
                              JointTrajectoryControllerState)
from controller_manager_msgs.srv import (ListControllers, ListControllerTypes, LoadController,
                                         ReloadControllerLibraries, SwitchController, SwitchControllerRequest,
                                         UnloadController)
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

R = FollowJointTrajectoryResult
S = SwitchControllerRequest
WAIT_S = 60.0                       # wall seconds: generous, for a loaded machine
ARM, ARM2, JSC = "arm_controller", "arm_controller_2", "joint_state_controller"
CM = "/controller_manager"


def trajectory(names, points, stamp=None):
    msg = JointTrajectory(joint_names=list(names))
    if stamp is not None:
        msg.header.stamp = stamp
    for t_s, q in points:
        msg.points.append(JointTrajectoryPoint(positions=list(q), time_from_start=rospy.Duration(t_s)))
    return msg


class ControllerSurface(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("check_controller_surface")
        cls.states, cls.joint_states = [], []
        rospy.Subscriber(f"/{ARM}/state", JointTrajectoryControllerState, cls.states.append, queue_size=1000)
        rospy.Subscriber("/joint_states", JointState, cls.joint_states.append, queue_size=1000)
        cls.command = rospy.Publisher(f"/{ARM}/command", JointTrajectory, queue_size=10)
        cls.client = actionlib.SimpleActionClient(f"/{ARM}/follow_joint_trajectory", FollowJointTrajectoryAction)
        assert cls.client.wait_for_server(rospy.Duration(WAIT_S)), "no follow_joint_trajectory server"
        cls.raw = actionlib.ActionClient(f"/{ARM}/follow_joint_trajectory", FollowJointTrajectoryAction)
        assert cls.raw.wait_for_server(rospy.Duration(WAIT_S)), "no follow_joint_trajectory server"
        for name, srv in (("list_controllers", ListControllers), ("list_controller_types", ListControllerTypes),
                          ("load_controller", LoadController), ("unload_controller", UnloadController),
                          ("switch_controller", SwitchController),
                          ("reload_controller_libraries", ReloadControllerLibraries)):
            rospy.wait_for_service(f"{CM}/{name}", WAIT_S)
            setattr(cls, name, rospy.ServiceProxy(f"{CM}/{name}", srv))
        deadline = time.monotonic() + WAIT_S
        while (not cls.states or cls.command.get_num_connections() == 0) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert cls.states and cls.command.get_num_connections() > 0, "no controller state or command subscriber"
        cls.names = list(cls.states[-1].joint_names)

    # --- helpers ----------------------------------------------------------------------------------------------
    def q_now(self):
        first = len(self.joint_states)
        deadline = time.monotonic() + WAIT_S
        while len(self.joint_states) == first and time.monotonic() < deadline:
            time.sleep(0.01)                          # a state from after whatever came before
        js = self.joint_states[-1]
        return np.array([js.position[js.name.index(n)] for n in self.names])

    def sim_sleep(self, duration_s):
        deadline = rospy.get_time() + duration_s
        while rospy.get_time() < deadline and not rospy.is_shutdown():
            rospy.sleep(0.02)

    def wait_for(self, condition, sim_s, what):
        deadline, wall = rospy.get_time() + sim_s, time.monotonic() + WAIT_S
        while not condition():
            self.assertTrue(rospy.get_time() < deadline and time.monotonic() < wall, what)
            rospy.sleep(0.02)

    def send(self, names, points, client=None):
        client = client or self.client
        client.send_goal(FollowJointTrajectoryGoal(trajectory=trajectory(names, points)))
        self.assertTrue(client.wait_for_result(rospy.Duration(WAIT_S)), "no result")
        return client.get_state(), client.get_result()

    def send_rejected(self, names, points):
        """(status, result) of a goal expected to be refused at once, through actionlib.ActionClient:
        SimpleActionClient drops a transition that arrives before its send_goal returns ("not tracking"), which an
        immediate rejection can be."""
        done = threading.Event()
        handle = self.raw.send_goal(FollowJointTrajectoryGoal(trajectory=trajectory(names, points)),
                                    lambda gh: done.set() if gh.get_comm_state() == CommState.DONE else None)
        self.assertTrue(done.wait(WAIT_S), "no result")
        return handle.get_goal_status(), handle.get_result()

    def controllers(self):
        return {c.name: c for c in self.list_controllers().controller}

    def desired_between(self, t0_s, t1_s):
        return np.array([m.desired.positions for m in list(self.states) if t0_s <= m.header.stamp.to_sec() <= t1_s])

    # --- the command and state topics -------------------------------------------------------------------------
    def test_1_topic_types_are_ros_controls(self):
        types = dict(rosgraph.Master("/check_controller_surface").getTopicTypes())
        self.assertEqual(types[f"/{ARM}/state"], "control_msgs/JointTrajectoryControllerState")
        self.assertEqual(types[f"/{ARM}/command"], "trajectory_msgs/JointTrajectory")
        s = self.states[-1]
        self.assertEqual(len(s.desired.positions), len(self.names))
        np.testing.assert_allclose(np.subtract(s.desired.positions, s.actual.positions), s.error.positions,
                                   atol=1e-12)

    def test_2_command_topic_follows_a_trajectory(self):
        q0 = self.q_now()
        q1, q2 = q0 + 0.1, q0 + np.linspace(0.1, 0.3, len(self.names))
        # the topic's joints in another order than the controller's, mapped by name
        order = self.names[::-1]
        self.command.publish(trajectory(order, [(0.5, q1[::-1]), (1.0, q2[::-1])]))
        self.wait_for(lambda: np.abs(self.q_now() - q2).max() < 0.005, 5.0, "the arm did not reach the last point")

    def test_3_command_replaces_the_rest_from_its_start_time(self):
        q0 = self.q_now()
        far = q0 + 0.4
        self.command.publish(trajectory(self.names, [(4.0, far)]))
        self.sim_sleep(1.0)
        sent_s = rospy.get_time()
        start_s = sent_s + 1.0
        self.command.publish(trajectory(self.names, [(0.5, q0)], stamp=rospy.Time.from_sec(start_s)))
        self.wait_for(lambda: np.abs(self.q_now() - q0).max() < 0.005, 6.0, "the arm did not come back")
        self.sim_sleep(start_s + 1.2 - rospy.get_time())
        before = self.desired_between(sent_s, start_s - 0.05)
        self.assertGreater(len(before), 10)
        # until its start time the first trajectory ran on: the desired state kept moving towards `far`
        progress = before[-1] - before[0]
        self.assertTrue(np.all(progress > 0.02), f"the first trajectory stopped early: {progress}")
        after = self.desired_between(start_s + 0.55, start_s + 1.0)
        self.assertGreater(len(after), 5)
        np.testing.assert_allclose(after[-1], q0, atol=1e-9)           # the replacement's point, at rest

    def test_4_empty_trajectory_stops_the_arm(self):
        q0 = self.q_now()
        self.command.publish(trajectory(self.names, [(10.0, q0 - 0.5)]))
        self.sim_sleep(1.5)
        self.command.publish(JointTrajectory())             # no joints, no points: stop
        self.sim_sleep(1.5)
        q1 = self.q_now()
        self.sim_sleep(1.0)
        q2 = self.q_now()
        np.testing.assert_allclose(q2, q1, atol=1e-3)       # at rest
        moved = np.abs(q2 - q0).max()
        self.assertTrue(0.01 < moved < 0.3, f"moved {moved} rad: not started, or not stopped")
        np.testing.assert_allclose(self.states[-1].desired.velocities, 0.0, atol=1e-12)

    # --- the action ---------------------------------------------------------------------------------------------
    def test_5_invalid_goals_are_rejected_and_an_empty_one_stops(self):
        q = self.q_now()
        bad_names = self.names[:-1] + ["no_such_joint"]
        nan_q = q.copy()
        nan_q[1] = float("nan")
        for names, points, code in ((bad_names, [(1.0, q)], R.INVALID_JOINTS),
                                    (self.names, [(1.0, q), (0.5, q)], R.INVALID_GOAL),     # times not increasing
                                    (self.names, [(1.0, nan_q)], R.INVALID_GOAL),
                                    ([], [], R.INVALID_JOINTS)):                           # an empty goal, no joints
            state, result = self.send_rejected(names, points)
            self.assertEqual((state, result.error_code), (GoalStatus.REJECTED, code), result.error_string)
        self.client.send_goal(FollowJointTrajectoryGoal(trajectory=trajectory(self.names, [(8.0, q + 0.4)])))
        self.sim_sleep(1.0)
        state, result = self.send(self.names, [])                # the controller's joints, no points: stop
        self.assertEqual((state, result.error_code), (GoalStatus.SUCCEEDED, R.SUCCESSFUL))
        self.assertTrue(self.client.wait_for_result(rospy.Duration(WAIT_S)))
        self.sim_sleep(1.5)
        q1 = self.q_now()
        self.sim_sleep(0.5)
        np.testing.assert_allclose(self.q_now(), q1, atol=1e-3)
        self.assertLess(np.abs(q1 - q).max(), 0.3)

    # --- controller_manager -----------------------------------------------------------------------------------
    def test_6_list_controllers_and_types(self):
        cs = self.controllers()
        self.assertEqual(set(cs), {ARM, JSC})
        self.assertEqual({n: c.state for n, c in cs.items()}, {ARM: "running", JSC: "running"})
        self.assertEqual(cs[ARM].type, "ur5_controllers/JointPositionController")
        self.assertEqual(cs[JSC].type, "rovi_control/JointStateController")
        (arm_res,), (jsc_res,) = cs[ARM].claimed_resources, cs[JSC].claimed_resources
        self.assertEqual((arm_res.hardware_interface, list(arm_res.resources)),
                         ("hardware_interface::EffortJointInterface", self.names))
        self.assertEqual((jsc_res.hardware_interface, list(jsc_res.resources)),
                         ("hardware_interface::JointStateInterface", []))
        types = self.list_controller_types()
        self.assertIn("ur5_controllers/JointPositionController", types.types)
        self.assertIn("rovi_control/JointStateController", types.types)
        self.assertEqual(len(types.base_classes), len(types.types))

    def test_7_switch_load_and_unload(self):
        q = self.q_now()
        self.assertFalse(self.switch_controller(start_controllers=["no_such"], strictness=S.STRICT).ok)
        self.assertEqual(self.controllers()[ARM].state, "running")
        self.assertFalse(self.load_controller("no_such").ok)
        self.assertTrue(self.load_controller(ARM2).ok)
        self.assertEqual(self.controllers()[ARM2].state, "initialized")
        # both on the same joints: not at once, in either strictness
        for strictness in (S.STRICT, S.BEST_EFFORT):
            self.assertFalse(self.switch_controller(start_controllers=[ARM2], strictness=strictness).ok)
        self.assertTrue(self.switch_controller(start_controllers=[ARM2], stop_controllers=[ARM],
                                               strictness=S.STRICT).ok)
        cs = self.controllers()
        self.assertEqual((cs[ARM].state, cs[ARM2].state), ("stopped", "running"))
        state, result = self.send_rejected(self.names, [(1.0, q + 0.1)])
        self.assertEqual((state, result.error_code), (GoalStatus.REJECTED, R.INVALID_GOAL))
        self.assertIn("not running", result.error_string)
        other = actionlib.SimpleActionClient(f"/{ARM2}/follow_joint_trajectory", FollowJointTrajectoryAction)
        self.assertTrue(other.wait_for_server(rospy.Duration(WAIT_S)))
        state, result = self.send(self.names, [(1.0, q + 0.1)], client=other)
        self.assertEqual((state, result.error_code), (GoalStatus.SUCCEEDED, R.SUCCESSFUL), result.error_string)
        self.assertFalse(self.unload_controller(ARM2).ok)                # running
        self.assertTrue(self.switch_controller(start_controllers=[ARM], stop_controllers=[ARM2],
                                               strictness=S.STRICT).ok)
        self.assertTrue(self.unload_controller(ARM2).ok)
        self.assertEqual(set(self.controllers()), {ARM, JSC})
        self.assertFalse(self.reload_controller_libraries(force_kill=False).ok)    # controllers are loaded
        state, result = self.send(self.names, [(1.0, q)])               # the first one is back in charge
        self.assertEqual((state, result.error_code), (GoalStatus.SUCCEEDED, R.SUCCESSFUL), result.error_string)
        np.testing.assert_allclose(self.q_now(), q, atol=0.01)


if __name__ == "__main__":
    rostest.rosrun("ur5_controllers", "controller_surface", ControllerSurface)
