"""The pipeline among several objects (issue 16, items 2 and 3), without physics: the target is the detection
labelled with the requested model, an unknown detection is never the target, every other detection goes into the
planning scene; the evaluation pairs true objects with detections for the confusion matrix."""
from types import SimpleNamespace

import numpy as np
import pytest

from ros_utils import transforms as tf
from rovi_system.experiments.pick_and_place_summary import confusion
from rovi_system.pipeline.config import IdentifyConfig
from rovi_system.pipeline.identification import UNKNOWN, IdentifyingEstimator, match_detections


def detection(label, x, y, score=0.9, yaw=0.0):
    return SimpleNamespace(label=label, world_T_obj=tf.make_transform((x, y, 0.75)) @ tf.rot_z(yaw), score=score)


class StubIdentifier:
    library = ("milk", "bottle")

    def __init__(self, detections):
        self.detections = detections

    def identify(self, cloud):
        return list(self.detections)

    def prepare(self):
        pass


def estimator_with(detections):
    estimator = IdentifyingEstimator(IdentifyConfig())
    estimator.identifier = lambda seed: StubIdentifier(detections)
    return estimator


def pad_cloud():
    """Points of a 6 cm x 6 cm x 10 cm block standing at (0.65, 1.05) on the pad."""
    g = np.linspace(-0.03, 0.03, 7)
    return np.array([(0.65 + a, 1.05 + b, 0.75 + h) for a in g for b in g for h in np.linspace(0.01, 0.10, 5)])


def test_the_target_is_the_best_detection_labelled_with_the_requested_model():
    estimator = estimator_with([detection("milk", 0.2, 1.0, 0.7), detection("bottle", 0.4, 1.05, 0.8),
                                detection("milk", 0.3, 1.1, 0.95), detection(UNKNOWN, 0.65, 1.05, 0.3)])
    estimate = estimator.estimate_cloud(pad_cloud(), "milk", seed=1)
    assert estimate.found and np.allclose(estimate.world_T_obj[:2, 3], [0.3, 1.1])
    seen = estimator.last_seen
    assert sorted(s.label for s in seen) == ["bottle", "milk", UNKNOWN]
    unknown = next(s for s in seen if not s.known)
    # a cylinder about the block's points (half diagonal 0.042 m) grown by the margin, as tall as the block + margin
    assert 0.042 + 0.02 - 1e-6 <= unknown.radius_m <= 0.042 + 0.02 + 0.01
    assert abs(unknown.height_m - 0.12) < 1e-6 and abs(unknown.world_T_obj[2, 3] - 0.75) < 1e-9


def test_an_unknown_detection_is_never_the_target():
    estimator = estimator_with([detection(UNKNOWN, 0.4, 1.05, 0.59), detection("bottle", 0.2, 1.05)])
    estimate = estimator.estimate_cloud(pad_cloud(), "milk", seed=1)
    assert not estimate.found and "no detection labelled milk" in estimate.reason
    assert not estimator_with([detection(UNKNOWN, 0.4, 1.05)]).estimate_cloud(pad_cloud(), "bottle", 1).found


def test_the_pipeline_puts_every_other_detection_into_the_planning_scene():
    from rovi_system.pipeline import MotionConfig
    from rovi_system.pipeline.config import load_pipeline_config
    from rovi_system.pipeline.fake_workcell import FakeWorkcell
    from rovi_system.pipeline.pick_and_place import PickAndPlace
    from rovi_system.pipeline.scene import scene_from_scenario
    from rovi_system.scenario import load_scenario
    from pathlib import Path
    scenario = load_scenario(Path(__file__).resolve().parents[1] / "scenarios" / "three_objects.yaml")
    estimator = estimator_with([detection("milk", 0.15, 1.05), detection("bottle", 0.40, 1.05),
                                detection(UNKNOWN, 0.65, 1.05)])
    pipeline = PickAndPlace(FakeWorkcell(), load_pipeline_config(), estimator=estimator)
    estimate = estimator.estimate_cloud(pad_cloud(), "bottle", seed=0)
    pipeline._seen = estimator.last_seen
    scene = scene_from_scenario(scenario)
    pipeline.plan_task(scene, estimate.world_T_obj, pipeline.config.motion.home_q_rad)
    names = set(pipeline.motion.scene.object_names())
    assert {"bottle1", "seen_0", "seen_2"} <= names and "seen_1" not in names    # seen_1: the target
    assert pipeline.motion.scene._model_types["seen_0"] == "milk"           # its model's collision geometry
    assert pipeline.motion.scene._model_types["seen_2"] is None             # the unknown one: a cylinder


def test_match_detections_pairs_by_distance_and_names_misses_and_spurious_ones():
    truth = [("milk", tf.make_transform((0.15, 1.05, 0.75))), ("bottle", tf.make_transform((0.40, 1.05, 0.75))),
             ("mug", tf.make_transform((0.65, 1.05, 0.75)))]
    found = [detection("bottle", 0.41, 1.05), detection(UNKNOWN, 0.66, 1.04), detection("milk", 0.3, 0.95)]
    pairs = match_detections(truth, found, ["milk", "bottle"])
    assert sorted(pairs) == sorted([("bottle", "bottle"), (UNKNOWN, UNKNOWN), ("milk", "missed"), ("none", "milk")])


def test_the_confusion_matrix_of_the_rows():
    rows = [{"identification": "milk>milk;bottle>bottle;unknown>unknown"},
            {"identification": "milk>bottle;bottle>bottle;unknown>missed;none>milk"}, {"identification": ""}]
    c = confusion(rows)
    assert c["counts"]["milk"] == {"bottle": 1, "milk": 1} and c["counts"]["unknown"] == {"missed": 1, "unknown": 1}
    assert (c["objects"], c["correct"], c["spurious_detections"]) == (6, 4, 1)
    assert c["accuracy"] == pytest.approx(4 / 6)
