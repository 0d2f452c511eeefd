"""The vision-based pick and place of one trial, phase by phase, on any ``Workcell``.

reset -> estimate_pose -> compute_grasp (first
reachable grasp of the table's kind) -> plan_pick (OMPL to the pre-pick, object in the scene) -> execute_pick ->
approach (straight slide-in) -> grasp (by effort) -> verify_grasp (jaw gap) -> lift (object attached) -> compute_place
-> plan_place -> execute_place -> place (straight descent) -> release -> retreat (straight back) -> home.

The object is never moved by the pipeline: only the gripper touches it. The trial's outcome (``TrialResult``) is
measured from the ground truth after the release, for evaluation only.
"""
from __future__ import annotations

import dataclasses
import math
import time
from typing import Callable, Dict, List, Optional

import numpy as np

import rovi_vision
from ros_utils import transforms as tf
from rovi_vision.estimators import EstimateStatus

from .config import PipelineConfig
from .grasp import GraspPlan, PlacePlan, grasp_candidates, place_candidates
from .motion import MotionGenerator, MotionResult
from .perception import Estimate, Estimator, make_estimator
from .phases import PhaseClock, PhaseEvent, PhaseFailure, PhaseRecord
from .scene import SceneSetup
from .status import FEASIBLE, Feasibility, FailureReason, GraspChoice, MotionStatus, Verdict, failure_code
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

    @property
    def contact_count(self) -> int:
        return len(self.contacts)


class PickAndPlace:
    """The pipeline: one object per trial, from the Kinect cloud to the place target and back home."""

    def __init__(self, workcell: Workcell, config: PipelineConfig, estimator: Optional[Estimator] = None,
                 event_sink: Optional[Callable[[PhaseEvent], None]] = None, vision_seed: int = 0):
        self.workcell = workcell
        self.config = config
        self.estimator = estimator or make_estimator(config.estimator, config.vision, config.vision_retry)
        self.event_sink = event_sink
        self.vision_seed = vision_seed
        self.motion = MotionGenerator(config.planner, config.motion, workcell.world_T_base())
        self.estimate_sink: Optional[Callable[[int, Estimate], None]] = None

    # --- helpers -------------------------------------------------------------------------------------------------
    def _plan_and_execute(self, clock: PhaseClock, plan_phase: str, execute_phase: str,
                          make_plan: Callable[[np.ndarray], MotionResult], watch, stats,
                          goal_tolerance_rad: Optional[float] = None) -> None:
        """Plan (bounded re-plans), execute; a failed execution re-plans from where the arm stopped."""
        b = self.config.budget
        for execution in range(b.execute_attempts):
            with clock.phase(plan_phase) as p:
                while True:
                    result = make_plan(self.workcell.joint_positions())
                    stats["planning_wall_s"] += result.planning_time_s
                    if result.success:
                        p.message = f"{result.method}, {result.trajectory.duration_s:.2f} s"
                        break
                    if p.attempt >= b.plan_attempts:
                        p.fail(result.message, failure_code(FailureReason.PLAN_FAILED, result.status))
                    p.retry(result.message)
            with clock.phase(execute_phase) as p:
                stats["last_command_q"] = result.trajectory.q_rad[-1]
                outcome = self.workcell.execute(result.trajectory, watch, goal_tolerance_rad)
                self._account(outcome, stats)
                if outcome.success:
                    return
                if execution + 1 >= b.execute_attempts:
                    self._execution_failed(p, outcome)
                p.message = f"failed, re-planning: {outcome.message}"

    def _line(self, clock: PhaseClock, phase: str, goal_world_T_tcp, watch, stats, check=True,
              goal_tolerance_rad: Optional[float] = None, q_from=None) -> None:
        """A straight TCP line from the arm's joints (or ``q_from``, e.g. the last commanded state) to the goal."""
        with clock.phase(phase) as p:
            q_from = self.workcell.joint_positions() if q_from is None else np.asarray(q_from, dtype=float)
            result = self.motion.line(q_from, goal_world_T_tcp, check_collisions=check)
            stats["planning_wall_s"] += result.planning_time_s
            if not result.success:
                p.fail(result.message, failure_code(FailureReason.PLAN_FAILED, result.status))
            stats["last_command_q"] = result.trajectory.q_rad[-1]
            outcome = self.workcell.execute(result.trajectory, watch, goal_tolerance_rad)
            self._account(outcome, stats)
            if not outcome.success:
                self._execution_failed(p, outcome)

    def _place(self, clock: PhaseClock, world_T_tcp_place: np.ndarray, watch, stats, goal_tolerance_rad) -> None:
        """The straight descent that sets the held object down.

        The arm sags under the payload the controller does not model (measured at the pre-place: ~3 mm and
        0.8 deg of tilt, mostly in the wrist), so an uncompensated descent sets the box down on one bottom edge,
        still hanging in the jaws, and it slaps flat and rocks at the release. With ``place_sag_compensation`` the
        steady-state joint error at rest (commanded minus measured, held object and all) is added to the descent,
        phased in over its first ``place_sag_ramp_fraction``: the box comes down level, and ``place_height_m`` < 0
        presses it onto the pad so that the pad takes its weight before the jaws open.
        """
        m = self.config.motion
        wc = self.workcell
        with clock.phase("place") as p:
            q_from = wc.joint_positions()
            offset = np.zeros(6)
            if m.place_sag_compensation and "last_command_q" in stats:
                wc.wait(m.place_sag_settle_s)
                q_from = np.asarray(stats["last_command_q"], dtype=float)
                offset = q_from - wc.joint_positions()
                if np.abs(offset).max() > m.place_sag_max_rad:
                    offset = np.zeros(6)          # not a payload sag: do not amplify whatever it is
                    q_from = wc.joint_positions()
            result = self.motion.line(q_from, world_T_tcp_place)
            stats["planning_wall_s"] += result.planning_time_s
            if not result.success:
                p.fail(result.message, failure_code(FailureReason.PLAN_FAILED, result.status))
            trajectory = self.motion.offset_trajectory(result.trajectory, offset, m.place_sag_ramp_fraction)
            margin = m.line_limit_margin_rad / 2.0      # the arm lags the command: keep it within the limits
            trajectory.q_rad = np.clip(trajectory.q_rad, self.motion.planner.q_min_rad + margin,
                                       self.motion.planner.q_max_rad - margin)
            stats["last_command_q"] = trajectory.q_rad[-1]
            outcome = wc.execute(trajectory, watch, goal_tolerance_rad)
            self._account(outcome, stats)
            if not outcome.success:
                self._execution_failed(p, outcome)
            p.message = f"sag compensation {np.degrees(np.abs(offset).max()):.2f} deg (largest joint)"

    @staticmethod
    def _execution_failed(phase, outcome) -> None:
        phase.fail(f"code {outcome.error_code}: {outcome.message}",
                   failure_code(FailureReason.EXECUTION_FAILED, outcome.error_code))

    @staticmethod
    def _chosen(phase, kind: str, candidates: list, index: Optional[int], tried: list, reason: FailureReason):
        """candidates[index] (a grasp or a place), named in the phase message; the phase fails if index is None."""
        if index is None:
            phase.fail(f"no reachable collision-free {kind} of {len(candidates)}: {'; '.join(map(str, tried))}",
                       failure_code(reason))
        chosen = candidates[index]
        phase.message = (f"{kind} {index + 1} of {len(candidates)}, approach yaw "
                         f"{math.degrees(chosen.approach_yaw_rad):.1f} deg")
        return chosen

    @staticmethod
    def _account(outcome, stats) -> None:
        stats["max_tracking_error_rad"] = max(stats["max_tracking_error_rad"], outcome.max_tracking_error_rad)
        stats["contacts"].extend(outcome.contacts)

    # --- the trial -----------------------------------------------------------------------------------------------
    def run_trial(self, trial: int, scene: SceneSetup) -> TrialResult:
        """Run one trial in ``scene``; never raises for an expected failure (it is in the result)."""
        cfg, wc = self.config, self.workcell
        spec = cfg.grasp(scene.object_model)
        clock = PhaseClock(trial, wc.sim_time_s, self.event_sink)
        t0, s0 = time.perf_counter(), None
        stats: Dict[str, object] = {"planning_wall_s": 0.0, "max_tracking_error_rad": 0.0, "contacts": []}
        watch = tuple(o.name for o in scene.obstacles)
        estimate: Optional[Estimate] = None
        true_pick = None
        grasp_width = math.nan
        failed, reason, message = "", "", ""
        home = np.asarray(cfg.motion.home_q_rad, dtype=float)
        try:
            with clock.phase("reset"):
                wc.reset(scene)
                s0 = wc.sim_time_s()
                self.motion.set_layout(scene)
                true_pick = wc.ground_truth(scene.object_name)     # evaluation only
            with clock.phase("estimate_pose") as p:
                while True:
                    estimate = self.estimator.estimate(wc, scene.object_model, self.vision_seed, p.attempt - 1)
                    if self.estimate_sink is not None:
                        self.estimate_sink(trial, estimate)
                    if estimate.status == EstimateStatus.found:
                        p.message = (f"{estimate.method}: ({estimate.x_m:.4f}, {estimate.y_m:.4f}) m, "
                                     f"yaw {math.degrees(estimate.yaw_rad):.1f} deg, fitness {estimate.fitness:.2f}")
                        break
                    if p.attempt >= cfg.budget.estimate_attempts:
                        p.fail(f"not found ({estimate.reason})",
                               failure_code(FailureReason.ESTIMATE_NOT_FOUND, estimate.status))
                    p.retry(f"not found ({estimate.reason})")
            with clock.phase("compute_grasp") as p:
                upright = tf.make_transform(estimate.world_T_obj[:3, 3]) @ tf.rot_z(tf.yaw_of(estimate.world_T_obj))
                self.motion.add_object(scene.object_name, scene.object_model, upright)
                grasps = grasp_candidates(estimate.world_T_obj, spec, cfg.motion, wc.world_T_base())
                index, q_pre_pick, tried, choice, carried = self._choose_grasp(grasps, scene)
                grasp: GraspPlan = self._chosen(p, "grasp", grasps, index, tried, FailureReason.NO_GRASP)
                p.message += "" if carried is None else f", {carried}"
            self._plan_and_execute(clock, "plan_pick", "execute_pick",
                                   lambda q: self.motion.plan_to_joints(q, q_pre_pick), watch, stats)
            self._line(clock, "approach", grasp.grasp, watch, stats)
            # no upright carry from this grasp: the carry will roll the object over, held by the pads alone
            effort = cfg.motion.grasp_effort_roll_over_n if choice == GraspChoice.NO_UPRIGHT_CARRY \
                else cfg.motion.grasp_effort_n
            with clock.phase("grasp") as p:
                for attempt in range(cfg.budget.grasp_attempts):
                    wc.set_release_contact(False)
                    wc.set_gripper_effort(effort, cfg.motion.grasp_settle_s)
                    grasp_width = wc.finger_width_m()
                    if abs(grasp_width - spec.width_m) <= spec.width_tolerance_m:
                        break
                    if attempt + 1 < cfg.budget.grasp_attempts:
                        p.retry(f"jaw gap {1e3 * grasp_width:.1f} mm; re-opening and closing again")
                        wc.set_release_contact(True)
                        wc.set_gripper_effort(cfg.motion.release_effort_n, cfg.motion.release_settle_s)
                p.message = f"jaw gap {1e3 * grasp_width:.1f} mm at {effort:.0f} N"
            with clock.phase("verify_grasp") as p:
                if abs(grasp_width - spec.width_m) > spec.width_tolerance_m:
                    p.fail(f"jaw gap {1e3 * grasp_width:.1f} mm, expected {1e3 * spec.width_m:.1f} ± "
                           f"{1e3 * spec.width_tolerance_m:.1f} mm", failure_code(FailureReason.GRASP_VERIFICATION))
                self.motion.attach(scene.object_name, wc.joint_positions())
            holding = cfg.motion.holding_goal_tolerance_rad
            self._line(clock, "lift", grasp.lift, watch, stats, goal_tolerance_rad=holding)
            with clock.phase("compute_place") as p:
                places = self._place_candidates(scene, grasp)
                candidates = [(pl.pre_place, [pl.place, pl.retreat]) for pl in places]
                index, carry, tried = None, None, []
                if cfg.motion.upright_carry:
                    index, carry, tried = self.motion.select_carry(candidates, wc.joint_positions())
                    stats["planning_wall_s"] += sum([carry.planning_time_s] if carry is not None else [])
                if index is not None:
                    q_pre_place = carry.trajectory.q_rad[-1]
                else:
                    index, q_pre_place, tried_ompl = self.motion.select_start(candidates, wc.joint_positions())
                    tried += tried_ompl
                place: PlacePlan = self._chosen(p, "place", places, index, tried, FailureReason.NO_PLACE)
                p.message += f", {'upright carry' if carry is not None else 'OMPL carry'}"
            q_carry_start = wc.joint_positions()
            self._plan_and_execute(
                clock, "plan_place", "execute_place",
                lambda q: carry if carry is not None and np.allclose(q, q_carry_start) else
                self._carry(q, place.pre_place, q_pre_place), watch, stats, holding)
            self._place(clock, place.place, watch, stats, holding)
            with clock.phase("release") as p:
                gap = self._open_jaws(cfg.motion.release_open_gap_m, cfg.motion.release_timeout_s)
                # Measured (location 2, 3 of 50): the carton can stay wedged between the opening jaws, pressed on
                # one bottom edge; backing the TCP off along the approach axis by a few mm frees it.
                for _ in range(cfg.budget.release_attempts - 1):
                    if gap >= cfg.motion.release_open_gap_m:
                        break
                    p.retry(f"jaw gap {1e3 * gap:.1f} mm: the object is stuck between the jaws; backing off")
                    wc_pose = self.motion.scene.world_T_base @ self._tcp(wc.joint_positions())
                    nudge = wc_pose.copy()
                    nudge[:3, 3] -= cfg.motion.release_unstick_m * wc_pose[:3, 1]
                    result = self.motion.line(wc.joint_positions(), nudge, check_collisions=False)
                    if result.success:
                        stats["last_command_q"] = result.trajectory.q_rad[-1]    # where the retreat starts
                        self._account(wc.execute(result.trajectory, watch), stats)
                    gap = self._open_jaws(cfg.motion.release_open_gap_m, cfg.motion.release_timeout_s)
                if gap < cfg.motion.release_open_gap_m:
                    p.fail(f"the jaws opened to {1e3 * gap:.1f} mm only, not {1e3 * cfg.motion.release_open_gap_m:.1f} "
                           f"mm, within {cfg.motion.release_timeout_s:.1f} s (the object is stuck between them)",
                           failure_code(FailureReason.RELEASE_STUCK))
                p.message = f"jaw gap {1e3 * gap:.1f} mm"
                self.motion.detach(scene.object_name, wc.joint_positions())
                wc.wait(cfg.motion.release_dwell_s)
            # The retreat only has to clear the object (home re-plans from wherever it ends): its goal tolerance is
            # the holding one, because the controller, with no integral action, keeps a steady-state error that
            # after the release can exceed its default 0.01 rad (measured 0.011 rad on joints 3 and 4).
            self._line(clock, "retreat", place.retreat, watch, stats,
                       goal_tolerance_rad=cfg.motion.retreat_goal_tolerance_rad,
                       q_from=stats["last_command_q"] if cfg.motion.place_sag_compensation else None)
            self._go_home(clock, home, watch, stats)
        except PhaseFailure as failure:
            failed, reason, message = failure.phase, failure.reason, failure.message
        return self._result(trial, scene, clock, stats, estimate, true_pick, grasp_width, failed, reason, message,
                            t0, s0 if s0 is not None else wc.sim_time_s())

    def _place_candidates(self, scene: SceneSetup, grasp: GraspPlan) -> list:
        """The place poses for the object held as ``grasp`` holds it (see grasp.place_candidates)."""
        m = self.config.motion
        r = m.place_roll_margin_rad
        return place_candidates(scene.place_xy, tf.invert(grasp.obj_T_tcp), m, self.workcell.world_T_base(),
                                rolls_rad=(0.0, r, -r) if r > 0 else (0.0,))

    def _choose_grasp(self, grasps: List[GraspPlan], scene: SceneSetup) -> tuple:
        """The grasp to use: of the reachable ones (a collision-free pre-pick from which the slide-in is
        feasible), the first from whose lift an upright carry (no roll-over) reaches a place, else the first.

        A square box can be taken by any of its faces, and which face decides the carry: a grasp whose only carry
        rolls the object over (or is an OMPL plan) measured worse at the place (the box slips and turns in the
        jaws, then jams between them or falls). Returns ``(index, q_pre_pick, tried, choice, note)``; ``index``
        None when no grasp is reachable; ``choice`` (``GraspChoice``) says how the choice was made, ``note`` the same
        for people (None: the first reachable one, unchecked).
        """
        m = self.config.motion
        q_now = self.workcell.joint_positions()
        reachable, tried = [], []
        for i, g in enumerate(grasps):
            g, q_pre_pick, why = self.reachable_grasp(g, scene.object_model, q_now)
            if q_pre_pick is None:
                tried.append(f"#{i}: {why}")
            else:
                grasps[i] = g
                reachable.append((i, q_pre_pick))
        if not reachable:
            return None, None, tried, None, None
        if not (m.upright_carry and m.grasp_by_upright_carry):
            return reachable[0][0], reachable[0][1], tried, GraspChoice.FIRST_REACHABLE, None
        blocked = set()                 # grasps whose slide-in or lift (object attached) is infeasible
        for lift_m in [m.lift_m] + [h for h in m.lift_alternatives_m if h > m.lift_m]:
            for i, q_pre_pick in reachable:
                grasp = grasps[i]
                if lift_m != m.lift_m:
                    lift = grasp.lift.copy()
                    lift[2, 3] = grasp.grasp[2, 3] + lift_m
                    grasps[i] = grasp = dataclasses.replace(grasp, lift=lift)
                verdict = self._upright_carry_after(grasp, q_pre_pick, scene)
                if verdict.ok:
                    return (i, q_pre_pick, tried, GraspChoice.UPRIGHT_CARRY,
                            f"lift {lift_m:.2f} m, then an upright carry")
                if lift_m == m.lift_m and verdict.code in (Feasibility.SLIDE_IN_FAILED, Feasibility.LIFT_FAILED):
                    blocked.add(i)
                tried.append(f"#{i}, lift {lift_m:.2f} m: {verdict.message}")
        for i, _ in reachable:          # none has one: the usual lift, the first reachable grasp that can lift
            lift = grasps[i].lift.copy()
            lift[2, 3] = grasps[i].grasp[2, 3] + m.lift_m
            grasps[i] = dataclasses.replace(grasps[i], lift=lift)
        i, q_pre_pick = next(((i, q) for i, q in reachable if i not in blocked), reachable[0])
        return (i, q_pre_pick, tried, GraspChoice.NO_UPRIGHT_CARRY,
                "no grasp has an upright carry: the first reachable one that can lift")

    def reachable_grasp(self, grasp: GraspPlan, model: str, q_now) -> tuple:
        """``(grasp, q_pre_pick, reason)`` as ``check_grasp``, the reason as text for people ("" if reachable)."""
        grasp, q_pre_pick, verdict = self.check_grasp(grasp, model, q_now)
        return grasp, q_pre_pick, verdict.message

    def check_grasp(self, grasp: GraspPlan, model: str, q_now) -> tuple:
        """``(grasp, q_pre_pick, verdict)``: ``grasp`` with the first pre-pick distance of the lookup table
        (``pre_pick_distance_m``, then ``pre_pick_alternatives_m``) whose pre-pick pose has a collision-free IK
        solution from which the straight slide-in is feasible; ``q_pre_pick`` None (verdict UNREACHABLE, and why)
        when none has. A shorter slide-in avoids the wrist singularities some longer ones pass (the line's IK then
        jumps branch: "joint 2 moves at 15-22 rad/s"), found for the face across the base direction."""
        spec = self.config.grasp(model)
        reasons = []
        for distance in [spec.pre_pick_distance_m] + [d for d in spec.pre_pick_alternatives_m
                                                      if d != spec.pre_pick_distance_m]:
            g = grasp
            if distance != spec.pre_pick_distance_m:
                pre_pick = grasp.grasp.copy()
                pre_pick[:3, 3] -= distance * grasp.grasp[:3, 1]
                g = dataclasses.replace(grasp, pre_pick=pre_pick)
            index, q_pre_pick, why = self.motion.select_start([(g.pre_pick, [g.grasp])], q_now)
            if index is not None:
                return g, q_pre_pick, FEASIBLE
            reasons.append(f"pre-pick {distance:.2f} m: {why[0].verdict.message if why else 'unreachable'}")
        return grasp, None, Verdict(Feasibility.UNREACHABLE, "; ".join(reasons))

    def _upright_carry_after(self, grasp: GraspPlan, q_pre_pick, scene: SceneSetup) -> Verdict:
        """Feasible if, holding the object as ``grasp`` would, the arm has an upright carry (no roll-over) from the
        lift to a place of ``_place_candidates``; else why not (SLIDE_IN_FAILED, LIFT_FAILED, NO_UPRIGHT_CARRY).
        The planning scene is left as it was."""
        name = scene.object_name
        scene_ = self.motion.scene
        world_T_obj = scene_.object_pose(name)
        approach = self.motion.line(q_pre_pick, grasp.grasp, check_collisions=False)
        if not approach.success:
            return Verdict(Feasibility.SLIDE_IN_FAILED, f"slide-in: {approach.message}")
        q_grasp = approach.trajectory.q_rad[-1]
        self.motion.attach(name, q_grasp)
        try:
            lift = self.motion.line(q_grasp, grasp.lift)
            if not lift.success:
                return Verdict(Feasibility.LIFT_FAILED, f"lift: {lift.message}")
            places = self._place_candidates(scene, grasp)
            index, _, _ = self.motion.select_carry([(pl.pre_place, [pl.place, pl.retreat]) for pl in places],
                                                   lift.trajectory.q_rad[-1], allow_roll_over=False)
            return FEASIBLE if index is not None else Verdict(Feasibility.NO_UPRIGHT_CARRY,
                                                              "no upright carry from its lift")
        finally:
            self.motion.detach(name, q_grasp)
            scene_.move_object(name, world_T_obj)

    def _carry(self, q_rad, world_T_tcp_pre_place: np.ndarray, q_pre_place: np.ndarray) -> MotionResult:
        """The carry to the pre-place pose: MotionGenerator.upright_carry when it can be, else an OMPL plan
        re-timed within the holding limits, refused if it turns the object about the jaw axis by more than
        ``carry_fallback_max_jaw_rotation_rad``."""
        m = self.config.motion
        messages = []
        if m.upright_carry:
            result = self.motion.upright_carry(q_rad, world_T_tcp_pre_place, q_pre_place)
            if result.success:
                return result
            messages.append(result.message)
        result = self.motion.plan_to_joints(q_rad, q_pre_place, holding=True)
        if result.success:
            turn = self.motion.jaw_axis_rotation_rad(result.trajectory.q_rad)
            if turn <= m.carry_fallback_max_jaw_rotation_rad:
                return result
            result = MotionResult(MotionStatus.TURNS_OBJECT, f"the {result.method} plan turns the object "
                                  f"{np.degrees(turn):.0f} deg about the jaw axis", None, result.planning_time_s,
                                  result.method)
        messages.append(result.message)
        return MotionResult(result.status, "; ".join(messages), None, result.planning_time_s, result.method)

    def _open_jaws(self, gap_m: float, timeout_s: float) -> float:
        """Command the release effort and wait until the jaw gap reaches ``gap_m`` (or ``timeout_s`` passes);
        returns the gap [m]."""
        wc, m = self.workcell, self.config.motion
        wc.set_release_contact(True)
        wc.set_gripper_effort(m.release_effort_n, 0.0)
        t_end = wc.sim_time_s() + timeout_s
        gap = wc.finger_width_m()
        while gap < gap_m and wc.sim_time_s() < t_end:
            wc.wait(m.release_poll_s)
            gap = wc.finger_width_m()
        return gap

    def _go_home(self, clock, home, watch, stats) -> None:
        b = self.config.budget
        with clock.phase("home") as p:
            for _ in range(b.execute_attempts):
                while True:
                    # a joint on its limit (q6 = pi after the over-the-shoulder place) may read a hair beyond it
                    q_now = np.clip(self.workcell.joint_positions(), self.motion.planner.q_min_rad,
                                    self.motion.planner.q_max_rad)
                    result = self.motion.plan_to_joints(q_now, home)
                    stats["planning_wall_s"] += result.planning_time_s
                    if result.success:
                        break
                    if p.attempt >= b.plan_attempts:
                        p.fail(result.message, failure_code(FailureReason.PLAN_FAILED, result.status))
                    p.retry(result.message)
                outcome = self.workcell.execute(result.trajectory, watch)
                self._account(outcome, stats)
                if outcome.success:
                    return
                p.retry(f"execution failed: {outcome.message}")
            p.fail("could not reach home", failure_code(FailureReason.NOT_HOME))

    def _tcp(self, q_rad) -> np.ndarray:
        return self.motion.planner.base_T_tcp(q_rad)

    def _result(self, trial, scene, clock, stats, estimate, true_pick, grasp_width, failed, reason, message, t0, s0):
        cfg, wc = self.config, self.workcell
        spec = cfg.grasps.get(scene.object_model)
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
        success = (not failed and math.isfinite(xy_error) and xy_error <= cfg.success.xy_tolerance_m
                   and tilt <= cfg.success.max_tilt_rad)
        if not failed and not success:
            failed, reason = "outcome", failure_code(FailureReason.OUTCOME)
            message = (f"object ended {1e3 * xy_error:.1f} mm from the target, tilted "
                       f"{math.degrees(tilt):.1f} deg")
        return TrialResult(trial, success, failed, reason, message, self.estimator.method, estimate, true_pick, final,
                           xy_error, tilt, est_xy, est_yaw, grasp_width, float(stats["max_tracking_error_rad"]),
                           list(stats["contacts"]), clock.records, time.perf_counter() - t0, wc.sim_time_s() - s0,
                           float(stats["planning_wall_s"]))
