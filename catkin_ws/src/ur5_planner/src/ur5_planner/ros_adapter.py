"""ROS conversions for ur5_planner (imports ROS message modules; no rospy, no master needed)."""
from __future__ import annotations

import numpy as np
import ur5_description

from .timing import Trajectory

ARM_JOINT_NAMES = ur5_description.ARM_JOINT_NAMES      # robot.yaml, the one source


def to_joint_trajectory(trajectory: Trajectory, joint_names=ARM_JOINT_NAMES, frame_id: str = "world",
                        stamp=None):
    """trajectory_msgs/JointTrajectory with one point per sample (positions, velocities, accelerations)."""
    import rospy
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    msg = JointTrajectory()
    msg.header.frame_id = frame_id
    if stamp is not None:
        msg.header.stamp = stamp
    msg.joint_names = list(joint_names)
    for t, q, qd, qdd in zip(trajectory.t_s, trajectory.q_rad, trajectory.qd_rad_s, trajectory.qdd_rad_s2):
        point = JointTrajectoryPoint()
        point.positions, point.velocities, point.accelerations = q.tolist(), qd.tolist(), qdd.tolist()
        point.time_from_start = rospy.Duration.from_sec(float(t))
        msg.points.append(point)
    return msg


def from_joint_trajectory(msg) -> Trajectory:
    """Trajectory from a JointTrajectory (missing velocities/accelerations become zeros)."""
    t = np.array([p.time_from_start.to_sec() for p in msg.points])
    q = np.array([p.positions for p in msg.points], dtype=float)

    def column(name):
        rows = [getattr(p, name) for p in msg.points]
        return np.array(rows, dtype=float) if all(len(r) == q.shape[1] for r in rows) else np.zeros_like(q)

    return Trajectory(t, q, column("velocities"), column("accelerations"), "message")
