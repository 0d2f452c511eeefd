<?xml version="1.0"?>
<package format="2">
  <name>wsg_50_common</name>
  <version>0.0.0</version>
  <description>A wire-compatible subset of the WSG50 ROS driver's wsg_50_common (github.com/nalt/wsg50-ros-pkg):
    Move.srv (move, grasp, release) and Status.msg, with the driver's field text so that the md5sums are
    equal and a client of the real driver works unchanged against the simulator.</description>
  <maintainer email="rovi-dev@users.noreply.github.com">ROVI developers</maintainer>
  <license>BSD-3-Clause</license>
  <url type="website">https://github.com/nalt/wsg50-ros-pkg</url>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
