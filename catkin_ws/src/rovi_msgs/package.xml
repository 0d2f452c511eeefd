<?xml version="1.0"?>
<package format="2">
  <name>rovi_msgs</name>
  <version>0.1.0</version>
  <description>ROVI's messages, services and actions: the simulator interface (modelled on gazebo_msgs),
    trajectory execution (the fields and error codes of control_msgs/FollowJointTrajectory) and pipeline events.</description>
  <maintainer email="rovi@example.com">ROVI developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>trajectory_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>actionlib_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
