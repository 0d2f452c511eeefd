"""The upright prior's yaw search, the cluster crop and the bounded descriptor stage (synthetic scenes)."""
import functools
import math

import numpy as np
import pytest

import rovi_vision as rv
from rovi_vision.depth import synthetic

SOURCE = rv.SyntheticModelSource()


@functools.lru_cache(maxsize=None)
def _face_on(yaw_rad: float) -> np.ndarray:
    # The Kinect looks along -y from y 1.96: at yaw 0 and 90 deg only the +y face and the roof show.
    milk = synthetic.SceneObject(synthetic.MILK, synthetic.object_pose(0.40, 1.05, yaw_rad))
    return synthetic.render_depth_scene([milk])


def _error(result, x_m, y_m, yaw_rad):
    return math.hypot(result.x_m - x_m, result.y_m - y_m), abs(rv.yaw_error(result.yaw_rad, yaw_rad, 2))


@pytest.mark.parametrize("yaw_rad", [0.0, math.pi / 2])
def test_face_on_views_are_found_by_the_yaw_search(yaw_rad):
    cloud = _face_on(yaw_rad)
    result = rv.estimate_pose(cloud, "milk", model_source=SOURCE)
    assert result.found, result.reason
    e_xy, e_yaw = _error(result, 0.40, 1.05, yaw_rad)
    assert e_xy < 2e-3 and e_yaw < math.radians(1.0)
    assert result.clusters == 1 and result.cluster_points > 30


def test_the_yaw_search_alone_needs_no_descriptors(scene, milk_truth):
    params = rv.DepthPoseParams()
    params.upright.ransac_enabled = False
    result = rv.estimate_pose(scene("milk"), "milk", params, SOURCE)
    assert result.found and result.hypothesis == "yaw_search"
    assert "descriptors" not in result.timings_s and result.correspondences == 0
    e_xy, e_yaw = _error(result, **milk_truth)
    assert e_xy < 1e-3 and e_yaw < math.radians(0.5)


def test_ransac_alone_still_registers_an_oblique_view(scene, milk_truth):
    params = rv.DepthPoseParams()
    params.upright.yaw_search_starts = 0
    params.ransac.max_iterations = 30000
    result = rv.estimate_pose(scene("milk"), "milk", params, SOURCE)
    assert result.found and result.hypothesis == "ransac", result.reason
    e_xy, e_yaw = _error(result, **milk_truth)
    assert e_xy < 1e-3 and e_yaw < math.radians(0.5)


def test_descriptors_only_at_keypoints_and_capped_correspondences(scene):
    params = rv.DepthPoseParams()
    params.features.keypoint_leaf_voxels = 0.0
    params.features.max_correspondences = 0
    every = rv.estimate_pose(scene("milk"), "milk", params, SOURCE)
    params.features.keypoint_leaf_voxels = 3.0
    params.features.max_correspondences = 20
    few = rv.estimate_pose(scene("milk"), "milk", params, SOURCE)
    assert every.found and few.found
    assert few.correspondences == 20 < every.correspondences == every.cluster_points


def test_noisy_cloud_is_found(scene, milk_truth):
    rng = np.random.default_rng(3)
    cloud = scene("milk") + rng.normal(0.0, 0.008, scene("milk").shape)
    result = rv.estimate_pose(cloud, "milk", model_source=SOURCE)
    assert result.found, result.reason
    assert _error(result, **milk_truth)[0] < 0.010


@pytest.mark.parametrize("sigma_m", [0.012, 0.020])
def test_noisy_empty_table_gives_no_pose(scene, sigma_m):
    rng = np.random.default_rng(4)
    cloud = scene("table") + rng.normal(0.0, sigma_m, scene("table").shape)
    result = rv.estimate_pose(cloud, "milk", model_source=SOURCE)
    assert not result.found and result.status in ("too_few_points", "no_hypothesis", "low_score")


def test_a_wall_is_not_a_carton():
    # A 30 cm long, 20 cm high slab on the table: its horizontal spread rules it out before registration.
    rng = np.random.default_rng(5)
    table = np.column_stack([rng.uniform(0.0, 0.8, 30000), rng.uniform(0.95, 1.3, 30000), np.full(30000, 0.75)])
    wall = np.column_stack([rng.uniform(0.25, 0.55, 20000), np.full(20000, 1.05), rng.uniform(0.75, 0.95, 20000)])
    result = rv.estimate_pose(np.concatenate([table, wall]), "milk", model_source=SOURCE)
    assert not result.found and result.status == "no_hypothesis"
    assert "plausible size" in result.reason and "spread" in result.reason


@pytest.mark.parametrize("section, field, value", [
    ("upright", "yaw_search_starts", -1), ("upright", "refine_candidates", 0), ("upright", "coarse_max_points", -5),
    ("cluster", "min_points", 0), ("cluster", "tolerance_voxels", 0.0), ("cluster", "max_spread_k", -1.0),
    ("features", "keypoint_leaf_voxels", -1.0), ("features", "max_correspondences", -1), ("noise", "leaf_k", -1.0),
])
def test_new_parameters_are_validated(section, field, value):
    params = rv.DepthPoseParams()
    setattr(getattr(params, section), field, value)
    with pytest.raises(ValueError, match=field):
        params.validate()
