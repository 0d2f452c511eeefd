"""PickAndPlace.run_trial on the FakeWorkcell (no physics): its retry and failure paths, each ending with the
phase and the code (failed_phase, failed_reason) the trial row records."""
import math

import numpy as np
import pytest

import ur5_planner
from rovi_system.pipeline.config import load_pipeline_config, package_dir
from ros_utils import transforms as tf
from rovi_system.pipeline.grasp import box_yaw_from_jaw_gap
from rovi_system.pipeline.fake_workcell import FakeScript, FakeWorkcell, ScriptedEstimator
from rovi_system.pipeline.motion import MotionResult
from rovi_system.pipeline.pick_and_place import PickAndPlace
from rovi_system.pipeline.scene import scene_from_scenario
from rovi_system.pipeline.status import FailureReason, MotionStatus, failure_code
from rovi_system.scenario import load_scenario

BAD_GAP_M = 0.002          # jaws closed on nothing: verify_grasp fails (ends a trial early, and cheaply)


@pytest.fixture(scope="module")
def setup():
    workcell = FakeWorkcell()
    config = load_pipeline_config()
    pipeline = PickAndPlace(workcell, config, estimator=ScriptedEstimator())
    scene = scene_from_scenario(load_scenario(package_dir() / "scenarios" / "pick_location_1.yaml"))
    return pipeline, workcell, scene


def _run(setup, **script):
    pipeline, workcell, scene = setup
    workcell.script = FakeScript(**script)
    workcell.executions.clear()
    return pipeline.run_trial(0, scene)


def _phases(result):
    return [r.phase for r in result.phases]


def test_a_clean_trial_succeeds_without_a_failure_code(setup):
    result = _run(setup)
    assert result.success, result.message
    assert result.failed_phase == "" and result.failed_reason == "" and result.message == ""
    assert _phases(result)[-1] == "home" and result.xy_error_m < 1e-6
    assert all(code == 0 for code, _ in setup[1].executions)


def test_a_failed_execution_re_plans_from_where_the_arm_stopped(setup):
    result = _run(setup, execution_codes=[-4], grasp_widths_m=[BAD_GAP_M] * 2)
    assert _phases(result)[3:7] == ["plan_pick", "execute_pick", "plan_pick", "execute_pick"]
    first, second = setup[1].executions[:2]
    assert first[0] == -4 and second[0] == 0
    # the second plan starts where the failed execution stopped the arm (half way), not at the first plan's start
    assert not np.allclose(second[1].q_rad[0], first[1].q_rad[0], atol=1e-3)
    assert result.failed_phase == "verify_grasp"
    assert result.failed_reason == FailureReason.GRASP_VERIFICATION.value


def test_executions_exhausted_end_the_trial_with_the_control_code(setup):
    attempts = load_pipeline_config().budget.execute_attempts
    result = _run(setup, execution_codes=[-4] * attempts)
    assert result.failed_phase == "execute_pick" and not result.success
    assert result.failed_reason == "EXECUTION_FAILED:-4"
    assert len(setup[1].executions) == attempts


def test_plan_attempts_exhausted_end_the_trial_with_the_planner_status(setup, monkeypatch):
    """The task plan finds the path to the pre-pick (executed as planned); its execution fails half way, and
    every re-plan from there times out."""
    pipeline = setup[0]
    calls = []
    plan_to_joints = pipeline.motion.plan_to_joints

    def first_plan_only(q_start, q_goal, holding=False):
        calls.append(q_start)
        if len(calls) == 1:
            return plan_to_joints(q_start, q_goal, holding)
        return MotionResult(ur5_planner.PlanStatus.TIMEOUT, "PRM: timeout after 1 attempt(s)", None, 0.01, "PRM")

    monkeypatch.setattr(pipeline.motion, "plan_to_joints", first_plan_only)
    result = _run(setup, execution_codes=[-4])
    assert result.failed_phase == "plan_pick" and result.failed_reason == "PLAN_FAILED:TIMEOUT"
    assert len(calls) == 1 + pipeline.config.budget.plan_attempts
    assert result.phases[-1].attempts == pipeline.config.budget.plan_attempts and not result.phases[-1].success


def test_no_path_to_the_pre_pick_is_infeasible_before_any_motion(setup, monkeypatch):
    pipeline, workcell, _ = setup

    def no_plan(q_start, q_goal, holding=False):
        return MotionResult(ur5_planner.PlanStatus.APPROXIMATE, "PRM: approximate after 1 attempt(s)", None, 0.01,
                            "PRM")

    monkeypatch.setattr(pipeline.motion, "plan_to_joints", no_plan)
    result = _run(setup)
    assert result.infeasible and result.failed_phase == "compute_grasp"
    assert result.failed_reason == "INFEASIBLE:NO_PATH_TO_PRE_PICK" and "no path to the pre-pick" in result.message
    assert workcell.executions == []


def test_the_estimator_is_retried_then_the_trial_goes_on(setup):
    result = _run(setup, estimates_found=[False, True], grasp_widths_m=[BAD_GAP_M] * 2)
    estimate = next(r for r in result.phases if r.phase == "estimate_pose")
    assert estimate.success and estimate.attempts == 2
    assert result.failed_phase == "verify_grasp"
    assert math.isfinite(result.estimate_xy_error_m) and result.estimate_yaw_error_rad == pytest.approx(0.0)


def test_an_estimate_never_found_fails_with_the_estimator_status(setup):
    attempts = load_pipeline_config().budget.estimate_attempts
    result = _run(setup, estimates_found=[False] * attempts)
    assert result.failed_phase == "estimate_pose"
    assert result.failed_reason == "ESTIMATE_NOT_FOUND:not_found"
    assert result.phases[-1].attempts == attempts and math.isnan(result.estimate_xy_error_m)
    assert setup[1].executions == []


def test_a_wrong_jaw_gap_is_re_closed_then_fails_the_grasp_verification(setup):
    attempts = load_pipeline_config().budget.grasp_attempts
    result = _run(setup, grasp_widths_m=[BAD_GAP_M] * attempts)
    grasp = next(r for r in result.phases if r.phase == "grasp")
    assert grasp.attempts == attempts
    assert result.failed_phase == "verify_grasp" and result.failed_reason == "GRASP_VERIFICATION"
    # a good gap on the second closing passes the verification (the trial then goes on to the lift)
    result = _run(setup, grasp_widths_m=[BAD_GAP_M], execution_codes=[0, 0, -4, -4])
    assert "verify_grasp" in _phases(result) and result.failed_phase == "lift"
    assert result.failed_reason == "EXECUTION_FAILED:-4"


def test_a_box_held_on_two_edges_is_squared_by_turning_the_grasp(setup):
    """Gap 73.5 mm (the jaws on two edges, about 2.7 deg off square); the first turn makes it worse (76 mm: the gap
    gives the size of the misalignment, not its sign), the second goes back past the start and squares it."""
    spec = load_pipeline_config().grasps["milk"]
    gaps = [0.0735, 0.0760, spec.width_m + 0.0001]
    result = _run(setup, grasp_widths_m=list(gaps))     # the script consumes its list
    grasp = next(r for r in result.phases if r.phase == "grasp")
    assert result.success and grasp.attempts == 3
    first = box_yaw_from_jaw_gap(gaps[0], spec.width_m)
    assert result.grasp_turn_rad == pytest.approx(first - box_yaw_from_jaw_gap(gaps[1], spec.width_m))
    assert result.grasp_turn_rad < 0 < first
    # the lift goes up turned as the grasp was: the TCP at its end has the squared grasp's yaw
    pipeline, workcell, scene = setup
    plan = pipeline.plan_task(scene, scene.world_T_obj, workcell._home)

    def world_T_tcp(q_rad):
        return pipeline.motion.scene.world_T_base @ pipeline.motion.planner.base_T_tcp(q_rad)

    lift_ends = [world_T_tcp(t.q_rad[-1]) for _, t in workcell.executions
                 if np.allclose(world_T_tcp(t.q_rad[-1])[:3, 3], plan.grasp.lift[:3, 3], atol=1e-4)]
    assert len(lift_ends) == 1
    assert tf.yaw_of(lift_ends[0]) == pytest.approx(tf.yaw_of(plan.grasp.lift) + result.grasp_turn_rad, abs=1e-6)


def test_a_square_first_close_turns_nothing(setup):
    result = _run(setup, grasp_widths_m=[load_pipeline_config().grasps["milk"].width_m])
    assert result.success and result.grasp_turn_rad == 0.0
    assert next(r for r in result.phases if r.phase == "grasp").attempts == 1


def _tcp_moves_along_approach_m(setup, result):
    """The release's nudges: each execution after the place that moves the TCP only along its approach axis (+y),
    as the signed distance [m]."""
    pipeline, workcell, _ = setup
    poses = [pipeline.motion.scene.world_T_base @ pipeline.motion.planner.base_T_tcp(t.q_rad[i])
             for _, t in workcell.executions for i in (0, -1)]
    moves = []
    for start, end in zip(poses[::2], poses[1::2]):
        d = end[:3, 3] - start[:3, 3]
        along = float(d @ start[:3, 1])
        if 1e-4 < abs(along) < 0.01 and np.linalg.norm(d - along * start[:3, 1]) < 1e-4:
            moves.append(along)
    return moves


def test_a_wedged_release_nudges_the_tcp_forward_then_back_until_the_jaws_open(setup):
    """Jaws stuck at 71 mm twice: the first nudge goes toward the object along the approach axis, the second backs
    off (measured on the issue-13 campaigns: backing off first dragged the carton), then the jaws open."""
    motion = load_pipeline_config().motion
    result = _run(setup, release_gaps_m=[0.071, 0.071])
    release = next(r for r in result.phases if r.phase == "release")
    assert result.success and release.attempts == 3, release.message
    assert _tcp_moves_along_approach_m(setup, result) == pytest.approx(
        [motion.release_unstick_m, -motion.release_unstick_m], abs=1e-4)


def test_a_release_that_stays_wedged_fails_with_release_stuck(setup):
    result = _run(setup, release_gaps_m=[0.071, 0.071, 0.071])
    assert (result.failed_phase, result.failed_reason) == ("release", "RELEASE_STUCK")


def test_codes_and_motion_status():
    assert failure_code(FailureReason.NO_GRASP) == "NO_GRASP"
    assert failure_code(FailureReason.PLAN_FAILED, ur5_planner.PlanStatus.INVALID_GOAL) == "PLAN_FAILED:INVALID_GOAL"
    assert failure_code(FailureReason.EXECUTION_FAILED, -5) == "EXECUTION_FAILED:-5"
    assert not MotionResult(MotionStatus.COLLIDES, "x", None, 0.0, "line").success
    assert not MotionResult(ur5_planner.PlanStatus.APPROXIMATE, "x", None, 0.0, "PRM").success


def test_the_pipeline_branches_on_codes_not_on_message_text():
    source = (package_dir() / "src" / "rovi_system" / "pipeline" / "pick_and_place.py").read_text()
    for text_branch in ("startswith(", "endswith(", "[4:]", ".message ==", "in result.message"):
        assert text_branch not in source
