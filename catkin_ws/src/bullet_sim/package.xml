<?xml version="1.0"?>
<package format="2">
  <name>bullet_sim</name>
  <version>0.1.0</version>
  <description>The ROVI workcell simulator: a pybullet (Bullet) node that stands in for Gazebo, with ground-truth state, sensors and ros_control-style controllers in the physics loop.</description>
  <maintainer email="rovi-dev@users.noreply.github.com">ROVI developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>rovi_msgs</exec_depend>
  <exec_depend>gazebo_msgs</exec_depend>
  <exec_depend>rovi_models</exec_depend>
  <exec_depend>ur5_description</exec_depend>
  <exec_depend>ur5_dynamics</exec_depend>
  <exec_depend>ros_utils</exec_depend>
  <exec_depend>rovi_control</exec_depend>
  <!-- the controllers config/controllers.yaml loads by default -->
  <exec_depend>ur5_controllers</exec_depend>
  <exec_depend>wsg50</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-rospkg</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>ur5_planner</test_depend>
  <test_depend>trajectory_msgs</test_depend>
  <test_depend>control_msgs</test_depend>
  <test_depend>actionlib</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>stereo_image_proc</test_depend>
  <test_depend>image_geometry</test_depend>
  <test_depend>stereo_msgs</test_depend>
  <exec_depend>python3-opencv</exec_depend>
</package>
