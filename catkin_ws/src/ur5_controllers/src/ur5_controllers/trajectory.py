"""Joint trajectory validation and piecewise-polynomial interpolation (as ros_controllers' joint_trajectory_controller).

Between two points the interpolant is chosen by what the points give, as in control_msgs:
positions only -> linear; positions and velocities -> cubic (Hermite); positions, velocities and accelerations ->
quintic. Every segment is stored as quintic coefficients, so sampling is one polynomial evaluation.
"""
import threading

import numpy as np

SUCCESSFUL = 0
INVALID_GOAL = -1
INVALID_JOINTS = -2
OLD_HEADER_TIMESTAMP = -3
PATH_TOLERANCE_VIOLATED = -4
GOAL_TOLERANCE_VIOLATED = -5
PREEMPTED = -100            # not a control_msgs code: the goal was replaced or cancelled (action status PREEMPTED)

LIMIT_MARGIN = 1e-9
# A goal's limits (docs/CONTRACTS.md "Limits"): a planner's trajectory has a few thousand points and lasts seconds;
# beyond these a goal is a client's bug (and would cost the controller memory and the action server its thread)
MAX_POINTS = 100_000
MAX_DURATION_S = 3600.0


class TrajectoryError(ValueError):
    """An invalid trajectory; ``code`` is the control_msgs error code."""

    def __init__(self, code, message):
        super().__init__(message)
        self.code = code


def quintic_coefficients(T, p0, v0, a0, p1, v1, a1):
    """Coefficients c (6, n) of p(s) = sum c_k s^k on [0, T] matching position, velocity and acceleration."""
    T2, T3 = T * T, T * T * T
    c = np.empty((6,) + np.shape(p0))
    c[0], c[1], c[2] = p0, v0, 0.5 * a0
    h = p1 - p0 - v0 * T - 0.5 * a0 * T2
    dv = v1 - v0 - a0 * T
    da = a1 - a0
    c[3] = (10.0 * h - 4.0 * dv * T + 0.5 * da * T2) / T3
    c[4] = (-15.0 * h + 7.0 * dv * T - da * T2) / (T3 * T)
    c[5] = (6.0 * h - 3.0 * dv * T + 0.5 * da * T2) / (T3 * T2)
    return c


def cubic_coefficients(T, p0, v0, p1, v1):
    c = np.zeros((6,) + np.shape(p0))
    c[0], c[1] = p0, v0
    c[2] = (3.0 * (p1 - p0) - (2.0 * v0 + v1) * T) / (T * T)
    c[3] = (2.0 * (p0 - p1) + (v0 + v1) * T) / (T * T * T)
    return c


def linear_coefficients(T, p0, p1):
    c = np.zeros((6,) + np.shape(p0))
    c[0], c[1] = p0, (p1 - p0) / T
    return c


class JointTrajectory:
    """A validated trajectory for a fixed joint order: times (K,) [s] from its start, positions (K, n) [rad] and
    optional velocities/accelerations (K, n). Sample it with :meth:`sample` after :meth:`build`."""

    def __init__(self, times_s, positions, velocities=None, accelerations=None):
        self.times_s = np.asarray(times_s, dtype=float)
        self.positions = np.asarray(positions, dtype=float)
        self.velocities = None if velocities is None else np.asarray(velocities, dtype=float)
        self.accelerations = None if accelerations is None else np.asarray(accelerations, dtype=float)
        self._t = None
        self._c = None

    @property
    def duration_s(self):
        return float(self.times_s[-1])

    def build(self, p0, v0, a0, t0_s=0.0):
        """Precompute the segments, starting from the current state (p0, v0, a0) at time ``t0_s`` from the start.

        ``t0_s`` > 0 (a trajectory whose start time has passed): the points at or before ``t0_s`` are dropped and
        the first segment bridges from the state to the first later point, as joint_trajectory_controller does.
        Raises TrajectoryError(OLD_HEADER_TIMESTAMP) when no point is left.
        """
        t, P = self.times_s, self.positions
        V = self.velocities
        A = self.accelerations
        t0 = float(t0_s)
        if t0 > 0.0:
            keep = t > t0
            if not keep.any():
                raise TrajectoryError(OLD_HEADER_TIMESTAMP, f"the trajectory (duration {t[-1]:.3f} s) ended "
                                                            f"{t0 - t[-1]:.3f} s before it was taken")
            t, P = t[keep], P[keep]
            V = None if V is None else V[keep]
            A = None if A is None else A[keep]
        from_state = t[0] > t0
        knots_t = [t0] if from_state else []
        if from_state:
            knots = [(np.asarray(p0, float), np.asarray(v0, float), np.asarray(a0, float))]
        else:
            knots = []
        n = P.shape[1]
        for k in range(len(t)):
            knots_t.append(float(t[k]))
            knots.append((P[k], V[k] if V is not None else np.zeros(n), A[k] if A is not None else np.zeros(n)))
        coeffs = []
        for k in range(len(knots) - 1):
            T = knots_t[k + 1] - knots_t[k]
            (pa, va, aa), (pb, vb, ab) = knots[k], knots[k + 1]
            first_from_state = (k == 0 and from_state)
            if A is not None:
                coeffs.append(quintic_coefficients(T, pa, va, aa, pb, vb, ab))
            elif V is not None:
                coeffs.append(cubic_coefficients(T, pa, va, pb, vb))
            elif first_from_state:       # from a moving state to the first point: keep velocity continuity
                coeffs.append(cubic_coefficients(T, pa, va, pb, np.zeros(n)))
            else:
                coeffs.append(linear_coefficients(T, pa, pb))
        self._t = np.array(knots_t)
        self._c = np.array(coeffs) if coeffs else np.zeros((0, 6, n))
        self._end = knots[-1]
        return self

    def sample(self, t_s, p_out, v_out, a_out):
        """Write the desired position, velocity and acceleration at ``t_s`` (from the start) into the outputs.

        Before the start: the first knot. After the end: the last point, at rest. Returns True once past the end.
        """
        pva, past_end = self.sample_many(np.array([t_s], dtype=float))
        p_out[:], v_out[:], a_out[:] = pva[0]
        return bool(past_end[0])

    def sample_many(self, t_s):
        """The desired states at the times ``t_s`` (K,) from the start: ``(pva (K, 3, n), past_end (K,) bool)``,
        where ``pva[k]`` is [position; velocity; acceleration]. Vectorised, so the controller can sample a block of
        cycles ahead in one call (the desired state does not depend on the measured one)."""
        times = self._t
        t = np.asarray(t_s, dtype=float)
        past_end = t >= times[-1]
        k = np.clip(np.searchsorted(times, t, side="right") - 1, 0, max(len(times) - 2, 0))
        s = np.maximum(t - times[k], 0.0)
        one, zero = np.ones_like(s), np.zeros_like(s)
        s2 = s * s
        s3 = s2 * s
        # [p; v; a] = B(s) c with B the rows of the monomials s^0..s^5 and their first two derivatives
        basis = np.stack([np.stack([one, s, s2, s3, s2 * s2, s3 * s2], axis=-1),
                          np.stack([zero, one, 2.0 * s, 3.0 * s2, 4.0 * s3, 5.0 * s2 * s2], axis=-1),
                          np.stack([zero, zero, 2.0 * one, 6.0 * s, 12.0 * s2, 20.0 * s3], axis=-1)], axis=1)
        if len(self._c):
            pva = np.matmul(basis, self._c[k])
        else:
            pva = np.zeros((len(t), 3, len(self._end[0])))
        if past_end.any():
            pva[past_end, 0] = self._end[0]
            pva[past_end, 1:] = 0.0
        return pva, past_end


def trajectory_from_points(joint_names, times_s, positions, velocities, accelerations, expected_names,
                           lower, upper, velocity_limit):
    """Validate a trajectory given in message order and return it as a JointTrajectory in ``expected_names`` order.

    ``velocities``/``accelerations`` are per-point lists that may be empty (not given) for every point.
    Raises TrajectoryError(INVALID_JOINTS | INVALID_GOAL, message).
    """
    names = list(joint_names)
    if sorted(names) != sorted(expected_names) or len(set(names)) != len(names):
        raise TrajectoryError(INVALID_JOINTS, f"joint names {names} do not match the controller's {list(expected_names)}")
    n = len(names)
    perm = [names.index(j) for j in expected_names]
    K = len(times_s)
    if K == 0:
        raise TrajectoryError(INVALID_GOAL, "the trajectory has no points")
    if K > MAX_POINTS:
        raise TrajectoryError(INVALID_GOAL, f"the trajectory has {K} points, more than the limit of {MAX_POINTS}")
    t = np.asarray(times_s, dtype=float)
    bad = np.flatnonzero(~np.isfinite(t) | (np.diff(t, prepend=-np.inf) <= 0.0) | (t < 0.0))
    if len(bad):        # name the first bad point, never the whole list
        k = int(bad[0])
        raise TrajectoryError(INVALID_GOAL, f"time_from_start must be finite, >= 0 and strictly increasing: point "
                                            f"{k} has {t[k]!r} s" + (f" after {t[k - 1]!r} s" if k else ""))
    if t[-1] > MAX_DURATION_S:
        raise TrajectoryError(INVALID_GOAL, f"the trajectory lasts {t[-1]:.1f} s, more than the limit of "
                                            f"{MAX_DURATION_S:g} s")

    def matrix(rows, what, required):
        given = [len(r) for r in rows]
        if not required and all(g == 0 for g in given):
            return None
        wrong = [k for k, g in enumerate(given) if g != n]
        if wrong:
            raise TrajectoryError(INVALID_GOAL, f"every point needs {n} {what}: point {wrong[0]} has "
                                                f"{given[wrong[0]]} ({len(wrong)} points wrong)")
        M = np.asarray(rows, dtype=float)[:, perm]
        if not np.all(np.isfinite(M)):
            k, j = np.argwhere(~np.isfinite(M))[0]
            raise TrajectoryError(INVALID_GOAL, f"{what} contain NaN or inf: point {k}, {expected_names[j]} = "
                                                f"{M[k, j]!r}")
        return M

    P = matrix(positions, "positions", True)
    V = matrix(velocities, "velocities", False)
    A = matrix(accelerations, "accelerations", False)
    if A is not None and V is None:
        raise TrajectoryError(INVALID_GOAL, "accelerations given without velocities")
    bad = np.argwhere((P < lower - LIMIT_MARGIN) | (P > upper + LIMIT_MARGIN))
    if len(bad):
        k, j = bad[0]
        raise TrajectoryError(INVALID_GOAL, f"point {k}: {expected_names[j]} = {P[k, j]:.4f} rad is outside "
                                            f"[{lower[j]:.4f}, {upper[j]:.4f}]")
    if V is not None:
        bad = np.argwhere(np.abs(V) > velocity_limit + LIMIT_MARGIN)
        if len(bad):
            k, j = bad[0]
            raise TrajectoryError(INVALID_GOAL, f"point {k}: {expected_names[j]} velocity {V[k, j]:.4f} rad/s "
                                                f"exceeds {velocity_limit[j]:.4f}")
    return JointTrajectory(t, P, V, A)


class TrajectoryGoal:
    """A trajectory handed to the controller, shared between the caller's thread and the physics thread.

    The physics thread sets ``error_code``/``error_string`` and then ``done``; ``feedback`` holds the latest
    ``(t_s, desired, actual, error)`` positions sample. Tolerances are arrays in the controller's joint order
    (<= 0 means no check); ``start_time_s`` is the sim time at which time_from_start = 0 (None: when picked up).
    """

    def __init__(self, trajectory, path_tolerance, goal_tolerance, goal_velocity_tolerance, goal_time_tolerance_s,
                 start_time_s=None):
        self.trajectory = trajectory
        self.path_tolerance = np.asarray(path_tolerance, dtype=float)
        self.goal_tolerance = np.asarray(goal_tolerance, dtype=float)
        self.goal_velocity_tolerance = np.asarray(goal_velocity_tolerance, dtype=float)
        self.goal_time_tolerance_s = float(goal_time_tolerance_s)
        self.start_time_s = start_time_s
        self.done = threading.Event()
        self.error_code = None
        self.error_string = ""
        self.max_error_per_joint = np.zeros(len(self.path_tolerance))   # max |qd - q| so far [rad]
        self.feedback = None
        self._cancel = False
        # the path check in the loop compares against +inf where a tolerance is disabled (<= 0)
        self.checks_path = bool(np.any(self.path_tolerance > 0))
        self.path_limit = np.where(self.path_tolerance > 0, self.path_tolerance, np.inf)
        self.path_limit_list = self.path_limit.tolist()

    @property
    def max_error(self):
        """The largest tracking error |qd - q| over all joints so far [rad]."""
        return float(self.max_error_per_joint.max()) if len(self.max_error_per_joint) else 0.0

    def cancel(self):
        self._cancel = True

    def finish(self, code, message=""):
        if not self.done.is_set():
            self.error_code, self.error_string = code, message
            self.done.set()


def resample_for_controller(t_s, q, qd, qdd, sample_dt_s):
    """The samples of a finely timed trajectory (e.g. a planner's 1 kHz one) sent to the controller: every k-th
    one, k chosen so that they are about ``sample_dt_s`` apart (the controller interpolates between them), the t = 0
    sample dropped (the controller starts from its current state) and the last one always kept.

    Returns ``(t_s, q, qd, qdd)`` arrays (qdd None when None is given).
    """
    t = np.asarray(t_s, dtype=float)
    if t.ndim != 1 or len(t) == 0:
        raise ValueError(f"resample_for_controller: t_s must be a non-empty 1-D array, got shape {t.shape}")
    if not float(sample_dt_s) > 0.0:
        raise ValueError(f"resample_for_controller: sample_dt_s must be > 0, got {sample_dt_s!r}")
    step = max(1, int(round(sample_dt_s / max(t[1] - t[0], 1e-9)))) if len(t) > 1 else 1
    index = np.arange(step, len(t), step)
    if len(index) == 0 or index[-1] != len(t) - 1:
        index = np.append(index, len(t) - 1)
    return (t[index], np.asarray(q, dtype=float)[index], np.asarray(qd, dtype=float)[index],
            None if qdd is None else np.asarray(qdd, dtype=float)[index])
