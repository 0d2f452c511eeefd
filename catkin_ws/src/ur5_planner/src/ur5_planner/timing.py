"""Time-optimal parameterisation of a joint-space path within velocity and acceleration limits (TOPP-RA).

The planner's path is piecewise linear. ``time_parameterize`` resamples each segment (spacing
``spline_spacing_rad``), fits a C2 cubic spline through the samples (it stays close to the segments and rounds the
corners) and runs TOPP-RA on it. The output is sampled every ``dt_s`` and then *checked*: if any sample exceeds
a limit (TOPP-RA enforces them on its grid, not between grid points), the whole trajectory is slowed uniformly by
the smallest factor that restores them. ``linear_trajectory`` is the exact fallback: straight segments with
synchronised bang-bang/trapezoidal profiles, stopping at every waypoint.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from .exceptions import InvalidInputError


@dataclass
class Trajectory:
    """A joint trajectory sampled at t_s (N,): positions q_rad, velocities qd_rad_s, accelerations qdd_rad_s2 (N, 6)."""
    t_s: np.ndarray
    q_rad: np.ndarray
    qd_rad_s: np.ndarray
    qdd_rad_s2: np.ndarray
    method: str = "toppra"

    @property
    def duration_s(self) -> float:
        return float(self.t_s[-1]) if len(self.t_s) else 0.0

    def limit_ratios(self, v_max_rad_s, a_max_rad_s2) -> tuple:
        """(max |qd| / v_max, max |qdd| / a_max) over all samples and joints; both <= 1 within the limits."""
        v = np.broadcast_to(np.asarray(v_max_rad_s, dtype=float), (6,))
        a = np.broadcast_to(np.asarray(a_max_rad_s2, dtype=float), (6,))
        return float(np.max(np.abs(self.qd_rad_s) / v)), float(np.max(np.abs(self.qdd_rad_s2) / a))

    def within_limits(self, v_max_rad_s, a_max_rad_s2, tolerance: float = 1e-9) -> bool:
        rv, ra = self.limit_ratios(v_max_rad_s, a_max_rad_s2)
        return rv <= 1.0 + tolerance and ra <= 1.0 + tolerance


def stationary_trajectory(q_rad, dt_s: float = 0.001) -> Trajectory:
    """Two samples ``dt_s`` apart at ``q_rad``, at rest: the trajectory of a goal equal to the start (a
    FollowJointTrajectory goal needs a point, and a stop at the start is what "go where you are" means)."""
    q = np.asarray(q_rad, dtype=float).reshape(6)
    if not np.all(np.isfinite(q)) or not dt_s > 0:
        raise InvalidInputError(f"stationary_trajectory: need 6 finite joint values and dt_s > 0, got {q.tolist()}, "
                                f"{dt_s!r}")
    zeros = np.zeros((2, 6))
    return Trajectory(np.array([0.0, float(dt_s)]), np.stack([q, q]), zeros, zeros.copy(), "stationary")


def _limits(value, what: str) -> np.ndarray:
    array = np.broadcast_to(np.asarray(value, dtype=float), (6,)).copy()
    if not np.all(np.isfinite(array)) or np.any(array <= 0):
        raise InvalidInputError(f"{what} must be finite and > 0, got {value!r}")
    return array


def _check_path(path_q_rad) -> np.ndarray:
    path = np.asarray(path_q_rad, dtype=float)
    if path.ndim != 2 or path.shape[1] != 6 or path.shape[0] < 2:
        raise InvalidInputError(f"path must be an (N >= 2, 6) array, got shape {path.shape}")
    if not np.all(np.isfinite(path)):
        raise InvalidInputError("path contains NaN or inf")
    return path


def _dedupe(path: np.ndarray, eps: float = 1e-9) -> np.ndarray:
    keep = np.concatenate([[True], np.linalg.norm(np.diff(path, axis=0), axis=1) > eps])
    return path[keep]


def _sample(evaluate: Callable, duration_s: float, dt_s: float) -> tuple:
    n = max(2, int(np.ceil(duration_s / dt_s)) + 1)
    t = np.minimum(np.arange(n) * dt_s, duration_s)
    t[-1] = duration_s
    return (t,) + tuple(evaluate(t))


def _enforce_limits(traj: Trajectory, evaluate: Callable, v_max, a_max, dt_s: float) -> Trajectory:
    """Slow the trajectory uniformly (t -> t / k) until every sample is within the limits. The samples move
    when k changes, so repeat with the accumulated factor until they all pass."""
    k_total = 1.0
    for _ in range(50):
        rv, ra = traj.limit_ratios(v_max, a_max)
        k = max(rv, np.sqrt(ra))
        if k <= 1.0:
            return traj
        k_total *= k * (1.0 + 1e-4)
        kk = k_total

        def scaled(t, kk=kk):
            q, qd, qdd = evaluate(np.asarray(t) / kk)
            return q, qd / kk, qdd / kk ** 2

        base = traj.method.split("+")[0]
        t, q, qd, qdd = _sample(scaled, _duration_of(evaluate) * kk, dt_s)
        traj = Trajectory(t, q, qd, qdd, base + "+scaled")
    return traj


def linear_trajectory(path_q_rad, v_max_rad_s, a_max_rad_s2, dt_s: float = 0.001) -> Trajectory:
    """Exact path-following trajectory: each straight segment with a synchronised time-optimal trapezoidal
    (or triangular) profile, at rest at every waypoint."""
    path = _dedupe(_check_path(path_q_rad))
    v_max, a_max = _limits(v_max_rad_s, "v_max_rad_s"), _limits(a_max_rad_s2, "a_max_rad_s2")
    segments = []
    t0 = 0.0
    for a, b in zip(path[:-1], path[1:]):
        d = b - a
        length = np.linalg.norm(d)
        u = d / length
        with np.errstate(divide="ignore"):
            vs = float(np.min(v_max / np.abs(u)))
            as_ = float(np.min(a_max / np.abs(u)))
        t_acc = vs / as_
        if as_ * t_acc ** 2 >= length:  # triangular
            t_acc = np.sqrt(length / as_)
            vs = as_ * t_acc
            t_flat = 0.0
        else:
            t_flat = (length - as_ * t_acc ** 2) / vs
        segments.append((t0, a, u, length, vs, as_, t_acc, t_flat))
        t0 += 2 * t_acc + t_flat
    duration = t0

    def evaluate(t):
        t = np.atleast_1d(t)
        q, qd, qdd = np.zeros((len(t), 6)), np.zeros((len(t), 6)), np.zeros((len(t), 6))
        starts = np.array([s[0] for s in segments])
        index = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(segments) - 1)
        for i, (start, a, u, length, vs, as_, t_acc, t_flat) in enumerate(segments):
            m = index == i
            tau = np.clip(t[m] - start, 0.0, 2 * t_acc + t_flat)
            s = np.where(tau < t_acc, 0.5 * as_ * tau ** 2,
                         np.where(tau < t_acc + t_flat, 0.5 * as_ * t_acc ** 2 + vs * (tau - t_acc),
                                  length - 0.5 * as_ * (2 * t_acc + t_flat - tau) ** 2))
            sd = np.where(tau < t_acc, as_ * tau, np.where(tau < t_acc + t_flat, vs, as_ * (2 * t_acc + t_flat - tau)))
            sdd = np.where(tau < t_acc, as_, np.where(tau < t_acc + t_flat, 0.0, -as_))
            q[m] = a + np.outer(np.minimum(s, length), u)
            qd[m] = np.outer(sd, u)
            qdd[m] = np.outer(sdd, u)
        return q, qd, qdd

    evaluate.duration_s = duration
    t, q, qd, qdd = _sample(evaluate, duration, dt_s)
    return _enforce_limits(Trajectory(t, q, qd, qdd, "linear"), evaluate, v_max, a_max, dt_s)


def _resample(path: np.ndarray, spacing_rad: float) -> np.ndarray:
    points = [path[0]]
    for a, b in zip(path[:-1], path[1:]):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / spacing_rad)))
        for k in range(1, n + 1):
            points.append(a + (b - a) * k / n)
    return np.asarray(points)


def time_parameterize(path_q_rad, v_max_rad_s, a_max_rad_s2, dt_s: float = 0.001,
                      spline_spacing_rad: float = 1.0) -> Trajectory:
    """Time-optimal trajectory (TOPP-RA) along a C2 spline through the resampled path, at rest at both ends."""
    import toppra  # pylint: disable=import-outside-toplevel  (slow import, only needed here)
    import toppra.algorithm  # pylint: disable=import-outside-toplevel
    import toppra.constraint  # pylint: disable=import-outside-toplevel

    logging.getLogger("toppra").setLevel(logging.WARNING)
    path = _dedupe(_check_path(path_q_rad))
    v_max, a_max = _limits(v_max_rad_s, "v_max_rad_s"), _limits(a_max_rad_s2, "a_max_rad_s2")
    if not (np.isfinite(dt_s) and dt_s > 0) or not (np.isfinite(spline_spacing_rad) and spline_spacing_rad > 0):
        raise InvalidInputError(f"dt_s and spline_spacing_rad must be > 0, got {dt_s}, {spline_spacing_rad}")
    if len(path) < 2:
        return Trajectory(np.zeros(1), path[:1], np.zeros((1, 6)), np.zeros((1, 6)), "none")
    points = _resample(path, spline_spacing_rad)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    spline = toppra.SplineInterpolator(s, points, bc_type="clamped")
    constraints = [toppra.constraint.JointVelocityConstraint(np.stack([-v_max, v_max], axis=1)),
                   toppra.constraint.JointAccelerationConstraint(np.stack([-a_max, a_max], axis=1))]
    grid = np.linspace(0.0, s[-1], max(100, 4 * len(points)) + 1)
    instance = toppra.algorithm.TOPPRA(constraints, spline, gridpoints=grid)
    _, sd_grid, _ = instance.compute_parameterization(0.0, 0.0)
    sd_grid = np.asarray(sd_grid, dtype=float)
    if sd_grid.shape != grid.shape or not np.all(np.isfinite(sd_grid)):
        return linear_trajectory(path, v_max, a_max, dt_s)   # TOPP-RA failed (numerically): exact fallback
    evaluate, duration = _const_accel_profile(spline, grid, np.maximum(sd_grid, 0.0))
    t, q, qd, qdd = _sample(evaluate, duration, dt_s)
    q[0], q[-1] = path[0], path[-1]
    return _enforce_limits(Trajectory(t, q, qd, qdd, "toppra"), evaluate, v_max, a_max, dt_s)


def blend_corners(path_q_rad, radii_rad, spacing_rad: float = 0.01) -> np.ndarray:
    """Dense samples of the path with each interior corner i replaced by a quadratic Bezier blend from
    V - r u_in to V + r u_out (r = radii_rad[i - 1], clipped to half the shorter adjacent segment): C1, straight
    elsewhere, within r of the corner. Samples are at most spacing_rad apart (L2)."""
    path = _dedupe(_check_path(path_q_rad))
    if len(path) < 3:
        return densify(path, spacing_rad)
    radii = np.asarray(radii_rad, dtype=float)
    if radii.shape != (len(path) - 2,) or not np.all(np.isfinite(radii)) or np.any(radii < 0):
        raise InvalidInputError(f"blend_corners: expected {len(path) - 2} radii >= 0, got {radii_rad!r}")
    lengths = np.linalg.norm(np.diff(path, axis=0), axis=1)
    r = np.minimum(radii, 0.5 * np.minimum(lengths[:-1], lengths[1:]))
    pieces = [path[:1]]
    previous_end = path[0]
    for i in range(1, len(path) - 1):
        u_in = (path[i] - path[i - 1]) / lengths[i - 1]
        u_out = (path[i + 1] - path[i]) / lengths[i]
        a, v, b = path[i] - r[i - 1] * u_in, path[i], path[i] + r[i - 1] * u_out
        pieces.append(densify(np.stack([previous_end, a]), spacing_rad)[1:])
        n = max(2, int(np.ceil(2 * r[i - 1] / spacing_rad)) + 1)
        t = np.linspace(0.0, 1.0, n)[1:, None]
        pieces.append((1 - t) ** 2 * a + 2 * t * (1 - t) * v + t ** 2 * b)
        previous_end = b
    pieces.append(densify(np.stack([previous_end, path[-1]]), spacing_rad)[1:])
    return _dedupe(np.concatenate(pieces))


def time_parameterize_dense(points_q_rad, v_max_rad_s, a_max_rad_s2, dt_s: float = 0.001,
                            grid_spacing_rad: float = 0.005) -> Trajectory:
    """Time-optimal trajectory (TOPP-RA) along a C2 spline through densely sampled path points (e.g. from
    blend_corners), at rest at both ends; the limits are checked on the output as in time_parameterize."""
    import toppra  # pylint: disable=import-outside-toplevel
    import toppra.algorithm  # pylint: disable=import-outside-toplevel
    import toppra.constraint  # pylint: disable=import-outside-toplevel

    logging.getLogger("toppra").setLevel(logging.WARNING)
    points = _dedupe(_check_path(points_q_rad))
    v_max, a_max = _limits(v_max_rad_s, "v_max_rad_s"), _limits(a_max_rad_s2, "a_max_rad_s2")
    if len(points) < 2:
        return Trajectory(np.zeros(1), points[:1], np.zeros((1, 6)), np.zeros((1, 6)), "none")
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    # Natural ends (q'' = 0): the chord-length parameter keeps unit speed up to the ends; clamped ends
    # (q' = 0) would stall the path there and TOPP-RA with it.
    spline = toppra.SplineInterpolator(s, points, bc_type="natural")
    constraints = [toppra.constraint.JointVelocityConstraint(np.stack([-v_max, v_max], axis=1)),
                   toppra.constraint.JointAccelerationConstraint(np.stack([-a_max, a_max], axis=1))]
    grid = np.linspace(0.0, s[-1], max(100, int(np.ceil(s[-1] / grid_spacing_rad))) + 1)
    instance = toppra.algorithm.TOPPRA(constraints, spline, gridpoints=grid)
    _, sd_grid, _ = instance.compute_parameterization(0.0, 0.0)
    sd_grid = np.asarray(sd_grid, dtype=float) if sd_grid is not None else np.zeros(0)
    if sd_grid.shape != grid.shape or not np.all(np.isfinite(sd_grid)):
        return linear_trajectory(points, v_max, a_max, dt_s)
    evaluate, duration = _const_accel_profile(spline, grid, np.maximum(sd_grid, 0.0))
    t, q, qd, qdd = _sample(evaluate, duration, dt_s)
    q[0], q[-1] = points[0], points[-1]
    return _enforce_limits(Trajectory(t, q, qd, qdd, "toppra_blend"), evaluate, v_max, a_max, dt_s)


def _const_accel_profile(spline, grid: np.ndarray, sd: np.ndarray):
    """s(t) with constant path acceleration between grid points (TOPP-RA's parameterisation), vectorised."""
    ds = np.diff(grid)
    dt = 2.0 * ds / np.maximum(sd[:-1] + sd[1:], 1e-12)
    sdd = (sd[1:] ** 2 - sd[:-1] ** 2) / (2.0 * ds)
    t_grid = np.concatenate([[0.0], np.cumsum(dt)])
    duration = float(t_grid[-1])

    def evaluate(t):
        t = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), 0.0, duration)
        i = np.clip(np.searchsorted(t_grid, t, side="right") - 1, 0, len(ds) - 1)
        tau = t - t_grid[i]
        s = np.minimum(grid[i] + sd[i] * tau + 0.5 * sdd[i] * tau ** 2, grid[-1])
        s_dot = sd[i] + sdd[i] * tau
        dq, ddq = spline(s, 1), spline(s, 2)
        return spline(s), dq * s_dot[:, None], ddq * (s_dot ** 2)[:, None] + dq * sdd[i][:, None]

    evaluate.duration_s = duration
    return evaluate, duration


def _duration_of(evaluate) -> float:
    return float(evaluate.duration_s)


def densify(q_rad: np.ndarray, max_step_rad: float) -> np.ndarray:
    """Insert linear interpolants so consecutive rows are at most max_step_rad apart (L2)."""
    q_rad = np.asarray(q_rad, dtype=float)
    counts = np.maximum(1, np.ceil(np.linalg.norm(np.diff(q_rad, axis=0), axis=1) / max_step_rad).astype(int))
    if len(q_rad) < 2 or counts.max() == 1:
        return q_rad
    out = [q_rad[:1]]
    for i, n in enumerate(counts):
        fractions = np.arange(1, n + 1)[:, None] / n
        out.append(q_rad[i] + (q_rad[i + 1] - q_rad[i]) * fractions)
    return np.concatenate(out)


def path_length_rad(path_q_rad: Sequence) -> float:
    path = np.asarray(path_q_rad, dtype=float)
    return float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1))) if len(path) > 1 else 0.0
