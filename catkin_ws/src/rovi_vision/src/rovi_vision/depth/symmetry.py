"""Rotational symmetry about the object's z axis: canonical yaw and symmetry-aware yaw error.

An object with symmetry order n (n >= 1) looks the same after a rotation of 2 pi / n about its z
axis (the milk carton: n = 2). Order 1 means no symmetry; order 0 means continuous symmetry (a
cylinder), for which the yaw is undefined and reported as 0.
"""
from __future__ import annotations

import math

import numpy as np


def _check_order(symmetry_order: int) -> int:
    if isinstance(symmetry_order, bool) or int(symmetry_order) != symmetry_order or symmetry_order < 0:
        raise ValueError(f"symmetry_order must be an integer >= 0, got {symmetry_order!r}")
    return int(symmetry_order)


def symmetry_period_rad(symmetry_order: int) -> float:
    """2 pi / n (inf for continuous symmetry)."""
    n = _check_order(symmetry_order)
    return math.inf if n == 0 else 2.0 * math.pi / n


def canonical_yaw(yaw_rad, symmetry_order: int):
    """yaw reduced to [-period/2, period/2) (the milk: [-pi/2, pi/2)); 0 for continuous symmetry.
    Works on floats and numpy arrays."""
    period = symmetry_period_rad(symmetry_order)
    yaw = np.asarray(yaw_rad, dtype=float)
    if not np.all(np.isfinite(yaw)):
        raise ValueError(f"canonical_yaw: yaw must be finite, got {yaw_rad!r}")
    out = np.zeros_like(yaw) if math.isinf(period) else (yaw + period / 2) % period - period / 2
    return float(out) if out.ndim == 0 else out


def yaw_error(estimate_rad, truth_rad, symmetry_order: int):
    """The project's one yaw error: the signed smallest difference estimate - truth [rad] modulo the
    symmetry period 2 pi / n, in [-period/2, period/2) (floats or numpy arrays).

    symmetry_order n >= 1: n-fold symmetric about z (1: none, 2: the milk). n = 0: rotationally
    symmetric about z (a cylinder): every yaw is right, so the error is 0 for any estimate and truth."""
    return canonical_yaw(np.asarray(estimate_rad, float) - np.asarray(truth_rad, float), symmetry_order)


def yaw_of(world_T_obj: np.ndarray) -> float:
    """Yaw of the object's x axis projected on the world xy plane."""
    R = np.asarray(world_T_obj, float)[:3, :3]
    return math.atan2(R[1, 0], R[0, 0])


def tilt_of(world_T_obj: np.ndarray) -> float:
    """Angle between the object's z axis and the world z axis [rad]."""
    R = np.asarray(world_T_obj, float)[:3, :3]
    return math.acos(max(-1.0, min(1.0, R[2, 2])))


def canonical_pose(world_T_obj: np.ndarray, symmetry_order: int) -> np.ndarray:
    """world_T_obj turned about the object's own z axis by a multiple of the symmetry period (any
    angle for continuous symmetry), the same physical pose for a symmetric object, so that the yaw
    is canonical. Exact for an upright object."""
    T = np.array(world_T_obj, dtype=float)
    period = symmetry_period_rad(symmetry_order)
    yaw = yaw_of(T)
    turn = -yaw if math.isinf(period) else canonical_yaw(yaw, symmetry_order) - yaw
    c, s = math.cos(turn), math.sin(turn)
    T[:3, :3] = T[:3, :3] @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return T
