"""The identification benchmark's protocol pieces (no rendering): seeded non-overlapping layouts on the pad, the
matching of detections to objects, the scene-major plan, the summary and the CLI's bad input."""
import argparse
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rovi_system.experiments import identification as ide
from rovi_system.experiments import runner

RADIUS = {"milk": 0.0502, "bottle": 0.040}


def test_layouts_are_seeded_on_the_pad_and_apart():
    config = ide.load_experiment_config()
    for n in (2, 3, 4):
        for s in range(20):
            a = ide.random_layout(runner.trial_rng(0, 0, n, s), ["milk", "bottle"], RADIUS, n, config)
            b = ide.random_layout(runner.trial_rng(0, 0, n, s), ["milk", "bottle"], RADIUS, n, config)
            assert a == b and len(a) == n
            x0, x1, y0, y1 = config.pad_xy_m
            for model, x, y, yaw in a:
                r = RADIUS[model]
                assert x0 + r <= x <= x1 - r and y0 + r <= y <= y1 - r and -math.pi <= yaw <= math.pi
            for i, (m1, x1_, y1_, _) in enumerate(a):
                for m2, x2, y2, _ in a[i + 1:]:
                    assert math.hypot(x1_ - x2, y1_ - y2) >= RADIUS[m1] + RADIUS[m2] + config.min_gap_m - 1e-12


def test_an_impossible_layout_is_a_clear_error():
    config = ide.load_experiment_config()
    with pytest.raises(ValueError, match="no layout of 8 objects"):
        ide.random_layout(runner.trial_rng(0, 1), ["big"], {"big": 0.14}, 8, config, max_tries=1000)


class _D:
    def __init__(self, label, x, y):
        self.label, self.world_T_obj = label, np.eye(4)
        self.world_T_obj[:2, 3] = (x, y)


def test_each_detection_matches_one_object_at_most():
    truth = [np.eye(4), np.eye(4)]
    truth[1][:2, 3] = (0.10, 0.0)
    detections = [_D("milk", 0.005, 0.0), _D("bottle", 0.011, 0.0), _D("unknown", 0.5, 0.5)]
    assert ide._match(truth, detections, 0.04) == [0, None]   # the second is 89 mm from the other object
    detections.append(_D("bottle", 0.095, 0.0))
    assert ide._match(truth, detections, 0.04) == [0, 3]


def test_the_plan_is_scene_major():
    config = ide.load_experiment_config()
    config.scenes, config.objects = 2, [2, 4]
    keys = ide.plan(config, argparse.Namespace())
    assert [(k["scene"], k["objects"]) for k in keys] == [(0, 2), (0, 4), (1, 2), (1, 4)]
    assert [k["trial"] for k in keys] == [0, 1, 2, 3]


def test_summary_counts_accuracy_and_the_confusion_matrix():
    config = ide.load_experiment_config()
    config.objects, config.sigmas = [2], [0.0]
    rows = []
    for scene, labels in enumerate([("milk", "bottle"), ("milk", "unknown")]):
        for i, (model, label) in enumerate(zip(("milk", "bottle"), labels)):
            rows.append({"objects": "2", "scene": str(scene), "sigma": "0.0", "model": model, "label": label,
                         "correct": str(int(model == label)), "extra_detections": "0",
                         "scene_correct": str(int(labels == ("milk", "bottle"))), "wall_s": "1.0", "cpu_s": "0.5"})
    table = ide.summarize(config, rows, {})["table"]
    assert len(table) == 1
    t = table[0]
    assert t["accuracy_pct"] == 75.0 and t["scene_accuracy_pct"] == 50.0 and t["target_met"] is False
    assert t["confusion"] == {"bottle": {"bottle": 1, "unknown": 1}, "milk": {"milk": 2}}


def test_bad_input_exits_2_before_anything_runs(tmp_path):
    script = Path(ide.__file__).resolve().parents[3] / "scripts" / "identification"
    out = tmp_path / "never"
    done = subprocess.run([sys.executable, str(script), "--out", str(out), "--objects", "0"], capture_output=True,
                          text=True)
    assert done.returncode == 2 and "objects" in done.stderr
    assert not out.exists()
    assert subprocess.run([sys.executable, str(script), "--help"], capture_output=True).returncode == 0
