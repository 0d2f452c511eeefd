"""Cartesian -> joint conversion: the nearest-solution rule, round trips through FK, limits and failure reports.

Most tests use a stand-in kinematics built on ur_analytic_ik (the analytic UR5 IK from PyPI, in the venv) in its own
base/tool0 frames, so that the conversion logic is tested whether or not ur5_dynamics is built. The last tests use
ur5_dynamics itself, on the experiment's waypoints, and skip (saying so) only when that module is missing.
"""

import sys

import numpy as np
import pytest

import rovi_planner as rp

ur_analytic_ik = pytest.importorskip("ur_analytic_ik", reason="ur_analytic_ik (pinned in requirements.txt) missing")


class AnalyticUR5:
    """The ur5_dynamics kinematics interface (inv_kin_batch, fwd_kin_batch and the joint limits) on ur_analytic_ik."""

    Q_MIN = np.full(6, -np.pi)
    Q_MAX = np.full(6, np.pi)
    QD_MAX = np.full(6, np.pi)

    def inv_kin_batch(self, Ts):
        Ts = np.asarray(Ts, dtype=np.float64)
        solutions = np.full((len(Ts), 8, 6), np.nan)
        counts = np.zeros(len(Ts), dtype=np.int64)
        for i, T in enumerate(Ts):
            found = [np.angle(np.exp(1j * q)) for q in ur_analytic_ik.ur5.inverse_kinematics(np.ascontiguousarray(T))]
            found = [q for q in found if np.all(np.isfinite(q))]
            counts[i] = len(found)
            if found:
                solutions[i, : len(found)] = found
        return solutions, counts

    def fwd_kin_batch(self, Q):
        return np.array([ur_analytic_ik.ur5.forward_kinematics(*q) for q in np.asarray(Q, dtype=np.float64)])


KIN = AnalyticUR5()
Q_START = np.array([0.3, -1.2, 1.4, -1.5, -1.6, 0.2])


def rot_z(angle):
    c, s = np.cos(angle), np.sin(angle)
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    return T


def shifted(T, dxyz, yaw=0.0):
    out = T @ rot_z(yaw)
    out[:3, 3] += dxyz
    return out


def sample_waypoints():
    T0 = KIN.fwd_kin_batch([Q_START])[0]
    return np.array([T0, shifted(T0, (0.10, 0.05, -0.05), 0.3), shifted(T0, (0.15, -0.05, 0.05), -0.2)])


def test_round_trip_and_nearest_rule():
    W = sample_waypoints()
    for traj in (rp.traj_lin(W, 0.1, 0.1), rp.traj_par(W, 0.1, 0.1, 0.02)):
        result = rp.to_joint_trajectory(traj, 0.01, Q_START, kinematics=KIN)
        assert result.ok, result.message
        assert result.status == rp.ConversionStatus.OK and result.raise_for_status() is result
        times, poses = traj.sample(0.01)
        np.testing.assert_array_equal(result.times_s, times)
        assert result.q_rad.shape == result.qd_rad_s.shape == result.qdd_rad_s2.shape == (len(times), 6)
        np.testing.assert_allclose(KIN.fwd_kin_batch(result.q_rad), poses, atol=1e-9)
        assert result.start_jump_rad < 1e-9  # starts where the robot is
        # Continuous branch: no step larger than the velocity bound allows.
        assert np.abs(np.diff(result.q_rad, axis=0)).max() < np.pi * 0.01
        assert 0.0 < result.max_qd_ratio < 1.0
        np.testing.assert_allclose(result.max_abs_qd_rad_s, np.abs(result.qd_rad_s).max(axis=0))
        assert result.unreachable_indices.size == 0 and result.violation_index is None


def test_finite_difference_velocities_match_the_twist():
    """qd from the joint samples maps back, through a numerical Jacobian, to the Cartesian twist."""
    W = sample_waypoints()
    traj = rp.traj_lin(W, 0.1, 0.1)
    result = rp.to_joint_trajectory(traj, 0.005, Q_START, kinematics=KIN)
    i = len(result.times_s) // 3  # mid-segment, away from the profile's corners
    q, qd = result.q_rad[i], result.qd_rad_s[i]
    h = 1e-6
    p_plus = KIN.fwd_kin_batch([q + h * qd])[0][:3, 3]
    p_minus = KIN.fwd_kin_batch([q - h * qd])[0][:3, 3]
    np.testing.assert_allclose((p_plus - p_minus) / (2 * h), traj.twist(result.times_s[i])[:3], atol=1e-6)


def test_tcp_trajectory_with_ee_T_tcp():
    ee_T_tcp = np.eye(4)
    ee_T_tcp[2, 3] = 0.15  # ur_analytic_ik's tool0 approaches along z
    W_tcp = sample_waypoints() @ ee_T_tcp
    traj = rp.traj_lin(W_tcp, 0.1, 0.1)
    result = rp.to_joint_trajectory(traj, 0.02, Q_START, ee_T_tcp, kinematics=KIN)
    assert result.ok, result.message
    np.testing.assert_allclose(KIN.fwd_kin_batch(result.q_rad) @ ee_T_tcp, traj.sample(0.02)[1], atol=1e-9)
    assert result.start_jump_rad < 1e-9


def test_first_sample_takes_solution_nearest_to_q0():
    W = sample_waypoints()
    traj = rp.traj_lin(W, 0.1, 0.1)
    solutions, counts = KIN.inv_kin_batch(W[:1])
    other = solutions[0, : counts[0]][np.argmax(np.linalg.norm(solutions[0, : counts[0]] - Q_START, axis=1))]
    result = rp.to_joint_trajectory(traj, 0.05, other + 0.01, kinematics=KIN)
    np.testing.assert_allclose(result.q_rad[0], other, atol=1e-9)
    assert result.start_jump_rad == pytest.approx(0.01, abs=1e-9)


def test_unreachable_samples_are_reported():
    W = sample_waypoints()
    W[2, :3, 3] += (1.5, 0.0, 0.0)  # well beyond the 0.85 m reach
    result = rp.to_joint_trajectory(rp.traj_lin(W, 0.5, 0.5), 0.01, Q_START, kinematics=KIN)
    assert result.status == rp.ConversionStatus.UNREACHABLE and not result.ok
    first = int(result.unreachable_indices[0])
    assert np.all(np.isnan(result.q_rad[result.unreachable_indices]))
    assert np.all(np.isfinite(result.q_rad[:first]))
    assert f"sample {first} at t = {result.times_s[first]:.3f} s" in result.message
    assert f"{len(result.unreachable_indices)} of {len(result.times_s)} samples" in result.message
    with pytest.raises(rp.UnreachableError, match="no IK solution"):
        result.raise_for_status()


def test_joint_velocity_violation_is_reported():
    W = sample_waypoints()
    limit = 0.05
    result = rp.to_joint_trajectory(rp.traj_lin(W, 0.1, 0.1), 0.01, Q_START, qd_limit_rad_s=limit, kinematics=KIN)
    assert result.status == rp.ConversionStatus.JOINT_VELOCITY_LIMIT
    i, j = result.violation_index, result.violation_joint
    assert abs(result.qd_rad_s[i, j]) > limit
    assert np.all(np.abs(result.qd_rad_s[:i]) <= limit)  # it is the first one
    assert result.violation_time_s == result.times_s[i]
    assert f"joint {j + 1} moves at" in result.message
    assert f"sample {i} (t = {result.times_s[i]:.3f} s)" in result.message
    np.testing.assert_allclose(result.qd_limit_rad_s, limit)
    with pytest.raises(rp.JointVelocityLimitError, match="over its limit"):
        result.raise_for_status()
    # Fast Cartesian motion breaks the real limit (pi rad/s) too.
    fast = rp.to_joint_trajectory(rp.traj_lin(W, 3.0, 30.0), 0.002, Q_START, kinematics=KIN)
    assert fast.status == rp.ConversionStatus.JOINT_VELOCITY_LIMIT and fast.max_qd_ratio > 1.0


def test_bad_arguments_raise_value_error():
    traj = rp.traj_lin(sample_waypoints(), 0.1, 0.1)
    for dt in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="dt must be positive"):
            rp.to_joint_trajectory(traj, dt, Q_START, kinematics=KIN)
    with pytest.raises(ValueError, match="q0 must be 6 finite joint angles"):
        rp.to_joint_trajectory(traj, 0.01, Q_START[:5], kinematics=KIN)
    with pytest.raises(ValueError, match="q0 must be 6 finite joint angles"):
        rp.to_joint_trajectory(traj, 0.01, np.r_[Q_START[:5], np.nan], kinematics=KIN)
    with pytest.raises(ValueError, match="ee_T_tcp must have shape"):
        rp.to_joint_trajectory(traj, 0.01, Q_START, np.eye(3), kinematics=KIN)
    with pytest.raises(ValueError, match="lacks Q_MIN, Q_MAX, QD_MAX"):
        ik_only = type("IkOnly", (), {"inv_kin_batch": KIN.inv_kin_batch})()
        rp.to_joint_trajectory(traj, 0.01, Q_START, kinematics=ik_only)
    with pytest.raises(ValueError, match="ee_T_tcp is not a rigid transform"):
        rp.to_joint_trajectory(traj, 0.01, Q_START, 2.0 * np.eye(4), kinematics=KIN)
    with pytest.raises(ValueError, match="qd_limit_rad_s must be positive"):
        rp.to_joint_trajectory(traj, 0.01, Q_START, qd_limit_rad_s=-1.0, kinematics=KIN)


def test_missing_ur5_dynamics_is_a_clear_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "ur5_dynamics", None)  # makes "import ur5_dynamics" fail
    traj = rp.traj_lin(sample_waypoints(), 0.1, 0.1)
    with pytest.raises(rp.KinematicsUnavailableError, match="needs the ur5_dynamics module"):
        rp.to_joint_trajectory(traj, 0.01, Q_START)


def test_joint_trajectory_msg():
    from rovi_planner.ros_adapter import joint_trajectory_msg

    traj = rp.traj_lin(sample_waypoints(), 0.1, 0.1)
    result = rp.to_joint_trajectory(traj, 0.01, Q_START, kinematics=KIN)
    names = [f"joint{i}" for i in range(1, 7)]
    msg = joint_trajectory_msg(result, names)
    assert msg.joint_names == names and len(msg.points) == len(result.times_s)
    last = msg.points[-1]
    assert last.time_from_start.to_sec() == pytest.approx(traj.duration_s, abs=1e-9)
    np.testing.assert_allclose(last.positions, result.q_rad[-1])
    np.testing.assert_allclose(msg.points[10].velocities, result.qd_rad_s[10])
    with pytest.raises(ValueError, match="5 joint names for 6 joints"):
        joint_trajectory_msg(result, names[:5])
    bad = rp.to_joint_trajectory(traj, 0.01, Q_START, qd_limit_rad_s=0.01, kinematics=KIN)
    with pytest.raises(rp.JointVelocityLimitError):
        joint_trajectory_msg(bad, names)


# --- with the project's kinematics (ur5_dynamics) on the planning_interpolation waypoints ---

def _ur5_dynamics():
    return pytest.importorskip("ur5_dynamics", reason="ur5_dynamics is not built yet: the round trip through the "
                                                      "project's own FK/IK cannot run")


def _experiment_waypoints(ur5, pick_x_base):
    """Spec §4.3 rows 0-6 (b_T_ee), row 0 the home flange pose from FK."""
    home = ur5.fwd_kin(np.asarray(ur5.HOME_Q, dtype=float))
    rows = [(0.25, -0.1007, 0.46), (0.25, -0.1007, 0.26), (0.25, -0.0007, 0.06), (0.25, 0.0993, 0.06),
            (pick_x_base, 0.2493, 0.11), (pick_x_base, 0.3493, 0.11)]
    out = [home]
    for p in rows:
        T = np.eye(4)
        T[:3, 3] = p
        out.append(T)
    return np.array(out)


# The UR5 cannot put its wrist axis (flange minus d6 = 0.0823 m along the approach axis, flange +y) nearer than
# d4 = 0.10915 m to the base z axis. Pick 0's path from the fork to the pre-pick pose passes 0.088 m from it.
D4_M, D6_M = 0.10915, 0.0823


@pytest.mark.parametrize("pick_x_base", [-0.25, 0.0, 0.25])
def test_ur5_dynamics_round_trip(pick_x_base):
    ur5 = _ur5_dynamics()
    W = _experiment_waypoints(ur5, pick_x_base)
    for traj in (rp.traj_lin(W, 0.1, 0.1), rp.traj_par(W, 0.1, 0.1, 0.05)):
        result = rp.to_joint_trajectory(traj, 0.01, ur5.HOME_Q)
        _, poses = traj.sample(0.01)
        reachable = np.all(np.isfinite(result.q_rad), axis=1)
        np.testing.assert_allclose(ur5.fwd_kin_batch(result.q_rad[reachable]), poses[reachable], atol=1e-6)
        assert result.start_jump_rad < 1e-3  # row 0 is FK(HOME_Q)
        wrist = poses[:, :3, 3] - D6_M * poses[:, :3, 1]
        inside = np.hypot(wrist[:, 0], wrist[:, 1]) < D4_M - 1e-4
        outside = np.hypot(wrist[:, 0], wrist[:, 1]) > D4_M + 1e-4
        assert np.all(~reachable[inside]) and np.all(reachable[outside])
        if pick_x_base == -0.25:
            assert result.status == rp.ConversionStatus.UNREACHABLE and inside.sum() > 100
        else:
            assert result.ok, result.message
            assert result.max_qd_ratio < 1.0


def test_nearest_rule_on_synthetic_solution_sets():
    """Candidate order does not matter, NaN padding is skipped, and a gap keeps the last choice as reference."""
    from rovi_planner.joint_trajectory import _nearest_solutions

    a, b = np.zeros(6), np.full(6, 1.0)
    nan = np.full(6, np.nan)
    solutions = np.array([[a, b, nan], [nan, nan, nan], [b + 0.1, a + 0.1, nan], [nan, a, b]])
    counts = np.array([2, 0, 2, 3])
    q, unreachable = _nearest_solutions(solutions, counts, q0=np.full(6, 0.9))
    np.testing.assert_array_equal(q[0], b)
    assert np.all(np.isnan(q[1])) and unreachable.tolist() == [1]
    np.testing.assert_array_equal(q[2], b + 0.1)
    np.testing.assert_array_equal(q[3], b)
    with pytest.raises(ValueError, match="count 4 of sample 0 is outside"):
        _nearest_solutions(solutions, np.array([4, 0, 2, 3]), np.zeros(6))
    with pytest.raises(ValueError, match="expected"):
        _nearest_solutions(solutions[:, :, :5], counts, np.zeros(6))


def test_nearest_rule_treats_a_joint_at_pi_and_minus_pi_as_one_angle():
    """The IK's [-pi, pi] normalisation gives +pi in one sample and -pi in the next for a joint that does not move:
    the rule must not take that for a 2 pi jump and leave the branch (a candidate near, not at, pi stays as is)."""
    from rovi_planner.joint_trajectory import _nearest_solutions

    stay = np.array([0.1, -1.9, 2.8, -0.86, 0.0, -np.pi])
    other = np.array([0.1, -0.4, 2.8, 0.72, 0.0, 0.0])          # the other wrist branch, 2.2 rad away
    flipped = stay.copy()
    flipped[5] = np.pi                                          # the same joints, normalised to +pi
    solutions = np.array([[other, flipped], [other, stay]])
    q, unreachable = _nearest_solutions(solutions, np.array([2, 2]), q0=stay)
    assert unreachable.size == 0
    np.testing.assert_array_equal(q[0], stay)                  # +pi offered as -pi: no jump
    np.testing.assert_array_equal(q[1], stay)
    near = stay.copy()
    near[5] = np.pi - 0.01                                      # 2 pi - 0.01 away: a real jump, not wrapped
    q, _ = _nearest_solutions(np.array([[other, near]]), np.array([2]), q0=stay)
    np.testing.assert_array_equal(q[0], other)


def test_ur5_dynamics_wrist_up_branch_crosses_the_wrist_singularity():
    """Spec §4.3 rows 1-6 of pick 1 from the wrist-up elbow-up solution at the orient via point: the fork ->
    pre-pick line crosses q1 = q5 = 0, where q6 sits at +-pi; the branch must be kept (it was left with a 2 pi
    'jump' of q6 before the wrap-aware rule), within the joint velocity limits."""
    ur5 = _ur5_dynamics()
    W = _experiment_waypoints(ur5, 0.0)[1:]
    solutions, counts = ur5.inv_kin_batch(W[:1])
    wrist_up = [q for q in solutions[0][: counts[0]] if q[2] > 0 and q[4] < 0 and abs(abs(q[5]) - np.pi) < 1e-6]
    assert len(wrist_up) == 1
    for traj in (rp.traj_lin(W, 0.1, 0.1), rp.traj_par(W, 0.1, 0.1, 0.05)):
        result = rp.to_joint_trajectory(traj, 0.01, wrist_up[0])
        assert result.ok, result.message
        assert result.max_qd_ratio < 0.5
        np.testing.assert_allclose(np.abs(result.q_rad[:, 5]), np.pi, atol=1e-6)   # q6 stays at pi throughout
        assert np.min(result.q_rad[:, 0]) < 0.0 < np.max(result.q_rad[:, 0])        # q1 crosses 0
        assert np.all(result.q_rad[:, 2] > 0.0)                                       # elbow up throughout
