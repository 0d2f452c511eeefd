"""pipeline/perception.py: a thin adapter over rovi_vision.estimators; Estimate carries the estimator's status."""
import numpy as np
import pytest

from rovi_system.pipeline import perception
from rovi_vision.estimators import DepthEstimator, EstimateStatus


class _Workcell:
    def __init__(self, world_T_obj=None, cloud=None):
        self.world_T_obj, self.cloud = world_T_obj, cloud

    def ground_truth(self, name):
        return self.world_T_obj

    def kinect_cloud_world(self):
        return self.cloud


def test_ground_truth_estimates_carry_a_status():
    found = perception.GroundTruthEstimator().estimate(_Workcell(np.eye(4)), "milk", seed=0)
    assert found.found and found.status is EstimateStatus.found
    missing = perception.GroundTruthEstimator().estimate(_Workcell(None), "milk", seed=0)
    assert not missing.found and missing.status is EstimateStatus.not_found and missing.reason


def test_ransac_adapter_uses_the_estimator_module_with_a_set_per_attempt():
    estimator = perception.make_estimator("ransac", {"voxel_m": 0.007}, [{"voxel_m": 0.008}])
    assert isinstance(estimator.depth, DepthEstimator)
    assert [p.voxel_m for p in estimator.depth.params] == [0.007, 0.008]
    empty = np.full((100, 3), np.nan, np.float32)
    result = estimator.estimate(_Workcell(cloud=empty), "milk", seed=3, attempt=1)
    assert estimator.last_cloud is empty and result.cloud_points == 100
    assert not result.found and result.status is EstimateStatus.no_finite_points and result.method == "ransac"
    assert np.isnan(result.world_T_obj).all() and np.isnan(result.yaw_rad)
    with pytest.raises(ValueError, match="unknown estimator"):
        perception.make_estimator("sift")
