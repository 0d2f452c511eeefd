"""Motion planning on OMPL over a PlanningScene, with time-optimal parameterisation.

    planner = MotionPlanner(scene, PlannerConfig(planner="PRM"))
    result = planner.plan(HOME_Q_RAD, PoseGoal(base_T_tcp))      # or JointGoal(q_rad)
    if result.success: result.trajectory.t_s, .q_rad, .qd_rad_s, .qdd_rad_s2

Outcomes are statuses (``PlanStatus``), never exceptions; malformed input raises ``InvalidInputError`` (unknown
planner: ``UnknownPlannerError`` with the list of valid names).
"""
from __future__ import annotations

import enum
import math
import time
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from .exceptions import InvalidInputError, NoIkError, UnknownPlannerError
from .scene import PlanningScene, _pose, _q
from .smoothing import bspline_curve, direct_curve, time_lower_bound
from .timing import (Trajectory, blend_corners, densify, linear_trajectory, time_parameterize,
                     time_parameterize_dense)

TCP_LINK = "tcp"
EE_LINK = "ee"
MOTION_CHECKS = {"clearance": _core.MotionCheck.Clearance, "discrete": _core.MotionCheck.Discrete}


class PlanStatus(enum.IntEnum):
    """0 success, > 0 degraded, < 0 failure (the KDL convention)."""
    EXACT = 0
    APPROXIMATE = 1
    TIMEOUT = -1
    INVALID_START = -2
    INVALID_GOAL = -3
    UNRECOGNIZED_GOAL = -4
    CRASH = -5
    ABORT = -6
    INVALID_PATH = -7          # the path failed the final collision re-check (never expected)
    INVALID_TRAJECTORY = -8    # no time parameterisation passed the collision re-check


_FROM_CORE = {
    _core.PlanStatus.Exact: PlanStatus.EXACT, _core.PlanStatus.Approximate: PlanStatus.APPROXIMATE,
    _core.PlanStatus.Timeout: PlanStatus.TIMEOUT, _core.PlanStatus.InvalidStart: PlanStatus.INVALID_START,
    _core.PlanStatus.InvalidGoal: PlanStatus.INVALID_GOAL,
    _core.PlanStatus.UnrecognizedGoal: PlanStatus.UNRECOGNIZED_GOAL, _core.PlanStatus.Crash: PlanStatus.CRASH,
    _core.PlanStatus.Abort: PlanStatus.ABORT, _core.PlanStatus.InvalidPath: PlanStatus.INVALID_PATH,
}


@dataclass
class JointGoal:
    q_rad: Sequence[float]


@dataclass
class PoseGoal:
    """A TCP pose in the base frame (link0) with a position box (full side lengths [m], goal frame) and
    absolute tolerances [rad] on the XYZ Euler angles of goal_R^T * tcp_R; the default leaves yaw (TCP z) free."""
    base_T_tcp: np.ndarray
    position_tolerance_m: Sequence[float] = (0.001, 0.001, 0.001)
    orientation_tolerance_rad: Sequence[float] = (0.001, 0.001, 3.14)

    def to_core(self) -> "_core.PoseGoalSpec":
        spec = _core.PoseGoalSpec()
        spec.base_T_tcp = _pose(self.base_T_tcp, "PoseGoal.base_T_tcp")
        for name in ("position_tolerance_m", "orientation_tolerance_rad"):
            value = np.asarray(getattr(self, name), dtype=float)
            if value.shape != (3,) or not np.all(np.isfinite(value)) or np.any(value < 0):
                raise InvalidInputError(f"PoseGoal.{name}: expected 3 finite values >= 0, got {value.tolist()}")
            setattr(spec, name, value)
        return spec


@dataclass
class PlannerConfig:
    """Planner parameters (YAML keys of config/planner.yaml, section ``planner``)."""
    planner: str = "PRM"
    max_planning_time_s: float = 1.0
    planning_attempts: int = 1
    motion_resolution_rad: float = 0.005      # longest joint-space step (L2) between checked states
    reuse_roadmap: bool = True
    simplify: bool = True
    simplify_time_s: float = 0.1
    stop_at_first_solution: bool = True
    planner_params: Dict[str, Dict[str, Any]] = field(default_factory=dict)   # {planner: {OMPL param: value}}
    time_parameterize: bool = True
    max_velocity_rad_s: float = math.pi
    max_acceleration_rad_s2: float = 4.0     # our UR5 limit (doc/README: tracked without effort saturation)
    dt_s: float = 0.001
    spline_spacing_rad: float = 1.0
    seed: Optional[int] = None                # OMPL's global seed (effective before the first planner exists)
    log_level: str = "warn"
    motion_check: str = "clearance"           # clearance: certified, exact; discrete: states every resolution
    goal_yaw_samples: int = 73                # pose goals: IK seeds on this yaw grid over the z tolerance
    goal_approach_m: float = 0.0              # pose goals: > 0 plans to states this far back along the approach
    goal_approach_states: int = 8             # ... and prepares this many of them (best goals first)
    smoothing: bool = True                    # post-processing: also time smooth curves (smoothing.py, README)
    smoothing_goal_states: int = 16           # ... direct curves to at most this many goal states (by lower bound)
    smoothing_pulls: Sequence[float] = (0.0, 0.1, 0.2, 0.3, 0.45)   # ... their end-tangent pulls (0: straight)
    smoothing_subdivisions: Sequence[int] = (1, 2, 4)   # ... B-splines of the path polygon, edges split this often
    smoothing_max_timings: int = 8            # ... at most this many TOPP-RA runs on smooth candidates
    smoothing_fallback_ratio: float = 1.15    # ... also the corner-blended path when the best is slower than this
                                              #     times the path's lower bound
    smoothing_grid_rad: float = 0.02          # ... their TOPP-RA grid step

    def validate(self):
        if self.planner not in _core.MotionPlanner.planner_names():
            raise ValueError(f"unknown planner {self.planner!r}; valid planners: "
                             f"{list(_core.MotionPlanner.planner_names())}")
        positive = ("max_planning_time_s", "motion_resolution_rad", "max_velocity_rad_s",
                    "max_acceleration_rad_s2", "dt_s", "spline_spacing_rad")
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be finite and > 0, got {value!r}")
        if self.planning_attempts < 1:
            raise ValueError(f"planning_attempts must be >= 1, got {self.planning_attempts}")
        if self.simplify_time_s < 0:
            raise ValueError("simplify_time_s must be >= 0")
        if self.motion_check not in MOTION_CHECKS:
            raise ValueError(f"motion_check must be one of {sorted(MOTION_CHECKS)}, got {self.motion_check!r}")
        if not (math.isfinite(self.goal_approach_m) and self.goal_approach_m >= 0):
            raise ValueError(f"goal_approach_m must be finite and >= 0, got {self.goal_approach_m!r}")
        if self.goal_approach_states < 1 or self.goal_yaw_samples < 1:
            raise ValueError("goal_approach_states and goal_yaw_samples must be >= 1")
        if self.smoothing_goal_states < 0 or self.smoothing_max_timings < 0:
            raise ValueError("smoothing_goal_states and smoothing_max_timings must be >= 0")
        if any(not (math.isfinite(p) and p >= 0) for p in self.smoothing_pulls):
            raise ValueError(f"smoothing_pulls must be finite and >= 0, got {list(self.smoothing_pulls)}")
        if any(int(k) < 1 for k in self.smoothing_subdivisions):
            raise ValueError(f"smoothing_subdivisions must be >= 1, got {list(self.smoothing_subdivisions)}")
        if not (math.isfinite(self.smoothing_grid_rad) and self.smoothing_grid_rad > 0):
            raise ValueError(f"smoothing_grid_rad must be finite and > 0, got {self.smoothing_grid_rad!r}")


@dataclass
class PlanResult:
    status: PlanStatus
    message: str
    planner: str
    path_q_rad: np.ndarray                       # (N, 6) waypoints of the simplified path
    trajectory: Optional[Trajectory] = None      # its geometric path may be a smooth curve (trajectory.method)
    planning_time_s: float = 0.0                 # OMPL solve (all attempts)
    goal_time_s: float = 0.0                     # pose goals: IK seeds and approach states, before the solve
    simplify_time_s: float = 0.0
    parameterization_time_s: float = 0.0         # time parameterisation and its collision re-check
    path_length_rad: float = 0.0
    attempts: int = 0
    roadmap_reused: bool = False
    roadmap_vertices: int = 0
    start_contacts: List[Tuple[str, str, float]] = field(default_factory=list)

    @property
    def success(self) -> bool:
        return self.status == PlanStatus.EXACT

    @property
    def duration_s(self) -> float:
        return self.trajectory.duration_s if self.trajectory is not None else float("nan")

    @property
    def query_time_s(self) -> float:
        """Goal preparation plus the OMPL solve: the time a caller waits for a path (without simplification)."""
        return self.goal_time_s + self.planning_time_s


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


def planner_names() -> List[str]:
    """The planner names that ``MotionPlanner.plan`` accepts."""
    return list(_core.MotionPlanner.planner_names())


def planner_params(planner: str) -> Dict[str, str]:
    """OMPL parameters of a planner: name -> 'default (range ...)'."""
    _check_planner(planner)
    return dict(_core.MotionPlanner.planner_params(planner))


def _check_planner(name: str) -> None:
    if name not in planner_names():
        raise UnknownPlannerError(f"unknown planner {name!r}; valid planners: {planner_names()}")


class MotionPlanner:
    """OMPL planning for the UR5 arm in a PlanningScene (which it keeps alive)."""

    def __init__(self, scene: PlanningScene, config: Optional[PlannerConfig] = None):
        self.scene = scene
        self.config = config or PlannerConfig()
        self.config.validate()
        _core.set_log_level(self.config.log_level)
        if self.config.seed is not None:
            _core.set_random_seed(int(self.config.seed))
        robot = scene.robot
        self.q_min_rad, self.q_max_rad = robot.q_min_rad.copy(), robot.q_max_rad.copy()
        self.core = _core.MotionPlanner(scene.core, self.q_min_rad, self.q_max_rad, EE_LINK, TCP_LINK,
                                        self.config.motion_resolution_rad)
        self.core.set_motion_check(MOTION_CHECKS[self.config.motion_check])

    # ---- kinematics ----
    def base_T_tcp(self, q_rad) -> np.ndarray:
        return np.asarray(self.core.base_T_tcp(_q(q_rad)))

    def ik(self, base_T_tcp) -> np.ndarray:
        """All IK solutions (k, 6) of a TCP pose within the joint limits, FK-verified, collisions not checked."""
        spec = PoseGoal(base_T_tcp, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)).to_core()
        solutions, _ = self._call(self.core.goal_solutions, spec, 1)
        return np.asarray(solutions).reshape(-1, 6)

    # ---- planning ----
    def plan(self, start_q_rad, goal: Union[JointGoal, PoseGoal], planner: Optional[str] = None,
             max_planning_time_s: Optional[float] = None, planning_attempts: Optional[int] = None,
             reuse_roadmap: Optional[bool] = None) -> PlanResult:
        """Plan from start_q_rad to a joint or TCP-pose goal; see PlanResult for the outcome."""
        name = planner or self.config.planner
        _check_planner(name)
        start = _q(start_q_rad, "start_q_rad")
        settings = self._settings(name, max_planning_time_s, planning_attempts, reuse_roadmap)
        result = self._plan_once(start, goal, name, settings)
        if result.status == PlanStatus.INVALID_TRAJECTORY and result.planning_time_s < settings.max_planning_time_s:
            # The path passed OMPL's discrete checks but its trajectory touched an obstacle between them: plan again
            # in the time left.
            settings.max_planning_time_s -= result.planning_time_s
            retry = self._plan_once(start, goal, name, settings)
            retry.planning_time_s += result.planning_time_s
            retry.message += " (second plan: the first path failed the trajectory re-check)"
            result = retry
        return result

    def _plan_once(self, start, goal, name, settings) -> PlanResult:
        if isinstance(goal, JointGoal):
            core_result = self._call(self.core.plan_to_joints, start, _q(goal.q_rad, "JointGoal.q_rad"), name,
                                     settings)
        elif isinstance(goal, PoseGoal):
            if not self.core.has_ik():
                raise NoIkError("pose goals need ur5_dynamics' IK; this build has none")
            core_result = self._call(self.core.plan_to_pose, start, goal.to_core(), name, settings)
        else:
            raise InvalidInputError(f"goal must be a JointGoal or a PoseGoal, got {type(goal).__name__}")
        result = PlanResult(
            status=_FROM_CORE[core_result.status], message=core_result.message, planner=name,
            path_q_rad=np.asarray(core_result.path).reshape(-1, 6), planning_time_s=core_result.planning_time_s,
            goal_time_s=core_result.goal_time_s,
            simplify_time_s=core_result.simplify_time_s, path_length_rad=core_result.path_length_rad,
            attempts=core_result.attempts, roadmap_reused=core_result.roadmap_reused,
            roadmap_vertices=core_result.roadmap_vertices,
            start_contacts=[(c.first, c.second, c.distance_m) for c in core_result.start_contacts])
        if result.status == PlanStatus.EXACT and self.config.time_parameterize:
            self.parameterize(result, goal)
        return result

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
        ``result.parameterization_time_s`` is the time of all of it."""
        t0 = time.perf_counter()
        c = self.config
        path = np.asarray(result.path_q_rad, dtype=float)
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

    def within_joint_limits(self, q_rad) -> bool:
        """Every row of q_rad is within the joint position limits."""
        Q = np.asarray(q_rad, dtype=float)
        return bool(np.all(Q >= self.q_min_rad) and np.all(Q <= self.q_max_rad))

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

    def check_path(self, q_rad) -> bool:
        """The piecewise-linear joint path through the rows of q_rad is collision-free everywhere (certified)."""
        Q = np.ascontiguousarray(np.asarray(q_rad, dtype=float))
        if Q.ndim != 2 or Q.shape[1] != 6 or len(Q) < 1:
            raise InvalidInputError(f"check_path: expected an (N >= 1, 6) array, got shape {Q.shape}")
        return bool(self._call(self.core.check_path, Q)[0])

    def trajectory_is_valid(self, trajectory: Trajectory) -> bool:
        """The trajectory is collision-free between and at its samples: certified on the piecewise-linear
        interpolation of its samples (what the controller executes), which also covers every sample."""
        return self.check_path(trajectory.q_rad)

    def trajectory_is_valid_discrete(self, trajectory: Trajectory) -> bool:
        """Every sample, densified to the motion resolution, is collision-free (the discrete re-check)."""
        states = densify(trajectory.q_rad, self.config.motion_resolution_rad)
        return bool(np.all(self.scene.check_batch(states)))

    def check_motion(self, a_rad, b_rad) -> bool:
        """The straight joint-space motion a -> b is collision-free at the motion resolution."""
        return bool(self.core.check_motion(_q(a_rad, "a_rad"), _q(b_rad, "b_rad")))

    def goal_solutions(self, goal: PoseGoal, yaw_samples: int = 73) -> Tuple[np.ndarray, np.ndarray]:
        """IK solutions of a pose goal on a yaw grid over its z tolerance, and which are collision-free."""
        solutions, valid = self._call(self.core.goal_solutions, goal.to_core(), int(yaw_samples))
        return np.asarray(solutions).reshape(-1, 6), np.asarray(valid, dtype=bool)

    def clear_roadmaps(self) -> None:
        self.core.clear_roadmaps()

    def _settings(self, name, max_planning_time_s, planning_attempts, reuse_roadmap) -> "_core.PlannerSettings":
        c = self.config
        s = _core.PlannerSettings()
        s.max_planning_time_s = float(c.max_planning_time_s if max_planning_time_s is None else max_planning_time_s)
        s.planning_attempts = int(c.planning_attempts if planning_attempts is None else planning_attempts)
        s.reuse_roadmap = bool(c.reuse_roadmap if reuse_roadmap is None else reuse_roadmap)
        s.simplify = c.simplify
        s.simplify_time_s = c.simplify_time_s
        s.stop_at_first_solution = c.stop_at_first_solution
        s.goal_joint_speed_rad_s = np.broadcast_to(np.asarray(c.max_velocity_rad_s, dtype=float), (6,)).copy()
        s.goal_yaw_samples = int(c.goal_yaw_samples)
        s.goal_approach_m = float(c.goal_approach_m)
        s.goal_approach_states = int(c.goal_approach_states)
        s.params = {str(k): str(v).lower() if isinstance(v, bool) else str(v)
                    for k, v in c.planner_params.get(name, {}).items()}
        if not (math.isfinite(s.max_planning_time_s) and s.max_planning_time_s > 0):
            raise InvalidInputError(f"max_planning_time_s must be finite and > 0, got {s.max_planning_time_s}")
        if s.planning_attempts < 1:
            raise InvalidInputError(f"planning_attempts must be >= 1, got {s.planning_attempts}")
        return s

    @staticmethod
    def _call(function, *args):
        try:
            return function(*args)
        except ValueError as error:
            raise InvalidInputError(str(error)) from error
