#!/usr/bin/env python3
"""Checker of trial_recording.test: one trial through the graph with record:=true and the markers node.

After the trial's final event: the trial markers show the planned legs, the executed TCP path, the grasp
candidates and the estimate beside the ground truth; then the recorder is stopped (rosnode kill, so that it closes
its bag), and the bag holds only the recorded topics, LZ4 chunks, the top camera at the reduced rate, at most
~max_bag_mb megabytes, and ``replay`` re-runs every recorded estimate to within ~max_replay_diff_m.

Private parameters: ~bag (the bag path; removed at the end), ~max_bag_mb (20), ~max_replay_diff_m (1e-5),
~image_rate_hz (the recording's image rate), ~image_topic (/camera/image_raw)."""
import sys
import threading
import time
import unittest
from pathlib import Path

import rosnode
import rospy
import rostest
from rovi_msgs.msg import PhaseEvent
from visualization_msgs.msg import Marker, MarkerArray

RECORDED = {"/tf_static", "/pose_estimation/estimation_cloud", "/pick_and_place/estimation_cloud",
            "/pick_and_place/pose_estimate", "/pick_and_place/ground_truth", "/pick_and_place/phase_events",
            "/camera/image_raw", "/camera/camera_info"}


def wait_for(predicate, timeout_wall_s: float, period_s: float = 0.5) -> bool:
    deadline = time.monotonic() + timeout_wall_s
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(period_s)
    return predicate()


class CheckTrialRecording(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.bag = Path(rospy.get_param("~bag"))
        cls.events, cls.trial_arrays, cls.done = [], [], threading.Event()

        def on_event(msg):
            cls.events.append(msg)
            if msg.phase == "trial":
                cls.done.set()

        rospy.Subscriber("/pick_and_place/phase_events", PhaseEvent, on_event, queue_size=1000)
        rospy.Subscriber("/workcell_markers/trial", MarkerArray, cls.trial_arrays.append, queue_size=10)
        # generous: the whole graph starts (the estimator prepares its model) on a possibly loaded machine
        cls.finished = cls.done.wait(400.0)
        if cls.finished:
            wait_for(lambda: cls.trial_arrays and any(m.ns == "executed_path" for m in cls.trial_arrays[-1].markers),
                     30.0)
            rosnode.kill_nodes(["/record"])       # rosbag record closes the bag when its node shuts down
            wait_for(cls.bag.is_file, 60.0)

    @classmethod
    def tearDownClass(cls):
        for path in (cls.bag, cls.bag.with_name(cls.bag.name + ".active")):
            if path.exists():
                path.unlink()

    def setUp(self):
        self.assertTrue(self.finished, f"the trial did not end ({len(self.events)} phase events)")
        final = [e for e in self.events if e.phase == "trial"][-1]
        self.assertEqual(final.event, "success", final.message)

    def test_trial_markers(self):
        self.assertTrue(self.trial_arrays, "no /workcell_markers/trial")
        last = self.trial_arrays[-1].markers
        self.assertEqual(last[0].action, Marker.DELETEALL)
        groups = {}
        for m in last[1:]:
            groups.setdefault(m.ns, []).append(m)
        self.assertEqual(set(groups), {"planned_path", "executed_path", "grasp_candidates", "estimate",
                                       "ground_truth"})
        executes = sum(1 for e in self.events if e.phase.startswith("execute_") and e.event == "start")
        self.assertGreaterEqual(len(groups["planned_path"]), executes, "fewer planned legs than executions")
        self.assertTrue(all(m.type == Marker.LINE_STRIP and len(m.points) >= 2 for m in groups["planned_path"]))
        self.assertGreater(len(groups["executed_path"][0].points), 10)
        self.assertTrue(all(m.type == Marker.ARROW for m in groups["grasp_candidates"]))
        for ns in ("estimate", "ground_truth"):
            self.assertEqual(sum(m.type == Marker.ARROW for m in groups[ns]), 3, ns)

    def test_bag_is_small_and_holds_what_replay_needs(self):
        import rosbag
        self.assertTrue(self.bag.is_file(), f"{self.bag}: no closed bag")
        size_mb = self.bag.stat().st_size / 1e6
        self.assertLessEqual(size_mb, float(rospy.get_param("~max_bag_mb", 20.0)))
        with rosbag.Bag(str(self.bag)) as bag:
            info = bag.get_type_and_topic_info()
            counts = {t: i.message_count for t, i in info.topics.items()}
            compression = bag.get_compression_info().compression
            start_s, end_s = bag.get_start_time(), bag.get_end_time()
        self.assertLessEqual(set(counts), RECORDED)
        self.assertEqual(compression, "lz4")
        self.assertGreaterEqual(counts.get("/pose_estimation/estimation_cloud", 0), 1)
        rate_hz = float(rospy.get_param("~image_rate_hz"))
        images = counts.get(rospy.get_param("~image_topic", "/camera/image_raw"), 0)
        self.assertGreater(images, 0, "no images in the bag")
        # the simulator's own rate, in sim time: at most one image per period, one more for the slot at the start
        self.assertLessEqual(images, rate_hz * (end_s - start_s) + 2)
        sys.stdout.write(f"\nbag {size_mb:.2f} MB, {sum(counts.values())} messages: {counts}\n")

    def test_replay_is_exact(self):
        from rovi_system.replay import replay
        rows = replay(self.bag)
        self.assertTrue(rows)
        limit_m = float(rospy.get_param("~max_replay_diff_m", 1e-5))
        for row in rows:
            self.assertTrue(row["found"] and row["recorded_found"], row)
            self.assertLessEqual(row["diff_to_recorded_m"], limit_m, row)


if __name__ == "__main__":
    rospy.init_node("check_trial_recording")
    rostest.rosrun("rovi_system", "check_trial_recording", CheckTrialRecording, sys.argv)
