<?xml version="1.0"?>
<!-- The pick-and-place demo on ROS: one trial of the whole graph (pick_and_place.launch), in real time by default.
     roslaunch rovi_system demo_pick_and_place.launch [gui:=true] [rviz:=true] [record:=true] [real_time_factor:=0]
     Without ROS: rosrun rovi_system demo_pick_and_place (in process); with ROS from the command line:
     rosrun rovi_system demo_pick_and_place with the option backend ros -->
<launch>
  <arg name="scenario" default="$(find rovi_system)/scenarios/pick_location_1.yaml" doc="scenario YAML"/>
  <arg name="out" default="$(env PWD)/demo_results" doc="results folder (trials.csv, the bag)"/>
  <arg name="estimator" default="ransac" doc="ransac (Kinect cloud) or linemod (top camera)"/>
  <arg name="real_time_factor" default="1.0" doc="sim seconds per wall second; 0 = as fast as possible"/>
  <arg name="gui" default="false" doc="pybullet GUI window (needs a display)"/>
  <arg name="rviz" default="false" doc="RViz with the workcell view"/>
  <arg name="record" default="false" doc="rosbag record of the graph's topics to out/pick_and_place.bag"/>

  <include file="$(find rovi_system)/launch/pick_and_place.launch">
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="trials" value="1"/>
    <arg name="out" value="$(arg out)"/>
    <arg name="estimator" value="$(arg estimator)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="gui" value="$(arg gui)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="record" value="$(arg record)"/>
    <arg name="bag" value="$(arg out)/pick_and_place.bag"/>
  </include>
</launch>
