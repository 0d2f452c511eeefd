<?xml version="1.0"?>
<package format="2">
  <name>rovi_msgs</name>
  <version>0.1.0</version>
  <description>ROVI's own messages and services: pipeline events and pose estimates, the planner's and the pose
    estimator's services, the planning scene, and the simulator's sim-only extras (step, capture, sensor noise).
    The standard interfaces are the wire-compatible control_msgs, gazebo_msgs and wsg_50_common.</description>
  <maintainer email="rovi-dev@users.noreply.github.com">ROVI developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>trajectory_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
