<?xml version="1.0"?>
<!-- Load the UR5 (+ WSG50) robot_description (xacro from the ROVI venv must be on PATH: source scripts/env.sh).
     Args: ee (wsg50|none), base pose x y z (m) and yaw (rad) of link0 in world; state_publisher:=true also runs
     robot_state_publisher (TF from /joint_states). -->
<launch>
  <arg name="ee" default="wsg50"/>
  <arg name="x" default="0.40"/>
  <arg name="y" default="0.55"/>
  <arg name="z" default="0.74"/>
  <arg name="yaw" default="0.0"/>
  <arg name="state_publisher" default="false"/>

  <param name="robot_description"
         command="xacro $(find ur5_description)/urdf/ur5.urdf.xacro ee:=$(arg ee) x:=$(arg x) y:=$(arg y) z:=$(arg z) yaw:=$(arg yaw)"/>

  <node if="$(arg state_publisher)" name="robot_state_publisher" pkg="robot_state_publisher"
        type="robot_state_publisher"/>
</launch>
