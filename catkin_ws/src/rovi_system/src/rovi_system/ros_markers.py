"""The workcell_markers node's work (imports rospy; ``scripts/workcell_markers_node`` is its thin shell): RViz
markers of the scenario's scene and of the trial in progress, built by ``rovi_system.markers``.

Publishes ~world (visualization_msgs/MarkerArray, latched: table, pads, obstacles and the object of the scenario's
scene) and ~trial (MarkerArray, latched, renewed as the trial goes: the planned TCP path of every leg sent to the arm
controller (<arm_action>/goal through the URDF's forward kinematics), the TCP path as executed (tf world -> tcp,
sampled every sample_period_s of sim time), the grasp candidates of the latest estimate (pipeline.grasp, the
configuration the orchestrator loads), the estimate beside the ground truth). A trial's "reset" start clears ~trial.
"""
from __future__ import annotations

import dataclasses
import threading
from pathlib import Path

import numpy as np
import rospy

from ros_utils import transforms as tf
from ros_utils.params import check_seed

from . import markers


@dataclasses.dataclass
class WorkcellMarkersConfig:
    scenario: str = "scenarios/pick_location_1.yaml"
    seed: int = 0
    profile: str = "config/sim_cell.yaml"      # the cell's names (arm action, joint names, world frame)
    pipeline_config: str = ""                   # "" = config/pick_and_place.yaml (the grasp table, the motion)
    orchestrator_ns: str = "/pick_and_place"    # its ~pose_estimate, ~ground_truth, ~phase_events
    tcp_frame: str = "tcp"
    sample_period_s: float = 0.05               # executed path: tf sampled this often [s sim time]
    markers: markers.MarkerConfig = dataclasses.field(default_factory=markers.MarkerConfig)  # config/markers.yaml

    def validate(self):
        check_seed(self.seed, "seed", "workcell_markers")
        if not self.sample_period_s > 0.0:
            raise ValueError(f"sample_period_s must be > 0, got {self.sample_period_s}")
        self.markers.validate()


def _package_path(path: str) -> Path:
    from .pipeline.config import package_dir
    p = Path(path)
    return p if p.is_absolute() or p.exists() else package_dir() / p


class WorkcellMarkers:
    """The publishers, subscribers and the tf sampler of the node; the marker state is a markers.TrialMarkers."""

    def __init__(self, cfg: WorkcellMarkersConfig):
        import tf2_ros
        from control_msgs.msg import FollowJointTrajectoryActionGoal
        from gazebo_msgs.msg import ModelState
        from rovi_msgs.msg import PhaseEvent, PoseEstimate
        from visualization_msgs.msg import MarkerArray
        import ur5_description
        from rovi_system.experiments.pick_and_place import trial_scene
        from rovi_system.scenario import load_scenario
        from ur5_planner.planner import MotionPlanner
        from ur5_planner.scene import PlanningScene
        from .pipeline.config import load_pipeline_config
        from .pipeline.ros_workcell import load_profile

        self.cfg = cfg
        self.marker_config = dataclasses.replace(cfg.markers)
        profile = load_profile(_package_path(cfg.profile))
        self.marker_config.frame_id = profile.world_frame
        self.pipeline = load_pipeline_config(_package_path(cfg.pipeline_config) if cfg.pipeline_config else None)
        self.scene = trial_scene(load_scenario(_package_path(cfg.scenario)), 0, cfg.seed, False, None, 0.0)
        urdf = rospy.get_param("/robot_description")
        self.chain_joints = list(ur5_description.arm_joint_names(urdf))
        self.fk = MotionPlanner(PlanningScene(urdf))
        self.world_T_base = self.fk.scene.robot.world_T_base
        self.trial = markers.TrialMarkers(self.marker_config)
        self.lock, self.dirty = threading.Lock(), True
        self.world_pub = rospy.Publisher("~world", MarkerArray, queue_size=1, latch=True)
        self.trial_pub = rospy.Publisher("~trial", MarkerArray, queue_size=2, latch=True)
        self.world_pub.publish(markers.world_markers(self.scene, config=self.marker_config))
        self.tf_buffer = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        ns = cfg.orchestrator_ns.rstrip("/")
        rospy.Subscriber(profile.arm_action + "/goal", FollowJointTrajectoryActionGoal, self.on_goal, queue_size=10)
        rospy.Subscriber(ns + "/pose_estimate", PoseEstimate, self.on_estimate, queue_size=10)
        rospy.Subscriber(ns + "/ground_truth", ModelState, self.on_truth, queue_size=10)
        rospy.Subscriber(ns + "/phase_events", PhaseEvent, self.on_event, queue_size=100)
        self.timer = rospy.Timer(rospy.Duration(cfg.sample_period_s), self.on_timer)

    def _update(self, change) -> None:
        with self.lock:
            change()
            self.dirty = True

    def on_goal(self, msg) -> None:
        names = list(msg.goal.trajectory.joint_names)
        if not set(self.chain_joints) <= set(names):
            rospy.logwarn_throttle(10.0, "workcell_markers: a goal on joints %s, not the URDF's arm joints %s: its "
                                   "path is not drawn", names, self.chain_joints)
            return
        order = [names.index(j) for j in self.chain_joints]
        Q_rad = np.array([[p.positions[i] for i in order] for p in msg.goal.trajectory.points])
        if len(Q_rad):
            path = markers.tcp_path(self.world_T_base, self.fk.base_T_tcp, Q_rad)
            self._update(lambda: self.trial.add_planned_leg(path))

    def on_estimate(self, msg) -> None:
        if not msg.found:
            return
        from .pipeline.grasp import grasp_candidates
        world_T_obj = tf.from_pose_msg(msg.pose)
        grasps = grasp_candidates(world_T_obj, self.pipeline.grasp(msg.model_name), self.pipeline.motion,
                                  self.world_T_base)
        self._update(lambda: (self.trial.set_estimate(msg.model_name, world_T_obj), self.trial.set_grasps(grasps)))

    def on_truth(self, msg) -> None:
        from ur5_planner.scene import model_type_of
        self._update(lambda: self.trial.set_truth(model_type_of(msg.model_name), tf.from_pose_msg(msg.pose)))

    def on_event(self, msg) -> None:
        if msg.phase == "reset" and msg.event == "start":
            self._update(self.trial.clear)

    def on_timer(self, _event) -> None:
        import tf2_ros
        try:
            t = self.tf_buffer.lookup_transform(self.marker_config.frame_id, self.cfg.tcp_frame, rospy.Time(0))
        except (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException):
            t = None           # no tf yet (or a jump back in sim time): nothing to sample this time
        with self.lock:
            if t is not None and self.trial.add_executed_point(tf.from_transform_msg(t.transform)[:3, 3]):
                self.dirty = True
            if not self.dirty:
                return
            array, self.dirty = self.trial.marker_array(), False
        self.trial_pub.publish(array)
