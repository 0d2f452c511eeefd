<?xml version="1.0"?>
<!-- Load the UR5 (+ WSG50) robot_description (xacro from the ROVI venv must be on PATH: source scripts/env.sh);
     state_publisher:=true also runs robot_state_publisher (TF from /joint_states). -->
<launch>
  <arg name="ee" default="wsg50" doc="end effector at the flange: wsg50 or none"/>
  <arg name="x" default="0.40" doc="base (link0) x in world [m]"/>
  <arg name="y" default="0.55" doc="base (link0) y in world [m]"/>
  <arg name="z" default="0.74" doc="base (link0) z in world [m]"/>
  <arg name="yaw" default="0.0" doc="base rotation about world z [rad]"/>
  <arg name="arm_joint_names" default="joint1 joint2 joint3 joint4 joint5 joint6"
       doc="the six arm joints base to flange, space separated (ur_robot_driver's: shoulder_pan_joint shoulder_lift_joint elbow_joint wrist_1_joint wrist_2_joint wrist_3_joint)"/>
  <arg name="state_publisher" default="false" doc="also run robot_state_publisher"/>

  <param name="robot_description"
         command="xacro $(find ur5_description)/urdf/ur5.urdf.xacro ee:=$(arg ee) x:=$(arg x) y:=$(arg y) z:=$(arg z) yaw:=$(arg yaw) 'arm_joint_names:=$(arg arm_joint_names)'"/>

  <node if="$(arg state_publisher)" name="robot_state_publisher" pkg="robot_state_publisher"
        type="robot_state_publisher"/>
</launch>
