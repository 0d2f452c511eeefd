"""The execution of a task plan's legs on a ``Workcell``: the pick (pre-pick, slide-in, grasp, lift) and the put-down
(carry, descent, release, retreat), each phase timed and retried within ``config.BudgetConfig``.

Every motion is checked in the planning scene before it is sent; a step that fails at run time re-plans from the
measured (or the last commanded) state within the plan's strategy, then its later fallbacks. The object is moved
by the gripper only.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Callable, Optional

import numpy as np

from .config import GraspSpec, PipelineConfig
from .grasp import PlacePlan, box_yaw_from_jaw_gap, turned_about_vertical
from .motion import MotionGenerator, MotionResult
from .phases import PhaseClock
from .scene import SceneSetup
from .status import FailureReason, Fallback, failure_code
from .task_plan import CARRY_FALLBACK, CARRY_KINDS, TaskPlan, TaskPlanner, shorten
from .workcell import Workcell


class LegExecutor:
    """Runs the legs of task plans on ``workcell``; ``stats`` (planning wall time, tracking error, contacts,
    fallbacks, the last commanded state) is the trial's, passed with each call."""

    def __init__(self, workcell: Workcell, config: PipelineConfig, motion: MotionGenerator, task_planner: TaskPlanner):
        self.workcell = workcell
        self.config = config
        self.motion = motion
        self.task_planner = task_planner

    # --- the legs ------------------------------------------------------------------------------------------------
    def pick(self, clock: PhaseClock, plan: TaskPlan, scene: SceneSetup, spec: GraspSpec, watch, stats) -> float:
        """To the pre-pick, the slide-in, the grasp (by effort, re-closed), its verification (the jaw gap) and the
        lift with the object attached; returns the jaw gap [m]."""
        cfg, wc = self.config, self.workcell
        grasp_width = math.nan
        planned = plan.pick_motion      # found (and timed in planning_wall_s) by the task plan, from this state

        def to_pre_pick(q_rad):
            if planned is not None and planned.success and np.allclose(q_rad, planned.trajectory.q_rad[0], atol=1e-4):
                return dataclasses.replace(planned, planning_time_s=0.0)
            return self.motion.plan_to_joints(q_rad, plan.q_pre_pick)

        self._plan_and_execute(clock, "plan_pick", "execute_pick", to_pre_pick, watch, stats)
        self._line(clock, "approach", plan.grasp.grasp, watch, stats)
        # A carry other than the straight upright one (a reconfiguration, a roll-over, an OMPL path) swings or turns
        # the object: held harder. At -20 N a reconfiguring carry let the carton turn 48 deg in the jaws at its start
        # and fall at the release (milk at (0.648, 0.993, 0.068 rad), the estimate 0.6 deg off in yaw); at -35 N
        # it arrives within 3 deg of upright.
        straight = plan.carry_kind == "upright" and plan.carry is not None and plan.carry.method == "upright_carry"
        effort = cfg.motion.grasp_effort_n if straight else cfg.motion.grasp_effort_roll_over_n
        # the candidate's own jaw gap (a generated grasp's); the table's width_m where the plan has none
        expected_m = plan.grasp.width_m if math.isfinite(plan.grasp.width_m) else spec.width_m
        with clock.phase("grasp") as p:
            for attempt in range(cfg.budget.grasp_attempts):
                wc.set_release_contact(False)
                wc.set_gripper_effort(effort, cfg.motion.grasp_settle_s)
                grasp_width = stats["grasp_width_m"] = wc.finger_width_m()
                if abs(grasp_width - expected_m) <= spec.width_tolerance_m or self._on_edges(spec, grasp_width):
                    break
                if attempt + 1 < cfg.budget.grasp_attempts:
                    p.retry(f"jaw gap {1e3 * grasp_width:.1f} mm; re-opening and closing again")
                    wc.set_release_contact(True)
                    wc.set_gripper_effort(cfg.motion.release_effort_n, cfg.motion.release_settle_s)
            turn_rad = 0.0
            if self._on_edges(spec, grasp_width):
                grasp_width, turn_rad = self._square(p, plan, spec, effort, grasp_width, watch, stats)
                stats["grasp_width_m"] = grasp_width
            stats["grasp_turn_rad"] = turn_rad
            p.message = f"jaw gap {1e3 * grasp_width:.1f} mm at {effort:.0f} N" + (
                f", turned {math.degrees(turn_rad):+.2f} deg to square" if turn_rad else "")
        with clock.phase("verify_grasp") as p:
            if abs(grasp_width - expected_m) > spec.width_tolerance_m:
                p.fail(f"jaw gap {1e3 * grasp_width:.1f} mm, expected {1e3 * expected_m:.1f} ± "
                       f"{1e3 * spec.width_tolerance_m:.1f} mm", failure_code(FailureReason.GRASP_VERIFICATION))
            self.motion.attach(scene.object_name, wc.joint_positions())
        holding = cfg.motion.holding_goal_tolerance_rad
        self.lift(clock, plan, watch, stats, holding, turn_rad)
        return grasp_width

    @staticmethod
    def _on_edges(spec: GraspSpec, gap_m: float) -> bool:
        """Whether the jaws hold a box of square section on two opposite edges: a gap above square (by more than
        ``square_tolerance_m``) and within its diagonal (the most a turned box spans)."""
        return (spec.square_tolerance_m > 0
                and spec.width_m + spec.square_tolerance_m < gap_m <= math.sqrt(2.0) * spec.width_m)

    def _square(self, phase, plan: TaskPlan, spec: GraspSpec, effort_n: float, gap_m: float, watch,
                stats) -> tuple:
        """Re-grasps a box held on two opposite edges (jaw gap above ``width_m + square_tolerance_m``), each time
        turned about the vertical through the grasp by the yaw its gap implies; a gap that grows means the turn
        went the wrong way (the gap gives the size of the misalignment, not its sign), and the next turn goes
        back; a turn that is not a free line is tried the other way. Returns ``(gap_m, turn_rad)``, the turn from
        the planned grasp; stops where neither way is free (the jaws stay closed as they are)."""
        cfg, wc, m = self.config, self.workcell, self.config.motion
        pivot = plan.grasp.grasp[:3, 3]
        turn_rad, sign = 0.0, 1.0
        for _ in range(cfg.budget.squaring_attempts):
            if not self._on_edges(spec, gap_m):
                break
            size = box_yaw_from_jaw_gap(gap_m, spec.width_m)
            q_from = np.asarray(stats.get("last_command_q", wc.joint_positions()), dtype=float)
            for step in (sign * size, -sign * size):     # where one way is blocked, the other may be the right one
                result = self.motion.line(q_from, turned_about_vertical(plan.grasp.grasp, pivot, turn_rad + step))
                stats["planning_wall_s"] += result.planning_time_s
                if result.success:
                    break
            if not result.success:
                phase.retry(f"no free turn of ±{math.degrees(size):.2f} deg to square the grasp: {result.message}")
                break
            if step != sign * size:
                sign = -sign
            phase.retry(f"jaw gap {1e3 * gap_m:.2f} mm: the jaws hold the box on two edges; turning "
                        f"{math.degrees(step):+.2f} deg and closing again")
            wc.set_release_contact(True)
            wc.set_gripper_effort(m.release_effort_n, m.release_settle_s)
            stats["last_command_q"] = result.trajectory.q_rad[-1]
            self._account(wc.execute(result.trajectory, watch), stats)
            wc.set_release_contact(False)
            wc.set_gripper_effort(effort_n, m.grasp_settle_s)
            turn_rad += step
            new_gap_m = wc.finger_width_m()
            if new_gap_m > gap_m:
                sign = -sign
            gap_m = new_gap_m
        return gap_m, turn_rad

    def put_down(self, clock: PhaseClock, plan: TaskPlan, scene: SceneSetup, watch, stats) -> None:
        """The carry to the plan's place (re-planned if the lift did not end as planned), the descent, the
        release (the object detached) and the retreat."""
        cfg, wc = self.config, self.workcell
        holding = cfg.motion.holding_goal_tolerance_rad
        with clock.phase("compute_place") as p:
            place, carry, q_pre_place = self._replan_carry(p, plan, scene, stats)
        q_carry_start = wc.joint_positions()
        self._plan_and_execute(
            clock, "plan_place", "execute_place",
            lambda q: carry if np.allclose(q, q_carry_start) else
            self._carry_again(q, place, q_pre_place, plan.carry_kind), watch, stats, holding)
        self._place(clock, place.place, watch, stats, holding)
        with clock.phase("release") as p:
            gap = self._open_jaws(cfg.motion.release_open_gap_m, cfg.motion.release_timeout_s)
            # The object can stay wedged between the opening jaws, held by friction on contacts whose normals lie
            # along the approach axis; moving the TCP a few mm along that axis frees it. Measured on the 6 stuck
            # releases of the issue-13 campaigns (2 nudges each): forward (toward the object), then back, freed 5
            # (the sixth, a bottle wedged at 81.7 mm, stays stuck); backing off twice freed none, and it dragged
            # the carton up to 68 mm.
            for k in range(cfg.budget.release_attempts - 1):
                if gap >= cfg.motion.release_open_gap_m:
                    break
                forward = k % 2 == 0
                p.retry(f"jaw gap {1e3 * gap:.1f} mm: the object is stuck between the jaws; nudging the TCP "
                        f"{'forward' if forward else 'back'}")
                q_now = self._within_limits(wc.joint_positions())
                wc_pose = self.motion.scene.world_T_base @ self._tcp(q_now)
                nudge = wc_pose.copy()
                nudge[:3, 3] += (1.0 if forward else -1.0) * cfg.motion.release_unstick_m * wc_pose[:3, 1]
                result = self.motion.line(q_now, nudge, check_collisions=False)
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
        """A straight TCP line from the arm's joints (or ``q_from``, e.g. the last commanded state) to the goal;
        where the line from the measured joints is infeasible (the arm stopped a little off the commanded state and
        the line's IK jumps branch there, or it grazes), the same line from the last commanded state, as planned."""
        with clock.phase(phase) as p:
            measured = q_from is None
            q_from = self.workcell.joint_positions() if q_from is None else np.asarray(q_from, dtype=float)
            result = self.motion.line(q_from, goal_world_T_tcp, check_collisions=check)
            stats["planning_wall_s"] += result.planning_time_s
            if not result.success and measured and "last_command_q" in stats:
                first = result.message
                result = self.motion.line(stats["last_command_q"], goal_world_T_tcp, check_collisions=check)
                stats["planning_wall_s"] += result.planning_time_s
                if result.success:
                    p.message = f"from the commanded state ({first})"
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
    def _account(outcome, stats) -> None:
        stats["max_tracking_error_rad"] = max(stats["max_tracking_error_rad"], outcome.max_tracking_error_rad)
        stats["contacts"].extend(outcome.contacts)

    def lift(self, clock: PhaseClock, plan: TaskPlan, watch, stats, holding: float, turn_rad: float = 0.0) -> None:
        """The planned lift (turned with a squared grasp), from the measured joints; where that line collides (the
        arm ended the grasp a little off the plan, and the lift grazes an arm link), the plan's own line from the
        commanded grasp state."""
        goal = plan.grasp.lift if not turn_rad else turned_about_vertical(plan.grasp.lift, plan.grasp.grasp[:3, 3],
                                                                          turn_rad)
        self._line(clock, "lift", goal, watch, stats, goal_tolerance_rad=holding)

    def _replan_carry(self, phase, plan: TaskPlan, scene: SceneSetup, stats) -> tuple:
        """``(place, carry, q_pre_place)`` from the measured state after the lift (a carry that starts where the
        arm sags under the payload, not where the lift was commanded to end: a jump there jerks the held object):
        the plan's kind of carry to the plan's pre-place state first, else a new one, the plan's place and kind
        first, then its other places (other_place_yaw), then the later carry kinds (their fallbacks)."""
        tp, q_now = self.task_planner, self.workcell.joint_positions()
        places = plan.places
        carry = self._carry_again(q_now, plan.place, plan.q_pre_place, plan.carry_kind)
        stats["planning_wall_s"] += carry.planning_time_s
        if carry.success:
            phase.message = f"the plan's {plan.carry_kind} carry to place {plan.place_index + 1} of {len(places)}"
            return plan.place, carry, plan.q_pre_place
        # the plan's own carry from where the lift was commanded to end (the arm starts it a sag away), if it is
        # still collision-free with the object as it was attached: measured, a roll-over from the sagging state
        # grazed the table where the planned one did not
        q_cmd = stats.get("last_command_q")
        if (plan.carry is not None and q_cmd is not None and np.allclose(q_cmd, plan.q_lift, atol=1e-4)
                and self.motion.planner.check_path(np.vstack([q_cmd, plan.carry.trajectory.q_rad]))):
            phase.message = (f"the plan's {plan.carry_kind} carry to place {plan.place_index + 1} of {len(places)}, "
                             f"from the commanded lift end ({carry.message})")
            return plan.place, plan.carry, plan.q_pre_place
        order = [plan.place_index] + [i for i in range(len(places)) if i != plan.place_index]
        kinds = [k for k in self.config.task_plan.strategies if k in CARRY_KINDS]
        kinds = kinds[kinds.index(plan.carry_kind):] if plan.carry_kind in kinds else [plan.carry_kind]
        tried = []
        for kind in kinds:
            for group in (order[:1], order[1:]):
                candidates = [(places[i].pre_place, [places[i].place, places[i].retreat]) for i in group]
                if kind == "ompl":
                    k, q_pre_place, why = self.motion.select_start(candidates, q_now)
                    carry = None if k is None else tp.ompl_carry(q_now, q_pre_place)
                    if carry is not None and not carry.success:
                        why, k = [carry.message], None
                else:
                    k, carry, why = tp.select_carry(candidates, q_now, roll_over=kind == "roll_over")
                    q_pre_place = None if k is None else carry.trajectory.q_rad[-1]
                if carry is not None:
                    stats["planning_wall_s"] += carry.planning_time_s
                if k is None:
                    tried += [f"{kind}: {w}" for w in why]
                    continue
                used = stats["fallbacks"]
                if group is not order[:1] and Fallback.OTHER_PLACE_YAW not in used:
                    used.append(Fallback.OTHER_PLACE_YAW)
                if kind != plan.carry_kind and CARRY_FALLBACK[kind] not in used:
                    used.append(CARRY_FALLBACK[kind])
                place = places[group[k]]
                phase.message = (f"place {group[k] + 1} of {len(places)}, approach yaw "
                                 f"{math.degrees(place.approach_yaw_rad):.1f} deg, {kind} carry")
                return place, carry, q_pre_place
        phase.fail(f"no carry from the lift to any place: {shorten(tried, self.config.task_plan.reason_max_chars)}",
                   failure_code(FailureReason.NO_PLACE))

    def _carry_again(self, q_rad, place: PlacePlan, q_pre_place, kind: str) -> MotionResult:
        """The carry re-planned from ``q_rad`` (after a failed execution) to the chosen place, of the same kind."""
        if kind == "ompl":
            return self.task_planner.ompl_carry(q_rad, q_pre_place)
        return self.motion.upright_carry(q_rad, place.pre_place, q_pre_place, allow_roll_over=kind == "roll_over")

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

    def go_home(self, clock, home, watch, stats) -> None:
        b = self.config.budget
        with clock.phase("home") as p:
            for _ in range(b.execute_attempts):
                while True:
                    q_now = self._within_limits(self.workcell.joint_positions())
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

    def _within_limits(self, q_rad) -> np.ndarray:
        """A measured q clipped to the joint limits: a joint on its limit (q6 = pi after the over-the-shoulder
        place) may read a hair beyond it, which a trajectory from there refuses."""
        return np.clip(q_rad, self.motion.planner.q_min_rad, self.motion.planner.q_max_rad)

    def _tcp(self, q_rad) -> np.ndarray:
        return self.motion.planner.base_T_tcp(q_rad)
