"""Time parameterisation of a planned path: smooth candidates, each timed by TOPP-RA and re-checked; the quickest
wins (``TrajectoryParameterization.parameterize``, mixed into ``MotionPlanner``)."""
from __future__ import annotations

import time
from typing import List, Optional, Tuple, Union

import numpy as np

from .plan_types import JointGoal, PlanResult, PlanStatus, PoseGoal
from .scene import _q
from .smoothing import bspline_curve, direct_curve, time_lower_bound
from .timing import (Trajectory, blend_corners, linear_trajectory, stationary_trajectory, time_parameterize,
                     time_parameterize_dense)

# a path whose every waypoint lies this close to its start (max-norm [rad]) is "the goal is the start": far below
# the controllers' goal tolerances (0.01 rad), and below it there is no motion for the smoothing or TOPP-RA to time
AT_START_TOLERANCE_RAD = 1e-6


class _Candidates:
    """The quickest valid trajectory so far among the smooth candidates of one parameterisation."""

    def __init__(self, planner: "MotionPlanner"):
        self.planner = planner
        self.best: Optional[Trajectory] = None
        self.timings = 0

    @property
    def best_duration_s(self) -> float:
        return self.best.duration_s if self.best is not None else float("inf")

    def consider(self, points, label: str) -> Optional[Trajectory]:
        """Time the curve through ``points``; keep it when within the limits, quicker and collision-free. Returns
        the trajectory when within the limits (also when slower), None otherwise."""
        c = self.planner.config
        self.timings += 1
        trajectory = time_parameterize_dense(points, c.max_velocity_rad_s, c.max_acceleration_rad_s2, c.dt_s,
                                             grid_spacing_rad=c.smoothing_grid_rad)
        if not (trajectory.within_limits(c.max_velocity_rad_s, c.max_acceleration_rad_s2)
                and self.planner.within_joint_limits(trajectory.q_rad)):
            return None
        if trajectory.duration_s >= self.best_duration_s:
            return trajectory
        if not self.planner.trajectory_is_valid(trajectory):
            return None
        trajectory.method = f"{label}:{trajectory.method}"
        self.best = trajectory
        return trajectory


class TrajectoryParameterization:
    """The parameterisation half of ``MotionPlanner``: needs ``config``, ``check_path``, ``trajectory_is_valid``,
    ``within_joint_limits``, ``ik``, ``base_T_tcp`` and ``goal_solutions`` from it."""

    def parameterize(self, result: PlanResult, goal: Union[JointGoal, PoseGoal, None] = None) -> None:
        """Time-parameterise result's path within the limits of ``self.config`` and set ``result.trajectory``.

        Candidates, every one timed by TOPP-RA, checked against the limits on its output samples and re-checked
        for collisions on the piecewise-linear interpolation of those samples (certified); the quickest wins:
        1. (``smoothing``) smooth direct curves (``smoothing.direct_curve``: the straight segment first, then
           curves ending along the approach) from the start to the goal states quickest by the time lower bound
           (pose goals: every collision-free IK state of the goal region on the yaw grid; a goal state whose lower
           bound is not below the best duration found is skipped);
        2. (``smoothing``) the B-spline whose control polygon is the planner's path (``smoothing.bspline_curve``),
           its edges split more often until it is collision-free, with interior vertices removed greedily while
           that shortens the trajectory;
        3. when neither gave a trajectory: TOPP-RA along the path with its corners blended (as wide as the
           collision check allows), TOPP-RA on splines through the resampled path, the exact straight-segment
           profile.
        A path that stays within ``AT_START_TOLERANCE_RAD`` of its start (the goal is the start) gets the
        stationary trajectory (two samples at the start, at rest) instead. ``result.parameterization_time_s`` is the
        time of all of it."""
        t0 = time.perf_counter()
        c = self.config
        path = np.asarray(result.path_q_rad, dtype=float)
        if len(path) >= 1 and np.max(np.abs(path - path[0])) <= AT_START_TOLERANCE_RAD:
            result.trajectory = stationary_trajectory(path[0], c.dt_s)
            result.message += "; the goal is the start: a stationary trajectory"
            result.parameterization_time_s = time.perf_counter() - t0
            return
        pool = _Candidates(self)
        if c.smoothing and len(path) >= 2:
            self._direct_candidates(path, goal, pool)
            self._bspline_candidates(path, pool)
        best = [pool.best] if pool.best is not None else []
        bound = time_lower_bound(path[0], path[-1], c.max_velocity_rad_s, c.max_acceleration_rad_s2)
        if not best or best[0].duration_s > c.smoothing_fallback_ratio * bound:
            for trajectory in self._fallback_candidates(path):
                if not best or trajectory.duration_s < best[0].duration_s:
                    best[:] = [trajectory]
        if best:
            result.trajectory = best[0]
        else:
            result.status = PlanStatus.INVALID_TRAJECTORY
            result.message += "; no time parameterisation passed the collision and limit re-checks"
        result.parameterization_time_s = time.perf_counter() - t0

    _parameterize = parameterize     # the name used before the smoothing candidates

    def goal_candidates(self, start_q_rad, goal: Union[JointGoal, PoseGoal, None],
                        path_q_rad=None) -> List[Tuple[float, np.ndarray]]:
        """(time lower bound from the start, goal state) of the collision-free goal states, quickest first (ties:
        the shorter joint-space distance). Pose goals: the IK states of the goal region on the yaw grid
        (``goal_yaw_samples``); joint goals and None: the path's end."""
        c = self.config
        start = _q(start_q_rad, "start_q_rad")
        if isinstance(goal, PoseGoal):
            solutions, valid = self.goal_solutions(goal, c.goal_yaw_samples)
            states = solutions[valid]
        elif path_q_rad is not None and len(path_q_rad) >= 1:
            states = np.asarray(path_q_rad, dtype=float)[-1:]
        else:
            return []
        ranked = [(time_lower_bound(start, q, c.max_velocity_rad_s, c.max_acceleration_rad_s2),
                   float(np.linalg.norm(q - start)), q) for q in states]
        ranked.sort(key=lambda item: (item[0], item[1]))
        return [(bound, q) for bound, _, q in ranked]

    def approach_direction(self, goal_q_rad) -> Optional[np.ndarray]:
        """Unit joint-space direction of the approach into a goal state: from the state ``max(goal_approach_m,
        0.05)`` m back along the TCP approach axis (-y; the IK branch nearest the goal state) to it. None when that
        pose has no IK solution."""
        q = _q(goal_q_rad, "goal_q_rad")
        back = np.eye(4)
        back[1, 3] = -max(self.config.goal_approach_m, 0.05)
        others = self.ik(self.base_T_tcp(q) @ back)
        if len(others) == 0:
            return None
        d = q - others[np.argmin(np.linalg.norm(others - q, axis=1))]
        norm = float(np.linalg.norm(d))
        return d / norm if norm > 0 else None

    def _direct_candidates(self, path, goal, pool: "_Candidates") -> None:
        """Direct curves to the goal states by increasing lower bound; a goal state within 0.35 rad (max norm) of
        one whose curves all collided is skipped (its neighbours on the yaw grid share its obstacles), at most
        ``smoothing_goal_states`` are tried."""
        c = self.config
        failed: List[np.ndarray] = []
        tried = 0
        for bound, q in self.goal_candidates(path[0], goal, path):
            if tried >= c.smoothing_goal_states or pool.timings >= c.smoothing_max_timings:
                return
            if bound >= pool.best_duration_s:
                return      # sorted by the bound: no later goal state can beat the best trajectory
            if any(np.max(np.abs(q - f)) < 0.35 for f in failed):
                continue
            tried += 1
            if isinstance(goal, PoseGoal):
                direction = self.approach_direction(q)
            else:
                direction = path[-1] - path[-2] if len(path) >= 2 else None
            pulls = c.smoothing_pulls if direction is not None else [0.0]
            for pull in pulls:
                curve = direct_curve(path[0], q, direction if direction is not None else np.zeros(6), float(pull))
                if self.within_joint_limits(curve) and self.check_path(curve):
                    pool.consider(curve, f"direct{pull:g}")
                    break
            else:
                failed.append(q)

    def _bspline_candidates(self, path, pool: "_Candidates") -> None:
        c = self.config
        polygon = path[[0] + [i for i in range(1, len(path)) if np.linalg.norm(path[i] - path[i - 1]) > 1e-9]]

        def smooth(poly):
            for pieces in c.smoothing_subdivisions:
                curve = bspline_curve(poly, int(pieces))
                if self.within_joint_limits(curve) and self.check_path(curve):
                    return curve, int(pieces)
            return None, 0

        curve, pieces = smooth(polygon)
        if curve is None or pool.timings >= c.smoothing_max_timings:
            return
        trajectory = pool.consider(curve, f"bspline{pieces}")
        if trajectory is None:
            return
        duration = trajectory.duration_s
        # Greedy time-aware vertex removal (deterministic order: interior vertices from the start).
        i = 1
        while i < len(polygon) - 1 and pool.timings < c.smoothing_max_timings:
            shorter = np.delete(polygon, i, axis=0)
            curve, pieces = smooth(shorter)
            trajectory = pool.consider(curve, f"bspline{pieces}-{len(path) - len(shorter)}") \
                if curve is not None else None
            if trajectory is not None and trajectory.duration_s < duration:
                polygon, duration = shorter, trajectory.duration_s
            else:
                i += 1

    def _fallback_candidates(self, path) -> List[Trajectory]:
        """The corner-blended TOPP-RA trajectory, else spline fits, and the exact straight-segment profile: those
        that pass the collision and limit re-checks."""
        c = self.config
        candidates = []
        dense = self.blended_path(path)
        if dense is not None:
            trajectory = time_parameterize_dense(dense, c.max_velocity_rad_s, c.max_acceleration_rad_s2, c.dt_s,
                                                 grid_spacing_rad=0.005)
            if self.trajectory_is_valid(trajectory):
                candidates.append(trajectory)
        if not candidates:
            for k in range(3):
                trajectory = time_parameterize(path, c.max_velocity_rad_s, c.max_acceleration_rad_s2,
                                               c.dt_s, c.spline_spacing_rad / 2 ** k)
                if self.trajectory_is_valid(trajectory):
                    candidates.append(trajectory)
                    break
        linear = linear_trajectory(path, c.max_velocity_rad_s, c.max_acceleration_rad_s2, c.dt_s)
        if self.trajectory_is_valid(linear):
            candidates.append(linear)
        # The limits are checked on the output samples; a candidate that still exceeds them is never used.
        return [t for t in candidates if t.within_limits(c.max_velocity_rad_s, c.max_acceleration_rad_s2)
                and self.within_joint_limits(t.q_rad)]

    def blended_path(self, path_q_rad, halvings: int = 6) -> Optional[np.ndarray]:
        """Dense samples of the path with its corners blended (blend_corners), the blends as wide as possible
        (half the shorter adjacent segment, halved up to ``halvings`` times until certified free). None when
        even the narrowest blends collide."""
        path = np.asarray(path_q_rad, dtype=float)
        keep = [0] + [i for i in range(1, len(path)) if np.linalg.norm(path[i] - path[i - 1]) > 1e-9]
        path = path[keep]
        if len(path) < 3:
            return path if len(path) == 2 else None
        lengths = np.linalg.norm(np.diff(path, axis=0), axis=1)
        radii = 0.5 * np.minimum(lengths[:-1], lengths[1:])
        for i in range(len(radii)):
            for _ in range(halvings):
                local = np.zeros(len(radii))
                local[i] = radii[i]
                piece = blend_corners(path[i:i + 3], local[i:i + 1], spacing_rad=0.02)
                if self.check_path(piece):
                    break
                radii[i] *= 0.5
            else:
                radii[i] = 0.0
        dense = blend_corners(path, radii, spacing_rad=0.02)
        return dense if self.check_path(dense) else None
