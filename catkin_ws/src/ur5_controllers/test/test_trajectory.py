"""Trajectory segment maths and validation (ur5_controllers.trajectory)."""
import numpy as np
import pytest

from ur5_controllers import trajectory as tj

NAMES = ["a", "b"]
LO, HI, VMAX = np.full(2, -3.0), np.full(2, 3.0), np.full(2, 2.0)


def sample_all(traj, ts):
    p, v, a = np.zeros(2), np.zeros(2), np.zeros(2)
    out = []
    for t in ts:
        traj.sample(t, p, v, a)
        out.append((p.copy(), v.copy(), a.copy()))
    return out


def test_quintic_meets_its_boundary_conditions():
    rng = np.random.default_rng(4)
    p0, v0, a0, p1, v1, a1 = rng.normal(size=(6, 3))
    T = 0.7
    c = tj.quintic_coefficients(T, p0, v0, a0, p1, v1, a1)
    k = np.arange(6)
    pos = (c * T ** k[:, None]).sum(0)
    vel = (c[1:] * (k[1:] * T ** (k[1:] - 1))[:, None]).sum(0)
    acc = (c[2:] * (k[2:] * (k[2:] - 1) * T ** (k[2:] - 2))[:, None]).sum(0)
    np.testing.assert_allclose([pos, vel, acc], [p1, v1, a1], atol=1e-12)


def test_interpolation_order_follows_what_the_points_give():
    # positions only: linear between points (constant velocity)
    traj = tj.trajectory_from_points(NAMES, [0.0, 1.0], [[0, 0], [1, 2]], [[], []], [[], []], NAMES, LO, HI, VMAX)
    traj.build(np.zeros(2), np.zeros(2), np.zeros(2))
    (p, v, a), = sample_all(traj, [0.25])
    np.testing.assert_allclose(p, [0.25, 0.5])
    np.testing.assert_allclose(v, [1.0, 2.0])
    # with velocities: cubic through the given velocities; continuous at the knot
    traj = tj.trajectory_from_points(NAMES, [1.0, 2.0], [[1, 1], [2, 0]], [[0.5, 0], [0, 0]], [[], []],
                                     NAMES, LO, HI, VMAX).build(np.zeros(2), np.zeros(2), np.zeros(2))
    before, after = sample_all(traj, [1.0 - 1e-9, 1.0 + 1e-9])
    np.testing.assert_allclose(before[0], after[0], atol=1e-8)
    np.testing.assert_allclose(before[1], [0.5, 0.0], atol=1e-6)
    # past the end: the last point, at rest; reports the end
    p, v, a = np.zeros(2), np.zeros(2), np.zeros(2)
    assert traj.sample(5.0, p, v, a)
    np.testing.assert_allclose([p, v, a], [[2, 0], [0, 0], [0, 0]])


def test_starts_from_the_current_state():
    traj = tj.trajectory_from_points(NAMES, [1.0], [[1, 1]], [[]], [[]], NAMES, LO, HI, VMAX)
    traj.build(np.array([0.2, -0.2]), np.array([0.3, 0.0]), np.zeros(2))
    (p, v, _), = sample_all(traj, [0.0])
    np.testing.assert_allclose(p, [0.2, -0.2])
    np.testing.assert_allclose(v, [0.3, 0.0])


@pytest.mark.parametrize("names,times,pos,vel,code", [
    (["a", "c"], [1.0], [[0, 0]], [[]], tj.INVALID_JOINTS),
    (["a", "a"], [1.0], [[0, 0]], [[]], tj.INVALID_JOINTS),
    (NAMES, [], [], [], tj.INVALID_GOAL),
    (NAMES, [1.0, 0.5], [[0, 0], [0, 0]], [[], []], tj.INVALID_GOAL),
    (NAMES, [1.0], [[0, 0, 0]], [[]], tj.INVALID_GOAL),
    (NAMES, [1.0], [[np.nan, 0]], [[]], tj.INVALID_GOAL),
    (NAMES, [1.0], [[3.5, 0]], [[]], tj.INVALID_GOAL),
    (NAMES, [1.0], [[0, 0]], [[2.5, 0]], tj.INVALID_GOAL),
])
def test_invalid_trajectories(names, times, pos, vel, code):
    with pytest.raises(tj.TrajectoryError) as e:
        tj.trajectory_from_points(names, times, pos, vel, [[]] * len(times), NAMES, LO, HI, VMAX)
    assert e.value.code == code and str(e.value)


def _points(K, last_t_s=None):
    t = np.arange(1, K + 1) * 1e-3
    if last_t_s is not None:
        t[-1] = last_t_s
    return t, np.zeros((K, 2)), [[]] * K


@pytest.mark.parametrize("case, match", [
    ("too_many", "100001 points, more than the limit of 100000"),
    ("too_long", "lasts 3600.5 s, more than the limit of 3600 s"),
    ("nan_time", "point 5 has nan s"),
    ("not_monotone", "point 7 has 0.006 s after 0.007 s"),
    ("nan_position", "point 3, b = nan"),
])
def test_goal_size_duration_and_nan_limits_name_the_first_bad_point(case, match):
    t, P, V = _points(tj.MAX_POINTS + 1 if case == "too_many" else 10, 3600.5 if case == "too_long" else None)
    if case == "nan_time":
        t[5] = np.nan
    if case == "not_monotone":
        t[7] = 0.006
    if case == "nan_position":
        P[3, 1] = np.nan
    with pytest.raises(tj.TrajectoryError, match=match) as e:
        tj.trajectory_from_points(NAMES, t, P, V, V, NAMES, LO, HI, VMAX)
    assert e.value.code == tj.INVALID_GOAL and len(str(e.value)) < 200    # never the whole list quoted back
    t, P, V = _points(tj.MAX_POINTS, 3600.0)                                  # the limits themselves pass
    assert tj.trajectory_from_points(NAMES, t, P, V, V, NAMES, LO, HI, VMAX).duration_s == 3600.0


def test_resample_for_controller_keeps_every_kth_and_the_last():
    from ur5_controllers.trajectory import resample_for_controller
    t = np.arange(0, 1001) * 0.001                       # a 1 kHz trajectory of 1 s
    q = np.column_stack([t, 2 * t])
    rt, rq, rqd, rqdd = resample_for_controller(t, q, q, None, 0.01)
    np.testing.assert_array_equal(rt, t[10::10])         # t = 0 dropped, every 10th, the last one included
    np.testing.assert_array_equal(rq, q[10::10])
    assert rqdd is None
    rt, _, _, rqdd = resample_for_controller(t[:996], q[:996], q[:996], q[:996], 0.01)
    assert rt[-1] == t[995] and rt[-2] == t[990] and rqdd.shape == (len(rt), 2)
    assert resample_for_controller(t[:1], q[:1], q[:1], None, 0.01)[0].tolist() == [0.0]
    assert len(resample_for_controller(t[:5], q[:5], q[:5], None, 0.01)[0]) == 1   # coarser than the trajectory
    with pytest.raises(ValueError):
        resample_for_controller(t, q, q, None, 0.0)
