<?xml version="1.0"?>
<!-- The ROVI pick and place as a ROS graph, one process per node:
       bullet_sim (physics, controllers, sensors, /clock) + robot_state_publisher   (workcell.launch)
       pose_estimation (rovi_vision)   ~estimate_pose
       planner (ur5_planner)           ~plan, ~set_planning_scene
       pick_and_place (the orchestrator: RosWorkcell over actions, topics, tf and /gazebo services)
       workcell_markers (markers:=true, default with rviz:=true)   ~world, ~trial (RViz MarkerArrays)
       record (record:=true)           rosbag record, LZ4, of what replay needs
     roslaunch rovi_system pick_and_place.launch [trials:=3] [real_time_factor:=0] [record:=true] [rviz:=true]
     cell:=real: every node on a real cell's names (config/real_cell.yaml: ur_robot_driver's controller and UR joint
     names, the WSG50 driver, an openni/freenect Kinect), the simulator serving them; a real cell itself:
     cell:=real simulator:=false (its drivers' launch files provide robot_description and robot_state_publisher). -->
<launch>
  <arg name="scenario" default="$(find rovi_system)/scenarios/pick_location_1.yaml" doc="scenario YAML (object, pick and place poses, obstacles, noise)"/>
  <arg name="trials" default="1" doc="trials to run; the orchestrator exits when they are done"/>
  <arg name="seed" default="0" doc="campaign seed (trial scenes, sensor noise, RANSAC)"/>
  <arg name="out" default="" doc="results folder for trials.csv; empty = none"/>
  <arg name="estimator" default="ransac" doc="ransac (Kinect cloud) or linemod (top camera)"/>
  <arg name="gt_pose" default="false" doc="DIAGNOSIS ONLY: the true object pose instead of vision (labelled)"/>
  <arg name="in_process" default="false" doc="the orchestrator calls the estimator and the planner as libraries instead of their nodes"/>
  <arg name="real_time_factor" default="1.0" doc="sim seconds per wall second; 0 = as fast as possible (campaigns)"/>
  <arg name="sim_nice" default="0" doc="the simulator's nice value (10: at real_time_factor 0 the other nodes get the CPU first)"/>
  <arg name="gui" default="false" doc="pybullet GUI window (needs a display)"/>
  <arg name="rviz" default="false" doc="RViz with the workcell view"/>
  <arg name="simulator" default="true" doc="start the simulator (false: a real cell or a graph that is already running)"/>
  <arg name="orchestrator" default="true" doc="start the orchestrator (false: the campaign command drives the graph)"/>
  <arg name="cell" default="sim" doc="the cell's names: sim (the simulator's own) or real (config/real_cell.yaml); sets the defaults below"/>
  <arg name="real_names" value="$(eval {'sim': False, 'real': True}[arg('cell')])"
       doc="internal: true for cell:=real; any other cell than sim or real stops the launch here, naming it"/>
  <arg name="profile" default="$(find rovi_system)/config/$(arg cell)_cell.yaml" doc="the orchestrator's topic, action, service and joint names (default by cell)"/>
  <arg name="arm_joint_names"
       default="$(eval 'shoulder_pan_joint shoulder_lift_joint elbow_joint wrist_1_joint wrist_2_joint wrist_3_joint' if arg('real_names') else 'joint1 joint2 joint3 joint4 joint5 joint6')"
       doc="the six arm joints base to flange, space separated: the robot_description's and the planner's ~joint_names (default by cell)"/>
  <arg name="controllers_override"
       default="$(eval find('bullet_sim') + '/config/controllers_real_names.yaml' if arg('real_names') else '')"
       doc="the simulator's controllers YAML over bullet_sim/config/controllers.yaml; empty = none (default by cell)"/>
  <arg name="cloud_topic" default="$(eval '/camera/depth_registered/points' if arg('real_names') else '/kinect/depth/points')"
       doc="the Kinect cloud: the simulator's and the estimator's (default by cell)"/>
  <arg name="image_topic" default="$(eval '/top_camera/image_raw' if arg('real_names') else '/camera/image_raw')"
       doc="the top camera's image: the simulator's and the estimator's (default by cell)"/>
  <arg name="camera_info_topic" default="$(eval '/top_camera/camera_info' if arg('real_names') else '/camera/camera_info')"
       doc="the top camera's camera_info, the simulator's (default by cell)"/>
  <arg name="pipeline_config" default="$(find rovi_system)/config/pick_and_place.yaml" doc="pipeline YAML, also loaded into the estimator and planner nodes"/>
  <arg name="record" default="false"
       doc="rosbag record (LZ4) of what replay needs to the bag argument: each estimate's cloud, the estimates, the ground truth, the phase events, and the top camera at record_image_rate_hz"/>
  <arg name="bag" default="$(env PWD)/pick_and_place.bag" doc="bag path for record:=true"/>
  <arg name="record_image_rate_hz" default="0.5"
       doc="record:=true: the top camera's rate [Hz, sim time], the simulator's own (it renders no more than that); 0 = no images in the bag"/>
  <arg name="markers" default="$(arg rviz)" doc="the workcell_markers node (RViz markers of the world and the trial on /workcell_markers/world and /workcell_markers/trial)"/>

  <param name="/use_sim_time" value="true"/>

  <include if="$(arg simulator)" file="$(find rovi_system)/launch/workcell.launch">
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="sim_nice" value="$(arg sim_nice)"/>
    <arg name="objects" value="false"/>     <!-- each trial's scene spawns its own object and obstacles -->
    <arg name="obstacles" value="false"/>
    <arg name="gui" value="$(arg gui)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="cell" value="$(arg cell)"/>
    <arg name="arm_joint_names" value="$(arg arm_joint_names)"/>
    <arg name="controllers_override" value="$(arg controllers_override)"/>
    <arg name="cloud_topic" value="$(arg cloud_topic)"/>
    <arg name="image_topic" value="$(arg image_topic)"/>
    <arg name="camera_info_topic" value="$(arg camera_info_topic)"/>
    <arg name="camera_rate_hz" value="$(eval arg('record_image_rate_hz') if arg('record') and float(arg('record_image_rate_hz')) > 0 else '')"/>
  </include>

  <node name="pose_estimation" pkg="rovi_vision" type="pose_estimation_node" output="screen">
    <rosparam command="load" file="$(find rovi_vision)/config/pose_estimation.yaml"/>
    <rosparam command="load" file="$(arg pipeline_config)"/>
    <param name="cloud_topic" value="$(arg cloud_topic)"/>
    <param name="image_topic" value="$(arg image_topic)"/>
  </node>

  <node name="planner" pkg="ur5_planner" type="planner_node" output="screen">
    <rosparam command="load" file="$(find ur5_planner)/config/planner.yaml"/>
    <rosparam command="load" file="$(arg pipeline_config)"/>
    <rosparam param="joint_names" subst_value="true">$(eval arg('arm_joint_names').split())</rosparam>
  </node>

  <node if="$(arg orchestrator)" name="pick_and_place" pkg="rovi_system" type="pick_and_place_node" output="screen"
        required="true">
    <param name="scenario" value="$(arg scenario)"/>
    <param name="trials" value="$(arg trials)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="out" value="$(arg out)"/>
    <param name="estimator" value="$(arg estimator)"/>
    <param name="gt_pose" value="$(arg gt_pose)"/>
    <param name="in_process" value="$(arg in_process)"/>
    <param name="profile" value="$(arg profile)"/>
    <param name="pipeline_config" value="$(arg pipeline_config)"/>
  </node>

  <node if="$(arg markers)" name="workcell_markers" pkg="rovi_system" type="workcell_markers_node" output="screen">
    <rosparam command="load" file="$(find rovi_system)/config/markers.yaml" ns="markers"/>
    <param name="scenario" value="$(arg scenario)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="profile" value="$(arg profile)"/>
    <param name="pipeline_config" value="$(arg pipeline_config)"/>
  </node>

  <!-- What replay needs: the cloud each estimate used (the estimator node's, or the orchestrator's when it runs vision
       in process), the estimates and the ground truth; the phase events and /tf_static to place them; the top camera
       at the simulator's reduced rate (record_image_rate_hz). LZ4 chunks. Not /clock, /tf, /joint_states or the
       Kinect stream: replay needs none of them, and subscribing to a sensor makes the simulator render it. -->
  <arg name="image_topics" value="$(eval arg('image_topic') + ' ' + arg('camera_info_topic') if float(arg('record_image_rate_hz')) > 0 else '')"
       doc="internal: the top camera's topics in the bag (none for record_image_rate_hz 0)"/>
  <node if="$(arg record)" name="record" pkg="rosbag" type="record" output="screen"
        args="--lz4 -O $(arg bag) /tf_static
              /pose_estimation/estimation_cloud /pick_and_place/estimation_cloud
              /pick_and_place/pose_estimate /pick_and_place/ground_truth /pick_and_place/phase_events
              $(arg image_topics)"/>
</launch>
