"""Conversion of a Cartesian trajectory into a UR5 joint trajectory through the analytic IK.

Every sample of the Cartesian trajectory is solved with the analytic IK (all solutions within the joint limits, from
``ur5_dynamics.inv_kin_batch``) and the solution nearest (L2) to the previous sample's joints is kept, starting from
the robot's current joints q0: the nearest-solution rule of the original (spec §3.1). A joint at +-pi (the end of
the IK's [-pi, pi] range) is also offered as its 2 pi equivalent, so a joint that stays at pi does not look like a
2 pi jump (the original compared the normalised angles, which makes the rule leave the branch there). Joint velocities come from
second-order finite differences of the joint samples and are checked against the joint velocity limits (pi rad/s for
the UR5). A failure is a status of the result, not an exception; call raise_for_status() to turn it into one.
"""

import dataclasses
import enum
import importlib
from typing import Optional

import numpy as np

from rovi_planner import _core
from rovi_planner.exceptions import (
    JointVelocityLimitError,
    KinematicsUnavailableError,
    UnreachableError,
)

NUM_JOINTS = 6


class ConversionStatus(enum.IntEnum):
    """Outcome of to_joint_trajectory(), in KDL's convention: 0 success, negative failure."""

    OK = 0
    UNREACHABLE = -1
    JOINT_VELOCITY_LIMIT = -2


@dataclasses.dataclass(frozen=True)
class JointTrajectoryResult:
    """A joint trajectory sampled on the Cartesian trajectory's grid, with its checks.

    Arrays are float64: times_s (M,), q_rad (M, 6) with NaN rows at unreachable samples, qd_rad_s and qdd_rad_s2
    (M, 6) from finite differences; max_abs_qd_rad_s is over the samples where qd is defined. violation_* describe
    the first sample (in time) where some joint exceeds its velocity limit; unreachable_indices lists every sample
    without an IK solution.
    """

    status: ConversionStatus
    message: str
    times_s: np.ndarray
    q_rad: np.ndarray
    qd_rad_s: np.ndarray
    qdd_rad_s2: np.ndarray
    qd_limit_rad_s: np.ndarray
    max_abs_qd_rad_s: np.ndarray
    unreachable_indices: np.ndarray
    violation_index: Optional[int] = None
    violation_time_s: Optional[float] = None
    violation_joint: Optional[int] = None
    start_jump_rad: float = 0.0  # max |q(0) - q0| over the joints: how far the first sample is from q0

    @property
    def ok(self):
        return self.status == ConversionStatus.OK

    @property
    def max_qd_ratio(self):
        """Largest |qd| / limit over all joints and samples (NaN if some sample is unreachable)."""
        return float(np.max(self.max_abs_qd_rad_s / self.qd_limit_rad_s))

    def raise_for_status(self):
        """Raise UnreachableError or JointVelocityLimitError unless the status is OK; return self otherwise."""
        if self.status == ConversionStatus.UNREACHABLE:
            raise UnreachableError(self.message)
        if self.status == ConversionStatus.JOINT_VELOCITY_LIMIT:
            raise JointVelocityLimitError(self.message)
        return self


# what to_joint_trajectory needs of a kinematics object; the limits are the robot's (ur5_dynamics: from the URDF)
KINEMATICS_INTERFACE = ("inv_kin_batch", "Q_MIN", "Q_MAX", "QD_MAX")


def _load_kinematics(kinematics):
    if kinematics is None:
        try:
            kinematics = importlib.import_module("ur5_dynamics")
        except ImportError as exc:
            raise KinematicsUnavailableError(
                "to_joint_trajectory needs the ur5_dynamics module for the analytic IK, which cannot be imported "
                f"({exc})") from exc
    missing = [name for name in KINEMATICS_INTERFACE if not hasattr(kinematics, name)]
    if missing:
        raise ValueError(f"to_joint_trajectory: kinematics {kinematics!r} lacks {', '.join(missing)}")
    return kinematics


def _check_rigid(name, T):
    T = np.asarray(T, dtype=np.float64)
    if T.shape != (4, 4):
        raise ValueError(f"to_joint_trajectory: {name} must have shape (4, 4), got {T.shape}")
    if not np.all(np.isfinite(T)):
        raise ValueError(f"to_joint_trajectory: {name} contains NaN or infinite values")
    R = T[:3, :3]
    err = max(
        np.abs(R.T @ R - np.eye(3)).max(),
        abs(np.linalg.det(R) - 1.0),
        np.abs(T[3] - (0.0, 0.0, 0.0, 1.0)).max(),
    )
    if err > _core.RIGID_TOLERANCE:
        raise ValueError(f"to_joint_trajectory: {name} is not a rigid transform (error {err:.3g})")
    return T


# A joint angle this close to +-pi is also offered as its 2 pi equivalent (the other end of the [-pi, pi] range).
WRAP_TOLERANCE_RAD = 1e-6


def _with_wrapped_equivalents(solutions, counts, q_min, q_max, tol=WRAP_TOLERANCE_RAD):
    """Add, for every candidate, the equivalents with each joint that sits at an end of its range moved by 2 pi to
    the other end (still within [q_min - tol, q_max + tol]).

    The analytic IK normalises angles to [-pi, pi], so a joint that stays at pi (e.g. q6 of the side grasp's
    wrist-up branch) comes out as -pi in one sample and +pi in the next: a 2 pi gap that makes the nearest rule
    jump to another branch although the robot would not move that joint at all.
    """
    n, k, dof = solutions.shape
    valid = np.arange(k)[None, :] < counts[:, None]
    at_end = valid[..., None] & np.isfinite(solutions) & (np.abs(np.abs(solutions) - np.pi) <= tol)
    if not at_end.any():
        return solutions, counts
    rows = []
    for i in range(n):
        cands = []
        for c in solutions[i, : counts[i]]:
            variants = [c]
            for j in np.flatnonzero(np.isfinite(c) & (np.abs(np.abs(c) - np.pi) <= tol)):
                alt = c[j] - 2.0 * np.pi * np.sign(c[j])
                if q_min[j] - tol <= alt <= q_max[j] + tol:
                    variants += [np.where(np.arange(dof) == j, alt, v) for v in variants]
            cands.extend(variants)
        rows.append(cands)
    width = max(len(r) for r in rows)
    out = np.full((n, width, dof), np.nan)
    for i, r in enumerate(rows):
        if r:
            out[i, : len(r)] = r
    return out, np.array([len(r) for r in rows], dtype=np.int64)


def _nearest_solutions(solutions, counts, q0, q_min=None, q_max=None):
    """Keep, sample by sample, the IK solution nearest to the previous joints (in C++), candidates at +-pi also as
    their 2 pi equivalents within [q_min, q_max] (default [-pi, pi]). Returns (q, unreachable)."""
    solutions = np.asarray(solutions, dtype=np.float64)
    counts = np.asarray(counts, dtype=np.int64).reshape(-1)
    if solutions.ndim != 3 or solutions.shape[0] != counts.shape[0] or solutions.shape[2] != NUM_JOINTS:
        raise ValueError(f"inv_kin_batch returned solutions {solutions.shape} and counts {counts.shape}; expected "
                         f"(N, K, {NUM_JOINTS}) and (N,)")
    q_min = np.full(NUM_JOINTS, -np.pi) if q_min is None else np.broadcast_to(np.asarray(q_min, float), (NUM_JOINTS,))
    q_max = np.full(NUM_JOINTS, np.pi) if q_max is None else np.broadcast_to(np.asarray(q_max, float), (NUM_JOINTS,))
    solutions, counts = _with_wrapped_equivalents(solutions, counts, q_min, q_max)
    q, unreachable = _core.select_nearest(solutions, counts, q0)
    return q, np.asarray(unreachable, dtype=np.int64)


def to_joint_trajectory(traj, dt, q0, ee_T_tcp=None, *, qd_limit_rad_s=None, kinematics=None):
    """Convert a Cartesian trajectory into joint samples with the nearest-solution IK rule.

    traj: a CartesianTrajectory of the flange (base_T_ee), or of the TCP when ee_T_tcp is given.
    dt: sample step [s]; the grid is traj.sample(dt)'s (it includes the end time).
    q0: (6,) current joints [rad]; the first sample takes the IK solution nearest to it.
    ee_T_tcp: (4, 4) pose of the trajectory's frame in the flange frame (e.g. ur5_dynamics.EE_T_TCP), or None when
        the trajectory already describes the flange.
    qd_limit_rad_s: joint velocity limits, a scalar or (6,); default kinematics.QD_MAX (the URDF's for the UR5).
    kinematics: an object with inv_kin_batch(Ts (N, 4, 4)) -> (solutions (N, 8, 6) NaN-padded, counts (N,)) and
        the joint limits Q_MIN, Q_MAX (rad) and QD_MAX (rad/s), each (6,); default the ur5_dynamics module.

    Returns a JointTrajectoryResult; unreachable samples and velocity-limit violations are reported in its status,
    message and fields (index and time of the first violation). Raises ValueError for bad arguments and
    KinematicsUnavailableError when ur5_dynamics cannot be imported.
    """
    kin = _load_kinematics(kinematics)
    dt = float(dt)
    if not np.isfinite(dt) or dt <= 0.0:
        raise ValueError(f"to_joint_trajectory: dt must be positive and finite, got {dt}")
    q0 = np.asarray(q0, dtype=np.float64).reshape(-1)
    if q0.shape != (NUM_JOINTS,) or not np.all(np.isfinite(q0)):
        raise ValueError(f"to_joint_trajectory: q0 must be 6 finite joint angles, got {q0}")
    if qd_limit_rad_s is None:
        qd_limit_rad_s = kin.QD_MAX
    qd_limit = np.broadcast_to(np.asarray(qd_limit_rad_s, dtype=np.float64), (NUM_JOINTS,)).copy()
    if not np.all(np.isfinite(qd_limit)) or np.any(qd_limit <= 0.0):
        raise ValueError(f"to_joint_trajectory: qd_limit_rad_s must be positive and finite, got {qd_limit}")

    times, poses = traj.sample(dt)
    if ee_T_tcp is not None:
        poses = poses @ np.linalg.inv(_check_rigid("ee_T_tcp", ee_T_tcp))  # base_T_tcp @ tcp_T_ee = base_T_ee
    solutions, counts = kin.inv_kin_batch(poses)
    q, unreachable = _nearest_solutions(np.asarray(solutions), np.asarray(counts), q0,
                                        kin.Q_MIN, kin.Q_MAX)

    if len(times) > 1:
        qd = np.gradient(q, times, axis=0)
        qdd = np.gradient(qd, times, axis=0)
    else:
        qd = np.zeros_like(q)
        qdd = np.zeros_like(q)
    defined = np.all(np.isfinite(qd), axis=1)  # qd is NaN next to unreachable samples
    max_abs_qd = np.abs(qd[defined]).max(axis=0) if defined.any() else np.full(NUM_JOINTS, np.nan)
    fields = dict(
        times_s=times, q_rad=q, qd_rad_s=qd, qdd_rad_s2=qdd, qd_limit_rad_s=qd_limit,
        max_abs_qd_rad_s=max_abs_qd, unreachable_indices=unreachable,
        start_jump_rad=float(np.abs(q[0] - q0).max()) if np.all(np.isfinite(q[0])) else float("nan"),
    )

    if len(unreachable) > 0:
        i = int(unreachable[0])
        p = poses[i, :3, 3]
        message = (
            f"{len(unreachable)} of {len(times)} samples have no IK solution within the joint limits; the first is "
            f"sample {i} at t = {times[i]:.3f} s, flange at ({p[0]:.4f}, {p[1]:.4f}, {p[2]:.4f}) m in the base frame"
        )
        return JointTrajectoryResult(ConversionStatus.UNREACHABLE, message, **fields)

    over = np.abs(qd) > qd_limit
    if np.any(over):
        i, j = (int(v) for v in np.argwhere(over)[0])  # argwhere is row-major: earliest sample first
        message = (
            f"joint {j + 1} moves at {qd[i, j]:.3f} rad/s at sample {i} (t = {times[i]:.3f} s), over its limit of "
            f"{qd_limit[j]:.3f} rad/s; {int(np.any(over, axis=1).sum())} samples exceed a limit, the worst at "
            f"{np.max(max_abs_qd / qd_limit):.2f} times the limit"
        )
        return JointTrajectoryResult(
            ConversionStatus.JOINT_VELOCITY_LIMIT, message, violation_index=i, violation_time_s=float(times[i]),
            violation_joint=j, **fields)

    message = (
        f"{len(times)} samples over {times[-1]:.3f} s; max |qd| = {np.max(max_abs_qd):.3f} rad/s "
        f"({100.0 * np.max(max_abs_qd / qd_limit):.1f} % of the limit)"
    )
    return JointTrajectoryResult(ConversionStatus.OK, message, **fields)
