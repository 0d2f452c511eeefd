"""~identify without a master: its request limits (docs/CONTRACTS.md) and the PoseEstimateArray of detections."""
import math

import numpy as np
import pytest

srv = pytest.importorskip("rovi_msgs.srv")
if not hasattr(srv, "IdentifyRequest"):
    pytest.skip("rovi_msgs is built without Identify (rebuild rovi_msgs)", allow_module_level=True)
from ros_utils import transforms as tf  # noqa: E402
from rovi_vision.depth.identify import UNKNOWN, Detection  # noqa: E402
from rovi_vision.ros_identify import MAX_LIBRARY, request_error  # noqa: E402
from rovi_vision.ros_messages import detections_from_msg, detections_msg  # noqa: E402


def _request(**fields):
    req = srv.IdentifyRequest(method="ransac", library=["milk"], timeout_s=0.0)
    for key, value in fields.items():
        setattr(req, key, value)
    return req


@pytest.mark.parametrize("fields", [dict(), dict(library=[]), dict(library=["m"] * MAX_LIBRARY), dict(timeout_s=60.0)])
def test_requests_within_the_limits_pass(fields):
    assert request_error(_request(**fields)) is None


@pytest.mark.parametrize("fields, match", [(dict(library=["m"] * (MAX_LIBRARY + 1)), "library"),
                                           (dict(library=["m" * 65]), "65 characters"), (dict(method="x" * 65), "method"),
                                           (dict(timeout_s=float("nan")), "timeout_s"), (dict(timeout_s=-1.0), "timeout_s")])
def test_requests_beyond_the_limits_say_why(fields, match):
    error = request_error(_request(**fields))
    assert error is not None and match in error and len(error) < 200


def test_detections_become_one_estimate_each_and_unknown_is_not_found():
    milk = Detection("milk", tf.make_transform((0.3, 1.0, 0.75), rpy=(0, 0, 0.4)), 0.97, 300, {"milk": 0.97})
    unknown = Detection(UNKNOWN, tf.make_transform((0.5, 1.1, 0.75)), 0.41, 120, {"milk": 0.41})
    msg = detections_msg([milk, unknown], "ransac", "world", stamp=None, runtime_s=1.5)
    assert [e.model_name for e in msg.estimates] == ["milk", UNKNOWN]
    a, b = msg.estimates
    assert a.found and not b.found and "milk" in b.reason
    assert a.yaw == pytest.approx(0.4) and math.isnan(b.yaw) and (b.x, b.y) == pytest.approx((0.5, 1.1))
    assert a.fitness == pytest.approx(0.97) and a.runtime_s == 1.5 and msg.header.frame_id == "world"
    back = detections_from_msg(msg)
    np.testing.assert_allclose(back[0][1], milk.world_T_obj, atol=1e-9)
