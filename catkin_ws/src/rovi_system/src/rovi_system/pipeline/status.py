"""The pipeline's expected outcomes as codes: the pipeline branches on these, never on message text.

- ``MotionStatus``: why a motion the pipeline makes itself (a straight joint line, a TCP line, a carry) has no
  trajectory. OMPL plans carry ``ur5_planner.PlanStatus`` and the line's IK ``rovi_planner.ConversionStatus``
  instead; all three follow KDL's convention (0 success, < 0 failure), see ``motion.MotionResult.status``.
- ``Feasibility``: the verdict of the grasp and carry feasibility checks (``Verdict``: code + message for people).
- ``FailureReason``: why a trial failed; ``failure_code(reason, detail)`` is the ``TrialResult.failed_reason`` code
  ("" on success), e.g. ``PLAN_FAILED:TIMEOUT`` (the planner's status), ``EXECUTION_FAILED:-4`` (the control_msgs
  error code), ``ESTIMATE_NOT_FOUND:not_found`` (the estimator's status).
"""
from __future__ import annotations

import dataclasses
import enum


class MotionStatus(enum.IntEnum):
    """Outcome of a pipeline-made motion: 0 success, < 0 failure (the KDL convention)."""
    OK = 0
    COLLIDES = -1          # the straight joint-space or TCP line collides
    NO_LINE = -2           # KDL could not make the Cartesian line
    IK_BRANCH = -3         # the line's IK starts away from the arm (another IK branch)
    NO_CARRY = -4          # no carry keeps the held object upright
    TURNS_OBJECT = -5      # the fallback plan turns the held object about the jaw axis too far
    NO_TRAJECTORY = -6     # the planner's path came without a trajectory


class Feasibility(enum.Enum):
    """Verdict codes of the grasp and carry feasibility checks."""
    FEASIBLE = "FEASIBLE"
    NO_FREE_IK = "NO_FREE_IK"              # no collision-free IK solution of the start pose
    LINE_FAILED = "LINE_FAILED"            # a straight TCP line of the candidate is infeasible
    NEAR_JOINT_LIMIT = "NEAR_JOINT_LIMIT"  # a line passes within the margin of a joint limit
    UNREACHABLE = "UNREACHABLE"            # no pre-pick distance gave a reachable pre-pick
    SLIDE_IN_FAILED = "SLIDE_IN_FAILED"    # the slide-in from the pre-pick is infeasible
    LIFT_FAILED = "LIFT_FAILED"            # the lift, object attached, is infeasible
    NO_UPRIGHT_CARRY = "NO_UPRIGHT_CARRY"  # no upright carry from the lift reaches a place
    NO_CARRY = "NO_CARRY"                  # no carry (of the kinds allowed) reaches the candidate
    NO_PATH_TO_PRE_PICK = "NO_PATH_TO_PRE_PICK"   # every step feasible but the arm's path to the pre-pick


@dataclasses.dataclass(frozen=True)
class Verdict:
    """A feasibility check's answer: ``code`` to branch on, ``message`` for people ("" when feasible)."""
    code: Feasibility
    message: str = ""

    @property
    def ok(self) -> bool:
        return self.code == Feasibility.FEASIBLE


FEASIBLE = Verdict(Feasibility.FEASIBLE)


class GraspChoice(enum.Enum):
    """How ``PickAndPlace._choose_grasp`` chose its grasp."""
    FIRST_REACHABLE = "FIRST_REACHABLE"    # the first reachable grasp, carries not checked
    UPRIGHT_CARRY = "UPRIGHT_CARRY"        # a grasp from whose lift an upright carry reaches a place
    NO_UPRIGHT_CARRY = "NO_UPRIGHT_CARRY"  # none has one: the carry will roll the object over


class Fallback(enum.Enum):
    """The fallbacks a task plan may use (``TrialResult.fallback``: their values, ";"-joined)."""
    OTHER_GRASP_FACE = "other_grasp_face"      # not the first reachable grasp face of the table
    OTHER_PLACE_YAW = "other_place_yaw"        # not the first place candidate (yaw or roll)
    HIGHER_LIFT = "higher_lift"                # a lift above the configured one
    CONSTRAINED_CARRY = "constrained_carry"    # a carry planned in the joint space that keeps the object upright
    ROLL_OVER_CARRY = "roll_over_carry"        # no upright carry: one that rolls the object over (a full turn)
    OMPL_CARRY = "ompl_carry"                  # no upright or roll-over carry: an OMPL plan turning it little
    TOP_GRASP = "top_grasp"                    # a grasp from above (the table's ``top:`` entry)
    REGRASP = "regrasp"                        # set down on the pick pad at a better pose, then picked again


def fallback_names(fallbacks) -> str:
    """The ``TrialResult.fallback`` text: the values in the enum's order, ";"-joined, each once."""
    used = set(fallbacks)
    return ";".join(f.value for f in Fallback if f in used)


class FailureReason(enum.Enum):
    """Why a trial failed (the first part of ``TrialResult.failed_reason``)."""
    ESTIMATE_NOT_FOUND = "ESTIMATE_NOT_FOUND"      # detail: the estimator's status
    NO_GRASP = "NO_GRASP"                          # no reachable collision-free grasp
    GRASP_VERIFICATION = "GRASP_VERIFICATION"      # the jaw gap does not match the object's width
    NO_PLACE = "NO_PLACE"                          # no reachable collision-free place
    PLAN_FAILED = "PLAN_FAILED"                    # detail: the motion's status (planner, line IK or MotionStatus)
    EXECUTION_FAILED = "EXECUTION_FAILED"          # detail: the control_msgs error code
    NOT_HOME = "NOT_HOME"                          # every execution of the way home failed
    RELEASE_STUCK = "RELEASE_STUCK"                # the jaws did not open: the object is stuck between them
    OUTCOME = "OUTCOME"                            # the object ended off the target or tilted
    DISTURBED = "DISTURBED"                        # placed, but another object on the pad was moved (issue 16)
    EXCEPTION = "EXCEPTION"                        # an unexpected error (detail: its type)
    INFEASIBLE = "INFEASIBLE"                      # decided before any motion (detail: the Infeasible code)


def failure_code(reason: FailureReason, detail=None) -> str:
    """``REASON`` or ``REASON:DETAIL``; an enum detail gives its name, anything else its str()."""
    if detail is None or detail == "":
        return reason.value
    return f"{reason.value}:{detail.name if isinstance(detail, enum.Enum) else detail}"
