"""The whole depth pipeline on synthetic Kinect-like scenes (table, milk carton, clutter)."""
import math

import numpy as np
import pytest

import rovi_vision as rv
from rovi_vision import _core
from rovi_vision.depth import synthetic

SOURCE = rv.SyntheticModelSource()


def _check_pose(result, x_m, y_m, yaw_rad, tol_m=1e-3, tol_rad=math.radians(0.5)):
    assert result.found, result.reason
    assert math.hypot(result.x_m - x_m, result.y_m - y_m) < tol_m
    assert abs(rv.yaw_error(result.yaw_rad, yaw_rad, 2)) < tol_rad
    assert result.tilt_rad < tol_rad
    R = result.world_T_obj[:3, :3]
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-9)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-9)
    assert -math.pi / 2 <= result.yaw_rad < math.pi / 2


@pytest.mark.parametrize("kind", ["milk", "milk_clutter"])
def test_recovers_the_pose_in_a_partial_view(scene, milk_truth, kind):
    result = rv.estimate_pose(scene(kind), "milk", model_source=SOURCE)
    _check_pose(result, **milk_truth)
    assert result.world_T_obj[2, 3] == pytest.approx(synthetic.PAD_TOP_Z_M, abs=1e-3)
    assert result.fitness > 0.9 and result.icp_converged
    assert {"crop_box", "voxel_grid", "outlier_removal", "plane_removal", "ransac", "icp", "total"} <= set(
        result.timings_s)


def test_recovers_a_synthetically_transformed_model_cloud():
    # The model's own cloud, moved and cut to the half that faces the Kinect, plus table and clutter.
    rng = np.random.default_rng(7)
    model = SOURCE.model_cloud("milk")
    x, y, yaw = 0.33, 1.08, -1.2 + math.pi  # yaw outside the canonical range on purpose
    T = synthetic.object_pose(x, y, yaw)
    world = model @ T[:3, :3].T + T[:3, 3]
    viewpoint = synthetic.kinect_world_T_optical()[:3, 3]
    centre = T[:3, 3] + T[:3, :3] @ np.array([0, 0, 0.1])
    visible = ((world - centre) * (viewpoint - world)).sum(1) > 0  # convex: the half facing the sensor
    visible &= world[:, 2] > synthetic.PAD_TOP_Z_M + 0.002  # the bottom is on the table
    table = np.column_stack([rng.uniform(0, 0.8, 20000), rng.uniform(0.9018, 1.2, 20000),
                             np.full(20000, synthetic.PAD_TOP_Z_M)])
    clutter_T = synthetic.object_pose(0.62, 1.02, 0.3)
    clutter = synthetic.Cylinder(0.03, 0.12).sample_surface(seed=1) @ clutter_T[:3, :3].T + clutter_T[:3, 3]
    cloud = np.concatenate([world[visible], table, clutter])
    params = rv.DepthPoseParams()
    params.acceptance.min_fitness = 0.7  # this crude half-cut leaves some sensor-facing points out
    result = rv.estimate_pose(cloud, "milk", params, SOURCE)
    _check_pose(result, x, y, yaw)


def test_same_seed_same_result_and_thread_count_does_not_matter(scene):
    cloud = scene("milk_clutter")
    results = [rv.estimate_pose(cloud, "milk", rv.DepthPoseParams(num_threads=n), SOURCE) for n in (2, 2, 1)]
    for r in results[1:]:
        np.testing.assert_array_equal(r.world_T_obj, results[0].world_T_obj)
        assert r.ransac_iterations == results[0].ransac_iterations


def test_spin_images_work_too(scene, milk_truth):
    params = rv.DepthPoseParams()
    params.features.descriptor = "spin_image"
    params.features.feature_radius_voxels = 2.5  # the report's 0.025 m
    _check_pose(rv.estimate_pose(scene("milk"), "milk", params, SOURCE), **milk_truth)


def test_point_to_point_icp_refines_less_tightly(scene, milk_truth):
    params = rv.DepthPoseParams()
    params.icp.method = "point_to_point"
    _check_pose(rv.estimate_pose(scene("milk"), "milk", params, SOURCE), **milk_truth, tol_m=2e-3,
                tol_rad=math.radians(3.0))


def test_empty_cloud_is_not_found():
    result = rv.estimate_pose(np.zeros((0, 3)), "milk", model_source=SOURCE)
    assert not result.found and result.status == "empty_input" and "empty" in result.reason
    assert np.all(np.isnan(result.world_T_obj)) and math.isnan(result.x_m)


def test_all_nan_cloud_is_not_found():
    result = rv.estimate_pose(np.full((480, 640, 3), np.nan, np.float32), "milk", model_source=SOURCE)
    assert not result.found and result.status == "no_finite_points" and "NaN" in result.reason


def test_nothing_in_the_crop_box_is_not_found():
    cloud = np.random.default_rng(0).uniform(-1.0, -0.5, (1000, 3))
    result = rv.estimate_pose(cloud, "milk", model_source=SOURCE)
    assert not result.found and result.status == "empty_crop" and "crop box" in result.reason


def test_table_only_is_not_found(scene):
    result = rv.estimate_pose(scene("table"), "milk", model_source=SOURCE)
    assert not result.found and result.status == "too_few_points"


def test_another_object_is_not_found(scene):
    result = rv.estimate_pose(scene("bottle"), "milk", model_source=SOURCE)
    assert not result.found and result.status == "low_score", (result.fitness, result.inlier_rmse_m)
    assert "score too low" in result.reason
    assert np.all(np.isnan(result.world_T_obj)) and np.all(np.isfinite(result.candidate_world_T_obj))


def test_nan_points_are_ignored(scene, milk_truth):
    cloud = np.array(scene("milk"))
    cloud[::3] = np.nan
    _check_pose(rv.estimate_pose(cloud, "milk", model_source=SOURCE), **milk_truth)


def test_unknown_model_lists_the_known_ones(scene):
    with pytest.raises(rv.UnknownModelError, match="known models: bottle, milk"):
        rv.estimate_pose(scene("milk"), "teapot", model_source=SOURCE)


@pytest.mark.parametrize("cloud", [np.zeros((10, 2)), np.zeros(3), np.array([["a", "b", "c"]])])
def test_bad_cloud_shape_raises(cloud):
    with pytest.raises(ValueError, match="cloud_xyz_world"):
        rv.estimate_pose(cloud, "milk", model_source=SOURCE)


def test_preprocessing_stages_switch_and_reorder(scene):
    cloud = scene("milk")
    params = rv.DepthPoseParams()
    out_all, timings = rv.preprocess(cloud, params)
    assert list(timings) == ["crop_box", "voxel_grid", "plane_removal", "outlier_removal"]
    assert out_all[:, 2].min() > synthetic.PAD_TOP_Z_M + 0.5 * params.voxel_m  # the table is gone
    params.preprocess.plane_removal.enabled = False
    out_no_plane, timings = rv.preprocess(cloud, params)
    assert "plane_removal" not in timings and len(out_no_plane) > 3 * len(out_all)
    params.preprocess.order = ("crop_box",)
    out_crop, _ = rv.preprocess(cloud, params)
    lo, hi = np.array(params.preprocess.crop_box.min_xyz_m), np.array(params.preprocess.crop_box.max_xyz_m)
    assert np.all((out_crop >= lo) & (out_crop <= hi)) and len(out_crop) > len(out_no_plane)


def test_plane_removal_finds_the_table_plane():
    rng = np.random.default_rng(1)
    table = np.column_stack([rng.uniform(0, 0.8, 3000), rng.uniform(0.9, 1.2, 3000), np.full(3000, 0.75)])
    box = rng.uniform([0.3, 1.0, 0.78], [0.35, 1.05, 0.9], (300, 3))
    kept, plane = _core.remove_plane(np.concatenate([table, box]).astype(np.float32), _core.PlaneParams())
    np.testing.assert_allclose(plane, [0, 0, 1, -0.75], atol=1e-4)
    assert len(kept) == 300


def test_invalid_parameters_raise_value_error():
    params = rv.DepthPoseParams(voxel_m=-0.01)
    with pytest.raises(ValueError, match="voxel_m"):
        rv.PoseEstimator(params, SOURCE)
    params = rv.DepthPoseParams()
    params.preprocess.order = ("crop_box", "blur")
    with pytest.raises(ValueError, match="unknown stage"):
        rv.PoseEstimator(params, SOURCE)
    params = rv.DepthPoseParams()
    params.ransac.edge_ratio_range = (1.2, 1.3)
    with pytest.raises(ValueError, match="edge_ratio_range"):
        rv.PoseEstimator(params, SOURCE)


def test_params_load_from_a_mapping_with_unknown_keys_rejected():
    from ros_utils.params import ConfigError
    params = rv.params_from_dict(rv.DepthPoseParams, {"voxel_m": 0.008, "ransac": {"seed": 3}})
    assert params.voxel_m == 0.008 and params.ransac.seed == 3
    assert params.to_core().ransac.inlier_distance_m == pytest.approx(0.008)
    with pytest.raises(ConfigError, match="unknown key"):
        rv.params_from_dict(rv.DepthPoseParams, {"ransac": {"iterations": 5}})


def test_model_source_errors_are_clear():
    class Broken:
        def list_models(self):
            return ["milk"]

        def model_cloud(self, name):
            return np.zeros((5, 2))

    with pytest.raises(rv.ModelSourceError, match="shape"):
        rv.PoseEstimator(model_source=Broken()).prepare("milk")
