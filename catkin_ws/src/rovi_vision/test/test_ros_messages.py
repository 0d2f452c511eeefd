"""rovi_vision.ros_messages without a master: an estimate survives the EstimatePose response both ways (what the
node writes is what RemoteEstimator reads), not-found results keep their status, and clouds convert losslessly."""
import math

import numpy as np
import pytest

pytest.importorskip("rovi_msgs.srv")
import genpy  # noqa: E402

from ros_utils import transforms as tf  # noqa: E402
from ros_utils.sim_client import cloud_to_array  # noqa: E402
from rovi_vision import estimators  # noqa: E402
from rovi_vision.ros_messages import cloud_msg, error_response, from_response, to_response  # noqa: E402

S = estimators.EstimateStatus


def _result(status, pose):
    return estimators.EstimatorResult("ransac", "milk", status, "" if status == S.found else "too few inliers", pose,
                                      0.93, 0.31, 0.62, rmse_m=0.0012, noise_sigma_m=0.0004, cloud_points=276996)


def test_found_and_not_found_results_round_trip():
    pose = tf.make_transform((0.42, 1.05, 0.75), rpy=(0.0, 0.0, 0.7))
    for result in (_result(S.found, pose), _result(S.low_score, np.full((4, 4), np.nan))):
        res = to_response(result, "world", genpy.Time(12, 5), genpy.Time(11, 7))
        back = from_response(res)
        assert back.status == result.status and back.found == result.found
        for name in ("method", "model_name", "reason", "score", "runtime_s", "cpu_s", "rmse_m", "noise_sigma_m",
                     "cloud_points"):
            assert getattr(back, name) == pytest.approx(getattr(result, name)), name
        if result.found:
            np.testing.assert_allclose(back.world_T_obj, pose, atol=1e-12)
            assert res.estimate.yaw == pytest.approx(0.7) and res.status_message == "found"
        else:
            assert np.isnan(back.world_T_obj).all() and math.isnan(res.estimate.x)
            assert res.status_name == "low_score" and "too few inliers" in res.status_message
        assert res.input_stamp == genpy.Time(11, 7) and res.estimate.header.frame_id == "world"


def test_error_responses_carry_the_code_and_the_known_models():
    res = error_response(1, "unknown model 'teapot'", "teapot", "ransac", "world", genpy.Time(1), ["milk"])
    assert not res.success and res.error == res.UNKNOWN_MODEL and list(res.known_models) == ["milk"]
    assert not res.estimate.found and res.estimate.reason == "unknown model 'teapot'"


def test_clouds_convert_losslessly_in_float32():
    points = np.random.default_rng(0).uniform(-2, 2, (1000, 3)).astype(np.float32).astype(float)
    msg = cloud_msg(points, "world", genpy.Time(3))
    assert (msg.width, msg.height, msg.header.frame_id, msg.is_dense) == (1000, 1, "world", True)
    np.testing.assert_array_equal(cloud_to_array(msg), points)
