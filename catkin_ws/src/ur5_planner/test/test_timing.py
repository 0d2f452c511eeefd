"""Time parameterisation respects the limits, starts and ends at rest, and follows the path."""
import numpy as np
import pytest

import ur5_planner as up

PATH = np.array([[1.57, -1.57, 1.57, 1.57, 1.57, 0.0],
                 [2.20, -1.00, 1.20, 1.00, 1.57, 0.5],
                 [2.60, -0.40, 0.80, 0.90, 1.20, 1.2],
                 [2.60, -0.40, 0.80, 0.90, 1.20, 1.2]])   # a repeated waypoint is tolerated


@pytest.mark.parametrize("a_max", [1.0, 4.0])
def test_toppra_within_limits_and_at_rest(a_max):
    traj = up.time_parameterize(PATH, np.pi, a_max, dt_s=0.001)
    assert traj.within_limits(np.pi, a_max)
    np.testing.assert_allclose(traj.q_rad[[0, -1]], PATH[[0, -1]], atol=1e-9)
    assert np.abs(traj.qd_rad_s[[0, -1]]).max() < 1e-6
    assert np.allclose(np.diff(traj.t_s)[:-1], 0.001)
    # velocities are the derivative of positions
    np.testing.assert_allclose(np.gradient(traj.q_rad, traj.t_s, axis=0)[5:-5], traj.qd_rad_s[5:-5], atol=2e-2)
    # one limit is active somewhere (time-optimal, not just feasible)
    rv, ra = traj.limit_ratios(np.pi, a_max)
    assert max(rv, ra) > 0.95


def test_linear_fallback_is_exact_on_the_path_and_slower():
    linear = up.linear_trajectory(PATH, np.pi, 1.0)
    spline = up.time_parameterize(PATH, np.pi, 1.0)
    assert linear.within_limits(np.pi, 1.0)
    # every sample lies on a segment of the path
    a, b = PATH[0], PATH[1]
    first = linear.q_rad[linear.t_s < 0.5]
    u = (b - a) / np.linalg.norm(b - a)
    residual = (first - a) - np.outer((first - a) @ u, u)
    assert np.abs(residual).max() < 1e-12
    assert linear.duration_s > spline.duration_s


def test_lower_acceleration_gives_longer_trajectories():
    assert up.time_parameterize(PATH, np.pi, 1.0).duration_s > up.time_parameterize(PATH, np.pi, 4.0).duration_s


@pytest.mark.parametrize("bad", [np.zeros((1, 6)), np.zeros((3, 5)), np.full((2, 6), np.nan)])
def test_bad_paths_raise(bad):
    with pytest.raises(up.InvalidInputError):
        up.time_parameterize(bad, np.pi, 1.0)


def test_bad_limits_raise():
    with pytest.raises(up.InvalidInputError):
        up.time_parameterize(PATH, 0.0, 1.0)
    with pytest.raises(up.InvalidInputError):
        up.linear_trajectory(PATH, np.pi, -1.0)
