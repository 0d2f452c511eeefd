"""compare_backends.compare: the comparison of two pick_and_place summaries (synthetic ones: no campaign runs)."""
import os

from rovi_system.experiments.compare_backends import compare
from rovi_system.pipeline.ros_graph import _proc_usage


def _summary(successes, trials, wall_s, low, high, nodes=None):
    side = {"successes": successes, "trials": trials, "success_rate": successes / trials, "wilson95": [low, high],
            "xy_error_m_successes": {"mean": 0.001}, "robot_obstacle_contacts": 0,
            "wall_per_trial_s": {"mean": wall_s}}
    return {"per_scenario": {"pick_location_0": side}, "overall": side, "nodes": nodes or {},
            "load_average": {"start": [1.0, 1.0, 1.0]}}


def test_overlapping_intervals_and_the_wall_ratio():
    result = compare(_summary(30, 30, 5.0, 0.886, 1.0), _summary(29, 30, 7.5, 0.833, 0.994, {"/bullet_sim": {}}))
    row = result["locations"]["pick_location_0"]
    assert row["wilson_intervals_overlap"] is True
    assert abs(row["wall_per_trial_ratio_ros_to_sim"] - 1.5) < 1e-12
    assert set(result["locations"]) == {"pick_location_0", "overall"}
    assert result["ros_nodes"] == {"/bullet_sim": {}}


def test_disjoint_intervals_are_reported():
    result = compare(_summary(30, 30, 5.0, 0.886, 1.0), _summary(10, 30, 5.0, 0.19, 0.51))
    assert result["locations"]["overall"]["wilson_intervals_overlap"] is False


def test_proc_usage_of_this_process_and_of_no_process():
    usage = _proc_usage(os.getpid())
    assert usage["rss_mb"] > 1.0 and usage["cpu_s"] >= 0.0 and usage["pid"] == os.getpid()
    assert _proc_usage(2 ** 22 + 12345) is None
