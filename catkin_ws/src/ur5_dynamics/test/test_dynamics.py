"""ur5_dynamics dynamics: structure of M and C, the payload, RNE, batch forms and bad input.

The cross-check of M, C qd and g against pybullet on the same URDF is in
bullet_sim/test/test_dynamics_against_pybullet.py (pybullet is the independent reference; only bullet_sim imports it).
"""
import numpy as np
import pytest

import ur5_description
import ur5_dynamics as u


def test_mass_matrix_symmetric_positive_definite():
    for q in np.random.default_rng(12).uniform(u.Q_MIN, u.Q_MAX, size=(200, 6)):
        M = u.mass(q)
        np.testing.assert_allclose(M, M.T, atol=1e-12)
        assert np.linalg.eigvalsh(M).min() > 0.0


def test_coriolis_is_christoffel_consistent():
    rng = np.random.default_rng(13)
    h = 1e-6
    for _ in range(50):
        q = rng.uniform(u.Q_MIN, u.Q_MAX)
        qd = rng.uniform(-u.QD_MAX, u.QD_MAX)
        C = u.coriolis(q, qd)
        M_dot = (u.mass(q + h * qd) - u.mass(q - h * qd)) / (2 * h)
        N = M_dot - 2 * C
        assert np.max(np.abs(N + N.T)) <= 1e-6 * max(1.0, np.max(np.abs(M_dot))), np.max(np.abs(N + N.T))
        # C qd equals KDL's Coriolis torque, C is linear in qd
        np.testing.assert_allclose(C @ qd, u._DYNAMICS.coriolis_torque(q, qd), atol=1e-10)
        qd2 = rng.uniform(-1, 1, 6)
        np.testing.assert_allclose(u.coriolis(q, 2.0 * qd - 3.0 * qd2), 2.0 * C - 3.0 * u.coriolis(q, qd2),
                                   atol=1e-10)


def test_inverse_dynamics_and_one_pass_agree():
    rng = np.random.default_rng(14)
    for _ in range(100):
        q, qd, qdd = rng.uniform(-np.pi, np.pi, (3, 6))
        M, C, g = u.mass_coriolis_gravity(q, qd)
        np.testing.assert_allclose(M, u.mass(q), atol=1e-12)
        np.testing.assert_allclose(C, u.coriolis(q, qd), atol=1e-12)
        np.testing.assert_allclose(g, u.gravity(q), atol=1e-12)
        tau = u.inverse_dynamics(q, qd, qdd)
        expected = M @ qdd + C @ qd + g
        assert np.linalg.norm(tau - expected) / max(np.linalg.norm(expected), 1e-12) <= 1e-12
    Q = rng.uniform(-np.pi, np.pi, (5, 6))
    np.testing.assert_allclose(u.mass_batch(Q)[3], u.mass(Q[3]))
    np.testing.assert_allclose(u.gravity_batch(Q)[4], u.gravity(Q[4]))


def test_gripper_is_a_payload():
    payload = u._DYNAMICS.payload
    assert payload.mass_kg == pytest.approx(1.0 + 2 * (0.3 + 0.1 + 0.05))
    assert set(payload.links) == {"wsg50_base", "wsg50_slider_l", "wsg50_slider_r", "wsg50_finger_l",
                                  "wsg50_finger_r", "wsg50_tip_l", "wsg50_tip_r"}
    # the payload sits on the approach axis beyond the flange (ee is 0.0823 along link6's y)
    assert 0.0823 < payload.com_m[1] < 0.0823 + 0.1704 and abs(payload.com_m[2]) < 1e-12
    np.testing.assert_allclose(payload.inertia_com, payload.inertia_com.T, atol=1e-15)
    bare = u.Dynamics(ur5_description.urdf_xml(ee="none"), gravity=u.GRAVITY)
    assert bare.payload.mass_kg == 0.0
    # at q = 0 the shoulder axis (joint2) is the base y axis lifted by d1, so the payload's weight adds
    # m g |x_com| to the shoulder torque
    q = np.zeros(6)
    link6_T_ee = np.eye(4)
    link6_T_ee[1, 3] = 0.0823
    base_T_link6 = u.fwd_kin(q) @ np.linalg.inv(link6_T_ee)
    com_base = base_T_link6[:3, :3] @ payload.com_m + base_T_link6[:3, 3]
    extra = u.gravity(q) - bare.gravity(q)
    assert abs(extra[1]) == pytest.approx(payload.mass_kg * 9.80665 * abs(com_base[0]), rel=1e-9)
    # fingers wide open move the payload's centre of mass but not its mass
    wide = u.Dynamics(ur5_description.URDF_PATH.read_text(), payload_joint_positions={"joint_r": 0.05, "joint_l": 0.05})
    assert wide.payload.mass_kg == pytest.approx(payload.mass_kg)


@pytest.mark.parametrize("call, message", [
    (lambda: u.mass(np.zeros(7)), "q: expected 6 values, got 7"),
    (lambda: u.coriolis(np.zeros(6), [0, 0, 0, np.nan, 0, 0]), "qd: entry 3 is not finite"),
    (lambda: u.gravity([np.inf] * 6), "q: entry 0"),
    (lambda: u.inverse_dynamics(np.zeros(6), np.zeros(6), np.zeros(2)), "qdd: expected 6"),
    (lambda: u.mass_batch(np.zeros((2, 3))), r"expected shape \(N, 6\)"),
    (lambda: u.Dynamics("<robot name='x'><link name='a'/></robot>"), "no chain from 'link0' to 'ee'"),
    (lambda: u.Dynamics("not xml"), "could not be parsed"),
    (lambda: u.Dynamics(ur5_description.URDF_PATH.read_text()), "no position given for payload joint"),
    (lambda: u.Dynamics(ur5_description.URDF_PATH.read_text(),
                        payload_joint_positions={"joint_r": 0.0, "joint_l": 0.0, "joint_x": 0.0}), "joint_x"),
])
def test_bad_input_raises_value_error(call, message):
    with pytest.raises(ValueError, match=message):
        call()
