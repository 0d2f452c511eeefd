<?xml version="1.0"?>
<!-- The ROVI workcell: bullet_sim (physics, controllers, sensors, /clock), the robot description and
     robot_state_publisher, optionally RViz.
       roslaunch rovi_system workcell.launch                       (real time, headless)
       roslaunch rovi_system workcell.launch gui:=true rviz:=true  (pybullet window and RViz)
       roslaunch rovi_system workcell.launch real_time_factor:=0   (as fast as possible, for experiments)
       roslaunch rovi_system workcell.launch cell:=real            (a real cell's names, config/real_cell.yaml)
     Every node uses sim time from bullet_sim's /clock. The model services are gazebo_msgs ones under
     $(arg gazebo_namespace) (/gazebo/get_model_state, ...), the sim-only extras under /bullet_sim.
     cell:=real serves the names of ur_robot_driver (scaled_pos_joint_traj_controller, UR joint names), the WSG50
     driver and an openni/freenect Kinect instead of the simulator's own: the defaults of arm_joint_names,
     controllers_override and the sensor topics follow cell; each can still be set on its own. -->
<launch>
  <arg name="gui" default="false" doc="open the pybullet GUI window"/>
  <arg name="rviz" default="false" doc="start RViz with config/workcell.rviz"/>
  <arg name="real_time_factor" default="1.0" doc="sim seconds per wall second, as Gazebo's; 0 = as fast as possible"/>
  <arg name="sim_nice" default="0" doc="the simulator's nice value: at real_time_factor 0 it takes every free cycle, and 10 gives the other nodes the CPU first (its time then runs slower, never differently)"/>
  <arg name="world" default="" doc="SDF world file; empty = models/worlds/workcell.world"/>
  <arg name="objects" default="true" doc="spawn mug, milk, bottle and coffecan on the pick pad"/>
  <arg name="obstacles" default="true" doc="load the world's obstacles (coffecan1, mug1, crate1)"/>
  <arg name="seed" default="0" doc="the simulator's random seed"/>
  <arg name="paused" default="false" doc="start with physics paused (unpause with gazebo_namespace/unpause_physics)"/>
  <arg name="sensors" default="true" doc="simulate the cameras, Kinect and stereo pair (rendered while subscribed)"/>
  <arg name="max_steps_per_call" default="100000" doc="the most physics steps one ~step request may run (1 ms each); larger requests are refused, so no call can hold the physics thread for long"/>
  <arg name="tf_rate_hz" default="30.0" doc="robot_state_publisher's /tf rate of the moving links, in sim time"/>
  <arg name="gazebo_namespace" default="/gazebo"
       doc="namespace of the gazebo_msgs model services and model_states, as gazebo_ros serves them"/>
  <arg name="cell" default="sim"
       doc="whose names the simulator serves: sim (its own, config/sim_cell.yaml) or real (config/real_cell.yaml)"/>
  <arg name="real_names" value="$(eval {'sim': False, 'real': True}[arg('cell')])"
       doc="internal: true for cell:=real; any other cell than sim or real stops the launch here, naming it"/>
  <arg name="arm_joint_names"
       default="$(eval 'shoulder_pan_joint shoulder_lift_joint elbow_joint wrist_1_joint wrist_2_joint wrist_3_joint' if arg('real_names') else 'joint1 joint2 joint3 joint4 joint5 joint6')"
       doc="the robot_description's six arm joints base to flange, space separated (default by cell; the controllers must name the same)"/>
  <arg name="controllers_override"
       default="$(eval find('bullet_sim') + '/config/controllers_real_names.yaml' if arg('real_names') else '')"
       doc="a controllers YAML loaded over bullet_sim/config/controllers.yaml into ~controllers (names, namespaces); empty = none (default by cell)"/>
  <arg name="cloud_topic" default="$(eval '/camera/depth_registered/points' if arg('real_names') else '/kinect/depth/points')"
       doc="the Kinect cloud's topic (remap of kinect/depth/points; default by cell)"/>
  <arg name="image_topic" default="$(eval '/top_camera/image_raw' if arg('real_names') else '/camera/image_raw')"
       doc="the top camera's image topic (remap of camera/image_raw; default by cell)"/>
  <arg name="camera_info_topic" default="$(eval '/top_camera/camera_info' if arg('real_names') else '/camera/camera_info')"
       doc="the top camera's camera_info topic (remap of camera/camera_info; default by cell)"/>
  <arg name="camera_rate_hz" default="" doc="the top camera's rate [Hz, sim time]; empty = the simulator's default (30)"/>

  <param name="/use_sim_time" value="true"/>
  <include file="$(find ur5_description)/launch/description.launch">
    <arg name="arm_joint_names" value="$(arg arm_joint_names)"/>
  </include>
  <include file="$(find wsg50)/launch/wsg50.launch"/>

  <node name="bullet_sim" pkg="bullet_sim" type="bullet_sim_node" output="screen" required="true"
        launch-prefix="nice -n $(arg sim_nice)">
    <rosparam command="load" file="$(find bullet_sim)/config/physics.yaml" ns="physics"/>
    <rosparam command="load" file="$(find bullet_sim)/config/controllers.yaml" ns="controllers"/>
    <!-- merged key by key over controllers.yaml -->
    <rosparam if="$(eval arg('controllers_override') != '')" command="load" file="$(arg controllers_override)"
              ns="controllers"/>
    <!-- the sensor topics under other names; the defaults are not remapped (the node publishes them relative to its
         namespace) -->
    <remap if="$(eval arg('cloud_topic') != '/kinect/depth/points')" from="kinect/depth/points" to="$(arg cloud_topic)"/>
    <remap if="$(eval arg('image_topic') != '/camera/image_raw')" from="camera/image_raw" to="$(arg image_topic)"/>
    <remap if="$(eval arg('camera_info_topic') != '/camera/camera_info')" from="camera/camera_info"
           to="$(arg camera_info_topic)"/>
    <param name="gui" value="$(arg gui)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="world" value="$(arg world)"/>
    <param name="objects" value="$(arg objects)"/>
    <param name="obstacles" value="$(arg obstacles)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="paused" value="$(arg paused)"/>
    <param name="sensors_enabled" value="$(arg sensors)"/>
    <param name="gazebo_namespace" value="$(arg gazebo_namespace)"/>
    <param name="max_steps_per_call" value="$(arg max_steps_per_call)"/>
    <param if="$(eval arg('camera_rate_hz') != '')" name="sensors/camera/rate_hz" value="$(arg camera_rate_hz)" type="double"/>
  </node>

  <!-- The moving links' /tf is for viewers (RViz): 30 Hz of sim time. Each of its publications also asks the master
       for tf_prefix (searchParam + getParam), so at a high real-time factor a higher rate loads the master. -->
  <node name="robot_state_publisher" pkg="robot_state_publisher" type="robot_state_publisher">
    <param name="publish_frequency" value="$(arg tf_rate_hz)"/>
  </node>

  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" args="-d $(find rovi_system)/config/workcell.rviz"/>
</launch>
