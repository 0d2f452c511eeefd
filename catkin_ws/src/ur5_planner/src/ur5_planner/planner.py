"""Motion planning on OMPL over a PlanningScene, with time-optimal parameterisation.

    planner = MotionPlanner(scene, PlannerConfig(planner="PRM"))
    result = planner.plan(HOME_Q_RAD, PoseGoal(base_T_tcp))      # or JointGoal(q_rad)
    if result.success: result.trajectory.t_s, .q_rad, .qd_rad_s, .qdd_rad_s2

Outcomes are statuses (``PlanStatus``), never exceptions; malformed input raises ``InvalidInputError`` (unknown
planner: ``UnknownPlannerError`` with the list of valid names). Requests and outcomes are in ``plan_types``, the
time parameterisation in ``parameterization``.
"""
from __future__ import annotations

import math
from typing import Optional, Tuple, Union

import numpy as np

from . import _core
from .exceptions import InvalidInputError, NoIkError
from .parameterization import TrajectoryParameterization
from .plan_types import (_FROM_CORE, MOTION_CHECKS, JointGoal, PlannerConfig, PlanResult, PlanStatus,  # noqa: F401
                         PoseGoal, check_planner, is_roadmap_planner, planner_names, planner_params)
from .scene import PlanningScene, _call, _q
from .timing import Trajectory, densify

# a request's planning budget (docs/CONTRACTS.md "Limits"): a plan holds the planner (and its caller) this long
MAX_PLANNING_TIME_S = 60.0
MAX_PLANNING_ATTEMPTS = 64
TCP_LINK = "tcp"
EE_LINK = "ee"
_check_planner = check_planner



class MotionPlanner(TrajectoryParameterization):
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
        self._plan_seed: Optional[int] = None     # seed_plans(): the base of the per-plan seeds
        self._plans_seeded = 0

    # ---- kinematics ----
    def base_T_tcp(self, q_rad) -> np.ndarray:
        return np.asarray(self.core.base_T_tcp(_q(q_rad)))

    def ik(self, base_T_tcp) -> np.ndarray:
        """All IK solutions (k, 6) of a TCP pose within the joint limits, FK-verified, collisions not checked."""
        spec = PoseGoal(base_T_tcp, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)).to_core()
        solutions, _ = _call(self.core.goal_solutions, spec, 1)
        return np.asarray(solutions).reshape(-1, 6)

    # ---- seeding ----
    def seed_plans(self, seed: int) -> None:
        """From now on seed every plan: plan k after this call draws from SeedSequence([seed, k]) (OMPL's seed
        generator and the pose goal's sampler), and the cached roadmaps are dropped, so the plans depend on
        ``seed`` and on the requests since this call only, not on what this process planned before (a campaign
        calls it per trial). PRM then grows its roadmap by milestone counts in one thread (seeded_prm.hpp), not by
        wall time; only a plan that runs into its time limit may end elsewhere on another run."""
        self.core.clear_roadmaps()
        self._plan_seed = int(seed)
        self._plans_seeded = 0

    def _seed_next_plan(self) -> None:
        if self._plan_seed is None:
            return
        state = np.random.SeedSequence([self._plan_seed, self._plans_seeded]).generate_state(1)[0]
        self.core.set_plan_seed(int(state))
        self._plans_seeded += 1

    # ---- planning ----
    def plan(self, start_q_rad, goal: Union[JointGoal, PoseGoal], planner: Optional[str] = None,
             max_planning_time_s: Optional[float] = None, planning_attempts: Optional[int] = None,
             reuse_roadmap: Optional[bool] = None) -> PlanResult:
        """Plan from start_q_rad to a joint or TCP-pose goal; see PlanResult for the outcome."""
        name = planner or self.config.planner
        check_planner(name)
        start = _q(start_q_rad, "start_q_rad")
        settings = self._settings(name, max_planning_time_s, planning_attempts, reuse_roadmap)
        self._seed_next_plan()
        result = self._plan_once(start, goal, name, settings)
        budget = settings.max_planning_iterations
        if (result.status == PlanStatus.INVALID_TRAJECTORY and result.planning_time_s < settings.max_planning_time_s
                and (budget == 0 or result.iterations < budget)):
            # The path passed OMPL's discrete checks but its trajectory touched an obstacle between them: plan again
            # in the time (and the work) left.
            settings.max_planning_time_s -= result.planning_time_s
            if budget:
                settings.max_planning_iterations -= result.iterations
            retry = self._plan_once(start, goal, name, settings)
            retry.planning_time_s += result.planning_time_s
            retry.iterations += result.iterations
            retry.message += " (second plan: the first path failed the trajectory re-check)"
            result = retry
        return result

    def _plan_once(self, start, goal, name, settings) -> PlanResult:
        if isinstance(goal, JointGoal):
            core_result = _call(self.core.plan_to_joints, start, _q(goal.q_rad, "JointGoal.q_rad"), name,
                                settings)
        elif isinstance(goal, PoseGoal):
            if not self.core.has_ik():
                raise NoIkError("pose goals need ur5_dynamics' IK; this build has none")
            core_result = _call(self.core.plan_to_pose, start, goal.to_core(), name, settings)
        else:
            raise InvalidInputError(f"goal must be a JointGoal or a PoseGoal, got {type(goal).__name__}")
        result = PlanResult(
            status=_FROM_CORE[core_result.status], message=core_result.message, planner=name,
            path_q_rad=np.asarray(core_result.path).reshape(-1, 6), planning_time_s=core_result.planning_time_s,
            goal_time_s=core_result.goal_time_s,
            simplify_time_s=core_result.simplify_time_s, path_length_rad=core_result.path_length_rad,
            attempts=core_result.attempts, iterations=core_result.iterations,
            roadmap_reused=core_result.roadmap_reused,
            roadmap_vertices=core_result.roadmap_vertices,
            start_contacts=[(c.first, c.second, c.distance_m) for c in core_result.start_contacts])
        if result.status == PlanStatus.EXACT and self.config.time_parameterize:
            self.parameterize(result, goal)
        return result

    def within_joint_limits(self, q_rad) -> bool:
        """Every row of q_rad is within the joint position limits."""
        Q = np.asarray(q_rad, dtype=float)
        return bool(np.all(Q >= self.q_min_rad) and np.all(Q <= self.q_max_rad))

    def check_path(self, q_rad) -> bool:
        """The piecewise-linear joint path through the rows of q_rad is collision-free everywhere (certified)."""
        Q = np.ascontiguousarray(np.asarray(q_rad, dtype=float))
        if Q.ndim != 2 or Q.shape[1] != 6 or len(Q) < 1:
            raise InvalidInputError(f"check_path: expected an (N >= 1, 6) array, got shape {Q.shape}")
        return bool(_call(self.core.check_path, Q)[0])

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
        solutions, valid = _call(self.core.goal_solutions, goal.to_core(), int(yaw_samples))
        return np.asarray(solutions).reshape(-1, 6), np.asarray(valid, dtype=bool)

    def clear_roadmaps(self) -> None:
        self.core.clear_roadmaps()

    def _settings(self, name, max_planning_time_s, planning_attempts, reuse_roadmap) -> "_core.PlannerSettings":
        c = self.config
        s = _core.PlannerSettings()
        s.max_planning_time_s = float(c.max_planning_time_s if max_planning_time_s is None else max_planning_time_s)
        s.planning_attempts = int(c.planning_attempts if planning_attempts is None else planning_attempts)
        s.max_planning_iterations = int(c.max_planning_iterations)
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
        if not (math.isfinite(s.max_planning_time_s) and 0 < s.max_planning_time_s <= MAX_PLANNING_TIME_S):
            raise InvalidInputError(f"max_planning_time_s must be in (0, {MAX_PLANNING_TIME_S:g}] s, got "
                                    f"{s.max_planning_time_s}")
        if not 1 <= s.planning_attempts <= MAX_PLANNING_ATTEMPTS:
            raise InvalidInputError(f"planning_attempts must be in [1, {MAX_PLANNING_ATTEMPTS}], got "
                                    f"{s.planning_attempts}")
        return s
