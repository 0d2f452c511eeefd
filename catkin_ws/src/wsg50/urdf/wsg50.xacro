<?xml version="1.0"?>
<!-- Schunk WSG50 parallel gripper (workcell-spec 3.4), attached to a flange frame whose approach axis is +y.

     wsg50_base is the flange turned by pi about z (spec mount rpy 0 0 pi), so the fingers point along -y of
     wsg50_base (+y of the flange). Each side is slider -> finger -> tip; the prismatic joints joint_r and
     joint_l (0..0.05 m, q > 0 opens) move the sliders along their x axes, which point away from the centre
     (joint_l is turned by pi about y). Jaw gap between the pads = 0.002 + q_r + q_l.
     The tip pads are the grasp contact geometry: 11.3 x 53 x 19.4 mm boxes spanning 0.1174..0.1704 m along
     the approach axis. The tcp is the flange translated by ee_T_tcp = (0, 0.1507, 0), between the pads.
     Masses per side: slider 0.3, finger 0.1, tip 0.05 kg; base 1.0 kg (spec). Inertias are those of
     solid boxes of the collision shapes. -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">

  <xacro:property name="wsg50_ee_T_tcp_y" value="0.1507"/>
  <xacro:property name="wsg50_stroke" value="0.050"/>
  <xacro:property name="wsg50_min_gap" value="0.002"/>
  <!-- joint origins in wsg50_base -->
  <xacro:property name="wsg50_joint_x" value="0.005"/>
  <xacro:property name="wsg50_joint_y" value="-0.0719"/>

  <!-- boxes: size (x y z) and centre in the part's own link frame -->
  <xacro:property name="wsg50_base_size" value="0.166 0.0725 0.050"/>
  <xacro:property name="wsg50_base_xyz" value="-0.010 -0.03625 0"/>
  <xacro:property name="wsg50_slider_size" value="0.018 0.037 0.030"/>
  <xacro:property name="wsg50_slider_xyz" value="0.0173 -0.0185 0"/>
  <xacro:property name="wsg50_finger_size" value="0.020 0.073 0.030"/>
  <!-- finger frame (box centre) in the slider frame -->
  <xacro:property name="wsg50_finger_xyz" value="0.0173 -0.062 0"/>
  <xacro:property name="wsg50_tip_size" value="0.0113 0.053 0.0194"/>
  <!-- tip frame (pad centre) in the finger frame: pad inner face at 0.001 m from the centre line when q = 0 -->
  <xacro:property name="wsg50_tip_xyz" value="-0.01565 -0.010 0"/>

  <material name="wsg50_grey"><color rgba="0.55 0.55 0.58 1"/></material>
  <material name="wsg50_dark"><color rgba="0.20 0.20 0.22 1"/></material>
  <material name="wsg50_pad"><color rgba="0.85 0.45 0.10 1"/></material>

  <!-- a box part with a solid-box inertia about its centre -->
  <xacro:macro name="wsg50_box_link" params="name size xyz mass material">
    <xacro:property name="sx" value="${float(size.split()[0])}"/>
    <xacro:property name="sy" value="${float(size.split()[1])}"/>
    <xacro:property name="sz" value="${float(size.split()[2])}"/>
    <link name="${name}">
      <visual>
        <origin xyz="${xyz}" rpy="0 0 0"/>
        <geometry><box size="${size}"/></geometry>
        <material name="${material}"/>
      </visual>
      <collision>
        <origin xyz="${xyz}" rpy="0 0 0"/>
        <geometry><box size="${size}"/></geometry>
      </collision>
      <inertial>
        <origin xyz="${xyz}" rpy="0 0 0"/>
        <mass value="${mass}"/>
        <inertia ixx="${mass / 12.0 * (sy**2 + sz**2)}" ixy="0" ixz="0"
                 iyy="${mass / 12.0 * (sx**2 + sz**2)}" iyz="0"
                 izz="${mass / 12.0 * (sx**2 + sy**2)}"/>
      </inertial>
    </link>
  </xacro:macro>

  <!-- one jaw: prismatic slider, finger and tip pad; side is r or l -->
  <xacro:macro name="wsg50_jaw" params="side joint_xyz joint_rpy">
    <joint name="joint_${side}" type="prismatic">
      <parent link="wsg50_base"/>
      <child link="wsg50_slider_${side}"/>
      <origin xyz="${joint_xyz}" rpy="${joint_rpy}"/>
      <axis xyz="1 0 0"/>
      <limit lower="0.0" upper="${wsg50_stroke}" effort="150.0" velocity="${pi}"/>
      <dynamics damping="0.4" friction="0.0"/>
    </joint>
    <xacro:wsg50_box_link name="wsg50_slider_${side}" size="${wsg50_slider_size}" xyz="${wsg50_slider_xyz}"
                          mass="0.3" material="wsg50_dark"/>
    <joint name="wsg50_finger_${side}_joint" type="fixed">
      <parent link="wsg50_slider_${side}"/>
      <child link="wsg50_finger_${side}"/>
      <origin xyz="${wsg50_finger_xyz}" rpy="0 0 0"/>
    </joint>
    <xacro:wsg50_box_link name="wsg50_finger_${side}" size="${wsg50_finger_size}" xyz="0 0 0"
                          mass="0.1" material="wsg50_grey"/>
    <joint name="wsg50_tip_${side}_joint" type="fixed">
      <parent link="wsg50_finger_${side}"/>
      <child link="wsg50_tip_${side}"/>
      <origin xyz="${wsg50_tip_xyz}" rpy="0 0 0"/>
    </joint>
    <xacro:wsg50_box_link name="wsg50_tip_${side}" size="${wsg50_tip_size}" xyz="0 0 0"
                          mass="0.05" material="wsg50_pad"/>
  </xacro:macro>

  <!-- the gripper at `parent` (a flange frame with approach axis +y), plus the tcp frame -->
  <xacro:macro name="wsg50" params="parent">
    <joint name="wsg50_mount" type="fixed">
      <parent link="${parent}"/>
      <child link="wsg50_base"/>
      <origin xyz="0 0 0" rpy="0 0 ${pi}"/>
    </joint>
    <xacro:wsg50_box_link name="wsg50_base" size="${wsg50_base_size}" xyz="${wsg50_base_xyz}"
                          mass="1.0" material="wsg50_grey"/>
    <xacro:wsg50_jaw side="r" joint_xyz="${wsg50_joint_x} ${wsg50_joint_y} 0" joint_rpy="0 0 0"/>
    <xacro:wsg50_jaw side="l" joint_xyz="${-wsg50_joint_x} ${wsg50_joint_y} 0" joint_rpy="0 ${pi} 0"/>

    <joint name="joint_tcp" type="fixed">
      <parent link="${parent}"/>
      <child link="tcp"/>
      <origin xyz="0 ${wsg50_ee_T_tcp_y} 0" rpy="0 0 0"/>
    </joint>
    <!-- zero inertial: without one pybullet gives the link 1 kg -->
    <link name="tcp">
      <inertial>
        <mass value="0"/>
        <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
      </inertial>
    </link>
  </xacro:macro>
</robot>
