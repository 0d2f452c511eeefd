"""The task plan of one pick and place, decided in the planning scene before anything moves.

From the estimate, ``TaskPlanner.plan`` tries strategies in a fixed order and returns the first whose every step
is feasible: the pre-pick (collision-free IK), the slide-in, the lift with the object attached (also from starts
a little off the planned one: the arm ends the grasp where the controller and the payload leave it), the carry
to a place, the place descent and the retreat; last, the arm's path from where it stands to the pre-pick (a
joint line or an OMPL plan, kept in ``TaskPlan.pick_motion`` and executed as planned). The order, cheapest and
best-measured first:

1. an upright carry (never turns the object about the jaw axis), over the lifts (configured one first, then the
   higher ones), the reachable grasp faces and the place yaws;
2. a regrasp (``regrasp``): set the object down on the pick pad where the second pick has an upright carry;
3. a roll-over carry (a full turn about the approach axis, held by the pads' normal forces);
4. an OMPL carry that turns the object little about the jaw axis.

Where none exists, the plan is infeasible, with the furthest step any strategy reached as its code and every
rejection, shortened, as its reason. The planning scene is left as it was (the object standing at its estimate).
"""
from __future__ import annotations

import dataclasses
import math
import re
import time
from typing import Dict, List, Optional, Tuple

import numpy as np

from ros_utils import transforms as tf
from ros_utils.wall_profile import charging

from .config import PipelineConfig
from .grasp import GraspPlan, PlacePlan, grasp_candidates, place_candidates
from .motion import MotionGenerator, MotionResult, Rejection
from .scene import SceneSetup
from .status import FEASIBLE, Fallback, Feasibility, MotionStatus, Verdict, fallback_names

#: How far a strategy got, for the code of an infeasible plan (the furthest step reached wins).
_PROGRESS = (Feasibility.UNREACHABLE, Feasibility.NO_FREE_IK, Feasibility.SLIDE_IN_FAILED, Feasibility.LIFT_FAILED,
             Feasibility.NO_UPRIGHT_CARRY, Feasibility.NO_CARRY, Feasibility.NO_PATH_TO_PRE_PICK)

CARRY_KINDS = ("upright", "roll_over", "ompl")
STRATEGIES = ("upright", "regrasp", "roll_over", "ompl")      # a regrasp's legs carry upright
CARRY_FALLBACK = {"upright": None, "roll_over": Fallback.ROLL_OVER_CARRY, "ompl": Fallback.OMPL_CARRY}


@dataclasses.dataclass
class TaskPlan:
    """A pick and place whose every step was found feasible (``feasible``), or why there is none.

    Poses are world_T_tcp; joint states [rad]. ``carry`` was planned from ``q_lift`` (the execution re-plans it
    from the measured state, this plan's place first). ``fallbacks``: what differs from the first choice."""
    feasible: bool
    code: Feasibility                      # FEASIBLE, else the furthest step reached (UNREACHABLE ... NO_CARRY)
    reason: str                            # for people: the strategy, or every rejection (shortened)
    fallbacks: Tuple[Fallback, ...] = ()
    grasps: List[GraspPlan] = dataclasses.field(default_factory=list)
    grasp_index: int = -1
    grasp: Optional[GraspPlan] = None
    q_pre_pick: Optional[np.ndarray] = None
    q_grasp: Optional[np.ndarray] = None
    q_lift: Optional[np.ndarray] = None
    lift_m: float = math.nan
    places: List[PlacePlan] = dataclasses.field(default_factory=list)
    place_index: int = -1
    place: Optional[PlacePlan] = None
    carry_kind: str = ""                   # one of CARRY_KINDS
    carry: Optional[MotionResult] = None
    q_pre_place: Optional[np.ndarray] = None
    planning_wall_s: float = 0.0
    tried: str = ""                        # the strategies rejected before this one, shortened ("" if none)
    regrasp: Optional["TaskPlan"] = None   # set: this plan sets the object down on the pick pad; then this one
    pick_motion: Optional[MotionResult] = None   # the arm's path to q_pre_pick from the planning state (executed as is)

    @property
    def fallback(self) -> str:
        """``TrialResult.fallback``: the fallbacks' names, ";"-joined ("" for the first choice)."""
        return fallback_names(self.fallbacks)


def shorten(messages: List[str], limit: int) -> str:
    """The distinct messages in order, "; "-joined, cut at ``limit`` characters (with a count of the rest);
    numbers rounded to 3 decimals (the contact distances)."""
    seen: Dict[str, int] = {}
    for m in messages:
        m = re.sub(r"(-?\d+\.\d{3})\d+", r"\1", m)
        seen[m] = seen.get(m, 0) + 1
    parts = [m if n == 1 else f"{m} (x{n})" for m, n in seen.items()]
    text = "; ".join(parts)
    return text if len(text) <= limit else text[:limit - 20].rstrip() + f" ... ({len(parts)} reasons)"


@dataclasses.dataclass
class _Pick:
    """One reachable grasp with a given lift: its joint states, or why it cannot lift."""
    index: int
    grasp: GraspPlan
    q_pre_pick: np.ndarray
    verdict: Verdict = FEASIBLE
    q_grasp: Optional[np.ndarray] = None
    q_lift: Optional[np.ndarray] = None


class TaskPlanner:
    """Searches the strategies of one trial in the planning scene of ``motion`` (see the module doc)."""

    def __init__(self, motion: MotionGenerator, config: PipelineConfig, world_T_base: np.ndarray):
        self.motion = motion
        self.config = config
        self.world_T_base = np.asarray(world_T_base, dtype=float)
        self._depth = 0                       # plan() calls in progress (a regrasp plans its second pick inside)
        self._lines_cache: Dict[tuple, Verdict] = {}

    @charging("planning")

    def plan(self, scene: SceneSetup, world_T_obj: np.ndarray, q_now, strategies=None) -> TaskPlan:
        """The first feasible strategy (of ``strategies``, default ``task_plan.strategies``, in that order) for the
        object estimated at ``world_T_obj`` (the planning scene already holds the layout and the object there),
        the arm at ``q_now``."""
        if self._depth == 0:
            self._lines_cache = {}            # the lines' verdicts hold for this layout only
        self._depth += 1
        try:
            return self._plan(scene, world_T_obj, q_now, strategies)
        finally:
            self._depth -= 1

    # --- the search ----------------------------------------------------------------------------------------------
    def _plan(self, scene: SceneSetup, world_T_obj: np.ndarray, q_now, strategies) -> TaskPlan:
        from .regrasp import plan_regrasp
        t0 = time.perf_counter()
        m, spec = self.config.motion, self.config.grasp(scene.object_model)
        q_now = np.asarray(q_now, dtype=float)
        grasps = grasp_candidates(world_T_obj, spec, m, self.world_T_base)
        rejections: List[Tuple[Feasibility, str]] = []
        reachable = []
        for i, g in enumerate(grasps):
            g, q_pre_pick, verdict = self.check_grasp(g, scene.object_model, q_now)
            if q_pre_pick is None:
                rejections.append((Feasibility.UNREACHABLE, f"face {i}: {verdict.message}"))
            else:
                reachable.append((i, g, q_pre_pick))
        progress = Feasibility.UNREACHABLE if not reachable else Feasibility.SLIDE_IN_FAILED
        lifts = [m.lift_m] + [h for h in m.lift_alternatives_m if h > m.lift_m]
        if self._depth > 1:
            lifts = lifts[:1]     # a regrasp's second pick: the set-down is there to make the first choice work
        strategies = self.config.task_plan.strategies if strategies is None else strategies
        kinds = [k for k in strategies if k not in ("upright", "regrasp") or m.upright_carry]
        picks: Dict[Tuple[int, float], _Pick] = {}
        regrasp_budget = {"second_plans": self.config.task_plan.regrasp_max_second_plans}
        for kind in kinds:
            for lift_m in (lifts if kind != "regrasp" else [self.config.task_plan.regrasp_lift_m]):
                for i, g, q_pre_pick in reachable:
                    key = (i, lift_m)
                    if key not in picks:
                        picks[key] = self._lift(scene, _Pick(i, self._with_lift(g, lift_m), q_pre_pick), lift_m)
                        if not picks[key].verdict.ok:
                            rejections.append((picks[key].verdict.code,
                                               f"face {i}, lift {lift_m:.2f} m: {picks[key].verdict.message}"))
                    pick = picks[key]
                    if not pick.verdict.ok:
                        progress = max(progress, pick.verdict.code, key=_PROGRESS.index)
                        continue
                    if kind == "regrasp":
                        plan = plan_regrasp(self, scene, pick, regrasp_budget, first_face=reachable[0][0])
                    else:
                        plan = self._carry(scene, pick, kind)
                    if isinstance(plan, Verdict):
                        progress = max(progress, plan.code, key=_PROGRESS.index)
                        rejections.append((plan.code, f"face {i}, lift {lift_m:.2f} m, {kind}: {plan.message}"))
                        continue
                    if self._depth == 1:     # the first leg from where the arm is (a forecast's is re-planned)
                        plan.pick_motion = self.motion.plan_to_joints(q_now, plan.q_pre_pick)
                        if not plan.pick_motion.success:
                            progress = max(progress, Feasibility.NO_PATH_TO_PRE_PICK, key=_PROGRESS.index)
                            rejections.append((Feasibility.NO_PATH_TO_PRE_PICK, f"face {i}, lift {lift_m:.2f} m, "
                                               f"{kind}: no path to the pre-pick: {plan.pick_motion.message}"))
                            continue
                    plan.grasps = grasps
                    plan.lift_m = lift_m
                    if kind == "regrasp":
                        plan.reason = (f"face {i} of {len(grasps)}, set down at ({plan.place.world_T_obj_place[0, 3]:.3f}"
                                       f", {plan.place.world_T_obj_place[1, 3]:.3f}) m, then {plan.regrasp.reason}")
                        plan.fallbacks = tuple(plan.fallbacks) + tuple(plan.regrasp.fallbacks)
                    else:
                        plan.fallbacks = self._fallbacks(plan, reachable[0][0], lifts, kind)
                        plan.reason = (f"face {i} of {len(grasps)}, lift {lift_m:.2f} m, {kind} carry to place "
                                       f"{plan.place_index + 1} of {len(plan.places)}")
                    plan.planning_wall_s = time.perf_counter() - t0
                    plan.tried = shorten([r[1] for r in rejections], self.config.task_plan.reason_max_chars)
                    return plan
        # the furthest steps first: they say most about why
        rejections.sort(key=lambda r: -_PROGRESS.index(r[0]))
        summary = (f"no way to pick and place: no reachable grasp of {len(grasps)}" if not reachable else
                   f"no way to pick and place ({', '.join(kinds)}; {len(reachable)} of {len(grasps)} grasps reachable)")
        return TaskPlan(False, progress, shorten([summary] + [r[1] for r in rejections],
                                                 self.config.task_plan.reason_max_chars),
                        grasps=grasps, planning_wall_s=time.perf_counter() - t0)

    @staticmethod
    def _fallbacks(plan: TaskPlan, first_face: int, lifts, kind) -> Tuple[Fallback, ...]:
        """What differs from the first choice: the first reachable face (nearest the base direction), the
        configured lift, an upright carry. The place yaw is free (a sweep, not a fallback) until the execution
        must change it."""
        out = []
        if plan.grasp_index != first_face:
            out.append(Fallback.OTHER_GRASP_FACE)
        if plan.lift_m != lifts[0]:
            out.append(Fallback.HIGHER_LIFT)
        if CARRY_FALLBACK[kind] is not None:
            out.append(CARRY_FALLBACK[kind])
        return tuple(out)

    @staticmethod
    def _with_lift(grasp: GraspPlan, lift_m: float) -> GraspPlan:
        lift = grasp.grasp.copy()
        lift[2, 3] += lift_m
        return dataclasses.replace(grasp, lift=lift)

    # --- the steps -----------------------------------------------------------------------------------------------
    @charging("planning")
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

    def _lift(self, scene: SceneSetup, pick: _Pick, lift_m: float) -> _Pick:
        """``pick`` with its slide-in end and lift end, or the verdict why not (SLIDE_IN_FAILED, LIFT_FAILED).
        The lift is checked from the planned grasp state and from starts ``lift_start_offsets_rad`` off it."""
        approach = self.motion.line(pick.q_pre_pick, pick.grasp.grasp, check_collisions=False)
        if not approach.success:
            pick.verdict = Verdict(Feasibility.SLIDE_IN_FAILED, f"slide-in: {approach.message}")
            return pick
        pick.q_grasp = approach.trajectory.q_rad[-1]
        with _Attached(self.motion, scene.object_name, pick.q_grasp):
            lift = self.motion.line(pick.q_grasp, pick.grasp.lift)
            if not lift.success:
                pick.verdict = Verdict(Feasibility.LIFT_FAILED, f"lift: {lift.message}")
                return pick
            for offset in self.config.task_plan.lift_start_offsets_rad:
                q_from = pick.q_grasp + np.asarray(offset, dtype=float)
                off = self.motion.line(q_from, pick.grasp.lift)
                if not off.success and off.status == MotionStatus.COLLIDES:
                    pick.verdict = Verdict(Feasibility.LIFT_FAILED, f"lift {lift_m:.2f} m from {np.round(offset, 3)}"
                                           f" rad off the grasp: {off.message}")
                    return pick
            pick.q_lift = lift.trajectory.q_rad[-1]
        return pick

    def _carry(self, scene: SceneSetup, pick: _Pick, kind: str):
        """A ``TaskPlan`` whose carry of ``kind`` goes from the lift of ``pick`` to a place, or the Verdict why
        there is none."""
        places = self.place_candidates(scene, pick.grasp, rolls=kind == "upright")
        candidates = [(pl.pre_place, [pl.place, pl.retreat]) for pl in places]
        with _Attached(self.motion, scene.object_name, pick.q_grasp):
            carry, q_pre_place, index = None, None, None
            if kind in ("upright", "roll_over"):
                index, carry, tried = self.select_carry(candidates, pick.q_lift, roll_over=kind == "roll_over",
                                                        lines_key=tuple(np.round(pick.grasp.obj_T_tcp, 9).ravel()))
                if index is None:
                    code = Feasibility.NO_UPRIGHT_CARRY if kind == "upright" else Feasibility.NO_CARRY
                    return Verdict(code, shorten([str(t.verdict.message) for t in tried], 160))
                q_pre_place = carry.trajectory.q_rad[-1]
            else:
                index, q_pre_place, tried = self.motion.select_start(candidates, pick.q_lift)
                if index is None:
                    return Verdict(Feasibility.NO_CARRY, "no place: " + shorten([str(t) for t in tried], 160))
                carry = self.ompl_carry(pick.q_lift, q_pre_place)
                if not carry.success:
                    return Verdict(Feasibility.NO_CARRY, carry.message)
        return TaskPlan(True, Feasibility.FEASIBLE, "", grasp_index=pick.index, grasp=pick.grasp,
                        q_pre_pick=pick.q_pre_pick, q_grasp=pick.q_grasp, q_lift=pick.q_lift, places=places,
                        place_index=index, place=places[index], carry_kind=kind, carry=carry, q_pre_place=q_pre_place)

    def select_carry(self, candidates, q_start, roll_over: bool, lines_key=None) -> tuple:
        """``MotionGenerator.select_carry`` of one kind only: upright carries, or (``roll_over``) roll-overs only
        (the upright ones were tried first). ``lines_key`` (e.g. the grasp face: what is attached, and how) caches
        the place and retreat lines' verdicts per goal state within one task plan: the lifts of a face share their
        carries' goal states (measured: the lines were half of a plan's time)."""
        tried = []
        for index, (start, goals) in enumerate(candidates):
            result = self.motion.upright_carry(q_start, start, allow_roll_over=roll_over, only_roll_over=roll_over,
                                               accept_end=lambda q, goals=goals: self._lines_from(q, goals, lines_key))
            if result.success:
                return index, result, tried
            tried.append(Rejection(index, Verdict(Feasibility.NO_CARRY, result.message),
                                   " (roll-over)" if roll_over else ""))
        return None, None, tried

    def _lines_from(self, q_rad, goals, key) -> Verdict:
        """``MotionGenerator._lines_from``, cached under ``key`` (None: not cached)."""
        if key is None:
            return self.motion._lines_from(q_rad, goals)
        k = (key, tuple(np.round(q_rad, 9)), tuple(tuple(np.round(g, 9).ravel()) for g in goals))
        if k not in self._lines_cache:
            self._lines_cache[k] = self.motion._lines_from(q_rad, goals)
        return self._lines_cache[k]

    @charging("planning")

    def ompl_carry(self, q_start, q_pre_place) -> MotionResult:
        """An OMPL carry re-timed within the holding limits, refused if it turns the object about the jaw axis by
        more than ``carry_fallback_max_jaw_rotation_rad``."""
        result = self.motion.plan_to_joints(q_start, q_pre_place, holding=True)
        if not result.success:
            return result
        turn = self.motion.jaw_axis_rotation_rad(result.trajectory.q_rad)
        if turn <= self.config.motion.carry_fallback_max_jaw_rotation_rad:
            return result
        return MotionResult(MotionStatus.TURNS_OBJECT, f"the {result.method} plan turns the object "
                            f"{np.degrees(turn):.0f} deg about the jaw axis", None, result.planning_time_s,
                            result.method)

    def place_candidates(self, scene: SceneSetup, grasp: GraspPlan, rolls: bool = True) -> list:
        """The place poses for the object held as ``grasp`` holds it (see grasp.place_candidates); ``rolls``: with
        the small rolls that move q6 off its limit at the over-the-shoulder place (upright carries end there)."""
        m = self.config.motion
        r = m.place_roll_margin_rad
        return place_candidates(scene.place_xy, tf.invert(grasp.obj_T_tcp), m, self.world_T_base,
                                rolls_rad=(0.0, r, -r) if r > 0 and rolls else (0.0,))


class _Attached:
    """The object attached to the gripper at ``q_rad`` for a check, then standing where it stood before."""

    def __init__(self, motion: MotionGenerator, name: str, q_rad):
        self.motion, self.name, self.q_rad = motion, name, np.asarray(q_rad, dtype=float)
        self.attached_before = name in motion.scene.attached_objects()

    def __enter__(self):
        if not self.attached_before:
            self.world_T_obj = self.motion.scene.object_pose(self.name)
            self.motion.attach(self.name, self.q_rad)
        return self

    def __exit__(self, *exc):
        if not self.attached_before:
            self.motion.detach(self.name, self.q_rad)
            self.motion.scene.move_object(self.name, self.world_T_obj)
        return False
