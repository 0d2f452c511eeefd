<?xml version="1.0"?>
<!-- The ROVI robot: a UR5 on a fixed base in `world`, optionally with the WSG50 gripper at the flange.

     xacro args:
       ee       wsg50 | none   end effector at the flange `ee` (default wsg50)
       x y z    m              base (link0) position in world (default 0.40 0.55 0.74, on the table)
       yaw      rad            base rotation about world z (default 0)
       arm_joint_names         the six arm joints base to flange, space separated (default joint1 .. joint6,
                               config/robot.yaml; a real cell with ur_robot_driver: shoulder_pan_joint .. wrist_3_joint)
     Frames: world, link0 (base), link1..link6, ee (flange, approach +y), tcp (the link names do not change).
     With ee:=none the tcp coincides with ee. -->
<robot name="ur5" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="ee" default="wsg50"/>
  <xacro:arg name="x" default="0.40"/>
  <xacro:arg name="y" default="0.55"/>
  <xacro:arg name="z" default="0.74"/>
  <xacro:arg name="yaw" default="0.0"/>
  <xacro:arg name="arm_joint_names" default="joint1 joint2 joint3 joint4 joint5 joint6"/>
  <xacro:property name="ee" value="$(arg ee)"/>

  <xacro:include filename="ur5.xacro"/>

  <link name="world"/>
  <xacro:ur5_arm parent="world" joint_names="$(arg arm_joint_names)">
    <origin xyz="$(arg x) $(arg y) $(arg z)" rpy="0 0 $(arg yaw)"/>
  </xacro:ur5_arm>

  <xacro:if value="${ee == 'wsg50'}">
    <!-- the wsg50 package sits beside ur5_description (source and install trees alike); PyPI xacro has no $(find) without ament -->
    <xacro:include filename="../../wsg50/urdf/wsg50.xacro"/>
    <xacro:wsg50 parent="ee"/>
  </xacro:if>
  <xacro:if value="${ee == 'none'}">
    <joint name="joint_tcp" type="fixed">
      <parent link="ee"/>
      <child link="tcp"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
    </joint>
    <xacro:massless_link name="tcp"/>
  </xacro:if>
  <xacro:unless value="${ee in ('wsg50', 'none')}">
    <xacro:property name="ee_error" value="${xacro.fatal('ur5.urdf.xacro: unknown ee ' + ee + ', expected wsg50 or none')}"/>
    <link name="${ee_error}"/>
  </xacro:unless>
</robot>
