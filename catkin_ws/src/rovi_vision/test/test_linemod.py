"""LineMod template matching on rendered top-camera images (coarse template grid generated in a temp dir)."""
import dataclasses
import math

import numpy as np
import pytest

from ros_utils import transforms as tf
from rovi_vision import rgb

# 2 x 2 x 8 = 32 templates: enough to test the pipeline in seconds
COARSE_GRID = dict(x_m=(0.35, 0.45, 0.10), y_m=(1.02, 1.08, 0.06), yaw_rad=(0.0, 7.0 * math.pi / 4.0, math.pi / 4.0))


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    obj = rgb.milk_model()
    camera = rgb.top_camera()
    scene = rgb.PybulletWorkcellCamera(camera, obj)
    grid = rgb.GridParams(**COARSE_GRID)
    folder = tmp_path_factory.mktemp("linemod") / "templates"
    key = rgb.cache_key("online", grid, camera, obj)
    templates = rgb.cached_templates(folder, key, lambda: rgb.generate_online(scene, obj, grid))
    model = rgb.LinemodTrainer(rgb.TrainerParams(t_pyramid=(4, 2))).train(templates)
    params = rgb.DetectorParams()
    params.refine.max_yaw_change_rad = math.radians(25.0)  # half the coarse yaw step, plus a margin
    detector = rgb.LinemodDetector(model, params)
    yield dict(obj=obj, camera=camera, scene=scene, grid=grid, folder=folder, key=key, templates=templates,
               model=model, detector=detector)
    scene.close()


def render(setup, x, y, yaw, sigma=0.0, seed=0):
    scene = setup["scene"]
    scene.set_object_pose(None if x is None else tf.make_transform((x, y, 0.75), rpy=(0.0, 0.0, yaw)))
    return rgb.add_gaussian_noise(scene.capture_bgr(), sigma, seed)


def test_templates_cover_the_grid(setup):
    templates = setup["templates"]
    assert len(templates) == 32 == len(setup["model"])
    assert templates.info["skipped"] == 0
    np.testing.assert_allclose(templates.world_T_obj, setup["grid"].poses())
    for crop, mask in zip(templates.crops_bgr, templates.masks):
        assert 0.3 * mask.size < np.count_nonzero(mask) < mask.size  # the object, cut out with a margin


@pytest.mark.parametrize("index", [5, 19, 30])
def test_linemod_finds_the_right_template(setup, index):
    T = setup["templates"].world_T_obj[index]
    image = render(setup, T[0, 3], T[1, 3], tf.yaw_of(T))
    detections, diag = setup["detector"].detect(image)
    assert detections, diag["reason"]
    best = detections[0]
    # the exact template scores (near) 100 %; a neighbour of the same yaw 6-10 cm away sees the same view and
    # may tie with it, so the best must show the same yaw and imply the same pose (checked below)
    assert index in [d.template_index for d in detections[:3]]
    assert best.similarity > 90.0
    best_T = setup["templates"].world_T_obj[best.template_index]
    assert abs(float(setup["obj"].reduce_yaw(tf.yaw_of(best_T) - tf.yaw_of(T)))) < 1e-6
    # the pose the match implies is the template's (the image shows exactly that view)
    assert np.linalg.norm(best.world_T_obj[:2, 3] - T[:2, 3]) < 0.004
    # raw LineMod (no post-processing) may prefer a neighbouring template of the same yaw (the view barely
    # changes over 10 cm), but shifted by the pixel offset it implies the same pose
    detector, model = setup["detector"], setup["model"]
    tid, _, u, v = detector.match(image)[0]
    raw_index = int(model.template_index[tid])
    raw_pose = detector.hypothesis_pose(raw_index, u - model.top_left_px[tid, 0], v - model.top_left_px[tid, 1])
    assert np.linalg.norm(raw_pose[:2, 3] - T[:2, 3]) < 0.006
    assert abs(float(setup["obj"].reduce_yaw(tf.yaw_of(raw_pose) - tf.yaw_of(T)))) < 1e-6


def test_off_grid_pose_within_30_mm_and_10_deg(setup):
    x, y, yaw = 0.413, 1.061, math.radians(37.0) + math.pi  # between templates, on the far half-turn
    estimate = setup["detector"].estimate_pose(render(setup, x, y, yaw))
    assert estimate.found, estimate.reason
    assert math.hypot(estimate.x_m - x, estimate.y_m - y) < 0.030
    yaw_error = float(setup["obj"].reduce_yaw(estimate.yaw_rad - yaw))
    assert abs(yaw_error) < math.radians(10.0)
    assert -math.pi / 2 <= estimate.yaw_rad < math.pi / 2  # reduced by the 180 deg symmetry
    R = estimate.world_T_obj[:3, :3]
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-9)
    assert np.linalg.det(R) == pytest.approx(1.0)
    assert estimate.world_T_obj[0, 3] == estimate.x_m and estimate.frame_id == "world"
    assert estimate.iou > 0.8 and 0.0 < estimate.score <= 1.0 and estimate.runtime_s > 0.0


def test_off_grid_pose_with_image_noise(setup):
    x, y, yaw = 0.382, 1.035, math.radians(-8.0)
    estimate = setup["detector"].estimate_pose(render(setup, x, y, yaw, sigma=90.0, seed=3))
    assert estimate.found, estimate.reason
    assert math.hypot(estimate.x_m - x, estimate.y_m - y) < 0.030


def test_empty_scene_is_not_found_with_a_reason(setup):
    estimate = setup["detector"].estimate_pose(render(setup, None, None, None, sigma=90.0, seed=1))
    assert not estimate.found
    assert "no object" in estimate.reason
    assert math.isnan(estimate.x_m) and estimate.template_index == -1


def test_object_outside_the_pick_area_is_not_found(setup):
    # the object on the table away from the pick pad: outside the search window
    estimate = setup["detector"].estimate_pose(render(setup, 0.40, 0.70, 0.3))
    assert not estimate.found and estimate.reason


def test_cache_is_reused_when_the_params_match(setup):
    calls = []

    def generate():
        calls.append(1)
        return setup["templates"]

    again = rgb.cached_templates(setup["folder"], setup["key"], generate)
    assert not calls and again.info["cache_hit"]
    assert len(again) == len(setup["templates"])
    np.testing.assert_allclose(again.world_T_obj, setup["templates"].world_T_obj)
    np.testing.assert_array_equal(again.crops_bgr[7], setup["templates"].crops_bgr[7])
    np.testing.assert_array_equal(again.background_bgr, setup["templates"].background_bgr)
    # other params: a different hash, so the generator runs and the folder is rewritten
    other = dataclasses.replace(setup["grid"], margin_px=5)
    key = rgb.cache_key("online", other, setup["camera"], setup["obj"])
    rgb.cached_templates(setup["folder"].parent / "other", key, generate)
    assert calls == [1]
    with pytest.raises(rgb.TemplateCacheError):
        rgb.load_template_set(setup["folder"], expected_hash=rgb.templates.params_hash(key))


def test_offline_views_warp_into_the_top_camera(setup):
    obj, camera = setup["obj"], setup["camera"]
    views = rgb.ViewSphereParams(elevation_rad=(math.radians(80.0), math.radians(90.0), math.radians(10.0)),
                                 azimuth_step_rad=math.pi / 2, inplane_rad=(0.0, math.pi / 2, math.pi / 2),
                                 region_x_m=(0.2, 0.6), region_y_m=(0.95, 1.15))
    with rgb.PybulletObjectRenderer(obj) as renderer:
        templates = rgb.generate_offline(renderer, camera, obj, views)
    assert len(templates) >= 4
    for T in templates.world_T_obj:  # upright, on the table, in the region
        assert T[2, 2] == pytest.approx(1.0) and T[2, 3] == pytest.approx(0.75)
        assert 0.2 <= T[0, 3] <= 0.6 and 0.95 <= T[1, 3] <= 1.15
    # each warped mask is the object's silhouette at the pose it implies for the top camera
    for crop_mask, origin, T in zip(templates.masks, templates.origins_px, templates.world_T_obj):
        full = np.zeros((camera.height_px, camera.width_px), np.uint8)
        h, w = crop_mask.shape
        full[origin[1]:origin[1] + h, origin[0]:origin[0] + w] = crop_mask
        scorer = rgb.silhouette.SilhouetteScorer(camera, obj, full, (0, 0, camera.width_px, camera.height_px))
        assert scorer.iou(T) > 0.9
    # and an online render of the pose an offline template implies matches that template
    model = rgb.LinemodTrainer(rgb.TrainerParams(t_pyramid=(4, 2))).train(templates)
    detector = rgb.LinemodDetector(model, background_bgr=setup["templates"].background_bgr)
    T = templates.world_T_obj[0]
    estimate = detector.estimate_pose(render(setup, T[0, 3], T[1, 3], tf.yaw_of(T)))
    assert estimate.found, estimate.reason
    assert math.hypot(estimate.x_m - T[0, 3], estimate.y_m - T[1, 3]) < 0.005


def test_symmetry_reduction():
    obj = rgb.milk_model()
    assert obj.yaw_period_rad == pytest.approx(math.pi)
    np.testing.assert_allclose(obj.reduce_yaw([0.1, 0.1 + math.pi, -0.1 - math.pi, math.pi / 2]),
                               [0.1, 0.1, -0.1, -math.pi / 2], atol=1e-12)


def test_window_multiples():
    assert rgb.TrainerParams(t_pyramid=(4, 2)).window_multiples_px() == (64, 4)
    assert rgb.TrainerParams(t_pyramid=(8, 4, 2, 1)).window_multiples_px() == (128, 8)


@pytest.mark.parametrize("make", [
    lambda: rgb.TrainerParams(t_pyramid=()).validate(),
    lambda: rgb.TrainerParams(t_pyramid=(0, 2)).validate(),
    lambda: rgb.TrainerParams(t_pyramid=(8, 4, 2, 1), num_features=8).validate(),
    lambda: rgb.TrainerParams(weak_threshold=60.0, strong_threshold=50.0).validate(),
    lambda: rgb.DetectorParams(match_threshold=0.0).validate(),
    lambda: rgb.DetectorParams(top_k=0).validate(),
    lambda: rgb.DetectorParams(roi_px=(100, 0, 50, 10)).validate(),
    lambda: rgb.DetectorParams(min_iou=1.5).validate(),
    lambda: rgb.GridParams(x_m=(0.1, 0.2, 0.0)).validate(),
    lambda: rgb.GridParams(y_m=(1.1, 1.0, 0.025)).validate(),
    lambda: rgb.ViewSphereParams(elevation_rad=(0.5, 2.0, 0.1)).validate(),
    lambda: rgb.ViewSphereParams(radius_m=(-1.0,)).validate(),
    lambda: rgb.ForegroundParams(diff_threshold=0.0).validate(),
    lambda: rgb.RefineParams(step_xy_m=0.0).validate(),
    lambda: rgb.add_gaussian_noise(np.zeros((4, 4, 3), np.uint8), -1.0, 0),
    lambda: rgb.object_model("teapot"),
    lambda: rgb.PinholeCamera.from_hfov(640, 480, 4.0, np.eye(4)),
])
def test_bad_parameters_raise_value_error(make):
    with pytest.raises(ValueError):
        make()


def test_unknown_object_lists_the_known_ones():
    with pytest.raises(ValueError, match="milk"):
        rgb.object_model("teapot")


def test_bad_image_raises_value_error(setup):
    with pytest.raises(ValueError, match="uint8"):
        setup["detector"].estimate_pose(np.zeros((240, 320, 3), np.uint8))
    with pytest.raises(ValueError):
        setup["detector"].estimate_pose(np.zeros((480, 640, 3), np.float32))


def test_report_pyramid_also_trains_and_matches(setup):
    model = rgb.LinemodTrainer(rgb.TrainerParams(t_pyramid=(8, 4, 2, 1), num_features=32)).train(setup["templates"])
    assert len(model) > 0.5 * len(setup["templates"])  # some views have too few features at 1/8 scale
    detector = rgb.LinemodDetector(model)
    T = setup["templates"].world_T_obj[12]
    estimate = detector.estimate_pose(render(setup, T[0, 3] + 0.004, T[1, 3] - 0.003, tf.yaw_of(T)))
    assert estimate.found, estimate.reason
    assert math.hypot(estimate.x_m - T[0, 3] - 0.004, estimate.y_m - T[1, 3] + 0.003) < 0.01
