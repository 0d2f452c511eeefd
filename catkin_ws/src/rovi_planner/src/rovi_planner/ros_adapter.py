"""ROS message adapter for rovi_planner (kept out of the core API: it imports trajectory_msgs, never rospy)."""

import importlib

import genpy
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint


def _default_joint_names():
    try:
        return list(importlib.import_module("ur5_dynamics").JOINT_NAMES)
    except ImportError as exc:
        raise ValueError("joint_names not given and ur5_dynamics (JOINT_NAMES) cannot be imported") from exc


def joint_trajectory_msg(result, joint_names=None, stamp=None):
    """A trajectory_msgs/JointTrajectory from a JointTrajectoryResult (positions, velocities, accelerations).

    Raises the result's UnreachableError or JointVelocityLimitError unless its status is OK, so that an invalid
    trajectory never reaches the controller. joint_names defaults to ur5_dynamics.JOINT_NAMES; stamp (a
    genpy.Time/rospy.Time) defaults to zero, which the controller reads as "start now".
    """
    result.raise_for_status()
    names = list(joint_names) if joint_names is not None else _default_joint_names()
    if len(names) != result.q_rad.shape[1]:
        raise ValueError(f"joint_trajectory_msg: {len(names)} joint names for {result.q_rad.shape[1]} joints")
    msg = JointTrajectory()
    if stamp is not None:
        msg.header.stamp = stamp
    msg.joint_names = names
    for t, q, qd, qdd in zip(result.times_s, result.q_rad, result.qd_rad_s, result.qdd_rad_s2):
        msg.points.append(JointTrajectoryPoint(
            positions=q.tolist(), velocities=qd.tolist(), accelerations=qdd.tolist(),
            time_from_start=genpy.Duration.from_sec(float(t))))
    return msg
