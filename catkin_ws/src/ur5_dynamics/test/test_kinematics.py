"""ur5_dynamics kinematics: FK against an independent DH implementation, IK round trips, nearest solution, singular
and unreachable poses, the TCP variants, the Jacobian and bad input.

FK against the URDF in pybullet is checked in bullet_sim/test/test_kinematics_against_pybullet.py (pybullet is the
independent reference; only bullet_sim imports it).
"""
import numpy as np
import pytest

import ur5_description
import ur5_dynamics as u
import wsg50
from ur5_dynamics import _core

DH_D = np.array([0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823])
DH_A = np.array([0.0, -0.425, -0.39225, 0.0, 0.0, 0.0])
DH_ALPHA = np.array([np.pi / 2, 0.0, 0.0, np.pi / 2, -np.pi / 2, 0.0])
# fixed frames between the DH convention and the URDF: link0 = DH base turned by pi about z; ee = DH frame 6
# turned by pi/2 about x (so that the DH z6 approach axis is ee's +y)
LINK0_T_DH0 = np.diag([-1.0, -1.0, 1.0, 1.0])
DH6_T_EE = np.array([[1.0, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]])


def dh_fk(Q):
    """Independent numpy forward kinematics from the DH table, for Q (N, 6): link0_T_ee (N, 4, 4)."""
    Q = np.atleast_2d(Q)
    T = np.broadcast_to(LINK0_T_DH0, (len(Q), 4, 4)).copy()
    for i in range(6):
        c, s = np.cos(Q[:, i]), np.sin(Q[:, i])
        ca, sa = np.cos(DH_ALPHA[i]), np.sin(DH_ALPHA[i])
        A = np.zeros((len(Q), 4, 4))
        A[:, 0] = np.stack([c, -s * ca, s * sa, DH_A[i] * c], axis=1)
        A[:, 1] = np.stack([s, c * ca, -c * sa, DH_A[i] * s], axis=1)
        A[:, 2, 1:] = [sa, ca, DH_D[i]]
        A[:, 3, 3] = 1.0
        T = T @ A
    return T @ DH6_T_EE


def rotation_error(Ra, Rb):
    """Angle (rad) of Ra^T Rb, batched."""
    R = np.swapaxes(Ra, -1, -2) @ Rb
    cos = np.clip((np.trace(R, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
    sin = np.linalg.norm(np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0],
                                   R[..., 1, 0] - R[..., 0, 1]], axis=-1), axis=-1) / 2.0
    return np.arctan2(sin, cos)


def wrap(angle):
    return (angle + np.pi) % (2 * np.pi) - np.pi


def random_q(rng, n):
    return rng.uniform(u.Q_MIN, u.Q_MAX, size=(n, 6))


def shoulder_margin(Q):
    """phi = acos(d4 / r) of the q1 solution (0 at the shoulder singularity), from the wrist-2 centre."""
    T = np.linalg.inv(LINK0_T_DH0) @ dh_fk(Q) @ np.linalg.inv(DH6_T_EE)
    p05 = T[:, :3, 3] - DH_D[5] * T[:, :3, 2]
    return np.arccos(np.clip(DH_D[3] / np.hypot(p05[:, 0], p05[:, 1]), -1, 1))


def test_fwd_kin_matches_dh_table():
    Q = random_q(np.random.default_rng(1), 10000)
    expected = dh_fk(Q)
    got = u.fwd_kin_batch(Q)
    assert got.shape == (10000, 4, 4)
    assert np.max(np.linalg.norm(got[:, :3, 3] - expected[:, :3, 3], axis=1)) <= 1e-9
    assert np.max(rotation_error(got[:, :3, :3], expected[:, :3, :3])) <= 1e-9
    np.testing.assert_array_equal(got[0], u.fwd_kin(Q[0]))
    # home pose (workcell-spec 1.3)
    np.testing.assert_allclose(u.fwd_kin(u.HOME_Q)[:3, 3], [-0.1090, 0.2981, 0.4318], atol=1e-4)


def test_inv_kin_round_trip():
    rng = np.random.default_rng(3)
    Q = random_q(rng, 40000)
    # 1e-3 away from the wrist (sin q5), elbow (sin q3) and shoulder (phi) singularities
    keep = (np.abs(np.sin(Q[:, 4])) > 1e-3) & (np.abs(np.sin(Q[:, 2])) > 1e-3) & (shoulder_margin(Q) > 1e-3)
    Q = Q[keep][:10000]
    assert len(Q) == 10000
    Ts = u.fwd_kin_batch(Q)
    solutions, counts = u.inv_kin_batch(Ts)
    assert solutions.shape == (10000, 8, 6) and counts.shape == (10000,)
    assert np.all(counts >= 1) and np.all(counts <= 8)
    valid = np.arange(8)[None, :] < counts[:, None]
    assert np.all(np.isfinite(solutions[valid])) and np.all(np.isnan(solutions[~valid]))
    sols = solutions[valid]
    assert np.all(sols >= u.Q_MIN) and np.all(sols <= u.Q_MAX)
    T_sol = u.fwd_kin_batch(sols)
    T_want = np.repeat(Ts, counts, axis=0)
    assert np.max(np.linalg.norm(T_sol[:, :3, 3] - T_want[:, :3, 3], axis=1)) <= 1e-9
    assert np.max(rotation_error(T_sol[:, :3, :3], T_want[:, :3, :3])) <= 1e-9
    # one solution is the original q (mod 2 pi)
    distance = np.max(np.abs(wrap(solutions - Q[:, None, :])), axis=2)
    assert np.all(np.nanmin(np.where(valid, distance, np.nan), axis=1) <= 1e-9)
    print(f"\nIK round trip: mean number of solutions {counts.mean():.4f} over {len(Q)} random poses "
          f"(histogram 1..8: {np.bincount(counts, minlength=9)[1:].tolist()})")
    # the single-pose call returns the same solutions
    np.testing.assert_array_equal(u.inv_kin(Ts[0]), solutions[0, :counts[0]])


def test_nearest_solution():
    rng = np.random.default_rng(4)
    for q in random_q(rng, 500):
        T = u.fwd_kin(q)
        q0 = q + rng.normal(scale=0.5, size=6)
        every = u.inv_kin(T)
        nearest = u.inv_kin(T, q0)
        assert nearest.shape == (6,)
        np.testing.assert_array_equal(nearest, every[np.argmin(np.sum((every - q0) ** 2, axis=1))])
        np.testing.assert_allclose(wrap(u.inv_kin(T, q) - q), 0.0, atol=1e-9)
    # keyword form, and the TCP variant with the default ee_T_tcp
    T_tcp = u.fwd_kin_tcp(u.HOME_Q)
    np.testing.assert_allclose(u.inv_kin_tcp(T_tcp, q0=u.HOME_Q), u.HOME_Q, atol=1e-9)
    np.testing.assert_allclose(u.inv_kin(base_T_ee=u.fwd_kin(u.HOME_Q), q0=u.HOME_Q), u.HOME_Q, atol=1e-9)


def test_tcp_variants():
    rng = np.random.default_rng(5)
    ee_T_tcp = np.eye(4)
    ee_T_tcp[:3, 3] = [0.01, 0.2, -0.03]
    for q in random_q(rng, 50):
        np.testing.assert_allclose(u.fwd_kin_tcp(q), u.fwd_kin(q) @ u.EE_T_TCP, atol=1e-15)
        T = u.fwd_kin_tcp(q, ee_T_tcp)
        np.testing.assert_allclose(T, u.fwd_kin(q) @ ee_T_tcp, atol=1e-15)
        sols = u.inv_kin_tcp(T, ee_T_tcp=ee_T_tcp)
        assert len(sols) >= 1
        for s in sols:
            np.testing.assert_allclose(u.fwd_kin_tcp(s, ee_T_tcp), T, atol=1e-9)
    np.testing.assert_array_equal(u.EE_T_TCP[:3, 3], [0, 0.1507, 0])


@pytest.mark.parametrize("q", [
    [0.3, -1.0, 1.2, 0.4, 0.0, 0.7],          # wrist singular: q5 = 0 (axes 4 and 6 aligned)
    [0.3, -1.0, 1.2, 0.4, np.pi, 0.7],        # q5 = pi
    [0.3, -1.0, 0.0, 0.4, 1.1, 0.7],          # elbow stretched: q3 = 0
    [-1.2, -0.5, 0.0, 0.0, 0.0, 0.0],         # elbow and wrist together
])
def test_singular_poses_give_exact_solutions(q):
    T = u.fwd_kin(np.array(q))
    sols = u.inv_kin(T)
    assert 1 <= len(sols) < 8
    for s in sols:
        np.testing.assert_allclose(u.fwd_kin(s), T, atol=1e-9)
    # no duplicates
    assert len({tuple(np.round(s, 6)) for s in sols}) == len(sols)
    # the nearest overload fixes the free q6 of a wrist singularity at q0's value
    q0 = np.array(q)
    np.testing.assert_allclose(u.fwd_kin(u.inv_kin(T, q0)), T, atol=1e-9)


def test_shoulder_singular_pose():
    # wrist-2 centre exactly on the d4 cylinder about axis 1 (phi = 0): the two shoulder roots coincide
    T = np.eye(4)
    T[:3, :3] = u.fwd_kin(u.HOME_Q)[:3, :3]
    T_dh = np.linalg.inv(LINK0_T_DH0) @ T @ np.linalg.inv(DH6_T_EE)
    p05 = np.array([0.0, DH_D[3], 0.2])  # r = d4 exactly
    T_dh[:3, 3] = p05 + DH_D[5] * T_dh[:3, 2]
    T = LINK0_T_DH0 @ T_dh @ DH6_T_EE
    sols = u.inv_kin(T)
    assert 1 <= len(sols) <= 4
    for s in sols:
        np.testing.assert_allclose(u.fwd_kin(s), T, atol=1e-9)


def test_unreachable_pose_gives_documented_empty_result():
    far = np.eye(4)
    far[:3, 3] = [2.0, 0.0, 0.0]
    inside = np.eye(4)  # flange at the base origin: wrist inside the d4 cylinder about axis 1
    for T in (far, inside):
        assert u.inv_kin(T).shape == (0, 6)
        assert u.inv_kin(T, u.HOME_Q).shape == (0,)
    assert u.inv_kin_tcp(far, u.HOME_Q).shape == (0,) and u.inv_kin_tcp(far).shape == (0, 6)
    solutions, counts = u.inv_kin_batch(np.stack([far, u.fwd_kin(u.HOME_Q)]))
    assert counts[0] == 0 and np.all(np.isnan(solutions[0])) and counts[1] == 8


def test_jacobian_matches_finite_differences_and_kdl():
    rng = np.random.default_rng(6)
    h = 1e-6
    for q in random_q(rng, 20):
        J = u.jacobian(q)
        np.testing.assert_allclose(J, u._core.jacobian_analytic(q), atol=1e-12)
        T = u.fwd_kin(q)
        for i in range(6):
            dq = np.zeros(6)
            dq[i] = h
            Tp, Tm = u.fwd_kin(q + dq), u.fwd_kin(q - dq)
            v = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
            dR = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ T[:3, :3].T
            w = np.array([dR[2, 1], dR[0, 2], dR[1, 0]])
            np.testing.assert_allclose(J[:, i], np.concatenate([v, w]), atol=1e-7)
    np.testing.assert_allclose(u.jacobian_batch(np.stack([u.HOME_Q] * 3))[2], u.jacobian(u.HOME_Q))


@pytest.mark.parametrize("call, message", [
    (lambda: u.fwd_kin(np.zeros(5)), "expected 6 values, got 5"),
    (lambda: u.fwd_kin([0, 0, np.nan, 0, 0, 0]), "entry 2 is not finite"),
    (lambda: u.inv_kin(np.eye(4), np.zeros(7)), "q0: expected 6"),
    (lambda: u.inv_kin(np.eye(3)), "expected a 4x4"),
    (lambda: u.inv_kin(np.diag([1.0, 1.0, 1.1, 1.0])), "not a rigid transform"),
    (lambda: u.inv_kin(np.diag([1.0, 1.0, -1.0, 1.0])), "det"),
    (lambda: u.inv_kin(np.array([[1.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0.5, 1]])), "last row"),
    (lambda: u.inv_kin(np.full((4, 4), np.nan)), "NaN"),
    (lambda: u.inv_kin_tcp(np.eye(4), ee_T_tcp=2 * np.eye(4)), "ee_T_tcp"),
    (lambda: u.fwd_kin_batch(np.zeros((3, 5))), "expected shape (N, 6)"),
    (lambda: u.fwd_kin_batch(np.array([[0, 0, 0, 0, 0, np.inf]])), "Q[0]"),
    (lambda: u.inv_kin_batch(np.stack([np.eye(4), 3 * np.eye(4)])), "Ts[1]: not a rigid transform"),
    (lambda: u.inv_kin_batch(np.eye(4)), "expected shape (N, 4, 4)"),
])
def test_bad_input_raises_value_error(call, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)").replace("[", r"\[")
                       .replace("]", r"\]")):
        call()


def test_constants_come_from_the_robot_metadata():
    """One source per constant: ur5_description (names, home, URDF limits) and wsg50 (TCP); the C++ IK's own
    position limits must equal the URDF's."""
    limits = ur5_description.joint_limits(ur5_description.ARM_JOINT_NAMES)
    assert u.JOINT_NAMES == ur5_description.ARM_JOINT_NAMES
    np.testing.assert_array_equal(u.HOME_Q, ur5_description.HOME_Q_RAD)
    np.testing.assert_array_equal(u.Q_MIN, limits.lower)
    np.testing.assert_array_equal(u.Q_MAX, limits.upper)
    np.testing.assert_array_equal(u.QD_MAX, limits.velocity)
    np.testing.assert_array_equal(u.TAU_MAX, limits.effort)
    np.testing.assert_array_equal(u.EE_T_TCP, wsg50.EE_T_TCP)
    np.testing.assert_array_equal(_core.IK_Q_MIN, u.Q_MIN)
    np.testing.assert_array_equal(_core.IK_Q_MAX, u.Q_MAX)
    for constant in (u.HOME_Q, u.Q_MIN, u.Q_MAX, u.QD_MAX, u.TAU_MAX, u.EE_T_TCP):
        assert constant.dtype == np.float64 and not constant.flags.writeable
    # the default dynamics model's chain is the metadata's: its joints are the arm's joints
    assert tuple(u.default_dynamics().joint_names) == ur5_description.ARM_JOINT_NAMES
