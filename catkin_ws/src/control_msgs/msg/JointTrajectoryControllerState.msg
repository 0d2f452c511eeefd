# A joint trajectory controller's state (ros_control's <controller>/state); wire-compatible with
# control_msgs/JointTrajectoryControllerState (1.5).
Header header
string[] joint_names
trajectory_msgs/JointTrajectoryPoint desired
trajectory_msgs/JointTrajectoryPoint actual
trajectory_msgs/JointTrajectoryPoint error  # desired - actual
