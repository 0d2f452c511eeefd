"""Identification of several objects in Kinect clouds rendered by bullet_sim (the standard workcell with its
obstacles): the milk, the bottle and a third object each get the right label at sigma 0; a model left out of the
library is reported "unknown", never as a known label; touching objects, and an object partly hidden behind another,
are still split and labelled."""
import math

import numpy as np
import pytest

import rovi_vision as rv
from rovi_vision.depth import identify as idf

rovi_models = pytest.importorskip("rovi_models")
sensors = pytest.importorskip("bullet_sim.sensors")
simulator = pytest.importorskip("bullet_sim.simulator")
from ros_utils import transforms as tf  # noqa: E402

PAD_TOP_Z_M = 0.75
LIBRARY = ("milk", "bottle", "coffecan")
# The yaw's symmetry order: the can is continuous in models/coffecan/model.yaml (its lid is centred), so its yaw
# is not observable (rovi_vision's SYMMETRY_ORDER keeps 1 for the obstacle).
YAW_ORDER = {"milk": 2, "bottle": 0, "coffecan": 0}
# (model, x, y, yaw): apart; touching (the bottle against the milk's side, 0.5 mm gap); one behind the other as the
# Kinect (y = 1.96 m, looking along -y) sees them: the milk hides the lower part of the can.
SCENES = {
    "apart": [("milk", 0.22, 1.05, 0.5), ("bottle", 0.42, 1.10, 0.0), ("coffecan", 0.60, 1.02, 0.3)],
    "touching": [("milk", 0.35, 1.05, 0.0), ("bottle", 0.35 + 0.0355 + 0.040 + 0.0005, 1.05, 0.0)],
    "hidden": [("milk", 0.40, 1.14, 0.3), ("coffecan", 0.40, 0.98, 0.0)],
}


@pytest.fixture(scope="module")
def clouds():
    world = rovi_models.load_world()
    sim = simulator.Simulator({"obstacles": True, "objects": False}, None, None, world=world)
    suite = sensors.SensorSuite(sim.client_id, sensors.SensorRigConfig.from_world(world))
    out = {}
    try:
        for scene, objects in SCENES.items():
            truth = []
            for i, (model, x, y, yaw) in enumerate(objects):
                name = f"{model}_{scene}_{i}"
                sim.spawn_model(name, model, tf.make_transform((x, y, PAD_TOP_Z_M), rpy=(0.0, 0.0, yaw)),
                                static=True)
                truth.append((model, sim.get_model_state(name)[0], name))
            out[scene] = (truth, suite.kinect_cloud_world(keep_invalid=True))
            for _, _, name in truth:
                sim.delete_model(name)
    finally:
        sim.close()
    return out


@pytest.fixture(scope="module")
def identifier():
    return idf.Identifier(LIBRARY)


def match(detections, truth, tolerance_m=0.03):
    """For each true object, the detection whose position is nearest (within tolerance_m), or None."""
    out = []
    for model, T, _ in truth:
        near = [d for d in detections if np.hypot(*(d.world_T_obj[:2, 3] - T[:2, 3])) < tolerance_m]
        out.append(min(near, key=lambda d: np.hypot(*(d.world_T_obj[:2, 3] - T[:2, 3]))) if near else None)
    return out


@pytest.mark.parametrize("scene", sorted(SCENES))
def test_every_object_gets_its_label_at_sigma_0(clouds, identifier, scene):
    truth, cloud = clouds[scene]
    detections = identifier.identify(cloud)
    assert len(detections) == len(truth), [(d.label, d.score) for d in detections]
    for (model, T, _), d in zip(truth, match(detections, truth)):
        assert d is not None, f"no detection near the {model}: {[(d.label, d.world_T_obj[:2, 3]) for d in detections]}"
        assert d.label == model, (d.label, d.scores_by_model)
        assert d.score >= identifier.params.min_score
        assert np.hypot(*(d.world_T_obj[:2, 3] - T[:2, 3])) < 0.01
        order = YAW_ORDER[model]
        assert abs(math.degrees(rv.yaw_error(tf.yaw_of(d.world_T_obj), tf.yaw_of(T), order))) < 5.0
        assert set(d.scores_by_model) == set(LIBRARY)


def test_a_model_left_out_of_the_library_is_unknown(clouds):
    truth, cloud = clouds["apart"]
    detections = idf.Identifier(("milk", "bottle")).identify(cloud)
    can = [d for d in detections if np.hypot(*(d.world_T_obj[:2, 3] - truth[2][1][:2, 3])) < 0.06]
    assert can and all(d.label == idf.UNKNOWN for d in can), [(d.label, d.scores_by_model) for d in can]
    assert can[0].score < idf.IdentifyParams().min_score
    labels = sorted(d.label for d in detections)
    assert labels == sorted(["milk", "bottle", idf.UNKNOWN]), labels


def test_the_milk_alone_is_unknown_without_it_in_the_library(clouds):
    truth, cloud = clouds["touching"]
    detections = idf.Identifier(("bottle", "coffecan")).identify(cloud)
    assert "milk" not in {d.label for d in detections}
    near_milk = match(detections, truth[:1], tolerance_m=0.05)[0]
    assert near_milk is not None and near_milk.label == idf.UNKNOWN, [(d.label, d.score) for d in detections]


def test_touching_objects_form_one_cluster_but_two_detections(clouds, identifier):
    truth, cloud = clouds["touching"]
    seg = identifier.segment(cloud)
    assert len(seg.clusters) == 1  # the Euclidean clustering alone cannot split them
    assert sorted(d.label for d in identifier.identify(cloud)) == ["bottle", "milk"]


def test_an_empty_pad_gives_no_detection(identifier):
    world = rovi_models.load_world()
    sim = simulator.Simulator({"obstacles": True, "objects": False}, None, None, world=world)
    try:
        cloud = sensors.SensorSuite(sim.client_id, sensors.SensorRigConfig.from_world(world)).kinect_cloud_world()
    finally:
        sim.close()
    assert identifier.identify(cloud) == []


def test_min_score_is_a_ranged_parameter():
    with pytest.raises(ValueError, match="min_score"):
        idf.IdentifyParams(min_score=1.5).validate()
    with pytest.raises(ValueError, match="library"):
        idf.Identifier(())
    with pytest.raises(rv.UnknownModelError):
        idf.Identifier(("milk", "no_such_model"))
