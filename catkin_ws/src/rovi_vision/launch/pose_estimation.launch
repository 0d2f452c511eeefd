<?xml version="1.0"?>
<!-- The pose-estimation service node: ~estimate_pose (rovi_msgs/EstimatePose), ~estimate (rovi_msgs/PoseEstimate).
       roslaunch rovi_vision pose_estimation.launch [ns:=...] -->
<launch>
  <arg name="ns" default="/"/>
  <group ns="$(arg ns)">
    <node name="pose_estimation" pkg="rovi_vision" type="pose_estimation_node" output="screen">
      <rosparam command="load" file="$(find rovi_vision)/config/pose_estimation.yaml"/>
    </node>
  </group>
</launch>
