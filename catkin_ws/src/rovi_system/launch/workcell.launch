<?xml version="1.0"?>
<!-- The ROVI workcell: bullet_sim (physics, controllers, sensors, /clock), the robot description and
     robot_state_publisher, optionally RViz.
       roslaunch rovi_system workcell.launch                       (real time, headless)
       roslaunch rovi_system workcell.launch gui:=true rviz:=true  (pybullet window and RViz)
       roslaunch rovi_system workcell.launch real_time_factor:=0   (as fast as possible, for experiments)
     Every node uses sim time from bullet_sim's /clock. The model services are gazebo_msgs ones under
     $(arg gazebo_namespace) (/gazebo/get_model_state, ...), the sim-only extras under /bullet_sim. -->
<launch>
  <arg name="gui" default="false" doc="open the pybullet GUI window"/>
  <arg name="rviz" default="false" doc="start RViz with config/workcell.rviz"/>
  <arg name="real_time_factor" default="1.0" doc="sim seconds per wall second, as Gazebo's; 0 = as fast as possible"/>
  <arg name="world" default="" doc="SDF world file; empty = models/worlds/workcell.world"/>
  <arg name="objects" default="true" doc="spawn mug, milk, bottle and coffecan on the pick pad"/>
  <arg name="obstacles" default="true" doc="load the world's obstacles (coffecan1, mug1, crate1)"/>
  <arg name="seed" default="0" doc="the simulator's random seed"/>
  <arg name="paused" default="false" doc="start with physics paused (unpause with gazebo_namespace/unpause_physics)"/>
  <arg name="sensors" default="true" doc="simulate the cameras, Kinect and stereo pair (rendered while subscribed)"/>
  <arg name="tf_rate_hz" default="30.0" doc="robot_state_publisher's /tf rate of the moving links, in sim time"/>
  <arg name="gazebo_namespace" default="/gazebo"
       doc="namespace of the gazebo_msgs model services and model_states, as gazebo_ros serves them"/>

  <param name="/use_sim_time" value="true"/>
  <include file="$(find ur5_description)/launch/description.launch"/>
  <include file="$(find wsg50)/launch/wsg50.launch"/>

  <node name="bullet_sim" pkg="bullet_sim" type="bullet_sim_node" output="screen" required="true">
    <rosparam command="load" file="$(find bullet_sim)/config/physics.yaml" ns="physics"/>
    <rosparam command="load" file="$(find bullet_sim)/config/controllers.yaml" ns="controllers"/>
    <param name="gui" value="$(arg gui)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="world" value="$(arg world)"/>
    <param name="objects" value="$(arg objects)"/>
    <param name="obstacles" value="$(arg obstacles)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="paused" value="$(arg paused)"/>
    <param name="sensors_enabled" value="$(arg sensors)"/>
    <param name="gazebo_namespace" value="$(arg gazebo_namespace)"/>
  </node>

  <!-- The moving links' /tf is for viewers (RViz): 30 Hz of sim time. Each of its publications also asks the master
       for tf_prefix (searchParam + getParam), so at a high real-time factor a higher rate loads the master. -->
  <node name="robot_state_publisher" pkg="robot_state_publisher" type="robot_state_publisher">
    <param name="publish_frequency" value="$(arg tf_rate_hz)"/>
  </node>

  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" args="-d $(find rovi_system)/config/workcell.rviz"/>
</launch>
