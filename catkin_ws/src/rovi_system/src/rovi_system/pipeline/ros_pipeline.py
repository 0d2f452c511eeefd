"""The orchestrator's pipeline on a ROS graph (imports rospy: used by the orchestrator node and the campaigns' ROS
backend).

``build_ros_pipeline`` puts ``PickAndPlace`` on a ``RosWorkcell`` and, unless ``in_process``, makes it call the
pose-estimation node and the planner node through their services (the estimator node captures the Kinect cloud
itself; the planner node gets the orchestrator's planning scene before each plan). With ``in_process`` both run
here as libraries, on the clouds the RosWorkcell receives. Either way nothing here touches physics.
"""
from __future__ import annotations

import dataclasses
from typing import Optional

import numpy as np

from .config import PipelineConfig
from .perception import Estimate, Estimator, from_estimator_result
from .ros_workcell import RosWorkcell, RosWorkcellConfig
from .workcell import Workcell


@dataclasses.dataclass
class GraphNames:
    """Where the orchestrator finds the other nodes' services."""
    estimator_ns: str = "/pose_estimation"
    planner_ns: str = "/planner"


class RemoteEstimatorAdapter(Estimator):
    """The pipeline's Estimator over the pose-estimation node's ~estimate_pose (rovi_vision.ros_client).

    Asks for a cloud stamped after the request, so each attempt sees a fresh frame, as in-process."""

    def __init__(self, method: str, namespace: str, timeout_wall_s: float = 60.0):
        from rovi_vision.ros_client import RemoteEstimator
        self.method = method
        self.client = RemoteEstimator(namespace, timeout_wall_s=timeout_wall_s)
        self.last_cloud = None

    def estimate(self, workcell: Workcell, model_name: str, seed: int, attempt: int = 0) -> Estimate:
        from rovi_vision.estimators import EstimateStatus
        from rovi_vision.exceptions import EstimatorInputError
        try:
            result = self.client.estimate(model_name, self.method, seed, attempt, newer_than_s=workcell.sim_time_s())
        except EstimatorInputError as error:       # no fresh cloud (or no tf): a failed attempt, retried as one
            return Estimate(self.method, model_name, False, np.full((4, 4), np.nan), 0.0, str(error), 0.0, 0,
                            EstimateStatus.empty_input)
        return from_estimator_result(result, int(result.cloud_points))


class SceneSyncedPlanner:
    """``plan(q_start, goal)`` on the planner node, after pushing the orchestrator's planning scene to it (only when
    it changed): the node plans in the same scene the orchestrator checks its lines in."""

    def __init__(self, scene, namespace: str, timeout_wall_s: float = 60.0):
        from ur5_planner.ros_client import RemotePlanner
        self.scene = scene
        self.client = RemotePlanner(namespace, timeout_wall_s=timeout_wall_s)

    def plan(self, q_start, goal, **kwargs):
        self.client.sync_scene(self.scene)
        return self.client.plan(q_start, goal, **kwargs)


def build_ros_pipeline(config: PipelineConfig, workcell_config: Optional[RosWorkcellConfig] = None,
                       in_process: bool = False, names: Optional[GraphNames] = None, vision_seed: int = 0,
                       event_sink=None):
    """``(workcell, pipeline)`` on the running graph (after ``rospy.init_node``)."""
    from .pick_and_place import PickAndPlace

    names = names or GraphNames()
    workcell = RosWorkcell(workcell_config)
    estimator = None
    # several objects (issue 16): identification runs here, on the Kinect cloud from the graph (the estimator
    # node's service estimates one object)
    if not in_process and config.estimator != "ground_truth" and not config.several_objects:
        estimator = RemoteEstimatorAdapter(config.estimator, names.estimator_ns, workcell.config.timeout_wall_s)
    pipeline = PickAndPlace(workcell, config, estimator=estimator, event_sink=event_sink, vision_seed=vision_seed)
    if not in_process:
        pipeline.motion.plan_backend = SceneSyncedPlanner(pipeline.motion.scene, names.planner_ns,
                                                          workcell.config.timeout_wall_s)
    return workcell, pipeline
