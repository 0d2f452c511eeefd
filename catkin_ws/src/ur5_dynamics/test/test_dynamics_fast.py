"""The thin dynamics calls and the batches (issue 15, item 3): the RNEA/CRBA against KDL (today's path, 1e-12),
out= / lists / views / batches / threads bit for bit against the single calls, and bad shapes as ValueError naming
the argument. No timing here: the figures are `rosrun rovi_system benchmarks`'."""
import inspect
import threading

import numpy as np
import pytest

import ur5_dynamics as u

D = u._DYNAMICS  # pylint: disable=protected-access


def states(seed, n):
    rng = np.random.default_rng(seed)
    return (rng.uniform(u.Q_MIN, u.Q_MAX, (n, 6)), rng.uniform(-u.QD_MAX, u.QD_MAX, (n, 6)),
            rng.uniform(-20.0, 20.0, (n, 6)))


def relative(a, b):
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


def test_rnea_and_crba_equal_kdl_to_1e_12():
    Q, QD, QDD = states(21, 2000)
    worst = {"M": 0.0, "g": 0.0, "c": 0.0, "tau": 0.0, "C qd": 0.0}
    for q, qd, qdd in zip(Q, QD, QDD):
        worst["M"] = max(worst["M"], relative(u.mass(q), D.mass_kdl(q)))
        worst["g"] = max(worst["g"], relative(u.gravity(q), D.gravity_kdl(q)))
        worst["c"] = max(worst["c"], relative(u.coriolis_torque(q, qd), D.coriolis_torque_kdl(q, qd)))
        worst["tau"] = max(worst["tau"], relative(u.inverse_dynamics(q, qd, qdd), D.inverse_dynamics_kdl(q, qd, qdd)))
        worst["C qd"] = max(worst["C qd"], relative(u.coriolis(q, qd) @ qd, u.coriolis_torque(q, qd)))
    assert max(worst.values()) <= 1e-12, worst


def test_mass_is_exactly_symmetric():
    for q in states(22, 200)[0]:
        M = u.mass(q)
        assert np.array_equal(M, M.T)


def test_out_lists_views_and_columns_are_bit_identical_to_the_plain_call():
    Q, QD, QDD = states(23, 50)
    wide = np.concatenate([Q, QD], axis=1)  # rows of wide[:, :6] are C-contiguous, its columns are not
    for k in range(50):
        q, qd, qdd = Q[k], QD[k], QDD[k]
        tau = u.inverse_dynamics(q, qd, qdd)
        out = np.full(6, np.nan)
        assert u.inverse_dynamics(q, qd, qdd, out=out) is out and np.array_equal(out, tau)
        assert np.array_equal(u.inverse_dynamics(list(q), tuple(qd), qdd), tau)
        assert np.array_equal(u.inverse_dynamics(wide[k, :6], wide[k, 6:], qdd.reshape(6, 1)),
                              u.inverse_dynamics(q, qd, qdd))
        M = u.mass(q)
        M_out = np.empty((6, 6))
        assert u.mass(q, M_out) is M_out and np.array_equal(M_out, M)
        assert np.array_equal(u.mass(q=np.asfortranarray(q[None, :]).ravel()), M)
        g_out = np.empty(6)
        assert np.array_equal(u.gravity(q, out=g_out), u.gravity(list(q)))
        c_out = np.empty(6)
        assert np.array_equal(u.coriolis_torque(q, qd, out=c_out), u.coriolis_torque(q.tolist(), qd.tolist()))


def test_mass_coriolis_torque_gravity_is_the_three_calls_bit_for_bit():
    Q, QD, _ = states(24, 100)
    outs = (np.empty((6, 6)), np.empty(6), np.empty(6))
    for q, qd in zip(Q, QD):
        M, c, g = u.mass_coriolis_torque_gravity(q, qd)
        assert np.array_equal(M, u.mass(q)) and np.array_equal(c, u.coriolis_torque(q, qd))
        assert np.array_equal(g, u.gravity(q))
        filled = u.mass_coriolis_torque_gravity(q, qd, out=outs)
        assert all(a is b for a, b in zip(filled, outs))
        assert np.array_equal(outs[0], M) and np.array_equal(outs[1], c) and np.array_equal(outs[2], g)
        # and the older one-pass (M, C, g) in base coordinates agrees to rounding
        M1, C1, g1 = u.mass_coriolis_gravity(q, qd)
        assert relative(M1, M) <= 1e-12 and relative(C1 @ qd, c) <= 1e-12 and relative(g1, g) <= 1e-12


@pytest.mark.parametrize("n", [1, 7, 2500])
def test_batches_are_a_loop_of_single_calls_bit_for_bit_at_any_thread_count(n):
    Q, QD, QDD = states(25 + n, n)
    tau_loop = np.array([u.inverse_dynamics(q, qd, qdd) for q, qd, qdd in zip(Q, QD, QDD)])
    M_loop = np.array([u.mass(q) for q in Q])
    c_loop = np.array([u.coriolis_torque(q, qd) for q, qd in zip(Q, QD)])
    g_loop = np.array([u.gravity(q) for q in Q])
    for threads in (0, 1, 2, 5):
        assert np.array_equal(u.inverse_dynamics_batch(Q, QD, QDD, threads=threads), tau_loop)
        M, c, g = u.mass_coriolis_torque_gravity_batch(Q, QD, threads=threads)
        assert np.array_equal(M, M_loop) and np.array_equal(c, c_loop) and np.array_equal(g, g_loop)
        assert np.array_equal(u.mass_batch(Q, threads=threads), M_loop)
        assert np.array_equal(u.gravity_batch(Q, threads=threads), g_loop)
    out = np.empty((n, 6))
    assert u.inverse_dynamics_batch(Q, QD, QDD, out=out) is out and np.array_equal(out, tau_loop)
    # lists and non-contiguous input are converted once, same numbers
    assert np.array_equal(u.inverse_dynamics_batch(Q.tolist(), np.asfortranarray(QD), QDD), tau_loop)


def test_batches_from_several_python_threads_at_once():
    """The batches release the GIL and share no buffers: four Python threads on one model get the serial numbers."""
    Q, QD, QDD = states(26, 3000)
    expected = u.inverse_dynamics_batch(Q, QD, QDD, threads=1)
    results = [None] * 4

    def work(k):
        results[k] = u.inverse_dynamics_batch(Q, QD, QDD)

    workers = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join()
    assert all(np.array_equal(r, expected) for r in results)


def test_empty_batch():
    empty = np.zeros((0, 6))
    assert u.inverse_dynamics_batch(empty, empty, empty).shape == (0, 6)
    M, c, g = u.mass_coriolis_torque_gravity_batch(empty, empty)
    assert M.shape == (0, 6, 6) and c.shape == (0, 6) and g.shape == (0, 6)


def test_computed_torque_is_rnea_plus_damping_bit_for_bit():
    rng = np.random.default_rng(27)
    kp, kd = np.full(6, 800.0), np.full(6, 200.0)
    damping = np.array([2.0, 2.0, 2.0, 0.3, 0.3, 0.3])
    tau = np.empty(6)
    for _ in range(100):
        q, qd, q_d, qd_d, qdd_d = rng.uniform(-2, 2, (5, 6))
        assert u.computed_torque(q, qd, q_d, qd_d, qdd_d, kp, kd, damping, np.full(6, 1e9), tau) == 0
        a = qdd_d + kd * (qd_d - qd) + kp * (q_d - q)
        assert np.array_equal(tau, u.inverse_dynamics(q, qd, a) + damping * qd)


def test_signatures_are_introspectable():
    assert str(inspect.signature(u.mass)) == "(q, out=None)"
    assert str(inspect.signature(u.inverse_dynamics)) == "(q, qd, qdd, out=None)"
    assert "threads" in u.inverse_dynamics_batch.__doc__


Z = np.zeros(6)
ZN = np.zeros((5, 6))


@pytest.mark.parametrize("call, error, message", [
    (lambda: u.mass(np.zeros(5)), ValueError, r"^q: expected 6 values, got 5$"),
    (lambda: u.mass(np.zeros((2, 3))), ValueError, r"^q: expected 6 values, got an array of shape \(2, 3\)"),
    (lambda: u.inverse_dynamics(Z, Z, [0, 0, np.inf, 0, 0, 0]), ValueError, r"^qdd: entry 2 is not finite"),
    (lambda: u.inverse_dynamics(Z, "abcdef", Z), TypeError, r"^qd: expected 6 numbers"),
    (lambda: u.mass(Z, out=np.zeros((6, 5))), ValueError, r"^out: expected a writeable C-contiguous float64 array "
                                                         r"of shape \(6, 6\), got \(6, 5\)"),
    (lambda: u.gravity(Z, out=np.zeros(6, dtype=np.float32)), ValueError, r"^out: expected a writeable"),
    (lambda: u.gravity(Z, out=np.zeros(12)[::2]), ValueError, r"^out: expected a writeable C-contiguous"),
    (lambda: u.gravity(Z, out=u.HOME_Q), ValueError, r"^out: expected a writeable"),  # HOME_Q is read-only
    (lambda: u.mass_coriolis_torque_gravity(Z, Z, out=np.zeros(6)), ValueError, r"^out: expected a tuple \(M, c, g\)"),
    (lambda: u.mass_coriolis_torque_gravity(Z, Z, out=(np.zeros((6, 6)), np.zeros(6), np.zeros(5))), ValueError,
     r"^out\[2\] \(g\): expected"),
    (lambda: u.mass(), TypeError, r"mass\(\) missing required argument 'q'"),
    (lambda: u.mass(Z, None, None), TypeError, r"mass\(\) takes at most 2 arguments \(3 given\)"),
    (lambda: u.gravity(Z, output=Z), TypeError, r"gravity\(\) got an unexpected keyword argument 'output'"),
    (lambda: u.gravity(Z, q=Z), TypeError, r"gravity\(\) got multiple values for argument 'q'"),
    (lambda: u.computed_torque(Z, Z, Z, Z, Z, Z, Z, Z, Z, np.zeros(6, dtype=np.int64)), ValueError, r"^tau_out"),
    (lambda: u.inverse_dynamics_batch(np.zeros((5, 7)), ZN, ZN), ValueError, r"^Q: expected shape \(N, 6\), got "
                                                                             r"\(5, 7\)"),
    (lambda: u.inverse_dynamics_batch(ZN, np.zeros((4, 6)), ZN), ValueError, r"^QD: expected shape \(5, 6\) like Q, "
                                                                             r"got \(4, 6\)"),
    (lambda: u.inverse_dynamics_batch(ZN, ZN, np.zeros(6)), ValueError, r"^QDD: expected shape \(5, 6\) like Q, "
                                                                        r"got \(6,\)"),
    (lambda: u.inverse_dynamics_batch(ZN, ZN, np.where(np.eye(5, 6) > 0, np.nan, 0.0)), ValueError,
     r"^QDD\[0\]: entry 0 is not finite"),
    (lambda: u.inverse_dynamics_batch(ZN, ZN, ZN, out=np.zeros((5, 5))), ValueError, r"^out: expected a writeable "
                                                                                     r"C-contiguous float64 array of "
                                                                                     r"shape \(5, 6\)"),
    (lambda: u.inverse_dynamics_batch(ZN, ZN, ZN, threads=-1), ValueError, r"^threads: expected >= 0"),
    (lambda: u.mass_coriolis_torque_gravity_batch(ZN, np.zeros((5, 3))), ValueError, r"^QD: expected shape \(5, 6\)"),
    (lambda: u.mass_batch(np.zeros(6)), ValueError, r"^Q: expected shape \(N, 6\), got \(6,\)"),
    (lambda: u.gravity_batch([[1, 2, 3, 4, 5, np.nan]]), ValueError, r"^Q\[0\]: entry 5 is not finite"),
])
def test_bad_input_names_the_argument(call, error, message):
    with pytest.raises(error, match=message):
        call()
