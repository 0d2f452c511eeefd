<?xml version="1.0"?>
<package format="2">
  <name>controller_manager_msgs</name>
  <version>0.20.0</version>
  <description>Wire-compatible ROS 1 controller_manager_msgs (ros_control noetic, 0.20): the controller_manager's
    services (list, list types, load, unload, switch, reload libraries) and messages, with the upstream field text so
    that the md5sums are equal and ros_control clients work unchanged.</description>
  <maintainer email="rovi-dev@users.noreply.github.com">ROVI developers</maintainer>
  <license>BSD-3-Clause</license>
  <url type="website">https://github.com/ros-controls/ros_control</url>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
  <test_depend>python3-pytest</test_depend>
</package>
