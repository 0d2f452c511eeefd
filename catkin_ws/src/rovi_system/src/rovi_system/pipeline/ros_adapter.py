"""ROS side of the pipeline node (the only pipeline module that imports rospy): publishes /clock, joint states,
the sensors at their rates (bullet_sim's SensorRig, when subscribed), the phase events, the pose estimates, the
cloud each estimate used and the ground truth at the pick, so that ``rosbag record`` captures a whole run."""
from __future__ import annotations

import numpy as np
import rospy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Header

from ros_utils import transforms as tf
from rovi_msgs.msg import ModelState, PhaseEvent as PhaseEventMsg, PoseEstimate as PoseEstimateMsg

WORLD_FRAME = "world"


def stamp(t_s: float) -> rospy.Time:
    return rospy.Time.from_sec(max(0.0, float(t_s)))


def estimate_msg(estimate, t_s: float) -> PoseEstimateMsg:
    msg = PoseEstimateMsg()
    msg.header = Header(stamp=stamp(t_s), frame_id=WORLD_FRAME)
    msg.model_name, msg.method, msg.found = estimate.model_name, estimate.method, bool(estimate.found)
    msg.reason = estimate.reason if not estimate.found else ""
    if estimate.found:
        msg.pose = tf.to_pose_msg(estimate.world_T_obj)
        msg.x, msg.y, msg.yaw = estimate.x_m, estimate.y_m, estimate.yaw_rad
    else:
        msg.pose.orientation.w = 1.0
    msg.fitness, msg.runtime_s = float(estimate.fitness), float(estimate.runtime_s)
    return msg


class PipelinePublisher:
    """Publishes the workcell state from the physics loop (``on_step``) and the pipeline's events."""

    def __init__(self, workcell, publish_rate_hz: float = 100.0, recorder=None, recorder_period_s: float = 0.2):
        from bullet_sim.sensors import ros_io
        from bullet_sim.sensors.ros_io import SensorRig, pointcloud2_msg

        self.workcell = workcell
        self._pointcloud2_msg = pointcloud2_msg
        self.clock = rospy.Publisher("/clock", Clock, queue_size=10)
        self.joint_states = rospy.Publisher("joint_states", JointState, queue_size=10)
        self.events = rospy.Publisher("~phase_events", PhaseEventMsg, queue_size=100)
        self.estimates = rospy.Publisher("~pose_estimate", PoseEstimateMsg, queue_size=10, latch=True)
        self.ground_truth = rospy.Publisher("~ground_truth", ModelState, queue_size=10, latch=True)
        self.cloud = rospy.Publisher("~estimation_cloud", ros_io.PointCloud2, queue_size=2, latch=True)
        self.rig = SensorRig(workcell.sim.client_id, workcell._rig_config)
        self.names = list(workcell.sim.hardware.joint_names)
        self.recorder, self.recorder_period_s, self._next_frame_s = recorder, recorder_period_s, 0.0
        workcell.frame_period_s = 1.0 / publish_rate_hz
        workcell.frame_sink = self.on_step

    def on_step(self, t_s: float) -> None:
        self.clock.publish(Clock(clock=stamp(t_s)))
        hw = self.workcell.sim.hardware
        self.joint_states.publish(JointState(header=Header(stamp=stamp(t_s)), name=self.names,
                                             position=list(hw.position), velocity=list(hw.velocity),
                                             effort=list(hw.effort)))
        self.rig.update(t_s)
        if self.recorder is not None and t_s >= self._next_frame_s:
            self._next_frame_s = t_s + self.recorder_period_s
            self.recorder(t_s)

    def on_event(self, event) -> None:
        msg = PhaseEventMsg(header=Header(stamp=stamp(self.workcell.sim_time_s())), trial=int(event.trial),
                            phase=event.phase, event=event.event, duration_s=float(event.wall_s),
                            message=event.message)
        self.events.publish(msg)
        rospy.loginfo("trial %d %s: %s (%.2f s) %s", event.trial, event.phase, event.event, event.wall_s,
                      event.message)

    def on_estimate(self, trial: int, estimate, cloud_world, true_world_T_obj) -> None:
        t_s = self.workcell.sim_time_s()
        if cloud_world is not None:
            self.cloud.publish(self._pointcloud2_msg(np.asarray(cloud_world, dtype=np.float32),
                                                     Header(stamp=stamp(t_s), frame_id=WORLD_FRAME)))
        if true_world_T_obj is not None:
            self.ground_truth.publish(ModelState(model_name=f"{estimate.model_name}1",
                                                 pose=tf.to_pose_msg(true_world_T_obj), reference_frame=WORLD_FRAME))
        self.estimates.publish(estimate_msg(estimate, t_s))

    def on_trial(self, result) -> None:
        self.events.publish(PhaseEventMsg(header=Header(stamp=stamp(self.workcell.sim_time_s())),
                                          trial=int(result.trial), phase="trial",
                                          event="success" if result.success else "failure",
                                          duration_s=float(result.wall_s),
                                          message=self.trial_message(result)))

    @staticmethod
    def trial_message(result) -> str:
        """"" on success, else "phase [code]: message" (the code: TrialResult.failed_reason)."""
        if result.success:
            return ""
        code = f" [{result.failed_reason}]" if result.failed_reason else ""
        return result.failed_phase + code + (": " + result.message if result.message else "")
