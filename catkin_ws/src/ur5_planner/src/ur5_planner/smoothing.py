"""Smooth joint-space curves for time-optimal post-processing, and the rest-to-rest time lower bound.

TOPP-RA must slow down at every corner of a piecewise-linear path (at a sharp corner it must stop). The planner's
post-processing (``MotionPlanner.time_parameterize``) therefore also tries smooth curves, all collision-checked
(certified) before and after timing:

- ``direct_curve``: start -> goal, ending along a given joint-space direction (the approach into the grasp);
  with ``pull = 0`` it is the straight segment;
- ``bspline_curve``: the clamped cubic B-spline whose control polygon is the planner's path (each edge split into
  ``subdivisions`` pieces: more pieces hug the polygon more closely, with sharper turns). It starts and ends at the
  path's end points, tangent to its first and last edges.

``time_lower_bound`` is max_j of the time-optimal rest-to-rest time of joint j over |q_goal_j - q_start_j| alone
(bang-bang or trapezoidal): no trajectory between the two states, whatever its path, is faster.
"""
from __future__ import annotations

import numpy as np

from .exceptions import InvalidInputError


def rest_to_rest_time(distance_rad, v_max_rad_s, a_max_rad_s2) -> np.ndarray:
    """Shortest time to travel |distance| from rest to rest within |v| <= v_max, |a| <= a_max (per element)."""
    d = np.abs(np.asarray(distance_rad, dtype=float))
    v = np.broadcast_to(np.asarray(v_max_rad_s, dtype=float), d.shape)
    a = np.broadcast_to(np.asarray(a_max_rad_s2, dtype=float), d.shape)
    if np.any(v <= 0) or np.any(a <= 0):
        raise InvalidInputError("rest_to_rest_time: limits must be > 0")
    return np.where(d <= v * v / a, 2.0 * np.sqrt(d / a), d / v + v / a)


def time_lower_bound(start_rad, goal_rad, v_max_rad_s, a_max_rad_s2) -> float:
    """max_j rest_to_rest_time(goal_j - start_j): a lower bound on any trajectory's duration start -> goal."""
    d = np.asarray(goal_rad, dtype=float) - np.asarray(start_rad, dtype=float)
    return float(np.max(rest_to_rest_time(d, v_max_rad_s, a_max_rad_s2)))


def _samples_for(length_rad: float, spacing_rad: float) -> int:
    return max(2, int(np.ceil(length_rad / spacing_rad)) + 1)


def bezier(control_points, count: int) -> np.ndarray:
    """``count`` points of the Bezier curve of the control points (de Casteljau), parameter uniform in [0, 1]."""
    P = np.asarray(control_points, dtype=float)
    s = np.linspace(0.0, 1.0, count)[:, None, None]
    points = np.broadcast_to(P, (count,) + P.shape).copy()
    while points.shape[1] > 1:
        points = (1.0 - s) * points[:, :-1] + s * points[:, 1:]
    return points[:, 0]


def direct_curve(start_rad, goal_rad, end_direction, pull: float, spacing_rad: float = 0.01) -> np.ndarray:
    """Dense samples of a cubic Bezier start -> goal that ends along ``end_direction`` (joint space, towards the
    goal): control points start, the midpoint of start and C, C = goal - pull * |goal - start| * u, goal (u the unit
    end direction). pull = 0 gives the straight segment. Consecutive samples are about spacing_rad apart."""
    a, b = np.asarray(start_rad, dtype=float), np.asarray(goal_rad, dtype=float)
    u = np.asarray(end_direction, dtype=float)
    if a.shape != (6,) or b.shape != (6,) or u.shape != (6,) or not np.isfinite(pull) or pull < 0:
        raise InvalidInputError("direct_curve: expected 6-vectors and pull >= 0")
    length = float(np.linalg.norm(b - a))
    norm = float(np.linalg.norm(u))
    if length == 0.0 or pull == 0.0 or norm == 0.0:
        return np.linspace(a, b, _samples_for(length, spacing_rad))
    c = b - pull * length * u / norm
    polygon = np.array([a, 0.5 * (a + c), c, b])
    return bezier(polygon, _samples_for(1.5 * float(np.sum(np.linalg.norm(np.diff(polygon, axis=0), axis=1))),
                                        spacing_rad))


def subdivide(path_q_rad, pieces: int) -> np.ndarray:
    """Split every edge of the polygon into ``pieces`` equal parts."""
    path = np.asarray(path_q_rad, dtype=float)
    if pieces < 1:
        raise InvalidInputError("subdivide: pieces must be >= 1")
    out = [path[:1]]
    for a, b in zip(path[:-1], path[1:]):
        f = np.arange(1, pieces + 1)[:, None] / pieces
        out.append(a + (b - a) * f)
    return np.concatenate(out)


def bspline_curve(path_q_rad, subdivisions: int = 1, spacing_rad: float = 0.01) -> np.ndarray:
    """Dense samples of the clamped B-spline (cubic; quadratic for 3 control points) whose control polygon is the
    path with each edge split into ``subdivisions`` pieces (chord-length knots). Starts and ends at the path's end
    points, tangent to its first and last edges; stays in the convex hull of each 4 consecutive control points."""
    from scipy.interpolate import BSpline  # pylint: disable=import-outside-toplevel

    path = np.asarray(path_q_rad, dtype=float)
    if path.ndim != 2 or path.shape[1] != 6 or len(path) < 2 or not np.all(np.isfinite(path)):
        raise InvalidInputError(f"bspline_curve: expected a finite (N >= 2, 6) path, got shape {path.shape}")
    keep = [0] + [i for i in range(1, len(path)) if np.linalg.norm(path[i] - path[i - 1]) > 1e-9]
    P = subdivide(path[keep], subdivisions)
    length = float(np.sum(np.linalg.norm(np.diff(P, axis=0), axis=1)))
    if len(P) == 2:
        return np.linspace(P[0], P[1], _samples_for(length, spacing_rad))
    k = min(3, len(P) - 1)
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))]) / length
    # Interior knots: averages of k consecutive chord parameters (de Boor's averaging), clamped ends.
    inner = [float(np.mean(chord[j:j + k])) for j in range(1, len(P) - k)]
    knots = np.concatenate([np.zeros(k + 1), inner, np.ones(k + 1)])
    curve = BSpline(knots, P, k)
    s = np.linspace(0.0, 1.0, _samples_for(1.5 * length, spacing_rad))
    points = curve(s)
    points[0], points[-1] = P[0], P[-1]
    return points
