"""The vision-based pick and place of one trial, phase by phase, on any ``Workcell``.

reset -> estimate_pose -> compute_grasp (the task plan: every step from the pre-pick to the retreat checked in the
planning scene, ``task_plan.TaskPlanner``; none feasible: the trial is infeasible, before anything moves) ->
plan_pick (OMPL to the pre-pick, object in the scene) -> execute_pick -> approach (straight slide-in) -> grasp (by
effort) -> verify_grasp (jaw gap) -> lift (object attached) -> compute_place (the plan's carry re-planned from the
measured state) -> plan_place -> execute_place -> place (straight descent) -> release -> retreat (straight back) ->
home.

The object is never moved by the pipeline: only the gripper touches it. The trial's outcome (``TrialResult``) is
measured from the ground truth after the release, for evaluation only.
"""
from __future__ import annotations

import dataclasses
import math
import time
from typing import Callable, Dict, List, Optional, Tuple

import numpy as np

import rovi_vision
from ros_utils import transforms as tf
from rovi_vision.estimators import EstimateStatus

from .config import PipelineConfig
from .execution import LegExecutor
from .grasp import GraspPlan
from .motion import MotionGenerator
from .perception import Estimate, Estimator, make_estimator
from .phases import PhaseClock, PhaseEvent, PhaseFailure, PhaseRecord
from .scene import SceneSetup
from .status import FailureReason, failure_code, fallback_names
from .task_plan import TaskPlan, TaskPlanner
from .workcell import Contact, Workcell


@dataclasses.dataclass
class TrialResult:
    """What one trial did and how it ended."""
    trial: int
    success: bool
    failed_phase: str                  # "" on success
    failed_reason: str                 # the failure's code (status.failure_code), "" on success
    message: str                       # for people
    estimator: str                     # ransac, linemod or ground_truth (diagnosis)
    estimate: Optional[Estimate]
    true_world_T_obj_pick: Optional[np.ndarray]
    final_world_T_obj: Optional[np.ndarray]
    xy_error_m: float                  # final object xy to the place target (NaN if not measured)
    tilt_rad: float
    estimate_xy_error_m: float         # estimate vs ground truth at the pick
    estimate_yaw_error_rad: float
    grasp_width_m: float
    max_tracking_error_rad: float
    contacts: List[Contact]
    phases: List[PhaseRecord]
    wall_s: float
    sim_s: float
    planning_wall_s: float = math.nan  # wall time making the trial's motions (plans, lines, the carry) [s]
    # decided before any arm motion: no strategy has every step feasible (failed_reason "INFEASIBLE:<CODE>")
    infeasible: bool = False
    fallback: str = ""                 # ";"-joined status.Fallback values used, "" when the first choice worked
    grasp_turn_rad: float = math.nan   # the turn that squared the (last) grasp on a box (0: none needed)
    # issue 16: how far each other free object of the scene moved during the trial (ground truth, evaluation only:
    # after the reset's settle to the end) [m], by name; empty for a scene of one object
    others_disturbance_m: Dict[str, float] = dataclasses.field(default_factory=dict)
    # issue 16, evaluation only: (true label, identified label) of each object of the first estimate's scene
    # (identification.match_detections); empty when the pipeline assumed one object
    identification: List[Tuple[str, str]] = dataclasses.field(default_factory=list)

    @property
    def others_max_disturbance_m(self) -> float:
        return max(self.others_disturbance_m.values()) if self.others_disturbance_m else math.nan

    @property
    def contact_count(self) -> int:
        return len(self.contacts)


class PickAndPlace:
    """The pipeline: one object per trial, from the Kinect cloud to the place target and back home."""

    def __init__(self, workcell: Workcell, config: PipelineConfig, estimator: Optional[Estimator] = None,
                 event_sink: Optional[Callable[[PhaseEvent], None]] = None, vision_seed: int = 0):
        self.workcell = workcell
        self.config = config
        self.estimator = estimator or make_estimator(config.estimator, config.vision, config.vision_retry,
                                                     config.identify if config.several_objects else None)
        self._seen: List[object] = []      # the other objects identification found (identification.SeenObject)
        # what --task clear has placed so far: (name, world_T_stand, radius_m, height_m) cylinders (clear_task)
        self.placed: List[Tuple[str, np.ndarray, float, float]] = []
        self.event_sink = event_sink
        self.vision_seed = vision_seed
        self.motion = MotionGenerator(config.planner, config.motion, workcell.world_T_base())
        self.estimate_sink: Optional[Callable[[int, Estimate], None]] = None
        self.task_planner = TaskPlanner(self.motion, config, workcell.world_T_base())
        self.legs = LegExecutor(workcell, config, self.motion, self.task_planner)

    # --- helpers -------------------------------------------------------------------------------------------------
    def run_trial(self, trial: int, scene: SceneSetup, reset: bool = True) -> TrialResult:
        """Run one trial in ``scene``; never raises for an expected failure (it is in the result). ``reset``
        False: the workcell goes on as it is (the next pick of ``--task clear``: clear_task.run_clear)."""
        cfg, wc = self.config, self.workcell
        spec = cfg.grasp(scene.object_model)
        clock = PhaseClock(trial, wc.sim_time_s, self.event_sink)
        t0, s0 = time.perf_counter(), None
        stats: Dict[str, object] = {"planning_wall_s": 0.0, "max_tracking_error_rad": 0.0, "contacts": [],
                                    "infeasible": False, "fallbacks": []}
        watch = tuple(o.name for o in scene.obstacles + scene.others)
        true_pick = None
        others_before: Dict[str, np.ndarray] = {}
        self._seen = []
        failed, reason, message = "", "", ""
        home = np.asarray(cfg.motion.home_q_rad, dtype=float)
        try:
            with clock.phase("reset"):
                if reset:
                    wc.reset(scene)
                s0 = wc.sim_time_s()
                # the plans' seeds follow the scene's (seed, scenario, trial) stream, not the process's history
                # (a later pick of --task clear: its own stream of it, by the picks placed before)
                plan_key = [int(scene.noise_seed), 1] + ([] if reset else [2 + len(self.placed)])
                self.motion.start_trial(int(np.random.SeedSequence(plan_key).generate_state(1)[0]))
                self.motion.set_layout(scene)
                self.estimator.start_scene(scene)
                true_pick = wc.ground_truth(scene.object_name)     # evaluation only
                others_before = {o.name: wc.ground_truth(o.name) for o in scene.others}
            estimate = self._estimate(clock, trial, scene, stats, "estimate")
            stats["identification"] = self._identification(scene, true_pick, others_before)
            with clock.phase("compute_grasp") as p:
                plan = self.plan_task(scene, estimate.world_T_obj, wc.joint_positions())
                stats["planning_wall_s"] += plan.planning_wall_s
                stats["fallbacks"] = list(plan.fallbacks)
                if not plan.feasible:     # decided before anything moved
                    stats["infeasible"] = True
                    p.fail(plan.reason, failure_code(FailureReason.INFEASIBLE, plan.code))
                p.message = plan.reason
            if plan.regrasp is not None:     # set it down on the pick pad, look again, plan the pick again
                self.legs.pick(clock, plan, scene, spec, watch, stats)
                self.legs.put_down(clock, plan, scene, watch, stats)
                if cfg.several_objects:   # identification would take the arm above the pad for another object
                    self.legs.go_home(clock, home, watch, stats)
                again = self._estimate(clock, trial, scene, stats, "regrasp_estimate")
                with clock.phase("compute_grasp") as p:
                    plan = self.plan_task(scene, again.world_T_obj, wc.joint_positions(),
                                          strategies=[k for k in cfg.task_plan.strategies if k != "regrasp"])
                    stats["planning_wall_s"] += plan.planning_wall_s
                    if not plan.feasible:    # the arm has moved: a failure, not an infeasible trial
                        p.fail(f"after the regrasp's set-down: {plan.reason}",
                               failure_code(FailureReason.NO_GRASP, plan.code))
                    stats["fallbacks"] += [f for f in plan.fallbacks if f not in stats["fallbacks"]]
                    p.message = f"after the set-down: {plan.reason}"
            self.legs.pick(clock, plan, scene, spec, watch, stats)
            self.legs.put_down(clock, plan, scene, watch, stats)
            self.legs.go_home(clock, home, watch, stats)
        except PhaseFailure as failure:
            failed, reason, message = failure.phase, failure.reason, failure.message
        stats["others_before"] = others_before
        return self._result(trial, scene, clock, stats, stats.get("estimate"), true_pick, stats.get("grasp_width_m", math.nan),
                            failed, reason, message,
                            t0, s0 if s0 is not None else wc.sim_time_s())

    def _estimate(self, clock: PhaseClock, trial: int, scene: SceneSetup, stats, key: str) -> Estimate:
        """The object's pose from the estimator, retried within the budget (the phase fails if never found); each
        attempt's estimate is also ``stats[key]`` (the result records the last one)."""
        cfg, wc = self.config, self.workcell
        with clock.phase("estimate_pose") as p:
            while True:
                estimate = stats[key] = self.estimator.estimate(wc, scene.object_model, self.vision_seed,
                                                                p.attempt - 1)
                if self.estimate_sink is not None:
                    self.estimate_sink(trial, estimate)
                if estimate.status == EstimateStatus.found:
                    self._seen = list(getattr(self.estimator, "last_seen", []))
                    p.message = (f"{estimate.method}: ({estimate.x_m:.4f}, {estimate.y_m:.4f}) m, "
                                 f"yaw {math.degrees(estimate.yaw_rad):.1f} deg, fitness {estimate.fitness:.2f}"
                                 + (f"; {len(self._seen)} other object(s): "
                                    f"{sorted(o.label for o in self._seen)}" if self._seen else ""))
                    return estimate
                if p.attempt >= cfg.budget.estimate_attempts:
                    p.fail(f"not found ({estimate.reason})",
                           failure_code(FailureReason.ESTIMATE_NOT_FOUND, estimate.status))
                p.retry(f"not found ({estimate.reason})")

    # --- the task plan -------------------------------------------------------------------------------------------
    def plan_task(self, scene: SceneSetup, world_T_obj: np.ndarray, q_now, strategies=None) -> TaskPlan:
        """The task plan for the object estimated at ``world_T_obj`` in ``scene``'s layout, the arm at ``q_now``
        (``strategies``: default ``config.task_plan.strategies``): planning only (no physics, the workcell is not
        touched). Leaves the planning scene with the layout and the object standing upright at the estimate."""
        self.motion.set_layout(scene)
        upright = tf.make_transform(world_T_obj[:3, 3]) @ tf.rot_z(tf.yaw_of(world_T_obj))
        self.motion.add_object(scene.object_name, scene.object_model, upright)
        for seen in self._seen:           # issue 16: no plan may touch the other objects identification found
            if seen.known:
                self.motion.add_object(seen.name, seen.label, seen.world_T_obj)
            else:
                self.motion.add_cylinder(seen.name, seen.world_T_obj, seen.radius_m, seen.height_m)
        for name, world_T_stand, radius_m, height_m in self.placed:     # --task clear: on the place pad
            self.motion.add_cylinder(name, world_T_stand, radius_m, height_m)
        return self.task_planner.plan(scene, world_T_obj, q_now, strategies)

    def _identification(self, scene: SceneSetup, true_pick, others_before) -> List[Tuple[str, str]]:
        """EVALUATION ONLY: the first estimate's identification against the ground truth (empty when the pipeline
        assumed one object)."""
        detections = getattr(self.estimator, "last_detections", None)
        if detections is None or true_pick is None:
            return []
        from .identification import match_detections
        truth = [(scene.object_model, true_pick)] + [(o.model, others_before[o.name]) for o in scene.others
                                                     if others_before.get(o.name) is not None]
        return match_detections(truth, detections, self.estimator.library())

    def reachable_grasp(self, grasp: GraspPlan, model: str, q_now) -> tuple:
        """``(grasp, q_pre_pick, reason)`` as ``TaskPlanner.check_grasp``, the reason as text ("" if reachable)."""
        grasp, q_pre_pick, verdict = self.task_planner.check_grasp(grasp, model, q_now)
        return grasp, q_pre_pick, verdict.message

    def _result(self, trial, scene, clock, stats, estimate, true_pick, grasp_width, failed, reason, message, t0, s0):
        cfg, wc = self.config, self.workcell
        try:
            spec = cfg.grasp(scene.object_model)     # the table's, or the generated grasps' (the model's symmetry)
        except ValueError:
            spec = None
        final = wc.ground_truth(scene.object_name)
        xy_error = tilt = math.nan
        if final is not None and failed not in ("reset", "estimate_pose"):
            wc.wait(cfg.success.settle_s)
            final = wc.ground_truth(scene.object_name)
            xy_error = float(np.hypot(final[0, 3] - scene.place_xy[0], final[1, 3] - scene.place_xy[1]))
            tilt = float(math.acos(max(-1.0, min(1.0, final[2, 2]))))
        est_xy = est_yaw = math.nan
        if estimate is not None and estimate.status == EstimateStatus.found and true_pick is not None:
            est_xy = float(np.hypot(*(estimate.world_T_obj[:2, 3] - true_pick[:2, 3])))
            est_yaw = abs(float(rovi_vision.yaw_error(estimate.yaw_rad, tf.yaw_of(true_pick),
                                                      spec.symmetry_order if spec else 1)))
        disturbance = self._disturbance(stats.get("others_before", {}))
        success = (not failed and math.isfinite(xy_error) and xy_error <= cfg.success.xy_tolerance_m
                   and tilt <= cfg.success.max_tilt_rad)
        if not failed and not success:
            failed, reason = "outcome", failure_code(FailureReason.OUTCOME)
            message = (f"object ended {1e3 * xy_error:.1f} mm from the target, tilted "
                       f"{math.degrees(tilt):.1f} deg")
        moved = sorted(name for name, d in disturbance.items() if not d <= cfg.success.max_disturbance_m)
        if not failed and moved:         # the others must stay where they stood (issue 16: each <= 2 mm)
            success, failed, reason = False, "outcome", failure_code(FailureReason.DISTURBED)
            message = (f"other objects moved: " + ", ".join(f"{n} {1e3 * disturbance[n]:.1f} mm" for n in moved)
                       + f" (> {1e3 * cfg.success.max_disturbance_m:.1f} mm)")
        return TrialResult(trial, success, failed, reason, message, self.estimator.method, estimate, true_pick, final,
                           xy_error, tilt, est_xy, est_yaw, grasp_width, float(stats["max_tracking_error_rad"]),
                           list(stats["contacts"]), clock.records, time.perf_counter() - t0, wc.sim_time_s() - s0,
                           float(stats["planning_wall_s"]), bool(stats["infeasible"]),
                           fallback_names(stats["fallbacks"]), float(stats.get("grasp_turn_rad", math.nan)),
                           disturbance, list(stats.get("identification", [])))

    def _disturbance(self, before: Dict[str, Optional[np.ndarray]]) -> Dict[str, float]:
        """EVALUATION ONLY: how far each other object moved since ``before`` (ground truth) [m]; NaN for one that
        is gone."""
        out = {}
        for name, T0 in before.items():
            T1 = self.workcell.ground_truth(name)
            out[name] = (float(np.linalg.norm(T1[:3, 3] - T0[:3, 3])) if T0 is not None and T1 is not None
                         else math.nan)
        return out
