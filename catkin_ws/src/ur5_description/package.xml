<?xml version="1.0"?>
<package format="2">
  <name>ur5_description</name>
  <version>0.1.0</version>
  <description>The UR5 arm as a xacro URDF (DH parameters of the ROVI report, workcell-spec limits and inertials,
    primitive collision shapes), with the WSG50 gripper attached by the xacro argument ee, a launch file that loads
    robot_description, and a Python helper ur5_description.urdf_xml().</description>
  <maintainer email="rovi-dev@users.noreply.github.com">ROVI developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>ros_utils</exec_depend>
  <exec_depend>wsg50</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
