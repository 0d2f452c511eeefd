"""LineMod identification of several objects in one top-camera image of bullet_sim (coarse template grids generated
in a temp dir): the milk and the bottle each get their label; a model left out of the library is "unknown"."""
import math

import numpy as np
import pytest

from ros_utils import transforms as tf
from rovi_vision import estimators
from rovi_vision.rgb import identify as rid

rovi_models = pytest.importorskip("rovi_models")
sensors = pytest.importorskip("bullet_sim.sensors")
simulator = pytest.importorskip("bullet_sim.simulator")

# 2 x 2 x 4 = 16 templates per model: the objects stand on grid poses
GRID = dict(x_m=(0.30, 0.50, 0.20), y_m=(1.00, 1.08, 0.08), yaw_rad=(0.0, 3.0 * math.pi / 4.0, math.pi / 4.0))
SCENE = [("milk", 0.30, 1.00, math.pi / 4.0), ("bottle", 0.50, 1.08, 0.0)]


@pytest.fixture(scope="module")
def images(tmp_path_factory):
    world = rovi_models.load_world()
    sim = simulator.Simulator({"obstacles": True, "objects": False}, None, None, world=world)
    suite = sensors.SensorSuite(sim.client_id, sensors.SensorRigConfig.from_world(world))
    try:
        background = np.ascontiguousarray(np.asarray(suite.camera_rgb())[..., 2::-1])
        for i, (model, x, y, yaw) in enumerate(SCENE):
            sim.spawn_model(f"o{i}", model, tf.make_transform((x, y, 0.75), rpy=(0.0, 0.0, yaw)), static=True)
        scene = np.ascontiguousarray(np.asarray(suite.camera_rgb())[..., 2::-1])
    finally:
        sim.close()
    folder = tmp_path_factory.mktemp("templates")
    params = estimators.LinemodParams(template_folder=str(folder / "{model}"), full_circle=False, grid=GRID)
    return estimators.LinemodEstimator(params), background, scene


def nearest(detections, x, y):
    return min(detections, key=lambda d: math.hypot(d.world_T_obj[0, 3] - x, d.world_T_obj[1, 3] - y))


def test_every_object_gets_its_label(images):
    estimator, background, scene = images
    detections = rid.MultiLinemod(estimator, ("milk", "bottle"), background_bgr=background).identify(scene)
    assert sorted(d.label for d in detections) == ["bottle", "milk"], [(d.label, d.score) for d in detections]
    for model, x, y, _ in SCENE:
        d = nearest(detections, x, y)
        assert d.label == model and math.hypot(d.world_T_obj[0, 3] - x, d.world_T_obj[1, 3] - y) < 0.02
        assert set(d.scores_by_model) == {"milk", "bottle"}


def test_a_model_left_out_is_unknown(images):
    estimator, background, scene = images
    detections = rid.MultiLinemod(estimator, ("milk",), background_bgr=background).identify(scene)
    labels = sorted(d.label for d in detections)
    assert labels == ["milk", rid.UNKNOWN], [(d.label, d.score, d.world_T_obj[:2, 3]) for d in detections]
    assert nearest(detections, *SCENE[1][1:3]).label == rid.UNKNOWN


def test_the_empty_scene_has_no_detection(images):
    estimator, background, _ = images
    assert rid.MultiLinemod(estimator, ("milk", "bottle"), background_bgr=background).identify(background) == []


def test_bad_parameters():
    with pytest.raises(Exception, match="min_score"):
        rid.MultiLinemodParams(min_score=2.0).validate()
