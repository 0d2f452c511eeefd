<?xml version="1.0"?>
<package format="2">
  <name>rovi_control</name>
  <version>0.1.0</version>
  <description>The controller layer shared by the simulator and the controllers (ros_control style): the Controller base class with its guarded lifecycle, hardware handles and the abstract hardware interface, the controller manager (type-key loading) and the generic JointStateController.</description>
  <maintainer email="rovi-dev@users.noreply.github.com">ROVI developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>ros_utils</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <!-- ros_interface.py (loaded only by a ROS node) -->
  <exec_depend>rospy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <!-- ros_controller_manager.py (the controller_manager services) -->
  <exec_depend>controller_manager_msgs</exec_depend>
  <!-- ros_loop.py (a fake-hardware node loop for the controllers' rostests) -->
  <exec_depend>rosgraph_msgs</exec_depend>
  <test_depend>python3-pytest</test_depend>
</package>
