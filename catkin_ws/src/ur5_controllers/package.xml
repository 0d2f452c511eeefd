<?xml version="1.0"?>
<package format="2">
  <name>ur5_controllers</name>
  <version>0.1.0</version>
  <description>ros_control-style controllers for the UR5 (on rovi_control, run in bullet_sim): computed-torque joint position control with in-loop trajectory interpolation.</description>
  <maintainer email="rovi-dev@users.noreply.github.com">ROVI developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rovi_control</exec_depend>
  <exec_depend>ros_utils</exec_depend>
  <exec_depend>ur5_description</exec_depend>
  <exec_depend>ur5_dynamics</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <!-- ros_interface.py (loaded only by a ROS node) -->
  <exec_depend>rospy</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>control_msgs</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>actionlib_msgs</test_depend>
  <test_depend>controller_manager_msgs</test_depend>
  <test_depend>sensor_msgs</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
