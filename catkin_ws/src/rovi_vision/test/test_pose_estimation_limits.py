"""ros_pose_estimation.request_error without a master: the estimator node's request limits (docs/CONTRACTS.md)."""
import pytest

srv = pytest.importorskip("rovi_msgs.srv")
from rovi_vision.ros_pose_estimation import MAX_INPUT_TIMEOUT_S, MAX_NAME_CHARS, request_error  # noqa: E402


def _request(**fields):
    req = srv.EstimatePoseRequest(model_name="milk", method="ransac", seed=-1, attempt=0, timeout_s=0.0)
    for key, value in fields.items():
        setattr(req, key, value)
    return req


@pytest.mark.parametrize("fields", [dict(), dict(timeout_s=MAX_INPUT_TIMEOUT_S), dict(attempt=7), dict(seed=2 ** 31 - 1),
                                    dict(model_name="m" * MAX_NAME_CHARS), dict(method="")])
def test_requests_within_the_limits_pass(fields):
    assert request_error(_request(**fields)) is None


@pytest.mark.parametrize("fields, match", [
    (dict(timeout_s=MAX_INPUT_TIMEOUT_S + 0.1), "timeout_s"), (dict(timeout_s=float("nan")), "timeout_s"),
    (dict(timeout_s=float("inf")), "timeout_s"), (dict(timeout_s=-1.0), "timeout_s"), (dict(attempt=-1), "attempt"),
    (dict(model_name="m" * 200_000), "model_name has 200000 characters"), (dict(method="x" * 65), "method")])
def test_requests_beyond_the_limits_say_why_in_a_short_message(fields, match):
    error = request_error(_request(**fields))
    assert error is not None and match in error and len(error) < 200
