"""Side-by-side rows for `rosrun rovi_system benchmarks`: each of our dynamics and kinematics calls beside the peer's
equivalent (Pinocchio, ur_analytic_ik), timed in the same run, interleaved repeat by repeat so that both see the same
load, medians over the repeats.

``dynamics_rows(config)`` and ``kinematics_rows(config)`` -> (rows, checks): Row per call; checks is what says that
both sides compute the same thing (Pinocchio's model from our URDF agrees to ~1e-15; the IK solution sets agree).
A peer that cannot be imported gives rows with peer_us None and the reason.
"""
from __future__ import annotations

import statistics
import timeit
from dataclasses import asdict, dataclass, field
from typing import Callable, Dict, List, Optional, Tuple

import numpy as np

import ur5_dynamics as u
from ur5_dynamics import peers


@dataclass
class Config:
    seed: int = 0
    repeats: int = 11        # timing repeats per row (the medians are over these)
    number: int = 20000      # calls per repeat for the one-call rows
    batch: int = 10000       # states (poses) in the batch rows

    def check(self) -> None:
        if self.repeats < 1 or self.number < 1 or self.batch < 2:
            raise ValueError(f"benchmark config: need repeats >= 1, number >= 1 and batch >= 2, got repeats "
                             f"{self.repeats}, number {self.number}, batch {self.batch}")


@dataclass
class Row:
    section: str
    name: str
    unit: str                         # "us/call", "us/q", "us/pose"
    ours: str                         # the call timed
    ours_us: float                    # median
    peer: str                         # the peer's call, or why there is none
    peer_us: Optional[float]          # median, None without a peer
    ours_samples_us: List[float] = field(default_factory=list)
    peer_samples_us: List[float] = field(default_factory=list)

    @property
    def ratio(self) -> Optional[float]:
        """ours / peer (below 1: ours is faster)"""
        return None if self.peer_us is None else self.ours_us / self.peer_us

    def as_dict(self) -> Dict:
        result = asdict(self)
        result["ratio_ours_over_peer"] = self.ratio
        return result


def paired_medians(ours: Callable[[], object], theirs: Optional[Callable[[], object]], number: int, repeats: int,
                   per: int = 1) -> Tuple[List[float], List[float]]:
    """Per-item times (us) of each repeat, ours and theirs alternating which goes first."""
    ours_us, theirs_us = [], []
    for repeat in range(repeats):
        order = [(ours, ours_us), (theirs, theirs_us)]
        if repeat % 2:
            order.reverse()
        for function, samples in order:
            if function is not None:
                samples.append(timeit.Timer(function).timeit(number) / (number * per) * 1e6)
    return ours_us, theirs_us


def _row(section, name, unit, ours_text, ours, peer_text, theirs, number, repeats, per=1) -> Row:
    ours_us, theirs_us = paired_medians(ours, theirs, number, repeats, per)
    return Row(section, name, unit, ours_text, statistics.median(ours_us), peer_text,
               statistics.median(theirs_us) if theirs_us else None, ours_us, theirs_us)


def _states(config: Config):
    rng = np.random.default_rng(config.seed)
    n = config.batch
    return (rng.uniform(u.Q_MIN, u.Q_MAX, (n, 6)), rng.uniform(-u.QD_MAX, u.QD_MAX, (n, 6)),
            rng.uniform(-20.0, 20.0, (n, 6)))


def dynamics_rows(config: Config) -> Tuple[List[Row], Dict]:
    """M, g, C qd, RNEA one call (also with out=), the three together, and the batches, beside Pinocchio."""
    config.check()
    Q, QD, QDD = _states(config)
    q, qd, qdd = Q[0], QD[0], QDD[0]
    try:
        p = peers.pinocchio_model()
        pin, model, data, model0, data0 = p.pin, p.model, p.data, p.model_no_gravity, p.data_no_gravity
        checks = {"pinocchio": p.version, "max_relative_difference": peers.pinocchio_agreement(p, 1000, config.seed)}
        name = f"Pinocchio {p.version}"
    except peers.PeerUnavailable as error:
        pin = None
        checks = {"pinocchio": None, "unavailable": str(error)}
        name = f"none ({error})"

    def peer(text, function):
        return (f"{name} {text}", function) if pin is not None else (name, None)

    M_out, v_out = np.empty((6, 6)), np.empty(6)
    n, r, b = config.number, config.repeats, config.batch
    rows = [
        _row("dynamics", "mass matrix M(q), one call", "us/call", "mass(q)", lambda: u.mass(q),
             *peer("crba (upper triangle only)", lambda: pin.crba(model, data, q)), n, r),
        _row("dynamics", "mass matrix M(q), one call, into out=", "us/call", "mass(q, out=M)",
             lambda: u.mass(q, out=M_out), *peer("crba (upper triangle only)", lambda: pin.crba(model, data, q)), n, r),
        _row("dynamics", "gravity g(q), one call", "us/call", "gravity(q)", lambda: u.gravity(q),
             *peer("computeGeneralizedGravity", lambda: pin.computeGeneralizedGravity(model, data, q)), n, r),
        _row("dynamics", "C(q, qd) qd, one call", "us/call", "coriolis_torque(q, qd)", lambda: u.coriolis_torque(q, qd),
             *peer("nonLinearEffects, zero-gravity model", lambda: pin.nonLinearEffects(model0, data0, q, qd)), n, r),
        _row("dynamics", "RNEA, one call", "us/call", "inverse_dynamics(q, qd, qdd)",
             lambda: u.inverse_dynamics(q, qd, qdd), *peer("rnea", lambda: pin.rnea(model, data, q, qd, qdd)), n, r),
        _row("dynamics", "RNEA, one call, into out=", "us/call", "inverse_dynamics(q, qd, qdd, out=tau)",
             lambda: u.inverse_dynamics(q, qd, qdd, out=v_out),
             *peer("rnea", lambda: pin.rnea(model, data, q, qd, qdd)), n, r),
        _row("dynamics", "M, C qd and g together, one state", "us/call", "mass_coriolis_torque_gravity(q, qd)",
             lambda: u.mass_coriolis_torque_gravity(q, qd),
             *peer("crba + nonLinearEffects (zero gravity) + computeGeneralizedGravity",
                   lambda: (pin.crba(model, data, q), pin.nonLinearEffects(model0, data0, q, qd),
                            pin.computeGeneralizedGravity(model, data, q))), max(1, n // 2), r),
    ]

    def pin_rnea_loop():
        for i in range(b):
            pin.rnea(model, data, Q[i], QD[i], QDD[i])

    def pin_mcg_loop():
        for i in range(b):
            pin.crba(model, data, Q[i])
            pin.nonLinearEffects(model0, data0, Q[i], QD[i])
            pin.computeGeneralizedGravity(model, data, Q[i])

    auto = f"{u.batch_threads(b)} threads" if u.batch_threads(b) > 1 else "1 thread"
    loop_text = "a Python loop of rnea (its Python API has no batch call)"
    rows += [
        _row("dynamics", f"RNEA batch of {b}, per q", "us/q", f"inverse_dynamics_batch(Q, QD, QDD) ({auto})",
             lambda: u.inverse_dynamics_batch(Q, QD, QDD), *peer(loop_text, pin_rnea_loop), 1, r, b),
        _row("dynamics", f"RNEA batch of {b}, per q, one thread", "us/q",
             "inverse_dynamics_batch(Q, QD, QDD, threads=1)", lambda: u.inverse_dynamics_batch(Q, QD, QDD, threads=1),
             *peer(loop_text, pin_rnea_loop), 1, r, b),
        _row("dynamics", f"M, C qd and g batch of {b}, per state", "us/q",
             f"mass_coriolis_torque_gravity_batch(Q, QD) ({auto})", lambda: u.mass_coriolis_torque_gravity_batch(Q, QD),
             *peer("a Python loop of crba + nonLinearEffects + computeGeneralizedGravity", pin_mcg_loop), 1, r, b),
    ]
    return rows, checks


def kinematics_rows(config: Config) -> Tuple[List[Row], Dict]:
    """FK and IK (all solutions) one call, and the IK batch, beside ur_analytic_ik on the same poses."""
    config.check()
    Q = _states(config)[0]
    Ts = u.fwd_kin_batch(Q)
    q, T = Q[0], Ts[0]
    try:
        theirs = peers.import_ur_analytic_ik()
        their_Ts = peers.ur_analytic_ik_poses(theirs, Ts)
        from importlib.metadata import version  # pylint: disable=import-outside-toplevel
        name = f"ur_analytic_ik {version('ur-analytic-ik')}"
        solutions, counts = u.inv_kin_batch(Ts)
        checks = {"ur_analytic_ik": version("ur-analytic-ik"),
                  "solution_sets_agree_fraction": peers.ik_solution_sets_agree(theirs, their_Ts, solutions, counts)}
    except peers.PeerUnavailable as error:
        theirs = None
        checks = {"ur_analytic_ik": None, "unavailable": str(error)}
        name = f"none ({error})"

    def peer(text, function):
        return (f"{name} {text}", function) if theirs is not None else (name, None)

    def their_ik_loop():
        for pose in their_Ts:
            theirs.inverse_kinematics(pose)

    n, r, b = config.number, config.repeats, config.batch
    q_list = [float(x) for x in q]
    rows = [
        _row("kinematics", "FK, one call", "us/call", "fwd_kin(q)", lambda: u.fwd_kin(q),
             *peer("forward_kinematics(*q)", lambda: theirs.forward_kinematics(*q_list)), n, r),
        _row("kinematics", "IK, all solutions, one call", "us/call", "inv_kin(T)", lambda: u.inv_kin(T),
             *peer("inverse_kinematics(T)", lambda: theirs.inverse_kinematics(their_Ts[0])), max(1, n // 4), r),
        _row("kinematics", f"IK batch of {b}, per pose", "us/pose", "inv_kin_batch(Ts)", lambda: u.inv_kin_batch(Ts),
             *peer("a Python loop of inverse_kinematics (no batch call)", their_ik_loop), 1, r, b),
    ]
    return rows, checks
