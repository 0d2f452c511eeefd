"""Cartesian trajectories through waypoints (KDL core, see include/rovi_planner/cartesian_trajectory.hpp).

Waypoints are a sequence of 4x4 rigid transforms base_T_frame (the flange ``ee`` or the ``tcp`` in the robot base
``link0``; any fixed frame works), given as an (N, 4, 4) array or a list of (4, 4) arrays. Units are SI.
"""

import numpy as np

from rovi_planner import _core

CartesianTrajectory = _core.CartesianTrajectory
Interpolation = _core.Interpolation

#: Default equivalent radius [m/rad] of the original's planning_interpolation test (spec §4.3): it turns a rotation
#: angle into an equivalent path length, so that a line is as long as max(distance, eq_radius * angle).
DEFAULT_EQ_RADIUS_M = 0.001


def _as_waypoints(waypoints, fn):
    try:
        array = np.asarray(waypoints, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{fn}: waypoints must be an (N, 4, 4) array of numbers: {exc}") from None
    if array.ndim != 3 or array.shape[1:] != (4, 4):
        raise ValueError(f"{fn}: waypoints must have shape (N, 4, 4), got {array.shape}")
    return array


def traj_lin(waypoints, v_max, a_max, eq_radius=DEFAULT_EQ_RADIUS_M):
    """Point-to-point trajectory: one straight line per waypoint pair, stopping at every waypoint.

    Each segment is a KDL::Path_Line with single-axis rotational interpolation, timed by its own trapezoidal profile
    (KDL::VelocityProfile_Trap) limited to ``v_max`` [m/s] and ``a_max`` [m/s^2] along the path, so a segment of length
    d >= v_max^2 / a_max lasts d / v_max + v_max / a_max.

    Raises ValueError (with the index of the offending waypoint or segment) for fewer than two waypoints, non-finite
    or non-rigid transforms, non-positive limits, or two consecutive identical waypoints.
    """
    array = _as_waypoints(waypoints, "traj_lin")
    return _core.traj_lin(array, float(v_max), float(a_max), float(eq_radius))


def traj_par(waypoints, v_max, a_max, corner_radius, eq_radius=DEFAULT_EQ_RADIUS_M):
    """Trajectory through waypoints with rounded corners, without stopping at the intermediate waypoints.

    The path is a KDL::Path_RoundedComposite: straight lines blended by circular arcs of ``corner_radius`` [m], so
    the intermediate waypoints are passed at a distance (the report's "parabolic" interpolation). One trapezoidal
    profile limited to ``v_max`` [m/s] and ``a_max`` [m/s^2] times the whole path.

    Raises ValueError for the inputs traj_lin() rejects, coincident waypoint positions, a path that reverses at a
    waypoint, and a corner radius too large for the segments next to a corner (the message gives the waypoint and
    the lengths).
    """
    array = _as_waypoints(waypoints, "traj_par")
    return _core.traj_par(array, float(v_max), float(a_max), float(corner_radius), float(eq_radius))


def sampled_path_length_m(poses):
    """Length [m] of the polyline through the positions of poses (M, 4, 4): the translational path length."""
    poses = np.asarray(poses, dtype=np.float64)
    if poses.ndim != 3 or poses.shape[1:] != (4, 4):
        raise ValueError(f"sampled_path_length_m: poses must have shape (M, 4, 4), got {poses.shape}")
    return float(np.linalg.norm(np.diff(poses[:, :3, 3], axis=0), axis=1).sum())
