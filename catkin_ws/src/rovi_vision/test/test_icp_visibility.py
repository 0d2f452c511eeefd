"""The ICP refinement without the noise bias (issue 13): the visibility-culled model and the Gaussian-mixture
(EM) refinement, on synthetic Kinect-like scenes with isotropic noise; its parameters are checked by name."""
import math

import numpy as np
import pytest

import rovi_vision as rv
from rovi_vision.depth import synthetic
from rovi_vision.depth.params import from_dict

SOURCE = rv.SyntheticModelSource()
SIGMA_M = 0.012
OLD = {"icp": {"method": "point_to_plane", "visible_only": False}}   # nearest points on the whole model


def _scenes(along_rays: bool, sigma_m: float = SIGMA_M):
    """16 milk poses on the pick pad with sigma_m of noise on every coordinate, or on depth (along each camera ray)
    as the Kinect's."""
    rng = np.random.default_rng(21)
    camera = synthetic.DepthCamera()
    out = []
    for i in range(16):
        T = synthetic.object_pose(rng.uniform(0.2, 0.6), rng.uniform(1.0, 1.1), rng.uniform(-math.pi, math.pi))
        clean = synthetic.render_depth_scene([synthetic.SceneObject(synthetic.MILK, T)], camera=camera)
        noise = np.random.default_rng(100 + i)
        if along_rays:
            ray = clean - camera.origin_world_m
            ray /= np.linalg.norm(ray, axis=1, keepdims=True)
            out.append((T, (clean + noise.normal(0.0, sigma_m, (len(clean), 1)) * ray).astype(np.float32)))
        else:
            out.append((T, clean + noise.normal(0.0, sigma_m, clean.shape).astype(np.float32)))
    return out


@pytest.fixture(scope="module")
def noisy_scenes():
    return _scenes(along_rays=False)


def _mean_xy_error_mm(scenes, overrides):
    estimator = rv.PoseEstimator(from_dict(rv.DepthPoseParams, overrides), SOURCE)
    errors = []
    for T, cloud in scenes:
        result = estimator.estimate(cloud, "milk")
        assert result.found, result.reason
        errors.append(1000.0 * (result.world_T_obj[:2, 3] - T[:2, 3]))
    return np.mean(errors, axis=0)


def test_the_default_refinement_has_no_noise_bias(noisy_scenes):
    bias = _mean_xy_error_mm(noisy_scenes, {})
    assert math.hypot(*bias) < 3.0, bias


def test_these_scenes_show_the_bias_of_nearest_point_matches(noisy_scenes):
    # The same scenes with the old matching: the estimate moves toward the Kinect (+y), so the test above can fail.
    bias = _mean_xy_error_mm(noisy_scenes, OLD)
    assert bias[1] > 5.0, bias


def _poses(scenes, overrides):
    estimator = rv.PoseEstimator(from_dict(rv.DepthPoseParams, overrides), SOURCE)
    return np.array([estimator.estimate(cloud, "milk").world_T_obj for _, cloud in scenes])


def test_below_the_noise_floor_the_refinement_is_the_whole_model_icp():
    """Without noise the estimator does what the old whole-model ICP did (the same poses, so the same CPU time): the
    culled model and the mixture only act above icp.mixture_min_sigma_voxels. With the floor at 0 the culling acts on
    the same clean scenes and the poses differ, so this test can fail."""
    clean = _scenes(along_rays=False, sigma_m=0.0)[:6]
    iterations = {"max_iterations": rv.DepthPoseParams().icp.max_iterations}
    old = _poses(clean, {"icp": dict(OLD["icp"], **iterations)})
    np.testing.assert_allclose(_poses(clean, {}), old, atol=1e-12)
    culled_at_any_noise = _poses(clean, {"icp": {"mixture_min_sigma_voxels": 0.0}})
    assert np.abs(culled_at_any_noise - old).max() > 1e-6


def test_the_icp_parameters_are_declared_with_ranges():
    params = rv.DepthPoseParams()
    assert (params.icp.method, params.icp.visible_only) == ("gaussian_mixture", True)
    for field, value in (("visible_min_cos", 1.0), ("visible_min_cos", math.nan), ("mixture_min_sigma_voxels", -0.1),
                         ("mixture_max_iterations", 0), ("whole_model_yaw_iterations", -1)):
        bad = rv.DepthPoseParams()
        setattr(bad.icp, field, value)
        with pytest.raises(ValueError, match=f"icp: {field}"):
            bad.validate()
    bad = rv.DepthPoseParams()
    bad.icp.method = "gmm"
    with pytest.raises(ValueError, match="gaussian_mixture"):
        bad.validate()



@pytest.fixture(scope="module")
def depth_noise_scenes():
    return _scenes(along_rays=True)


def _yaw_errors_deg(scenes, overrides, symmetry_order):
    estimator = rv.PoseEstimator(from_dict(rv.DepthPoseParams, overrides), SOURCE)
    errors = []
    for T, cloud in scenes:
        result = estimator.estimate(cloud, "milk")
        assert result.found, result.reason
        yaw = math.atan2(result.world_T_obj[1, 0], result.world_T_obj[0, 0])
        errors.append(abs(math.degrees(rv.yaw_error(yaw, math.atan2(T[1, 0], T[0, 0]), symmetry_order))))
    return np.array(errors)


def test_whole_model_yaw_steps_steady_the_yaw_under_depth_noise(depth_noise_scenes):
    """The pick-and-place pipeline's estimator (config/pick_and_place.yaml: voxel 7 mm, the whole-model steps) at
    12 mm of depth noise: the yaw about the carton's square body (what the grasp needs; measured median 6.6 deg
    without the steps, 1.8 with) improves, and the translation keeps no bias."""
    pipeline = {"voxel_m": 0.007, "acceptance": {"min_fitness": 0.45}}
    whole = {**pipeline, "icp": {"whole_model_yaw_iterations": 10}}
    with_steps = _yaw_errors_deg(depth_noise_scenes, whole, 4)
    without = _yaw_errors_deg(depth_noise_scenes, pipeline, 4)
    assert np.median(with_steps) < 0.5 * np.median(without) and with_steps.max() < without.max()
    assert math.hypot(*_mean_xy_error_mm(depth_noise_scenes, whole)) < 3.0
