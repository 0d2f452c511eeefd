"""rovi_vision.estimators: the status enum, the depth estimator's parameter sets per attempt and seeds, LineMod
parameters, and the bound parameter structs' Python surface (kwargs, copies, dicts, errors)."""
import copy
import math

import numpy as np
import pytest

import rovi_vision as rv
from ros_utils.params import ConfigError
from rovi_vision import _core, estimators
from rovi_vision.depth import synthetic

SOURCE = rv.SyntheticModelSource()


def test_status_enum_is_the_core_enum_plus_not_found():
    for name, value in _core.Status.__members__.items():
        assert estimators.EstimateStatus[name] == int(value)
    assert estimators.EstimateStatus.found == 0
    assert all(s < 0 for s in estimators.EstimateStatus if s is not estimators.EstimateStatus.found)
    assert estimators.EstimateStatus.not_found.name == "not_found"


def test_depth_estimator_finds_the_milk_with_status_and_timings(scene, milk_truth):
    depth = estimators.DepthEstimator(model_source=SOURCE)
    result = depth.estimate(scene("milk"), "milk", seed=0)
    assert result.found and result.status is estimators.EstimateStatus.found and result.reason == ""
    assert math.hypot(result.world_T_obj[0, 3] - milk_truth["x_m"], result.world_T_obj[1, 3] - milk_truth["y_m"]) \
        < 1e-3
    assert result.score > 0.9 and result.runtime_s > 0 and result.cpu_s > 0 and result.method == "ransac"
    empty = depth.estimate(scene("table"), "milk", seed=0)
    assert not empty.found and empty.status < 0 and empty.reason and np.isnan(empty.world_T_obj).all()


def test_parameter_set_per_attempt_and_seed():
    depth = estimators.DepthEstimator.from_overrides({"voxel_m": 0.007}, [{"voxel_m": 0.008}], "vision",
                                                     model_source=SOURCE)
    assert [p.voxel_m for p in depth.params] == [0.007, 0.008]
    assert depth.estimator(0).params.voxel_m == 0.007
    assert depth.estimator(1).params.voxel_m == depth.estimator(5).params.voxel_m == 0.008
    seeded = depth.estimator(0, seed=11)
    assert seeded.params.ransac.seed == 11 and depth.params[0].ransac.seed == 0  # the set itself is unchanged
    assert depth.estimator(0, seed=11) is seeded
    with pytest.raises(ConfigError, match=r"vision\[1\]/ransac: unknown key"):
        estimators.DepthEstimator.from_overrides({}, [{"ransac": {"iterations": 3}}], "vision")


def test_the_sensor_position_per_call(scene, milk_truth):
    """viewpoint_world_m (the node: the cloud frame's origin) sets features.viewpoint_xyz_m of a separate estimator."""
    depth = estimators.DepthEstimator(model_source=SOURCE)
    kinect = tuple(synthetic.kinect_world_T_optical()[:3, 3])
    result = depth.estimate(scene("milk"), "milk", viewpoint_world_m=kinect)
    assert result.found
    assert math.hypot(result.world_T_obj[0, 3] - milk_truth["x_m"], result.world_T_obj[1, 3] - milk_truth["y_m"]) < 1e-3
    chosen = depth.estimator(0, None, kinect)
    assert chosen is not depth.estimator() and chosen is depth.estimator(0, None, np.array(kinect) + 1e-5)
    assert chosen.params.features.viewpoint_xyz_m == pytest.approx(kinect, abs=5e-4)
    assert list(depth.estimator().params.features.viewpoint_xyz_m) == [0.4, 1.96, 1.28]  # the default
    with pytest.raises(ValueError, match="viewpoint_world_m"):
        depth.estimator(0, None, (0.4, math.nan, 1.28))


def test_bound_params_python_surface():
    params = rv.DepthPoseParams(voxel_m=0.008, num_threads=1)
    assert (params.voxel_m, params.num_threads, params.symmetry_order) == (0.008, 1, None)
    with pytest.raises(AttributeError):
        rv.DepthPoseParams(no_such_field=1)
    other = rv.replace_params(params, ransac=rv.replace_params(params.ransac, seed=4))
    assert other.ransac.seed == 4 and params.ransac.seed == 0 and other.voxel_m == 0.008
    deep = copy.deepcopy(params)
    deep.icp.max_iterations = 3
    assert params.icp.max_iterations == 8
    as_dict = rv.params_to_dict(params)
    assert as_dict["ransac"]["edge_ratio_range"] == [0.7, 1.3] and as_dict["symmetry_order"] is None
    assert rv.params_to_dict(rv.params_from_dict(rv.DepthPoseParams, as_dict)) == as_dict
    assert "voxels" in rv.RansacParams.inlier_voxels.__doc__
    params.ransac.confidence = 1.5
    with pytest.raises(ValueError, match=r"ransac: confidence must be in \(0, 1\)"):
        params.validate()


@pytest.mark.parametrize("mapping, message", [
    ({"voxel_m": 0}, "voxel_m must be > 0, got 0.0"),
    ({"num_threads": 300}, r"num_threads must be in \[1, 256\], got 300"),
    ({"symmetry_order": -1}, "symmetry_order must be None or >= 0"),
    ({"features": {"descriptor": "shot"}}, r"features: descriptor must be one of \['fpfh', 'spin_image'\], got 'shot'"),
    ({"icp": {"leaf_voxels": -1.0}}, "icp: leaf_voxels must be >= 0, got -1.0"),
    ({"preprocess": {"order": ["crop_box", "crop_box"]}}, "preprocess: a stage appears twice"),
    ({"preprocess": {"crop_box": {"min_xyz_m": [1.0, 0.0, 0.0]}}}, "crop_box: min_xyz_m .* must be below max_xyz_m"),
    ({"upright": {"refine_candidates": 0}}, "upright: refine_candidates must be an integer >= 1, got 0"),
    ({"acceptance": {"min_fitness": 2.0}}, r"acceptance: min_fitness must be in \[0, 1\]"),
    ({"ransac": {"seed": -1}}, "seed"),
    ({"ransac": {"up_axis": [0.0, 0.0, 0.0]}}, "ransac: up_axis must be a finite non-zero 3-vector"),
])
def test_validation_messages_name_section_field_and_value(mapping, message):
    with pytest.raises(ConfigError, match=message):
        rv.params_from_dict(rv.DepthPoseParams, mapping, "cfg")


def test_linemod_params_and_unknown_methods():
    with pytest.raises(ValueError, match="templates"):
        estimators.LinemodParams(templates="somewhere").validate()
    with pytest.raises(ConfigError, match="unknown key"):
        estimators.LinemodEstimator.from_overrides({"pyramid": [4]})
    with pytest.raises(ConfigError, match="methods are"):
        estimators.make_estimator("sift")
    assert isinstance(estimators.make_estimator("ransac"), estimators.DepthEstimator)
