#!/usr/bin/env python3
"""Checker of pick_and_place.test: every trial ends with a successful "trial" event, every phase that started
ended, and a vision pose estimate was published (found, near the middle pick location)."""
import sys
import threading
import unittest

import rospy
import rostest
from rovi_msgs.msg import PhaseEvent, PoseEstimate


class CheckPickAndPlace(unittest.TestCase):
    def test_trials_succeed(self):
        trials = int(rospy.get_param("~trials", 2))
        events, estimates, done = [], [], threading.Event()

        def on_event(msg):
            events.append(msg)
            if sum(1 for e in events if e.phase == "trial") >= trials:
                done.set()

        rospy.Subscriber("phase_events", PhaseEvent, on_event, queue_size=1000)
        rospy.Subscriber("pose_estimate", PoseEstimate, estimates.append, queue_size=10)
        self.assertTrue(done.wait(140.0), f"only {sum(e.phase == 'trial' for e in events)} of {trials} trials ended")
        finals = [e for e in events if e.phase == "trial"]
        for e in finals:
            self.assertEqual(e.event, "success", f"trial {e.trial} failed: {e.message}")
        started = {(e.trial, e.phase) for e in events if e.event == "start"}
        ended = {(e.trial, e.phase) for e in events if e.event in ("success", "failure")}
        self.assertEqual(started - ended, set())
        self.assertTrue(estimates, "no pose estimate was published")
        last = estimates[-1]
        self.assertEqual(last.method, "ransac")
        self.assertTrue(last.found)
        self.assertAlmostEqual(last.x, 0.40, delta=0.01)
        self.assertAlmostEqual(last.y, 1.05, delta=0.01)


if __name__ == "__main__":
    rospy.init_node("check_pick_and_place")
    rostest.rosrun("rovi_system", "check_pick_and_place", CheckPickAndPlace, sys.argv)
