"""computed_torque: the controller's one-call law equals M a + C qd + g + D qd, clamped."""
import numpy as np
import pytest

import ur5_dynamics as ur5


def test_matches_the_textbook_law_and_clamps():
    rng = np.random.default_rng(7)
    kp, kd = np.full(6, 800.0), np.full(6, 200.0)
    damping = np.array([2.0, 2.0, 2.0, 0.3, 0.3, 0.3])
    big_limit = np.full(6, 1e9)
    tau = np.zeros(6)
    for _ in range(50):
        q, qd, q_d, qd_d, qdd_d = (rng.uniform(-2, 2, 6) for _ in range(5))
        a = qdd_d + kd * (qd_d - qd) + kp * (q_d - q)
        expected = ur5.mass(q) @ a + ur5.coriolis(q, qd) @ qd + ur5.gravity(q) + damping * qd
        assert ur5.computed_torque(q, qd, q_d, qd_d, qdd_d, kp, kd, damping, big_limit, tau) == 0
        np.testing.assert_allclose(tau, expected, rtol=1e-9, atol=1e-9)
        limit = np.abs(expected) * 0.5 + 1e-3
        clamped = ur5.computed_torque(q, qd, q_d, qd_d, qdd_d, kp, kd, damping, limit, tau)
        assert clamped == int(np.sum(np.abs(expected) > limit))
        np.testing.assert_allclose(tau, np.clip(expected, -limit, limit), rtol=1e-9, atol=1e-9)


def test_bad_input():
    z = np.zeros(6)
    with pytest.raises(ValueError, match="tau_out"):
        ur5.computed_torque(z, z, z, z, z, z, z, z, z, np.zeros(5))
    with pytest.raises(ValueError, match="qd_d"):
        ur5.computed_torque(z, z, z, np.array([np.nan] * 6), z, z, z, z, z, np.zeros(6))
