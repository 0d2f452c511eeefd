<?xml version="1.0"?>
<package format="2">
  <name>wsg50</name>
  <version>0.1.0</version>
  <description>The Schunk WSG50 parallel gripper: xacro macro (base, two prismatic jaws with sliders, fingers and
    tip pads, tcp frame), its configuration (ee_T_tcp, controller joint names) and the Python gripper controller.</description>
  <maintainer email="rovi-dev@users.noreply.github.com">ROVI developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rovi_control</exec_depend>
  <exec_depend>ros_utils</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- ros_interface.py (loaded only by a ROS node) -->
  <exec_depend>rospy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>control_msgs</exec_depend>
  <exec_depend>wsg_50_common</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>actionlib_msgs</test_depend>
  <test_depend>controller_manager_msgs</test_depend>
  <test_depend>sensor_msgs</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
