#!/usr/bin/env python3
"""Checker of pick_and_place.test: the trial ends with a successful "trial" event, every phase that started ended,
a vision estimate was published, the target stands within max_xy_error_m of the place target (measured here from
/gazebo/get_model_state), every other object of the scenario within ~max_disturbance_m (xy) of where it stood, and
the robot touched no obstacle (/bullet_sim/contacts, counted here).

Optional private parameters check the names the graph used (real_cell.test): ~joint_names (each one is in the
/joint_states messages), ~published_topics (each has a publisher at the end of the trial), ~services (each is
served) and ~absent_names (no topic, published or subscribed, and no service is that name or under it)."""
import sys
import threading
import unittest

import numpy as np
import rospy
import rosgraph
import rostest
from gazebo_msgs.msg import ContactsState
from gazebo_msgs.srv import GetModelState
from rovi_msgs.msg import PhaseEvent, PoseEstimate
from sensor_msgs.msg import JointState

from rovi_system.scenario import STANDARD_OBSTACLES, load_scenario


class CheckPickAndPlace(unittest.TestCase):
    def test_trial_through_the_graph(self):
        trials = int(rospy.get_param("~trials", 1))
        scenario = load_scenario(rospy.get_param("~scenario"))
        obstacles = set(STANDARD_OBSTACLES) if isinstance(scenario.obstacles, str) else \
            {o.name for o in scenario.obstacles}
        events, estimates, touches, done = [], [], [], threading.Event()
        joint_state_names = set()

        def on_event(msg):
            events.append(msg)
            if sum(1 for e in events if e.phase == "trial") >= trials:
                done.set()

        def on_contacts(msg):
            for s in msg.states:
                names = {s.collision1_name.split("::")[0], s.collision2_name.split("::")[0]}
                if "ur5" in names and names & obstacles:
                    touches.append((msg.header.stamp.to_sec(), s.collision1_name, s.collision2_name))

        rospy.Subscriber("/pick_and_place/phase_events", PhaseEvent, on_event, queue_size=1000)
        rospy.Subscriber("/pick_and_place/pose_estimate", PoseEstimate, estimates.append, queue_size=10)
        rospy.Subscriber("/bullet_sim/contacts", ContactsState, on_contacts, queue_size=1000)
        rospy.Subscriber("/joint_states", JointState, lambda msg: joint_state_names.update(msg.name), queue_size=100)
        # generous: the whole graph starts (the estimator prepares its model) on a possibly loaded machine
        self.assertTrue(done.wait(float(rospy.get_param("~wait_s", 260.0))),
                        f"only {sum(e.phase == 'trial' for e in events)} of {trials} trials ended")
        finals = [e for e in events if e.phase == "trial"]
        for e in finals:
            self.assertEqual(e.event, "success", f"trial {e.trial} failed: {e.message}")
        started = {(e.trial, e.phase) for e in events if e.event == "start"}
        ended = {(e.trial, e.phase) for e in events if e.event in ("success", "failure")}
        self.assertEqual(started - ended, set())
        self.assertTrue(estimates and estimates[-1].found, "no vision estimate was found")
        self.assertEqual(estimates[-1].method, "ransac")
        rospy.wait_for_service("/gazebo/get_model_state", 30.0)
        get_state = rospy.ServiceProxy("/gazebo/get_model_state", GetModelState)
        state = get_state(scenario.target, "world")
        self.assertTrue(state.success, state.status_message)
        error_m = float(np.hypot(state.pose.position.x - scenario.place.x, state.pose.position.y - scenario.place.y))
        self.assertLessEqual(error_m, float(rospy.get_param("~max_xy_error_m")),
                             f"the {scenario.object} stands {1e3 * error_m:.1f} mm from the place target")
        # issue 16: every other object of the scenario stands where it stood (~max_disturbance_m, xy)
        for other in scenario.others:
            pose = get_state(other.name, "world")
            self.assertTrue(pose.success, pose.status_message)
            moved_m = float(np.hypot(pose.pose.position.x - other.pick.x, pose.pose.position.y - other.pick.y))
            self.assertLessEqual(moved_m, float(rospy.get_param("~max_disturbance_m", 0.002)),
                                 f"{other.name} moved {1e3 * moved_m:.1f} mm")
        self.assertEqual(touches, [], f"robot-obstacle contacts: {touches[:5]}")
        self.check_names(joint_state_names)

    def check_names(self, joint_state_names):
        """The graph's names as the optional private parameters expect them (at the end of the trial)."""
        missing = [n for n in rospy.get_param("~joint_names", []) if n not in joint_state_names]
        self.assertEqual(missing, [], f"/joint_states lacks {missing}; it has {sorted(joint_state_names)}")
        publishers, subscribers, services = rosgraph.Master(rospy.get_name()).getSystemState()
        published = {topic for topic, _ in publishers}
        for topic in rospy.get_param("~published_topics", []):
            self.assertIn(topic, published, f"no node publishes {topic}")
        served = {service for service, _ in services}
        for service in rospy.get_param("~services", []):
            self.assertIn(service, served, f"no node serves {service}")
        graph_names = published | {topic for topic, _ in subscribers} | served
        for name in rospy.get_param("~absent_names", []):
            there = sorted(g for g in graph_names if g == name or g.startswith(name.rstrip("/") + "/"))
            self.assertEqual(there, [], f"the graph still uses {name}")


if __name__ == "__main__":
    rospy.init_node("check_pick_and_place")
    rostest.rosrun("rovi_system", "check_pick_and_place", CheckPickAndPlace, sys.argv)
