<?xml version="1.0"?>
<package format="2">
  <name>control_msgs</name>
  <version>1.5.2</version>
  <description>A wire-compatible subset of ROS 1 control_msgs 1.5 (Debian ships none): FollowJointTrajectory,
    GripperCommand, JointTolerance and JointTrajectoryControllerState, with the upstream field text so that the md5sums are equal and
    ros_control / ur_robot_driver clients work unchanged.</description>
  <maintainer email="rovi-dev@users.noreply.github.com">ROVI developers</maintainer>
  <license>BSD-3-Clause</license>
  <url type="website">https://github.com/ros-controls/control_msgs</url>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>actionlib_msgs</depend>
  <depend>std_msgs</depend>
  <depend>trajectory_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
