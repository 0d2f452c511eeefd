"""rovi_planner: interpolation-based Cartesian trajectories on KDL and their conversion to joint trajectories.

    traj = rovi_planner.traj_lin(base_T_ee_waypoints, v_max=0.1, a_max=0.1)
    traj = rovi_planner.traj_par(base_T_ee_waypoints, v_max=0.1, a_max=0.1, corner_radius=0.05)
    traj.duration_s, traj.path_length_m, traj.pose(t_s), traj.twist(t_s), traj.acc(t_s)
    times_s, poses = traj.sample(dt_s)                      # (M,), (M, 4, 4), sampled in C++
    result = rovi_planner.to_joint_trajectory(traj, 0.01, q0)  # analytic IK, nearest solution, velocity check

The ROS message adapter is rovi_planner.ros_adapter (joint_trajectory_msg). Nothing here imports rospy.
"""

from rovi_planner.cartesian import (
    DEFAULT_EQ_RADIUS_M,
    CartesianTrajectory,
    Interpolation,
    sampled_path_length_m,
    traj_lin,
    traj_par,
)
from rovi_planner.exceptions import (
    JointTrajectoryError,
    JointVelocityLimitError,
    KinematicsUnavailableError,
    RoviPlannerError,
    UnreachableError,
)
from rovi_planner.joint_trajectory import ConversionStatus, JointTrajectoryResult, to_joint_trajectory

__all__ = [
    "DEFAULT_EQ_RADIUS_M",
    "CartesianTrajectory",
    "ConversionStatus",
    "Interpolation",
    "JointTrajectoryError",
    "JointTrajectoryResult",
    "JointVelocityLimitError",
    "KinematicsUnavailableError",
    "RoviPlannerError",
    "UnreachableError",
    "sampled_path_length_m",
    "to_joint_trajectory",
    "traj_lin",
    "traj_par",
]
