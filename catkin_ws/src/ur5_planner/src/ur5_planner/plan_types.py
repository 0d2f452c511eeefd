"""Planning requests and outcomes: goals, ``PlannerConfig``, ``PlanStatus``, ``PlanResult``, and the planner names.

The planner names come from the one registry in the C++ core (name -> allocator, ``planner_registry.cpp``): every
check of a name asks it (``planner_names``, ``is_roadmap_planner``, ``check_planner``).
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _core
from .exceptions import InvalidInputError, UnknownPlannerError
from .scene import _pose
from .timing import Trajectory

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
    # > 0: a work budget beside the time limit, in planner iterations (OMPL termination checks, all attempts):
    # a seeded plan that ends on it ends the same way at any load (experiments set it; max_planning_time_s is
    # then a backstop). 0: the time limit alone.
    max_planning_iterations: int = 0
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
        check_planner(self.planner)          # UnknownPlannerError is a ValueError
        positive = ("max_planning_time_s", "motion_resolution_rad", "max_velocity_rad_s",
                    "max_acceleration_rad_s2", "dt_s", "spline_spacing_rad")
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be finite and > 0, got {value!r}")
        if self.planning_attempts < 1:
            raise ValueError(f"planning_attempts must be >= 1, got {self.planning_attempts}")
        if not 0 <= self.max_planning_iterations < 2 ** 32:
            raise ValueError(f"max_planning_iterations must be in [0, 2**32) (0: no work budget), got "
                             f"{self.max_planning_iterations}")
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
    iterations: int = 0                          # planner iterations (OMPL termination checks), all attempts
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


def planner_names() -> List[str]:
    """The planner names that ``MotionPlanner.plan`` accepts (the C++ registry's, in registration order)."""
    return list(_core.MotionPlanner.planner_names())


def is_roadmap_planner(name: str) -> bool:
    """PRM-family planners keep their roadmap between queries (``PlannerConfig.reuse_roadmap``)."""
    check_planner(name)
    return bool(_core.MotionPlanner.is_roadmap_planner(name))


def check_planner(name: str) -> None:
    """Raise ``UnknownPlannerError`` (listing the valid names) unless ``name`` is a registered planner."""
    if not _core.MotionPlanner.has_planner(name):
        raise UnknownPlannerError(f"unknown planner {name!r}; valid planners: {planner_names()}")


def planner_params(planner: str) -> Dict[str, str]:
    """OMPL parameters of a planner: name -> 'default (range ...)'."""
    check_planner(planner)
    return dict(_core.MotionPlanner.planner_params(planner))
