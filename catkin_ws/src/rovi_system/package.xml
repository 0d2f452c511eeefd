<?xml version="1.0"?>
<package format="2">
  <name>rovi_system</name>
  <version>0.1.0</version>
  <description>ROVI integration: launch files, the pick-and-place pipeline, scenarios and the experiments that reproduce the original report.</description>
  <maintainer email="rovi-dev@users.noreply.github.com">ROVI developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rovi_msgs</exec_depend>
  <exec_depend>control_msgs</exec_depend>
  <exec_depend>gazebo_msgs</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <test_depend>rostest</test_depend>
  <exec_depend>ros_utils</exec_depend>
  <exec_depend>bullet_sim</exec_depend>
  <exec_depend>rovi_models</exec_depend>
  <exec_depend>rovi_planner</exec_depend>
  <exec_depend>ur5_planner</exec_depend>
  <exec_depend>rovi_vision</exec_depend>
  <exec_depend>ur5_dynamics</exec_depend>
  <exec_depend>ur5_description</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>wsg50</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>ur5_controllers</exec_depend>
</package>
