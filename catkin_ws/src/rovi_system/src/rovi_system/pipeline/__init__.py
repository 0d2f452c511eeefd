"""The vision-based pick-and-place pipeline, independent of transport.

- ``workcell.Workcell``: what the pipeline needs from the workcell (scene reset, Kinect cloud, joints, trajectory
  execution with tracking error and contacts, gripper effort and jaw gap, ground truth for evaluation only);
  ``sim_workcell.SimWorkcell`` implements it in process on bullet_sim (deterministic, real_time_factor 0).
- ``pick_and_place.PickAndPlace``: the phases of one trial (``phases.PHASES``), each timed, logged and retried
  within ``config.BudgetConfig``; ``run_trial`` returns a ``TrialResult`` that names the failing phase, the
  fallbacks used (``status.Fallback``) and whether the trial was infeasible.
- ``task_plan.TaskPlanner``: before anything moves, the first strategy whose every step (pre-pick, slide-in, lift,
  carry, place, retreat) is feasible in the planning scene, with the fallbacks in a fixed order; none: infeasible.
- ``regrasp``: the fallback that sets the object down on the pick pad at a better pose and picks it again.
- ``execution.LegExecutor``: executes a plan's legs (the pick, the put-down), re-planning from the measured state.
- ``grasp``: the side grasp from the per-object lookup table, pre-pick, slide-in, lift and place poses.
- ``perception``: ransac (default), linemod, ground_truth (diagnosis only) estimators.
- ``motion``: OMPL plans (ur5_planner) and straight TCP lines (rovi_planner) in one collision scene;
  ``MotionResult.status`` is the planner's (or the line's, or a ``status.MotionStatus``) status enum.
- ``status``: the expected outcomes as codes (``FailureReason``, ``Feasibility``/``Verdict``, ``MotionStatus``);
  ``TrialResult.failed_reason`` is ``failure_code(reason, detail)``. The pipeline branches on codes, never on text.
- ``fake_workcell``: ``FakeWorkcell`` (no physics, scripted outcomes) and ``ScriptedEstimator`` for unit tests.
No rospy here.
"""
from .config import (BudgetConfig, GraspSpec, MotionConfig, PipelineConfig, SuccessConfig, default_config_path,
                     load_pipeline_config)
from .grasp import (GraspPlan, PlacePlan, grasp_at_yaw, grasp_candidates, place_at_yaw, place_candidates,
                    side_tcp_rotation)
from .perception import Estimate, Estimator, GroundTruthEstimator, RansacEstimator, make_estimator
from .phases import PHASES, PhaseEvent, PhaseFailure, PhaseRecord
from .pick_and_place import PickAndPlace, TrialResult
from .scene import ModelPose, SceneSetup, random_pick_pose, scene_from_scenario, standard_obstacles
from .status import FailureReason, Feasibility, MotionStatus, Verdict, failure_code
from .workcell import Contact, ExecutionResult, JointTrajectorySamples, Workcell

__all__ = [
    "BudgetConfig", "GraspSpec", "MotionConfig", "PipelineConfig", "SuccessConfig", "default_config_path",
    "load_pipeline_config", "GraspPlan", "PlacePlan", "grasp_at_yaw", "grasp_candidates", "place_at_yaw",
    "place_candidates", "side_tcp_rotation", "Estimate",
    "Estimator", "GroundTruthEstimator", "RansacEstimator", "make_estimator", "PHASES", "PhaseEvent", "PhaseFailure",
    "PhaseRecord", "PickAndPlace", "TrialResult", "ModelPose", "SceneSetup", "random_pick_pose",
    "scene_from_scenario", "standard_obstacles", "FailureReason", "Feasibility", "MotionStatus", "Verdict",
    "failure_code", "Contact", "ExecutionResult", "JointTrajectorySamples", "Workcell",
]
