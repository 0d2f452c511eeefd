"""ROS side of the orchestrator node: publishes the phase events, the pose estimates, the cloud each in-process
estimate used and the ground truth at the pick, so that ``rosbag record`` of the graph captures a whole run."""
from __future__ import annotations

import numpy as np
import rospy
from sensor_msgs.msg import PointCloud2, PointField
from std_msgs.msg import Header

from ros_utils import transforms as tf
from gazebo_msgs.msg import ModelState
from rovi_msgs.msg import PhaseEvent as PhaseEventMsg, PoseEstimate as PoseEstimateMsg

WORLD_FRAME = "world"


def pointcloud2_msg(points_xyz: np.ndarray, header: Header):
    """(N, 3) points -> an unorganised sensor_msgs/PointCloud2 with x, y, z float32 fields (little endian)."""
    points = np.ascontiguousarray(points_xyz, dtype="<f4").reshape(-1, 3)
    fields = [PointField(name, 4 * i, PointField.FLOAT32, 1) for i, name in enumerate("xyz")]
    return PointCloud2(header=header, height=1, width=len(points), fields=fields, is_bigendian=False,
                       point_step=12, row_step=12 * len(points), data=points.tobytes(), is_dense=True)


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
    """Publishes the orchestrator's phase events, pose estimates, the cloud each in-process estimate used and,
    labelled EVALUATION ONLY on ~ground_truth, the true pose at the pick (the simulator publishes /clock, the joint
    states and the sensors)."""

    def __init__(self, workcell):
        self.workcell = workcell
        self.events = rospy.Publisher("~phase_events", PhaseEventMsg, queue_size=100)
        self.estimates = rospy.Publisher("~pose_estimate", PoseEstimateMsg, queue_size=10, latch=True)
        self.ground_truth = rospy.Publisher("~ground_truth", ModelState, queue_size=10, latch=True)
        self.cloud = rospy.Publisher("~estimation_cloud", PointCloud2, queue_size=2, latch=True)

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
            self.cloud.publish(pointcloud2_msg(np.asarray(cloud_world, dtype=np.float32),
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
