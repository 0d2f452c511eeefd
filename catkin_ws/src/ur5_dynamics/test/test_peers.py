"""The peers are the same UR5: Pinocchio's model from our URDF (fingers locked where ours lumps them) gives our M, g,
C qd and RNEA to ~1e-9, ur_analytic_ik's solution sets are ours; and a tiny benchmark run has every row."""
import numpy as np
import pytest

import ur5_dynamics as u
from ur5_dynamics import peer_benchmark, peers


def _pinocchio():
    try:
        return peers.pinocchio_model()
    except peers.PeerUnavailable as error:
        pytest.skip(str(error))


def test_pinocchio_model_is_ours_to_1e_9():
    p = _pinocchio()
    assert p.model.nq == 6 and p.model.nv == 6
    worst = peers.pinocchio_agreement(p, n=300, seed=5)
    assert set(worst) == {"M", "g", "c", "tau"}
    assert max(worst.values()) <= 1e-9, worst
    # and the gripper is in it: without the payload the shoulder's gravity torque differs by the gripper's weight
    q = np.zeros(6)
    assert np.allclose(np.array(p.pin.computeGeneralizedGravity(p.model, p.data, q)), u.gravity(q), atol=1e-9)


def test_ur_analytic_ik_finds_our_solution_sets():
    try:
        theirs = peers.import_ur_analytic_ik()
    except peers.PeerUnavailable as error:
        pytest.skip(str(error))
    Q = np.random.default_rng(6).uniform(u.Q_MIN, u.Q_MAX, (200, 6))
    Ts = u.fwd_kin_batch(Q)
    solutions, counts = u.inv_kin_batch(Ts)
    assert peers.ik_solution_sets_agree(theirs, peers.ur_analytic_ik_poses(theirs, Ts), solutions, counts) == 1.0


def test_tiny_rows_have_both_sides_and_positive_medians():
    config = peer_benchmark.Config(seed=1, repeats=2, number=5, batch=20)
    for make in (peer_benchmark.dynamics_rows, peer_benchmark.kinematics_rows):
        rows, checks = make(config)
        assert rows and checks
        for row in rows:
            assert row.ours_us > 0 and len(row.ours_samples_us) == 2
            assert (row.peer_us is None) == (row.ratio is None)
            if row.peer_us is not None:
                assert row.ratio == pytest.approx(row.ours_us / row.peer_us) and len(row.peer_samples_us) == 2
    names = [row.name for row in peer_benchmark.dynamics_rows(config)[0]]
    assert "RNEA batch of 20, per q" in names and "mass matrix M(q), one call" in names


def test_bad_config():
    with pytest.raises(ValueError, match="batch >= 2"):
        peer_benchmark.dynamics_rows(peer_benchmark.Config(batch=1))
