"""rovi_planner Cartesian trajectories: Table 3 of the report, analytic durations, continuity, limits, bad inputs."""

import numpy as np
import pytest

import rovi_planner as rp

# planning_interpolation test parameters of the original (spec §4.3).
V_MAX, A_MAX, CORNER_RADIUS, EQ_RADIUS = 0.1, 0.1, 0.05, 0.001

# Waypoints b_T_ee of spec §4.3 (base frame link0), written out from the spec's table rather than computed the way
# the experiment computes them, so this test is an independent check of both. Rows 1-6 have identity rotation.
HOME_R = np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, -1.0, 0.0]])
HOME_P = (-0.1090, 0.2981, 0.4318)
# Row 0 of pick 1 and 2 in the original data: the arm had not settled at home (about 5 deg off), logged to 6 digits.
UNSETTLED_R = np.array([[-0.991795, -0.0901888, -0.0905991],
                        [0.0905289, 0.00487738, -0.995882],
                        [0.0902593, -0.995913, 0.00332733]])
UNSETTLED_P = (-0.0945361, 0.281933, 0.432916)
VIA_P = [(0.2500, -0.1007, 0.4600), (0.2500, -0.1007, 0.2600), (0.2500, -0.0007, 0.0600), (0.2500, 0.0993, 0.0600)]
PICK_X = {0: -0.25, 1: 0.0, 2: 0.25}  # base frame; world x = 0.15 / 0.40 / 0.65

# Report Table 3 [s], by pick index (the report's "Pose 1/2/3" are pick index 2/1/0).
TABLE3_S = {0: (22.85, 17.33), 1: (20.35, 14.93), 2: (18.97, 13.66)}


def pose(p, R=np.eye(3)):
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def waypoints(pick, start="original"):
    if start == "home" or pick == 0:
        first = pose(HOME_P, HOME_R)
    else:
        first = pose(UNSETTLED_P, UNSETTLED_R)
    x = PICK_X[pick]
    rest = [pose(p) for p in VIA_P] + [pose((x, 0.2493, 0.1100)), pose((x, 0.3493, 0.1100))]
    return np.array([first] + rest)


def trap_duration(d, v, a):
    """Duration of a rest-to-rest trapezoidal (or triangular) profile over a distance d."""
    return d / v + v / a if d >= v * v / a else 2.0 * np.sqrt(d / a)


def rotation_angle(R):
    return np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0))


@pytest.mark.parametrize("pick", [0, 1, 2])
def test_table3_durations_deterministic(pick):
    """The Table 3 durations within 0.5 %, identical over repeated builds."""
    W = waypoints(pick)
    lin = {rp.traj_lin(W, V_MAX, A_MAX, EQ_RADIUS).duration_s for _ in range(5)}
    par = {rp.traj_par(W, V_MAX, A_MAX, CORNER_RADIUS, EQ_RADIUS).duration_s for _ in range(5)}
    assert len(lin) == 1 and len(par) == 1, "durations must be deterministic"
    expected_lin, expected_par = TABLE3_S[pick]
    assert lin.pop() == pytest.approx(expected_lin, rel=0.005)
    assert par.pop() == pytest.approx(expected_par, rel=0.005)


def test_home_start_lengthens_picks_1_and_2():
    """From the settled home pose, the first segment is about 0.22 m longer than from the original's start."""
    for pick in (1, 2):
        original = rp.traj_lin(waypoints(pick), V_MAX, A_MAX, EQ_RADIUS).duration_s
        home = rp.traj_lin(waypoints(pick, "home"), V_MAX, A_MAX, EQ_RADIUS).duration_s
        d0_original = np.linalg.norm(np.subtract(VIA_P[0], UNSETTLED_P))
        d0_home = np.linalg.norm(np.subtract(VIA_P[0], HOME_P))
        assert home - original == pytest.approx((d0_home - d0_original) / V_MAX, abs=1e-9)


def test_linear_duration_is_sum_of_trapezoids():
    """Sum over the segments of d/v + v/a (or 2 sqrt(d/a) for short ones), d = max(distance, eq_radius * angle)."""
    rng = np.random.default_rng(7)
    cases = [(waypoints(p), V_MAX, A_MAX, EQ_RADIUS) for p in range(3)]
    # Random waypoints with short (triangular-profile) and rotation-dominated segments.
    from scipy.spatial.transform import Rotation

    W = np.array([pose(rng.uniform(-0.3, 0.3, 3), Rotation.random(random_state=rng.integers(1 << 31)).as_matrix())
                  for _ in range(8)])
    cases.append((W, 0.3, 0.5, 0.2))
    for W, v, a, eq in cases:
        expected = 0.0
        for A, B in zip(W[:-1], W[1:]):
            d = max(np.linalg.norm(B[:3, 3] - A[:3, 3]), eq * rotation_angle(A[:3, :3].T @ B[:3, :3]))
            expected += trap_duration(d, v, a)
        traj = rp.traj_lin(W, v, a, eq)
        assert traj.duration_s == pytest.approx(expected, rel=1e-12)
        assert traj.segment_end_times_s[-1] == pytest.approx(traj.duration_s, rel=1e-12)


def test_table3_segments_match_spec():
    """Spec §4.3: pick 2 linear = 6.156 + 3.0 + 3.236 + 2.0 + 2.581 + 2.0 s."""
    ends = rp.traj_lin(waypoints(2), V_MAX, A_MAX, EQ_RADIUS).segment_end_times_s
    np.testing.assert_allclose(np.diff(np.r_[0.0, ends]), [6.156, 3.0, 3.236, 2.0, 2.581, 2.0], atol=6e-4)


def test_path_lengths_match_spec():
    """EE path lengths lin / par of spec §6.2, both as KDL's path length and from the sampled positions."""
    spec = {0: (1.685, 1.633), 1: (1.435, 1.393), 2: (1.297, 1.266)}
    for pick, (lin_m, par_m) in spec.items():
        lin = rp.traj_lin(waypoints(pick), V_MAX, A_MAX, EQ_RADIUS)
        par = rp.traj_par(waypoints(pick), V_MAX, A_MAX, CORNER_RADIUS, EQ_RADIUS)
        assert lin.path_length_m == pytest.approx(lin_m, abs=6e-4)
        assert par.path_length_m == pytest.approx(par_m, abs=6e-4)
        assert rp.sampled_path_length_m(lin.sample(0.01)[1]) == pytest.approx(lin_m, abs=6e-4)
        assert rp.sampled_path_length_m(par.sample(0.01)[1]) == pytest.approx(par_m, abs=6e-4)
    assert par.path_length_m < lin.path_length_m  # the blends cut the corners


def _both(pick=1):
    W = waypoints(pick)
    return W, [rp.traj_lin(W, V_MAX, A_MAX, EQ_RADIUS), rp.traj_par(W, V_MAX, A_MAX, CORNER_RADIUS, EQ_RADIUS)]


def test_samples_are_continuous_and_consistent():
    """Positions, rotations and twists change smoothly, and twist/acc are the time derivatives of pose/twist."""
    dt = 1e-3
    W = waypoints(1)
    W_one_orientation = W.copy()
    W_one_orientation[0, :3, :3] = np.eye(3)  # see test_rounded_angular_velocity_jumps_where_lines_rotate
    trajs = [rp.traj_lin(W, V_MAX, A_MAX, EQ_RADIUS), rp.traj_par(W_one_orientation, V_MAX, A_MAX, CORNER_RADIUS)]
    for traj in trajs:
        t, P = traj.sample(dt)
        t2, P2, V, A = traj.sample_states(dt)
        np.testing.assert_array_equal(t, t2)
        np.testing.assert_array_equal(P, P2)
        h = np.diff(t)
        step_p = np.linalg.norm(np.diff(P[:, :3, 3], axis=0), axis=1)
        assert np.all(step_p <= V_MAX * h * (1 + 1e-9))
        # Position: finite difference equals the mean of the twists at the two ends (trapezoid rule).
        fd_v = np.diff(P[:, :3, 3], axis=0) / h[:, None]
        # (Where the acceleration jumps, at profile and line/arc junctions, the rule's error is up to |jump| h / 8.)
        np.testing.assert_allclose(fd_v, 0.5 * (V[1:, :3] + V[:-1, :3]), atol=5e-5)
        assert np.median(np.abs(fd_v - 0.5 * (V[1:, :3] + V[:-1, :3]))) < 1e-9
        # Rotation: the relative rotation over a step is about w * dt (w in the base frame).
        R_rel = np.einsum("nij,nkj->nik", P[1:, :3, :3], P[:-1, :3, :3])
        angle = np.arccos(np.clip((np.trace(R_rel, axis1=1, axis2=2) - 1) / 2, -1, 1))
        w_mid = np.linalg.norm(0.5 * (V[1:, 3:] + V[:-1, 3:]), axis=1)
        np.testing.assert_allclose(angle / h, w_mid, atol=2e-4)
        # Twist is continuous: its change over a step is bounded by the tangential plus centripetal acceleration.
        a_bound = A_MAX + (V_MAX ** 2 / CORNER_RADIUS if traj.interpolation == rp.Interpolation.ROUNDED else 0.0)
        assert np.all(np.linalg.norm(np.diff(V[:, :3], axis=0), axis=1) <= a_bound * h * (1 + 1e-6) + 1e-12)
        np.testing.assert_allclose(np.diff(V[:, :3], axis=0) / h[:, None], 0.5 * (A[1:, :3] + A[:-1, :3]),
                                   atol=0.11)  # the trapezoid's acceleration jumps between 0 and +-a at its corners
        assert np.median(np.abs(np.diff(V[:, :3], axis=0) / h[:, None] - 0.5 * (A[1:, :3] + A[:-1, :3]))) < 1e-6


def test_rounded_angular_velocity_jumps_where_lines_rotate():
    """KDL's rounded composite interpolates the rotation separately on each line and arc, so when a line rotates the
    frame (here the half turn from the home orientation) the angular velocity jumps at the ends of the next blend,
    while the linear velocity stays continuous. The linear trajectory has no jump: it stops at every waypoint."""
    dt = 1e-3
    for traj, expected_jumps, a_bound in (
            (rp.traj_par(waypoints(1), V_MAX, A_MAX, CORNER_RADIUS), 2, np.hypot(A_MAX, V_MAX ** 2 / CORNER_RADIUS)),
            (rp.traj_lin(waypoints(1), V_MAX, A_MAX), 0, A_MAX)):
        _, _, V, _ = traj.sample_states(dt)
        w_jump = np.abs(np.diff(np.linalg.norm(V[:, 3:], axis=1)))
        assert np.sum(w_jump > 0.05) == expected_jumps
        assert np.linalg.norm(np.diff(V[:, :3], axis=0), axis=1).max() <= a_bound * dt * (1 + 1e-6)


def test_velocity_never_exceeds_v_max_and_reaches_it():
    _, trajs = _both(0)
    for traj in trajs:
        _, _, V, _ = traj.sample_states(1e-3)
        speed = np.linalg.norm(V[:, :3], axis=1)
        assert speed.max() <= V_MAX * (1 + 1e-9)
        assert speed.max() == pytest.approx(V_MAX, rel=1e-9)  # long segments cruise at v_max
        assert speed[0] == pytest.approx(0.0, abs=1e-12) and speed[-1] == pytest.approx(0.0, abs=1e-12)
        acc = np.linalg.norm(np.array([traj.acc(t)[:3] for t in np.linspace(0, traj.duration_s, 777)]), axis=1)
        bound = A_MAX if traj.interpolation == rp.Interpolation.LINEAR else np.hypot(A_MAX, V_MAX ** 2 / CORNER_RADIUS)
        assert acc.max() <= bound * (1 + 1e-9)


def test_endpoints_equal_waypoints():
    W, (lin, par) = _both(2)
    for traj in (lin, par):
        np.testing.assert_allclose(traj.pose(0.0), W[0], atol=1e-5)  # 6-digit rotation, re-orthonormalised
        np.testing.assert_allclose(traj.pose(traj.duration_s), W[-1], atol=1e-12)
        t, P = traj.sample(0.01)
        assert t[0] == 0.0 and t[-1] == traj.duration_s
        np.testing.assert_allclose(P[-1], W[-1], atol=1e-12)
        np.testing.assert_allclose(traj.waypoints, W)
    # The linear trajectory passes every waypoint, at rest, at its segment end times.
    for T_wp, t_end in zip(W[1:], lin.segment_end_times_s):
        np.testing.assert_allclose(lin.pose(t_end), T_wp, atol=1e-9)
        np.testing.assert_allclose(lin.twist(t_end), 0.0, atol=1e-9)
    # The rounded one misses the corners by at most the blend's sagitta, r (1 / cos(alpha/2) - 1) < r here.
    _, P = par.sample(0.005)
    for T_wp in W[1:-1]:
        miss = np.linalg.norm(P[:, :3, 3] - T_wp[:3, 3], axis=1).min()
        assert 1e-4 < miss < CORNER_RADIUS


def test_sample_grid_and_time_clamping():
    _, (lin, _) = _both(0)
    t, P = lin.sample(0.01)
    assert len(t) == lin.num_samples(0.01) == P.shape[0]
    np.testing.assert_allclose(np.diff(t[:-1]), 0.01, atol=1e-12)
    assert 0.0 < t[-1] - t[-2] <= 0.01 + 1e-12
    exact = rp.traj_lin(np.array([np.eye(4), pose((1.0, 0.0, 0.0))]), 0.1, 0.1)  # 11 s
    t_exact, _ = exact.sample(0.5)
    assert len(t_exact) == 23 and t_exact[-1] == exact.duration_s
    np.testing.assert_allclose(lin.pose(-1.0), lin.pose(0.0))
    np.testing.assert_allclose(lin.pose(1e3), lin.pose(lin.duration_s))
    with pytest.raises(ValueError, match="NaN"):
        lin.pose(float("nan"))
    for bad_dt in (0.0, -0.01, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="dt_s"):
            lin.sample(bad_dt)
    with pytest.raises(ValueError, match="samples"):
        lin.sample(1e-9)


def test_python_surface():
    W = waypoints(0)
    traj = rp.traj_par(waypoints=list(W), v_max=V_MAX, a_max=A_MAX, corner_radius=CORNER_RADIUS, eq_radius=EQ_RADIUS)
    assert isinstance(traj, rp.CartesianTrajectory)
    assert traj.pose(t_s=1.0).shape == (4, 4) and traj.twist(1.0).shape == (6,) and traj.acc(1.0).shape == (6,)
    assert (traj.v_max, traj.a_max, traj.corner_radius, traj.eq_radius) == (V_MAX, A_MAX, CORNER_RADIUS, EQ_RADIUS)
    assert traj.build_time_s > 0.0
    assert "rounded" in repr(traj)
    assert rp.traj_lin(W, V_MAX, A_MAX).eq_radius == rp.DEFAULT_EQ_RADIUS_M == EQ_RADIUS


def _scaled(T, s):
    T = T.copy()
    T[:3, :3] *= s
    return T


@pytest.mark.parametrize("fn", ["lin", "par"])
def test_bad_inputs_raise_value_error(fn):
    W = waypoints(1)

    def build(waypoints_, v=V_MAX, a=A_MAX, r=CORNER_RADIUS, eq=EQ_RADIUS):
        if fn == "lin":
            return rp.traj_lin(waypoints_, v, a, eq)
        return rp.traj_par(waypoints_, v, a, r, eq)

    name = f"traj_{fn}"
    with pytest.raises(ValueError, match=f"{name}: need at least 2 waypoints, got 1"):
        build(W[:1])
    with pytest.raises(ValueError, match=r"shape \(N, 4, 4\), got \(7, 3, 3\)"):
        build(W[:, :3, :3])
    with pytest.raises(ValueError, match=r"shape \(N, 4, 4\)"):
        build(W[0])
    with pytest.raises(ValueError, match="waypoints must be"):
        build([["a"]])
    bad = W.copy()
    bad[3] = _scaled(bad[3], 1.01)
    with pytest.raises(ValueError, match=f"{name}: waypoint 3 is not a rigid transform"):
        build(bad)
    bad = W.copy()
    bad[2, :3, :3] = np.diag([1.0, 1.0, -1.0])  # a reflection
    with pytest.raises(ValueError, match="waypoint 2 is not a rigid transform"):
        build(bad)
    bad = W.copy()
    bad[4, 3] = (0.0, 0.0, 0.1, 1.0)
    with pytest.raises(ValueError, match="waypoint 4 is not a rigid"):
        build(bad)
    bad = W.copy()
    bad[5, 0, 3] = np.nan
    with pytest.raises(ValueError, match="waypoint 5 contains NaN"):
        build(bad)
    for value in (0.0, -0.1, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="v_max must be positive"):
            build(W, v=value)
        with pytest.raises(ValueError, match="a_max must be positive"):
            build(W, a=value)
        with pytest.raises(ValueError, match="eq_radius must be positive"):
            build(W, eq=value)
        if fn == "par":
            with pytest.raises(ValueError, match="corner_radius must be positive"):
                build(W, r=value)
    repeated = np.insert(W, 3, W[3], axis=0)
    with pytest.raises(ValueError, match="3" if fn == "lin" else "waypoints 3 and 4 have the same position"):
        build(repeated)


def test_corner_radius_too_large_names_the_corner():
    # Two 90 deg corners, so each blend needs d = r along both of its segments; segment 1->2 is 0.1 m long.
    W = np.array([pose((0, 0, 0)), pose((0.3, 0, 0)), pose((0.3, 0.1, 0)), pose((0.6, 0.1, 0))])
    with pytest.raises(ValueError, match=r"corner_radius 0.12 m is too large at waypoint 1: the blend ends 0.12 m "
                                         r"after it, but segment 1->2 is only 0.1 m long"):
        rp.traj_par(W, V_MAX, A_MAX, 0.12)
    with pytest.raises(ValueError, match=r"corner_radius 0.06 m is too large at waypoint 2: the blend starts 0.06 m "
                                         r"before it, but only 0.04 m of segment 1->2 is left"):
        rp.traj_par(W, V_MAX, A_MAX, 0.06)
    assert rp.traj_par(W, V_MAX, A_MAX, 0.049).path_length_m == pytest.approx(0.7 - 4 * 0.049 + np.pi * 0.049)
    with pytest.raises(ValueError, match="too large at waypoint 4"):
        rp.traj_par(waypoints(1), V_MAX, A_MAX, 0.12)  # the test's waypoints: blends at 3 and 4 overrun 3->4
    rp.traj_par(waypoints(1), V_MAX, A_MAX, 0.05, EQ_RADIUS)  # the original's radius fits


def test_reversal_and_pure_rotation():
    a, b = pose((0, 0, 0)), pose((0.2, 0, 0))
    with pytest.raises(ValueError, match="reverses direction at waypoint 1"):
        rp.traj_par(np.array([a, b, a]), V_MAX, A_MAX, 0.01)
    # A pure rotation is a valid linear segment, timed through eq_radius.
    from scipy.spatial.transform import Rotation

    spin = pose((0, 0, 0), Rotation.from_rotvec([0, 0, 1.0]).as_matrix())
    traj = rp.traj_lin(np.array([a, spin]), 0.1, 0.1, eq_radius=0.5)
    assert traj.duration_s == pytest.approx(trap_duration(0.5, 0.1, 0.1))
    np.testing.assert_allclose(traj.pose(traj.duration_s), spin, atol=1e-12)
