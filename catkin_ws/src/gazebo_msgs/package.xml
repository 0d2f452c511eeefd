<?xml version="1.0"?>
<package format="2">
  <name>gazebo_msgs</name>
  <version>2.9.2</version>
  <description>A wire-compatible subset of ROS 1 gazebo_msgs (noetic; Debian ships none): the model, link and
    contact messages and the model services the simulator serves, with the upstream field text so that the
    md5sums are equal and Gazebo client scripts work unchanged.</description>
  <maintainer email="rovi-dev@users.noreply.github.com">ROVI developers</maintainer>
  <license>BSD-3-Clause</license>
  <url type="website">https://github.com/ros-simulation/gazebo_ros_pkgs</url>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>geometry_msgs</depend>
  <depend>std_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
