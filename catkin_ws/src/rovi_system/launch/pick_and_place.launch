<?xml version="1.0"?>
<!-- The ROVI pick and place as a ROS graph, one process per node:
       bullet_sim (physics, controllers, sensors, /clock) + robot_state_publisher   (workcell.launch)
       pose_estimation (rovi_vision)   ~estimate_pose
       planner (ur5_planner)           ~plan, ~set_planning_scene
       pick_and_place (the orchestrator: RosWorkcell over actions, topics, tf and /gazebo services)
     roslaunch rovi_system pick_and_place.launch [trials:=3] [real_time_factor:=0] [record:=true] [rviz:=true]
     A real cell: the same graph with profile:=$(find rovi_system)/config/real_cell.yaml and no simulator. -->
<launch>
  <arg name="scenario" default="$(find rovi_system)/scenarios/pick_location_1.yaml" doc="scenario YAML (object, pick and place poses, obstacles, noise)"/>
  <arg name="trials" default="1" doc="trials to run; the orchestrator exits when they are done"/>
  <arg name="seed" default="0" doc="campaign seed (trial scenes, sensor noise, RANSAC)"/>
  <arg name="out" default="" doc="results folder for trials.csv; empty = none"/>
  <arg name="estimator" default="ransac" doc="ransac (Kinect cloud) or linemod (top camera)"/>
  <arg name="gt_pose" default="false" doc="DIAGNOSIS ONLY: the true object pose instead of vision (labelled)"/>
  <arg name="in_process" default="false" doc="the orchestrator calls the estimator and the planner as libraries instead of their nodes"/>
  <arg name="real_time_factor" default="1.0" doc="sim seconds per wall second; 0 = as fast as possible (campaigns)"/>
  <arg name="gui" default="false" doc="pybullet GUI window (needs a display)"/>
  <arg name="rviz" default="false" doc="RViz with the workcell view"/>
  <arg name="simulator" default="true" doc="start the simulator (false: a real cell or a graph that is already running)"/>
  <arg name="orchestrator" default="true" doc="start the orchestrator (false: the campaign command drives the graph)"/>
  <arg name="profile" default="$(find rovi_system)/config/sim_cell.yaml" doc="the cell's topic, action, service and joint names"/>
  <arg name="pipeline_config" default="$(find rovi_system)/config/pick_and_place.yaml" doc="pipeline YAML, also loaded into the estimator and planner nodes"/>
  <arg name="record" default="false" doc="rosbag record of the graph's own topics to the bag argument"/>
  <arg name="bag" default="$(env PWD)/pick_and_place.bag" doc="bag path for record:=true"/>

  <param name="/use_sim_time" value="true"/>

  <include if="$(arg simulator)" file="$(find rovi_system)/launch/workcell.launch">
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="objects" value="false"/>     <!-- each trial's scene spawns its own object and obstacles -->
    <arg name="obstacles" value="false"/>
    <arg name="gui" value="$(arg gui)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="seed" value="$(arg seed)"/>
  </include>

  <node name="pose_estimation" pkg="rovi_vision" type="pose_estimation_node" output="screen">
    <rosparam command="load" file="$(find rovi_vision)/config/pose_estimation.yaml"/>
    <rosparam command="load" file="$(arg pipeline_config)"/>
  </node>

  <node name="planner" pkg="ur5_planner" type="planner_node" output="screen">
    <rosparam command="load" file="$(find ur5_planner)/config/planner.yaml"/>
    <rosparam command="load" file="$(arg pipeline_config)"/>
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

  <!-- The graph's own topics: clock, robot state, tf, the clouds vision used, the pipeline's outputs and the contacts.
       (Not the raw sensor streams: subscribing to them would make the simulator render them all the time.) -->
  <node if="$(arg record)" name="record" pkg="rosbag" type="record" output="screen"
        args="-O $(arg bag) /clock /joint_states /tf /tf_static
              /pose_estimation/estimation_cloud /pose_estimation/estimate
              /pick_and_place/phase_events /pick_and_place/pose_estimate /pick_and_place/estimation_cloud
              /pick_and_place/ground_truth /bullet_sim/contacts"/>
</launch>
