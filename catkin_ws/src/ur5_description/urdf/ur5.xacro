<?xml version="1.0"?>
<!-- UR5 arm macro: link0 (base) .. link6 and the flange frame ee.

     Kinematics: the joint origins of workcell-spec 3.1, which realise the DH table of the report (Table 2):
       link0_T_ee(q) = Rz(pi) * DH(q) * Rx(pi/2)   (the DH base is link0 turned by pi about z; the flange
       approach axis is +y of ee, the DH z6 axis).
     Limits, damping and inertials: workcell-spec 3.2.
     Geometry: primitive cylinders sized like a real UR5 (base 0.152 m, shoulder/elbow joints 0.12/0.10 m,
     wrist joints 0.09 m diameter; upper arm and forearm tubes 0.09 and 0.076 m). Visual = collision. -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">

  <!-- DH parameters (report Table 2), m -->
  <xacro:property name="ur5_d1" value="0.089159"/>
  <xacro:property name="ur5_a2" value="-0.42500"/>
  <xacro:property name="ur5_a3" value="-0.39225"/>
  <xacro:property name="ur5_d4" value="0.10915"/>
  <xacro:property name="ur5_d5" value="0.09465"/>
  <xacro:property name="ur5_d6" value="0.0823"/>
  <!-- lateral offsets of the URDF chain: shoulder 0.13585, elbow -0.1197, wrist 2 0.093 (sum = d4) -->
  <xacro:property name="ur5_shoulder_offset" value="0.13585"/>
  <xacro:property name="ur5_elbow_offset" value="-0.1197"/>
  <xacro:property name="ur5_wrist2_offset" value="${ur5_d4 - ur5_shoulder_offset - ur5_elbow_offset}"/>

  <!-- joint limits (workcell-spec 3.2): rad, N m, rad/s -->
  <xacro:property name="ur5_q_limit" value="${pi}"/>
  <xacro:property name="ur5_qd_limit" value="${pi}"/>
  <xacro:property name="ur5_tau_big" value="112.0"/>
  <xacro:property name="ur5_tau_small" value="28.0"/>
  <xacro:property name="ur5_damping_big" value="2.0"/>
  <xacro:property name="ur5_damping_small" value="0.3"/>

  <material name="ur5_grey"><color rgba="0.75 0.75 0.78 1"/></material>
  <material name="ur5_blue"><color rgba="0.20 0.45 0.70 1"/></material>
  <material name="ur5_dark"><color rgba="0.15 0.15 0.15 1"/></material>

  <!-- one primitive part: the same cylinder as visual and collision -->
  <xacro:macro name="ur5_cylinder" params="radius length xyz rpy material">
    <visual>
      <origin xyz="${xyz}" rpy="${rpy}"/>
      <geometry><cylinder radius="${radius}" length="${length}"/></geometry>
      <material name="${material}"/>
    </visual>
    <collision>
      <origin xyz="${xyz}" rpy="${rpy}"/>
      <geometry><cylinder radius="${radius}" length="${length}"/></geometry>
    </collision>
  </xacro:macro>

  <!-- cylinder axes in a link frame -->
  <xacro:property name="along_z" value="0 0 0"/>
  <xacro:property name="along_y" value="${pi/2} 0 0"/>

  <xacro:macro name="ur5_inertial" params="mass xyz ixx iyy izz">
    <inertial>
      <origin xyz="${xyz}" rpy="0 0 0"/>
      <mass value="${mass}"/>
      <inertia ixx="${ixx}" ixy="0" ixz="0" iyy="${iyy}" iyz="0" izz="${izz}"/>
    </inertial>
  </xacro:macro>

  <!-- frame-only links carry an explicit zero inertial: without one pybullet gives a link 1 kg -->
  <xacro:macro name="massless_link" params="name">
    <link name="${name}">
      <inertial>
        <mass value="0"/>
        <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
      </inertial>
    </link>
  </xacro:macro>

  <xacro:macro name="ur5_revolute" params="name parent child xyz rpy axis effort damping">
    <joint name="${name}" type="revolute">
      <parent link="${parent}"/>
      <child link="${child}"/>
      <origin xyz="${xyz}" rpy="${rpy}"/>
      <axis xyz="${axis}"/>
      <limit lower="${-ur5_q_limit}" upper="${ur5_q_limit}" effort="${effort}" velocity="${ur5_qd_limit}"/>
      <dynamics damping="${damping}" friction="0.0"/>
    </joint>
  </xacro:macro>

  <!-- joint_names: the six arm joints base to flange, e.g. "joint1 joint2 joint3 joint4 joint5 joint6" (ROVI) or
       ur_robot_driver's "shoulder_pan_joint shoulder_lift_joint elbow_joint wrist_1_joint wrist_2_joint wrist_3_joint" -->
  <xacro:macro name="ur5_arm" params="parent joint_names *origin">
    <xacro:property name="ur5_joints" value="${joint_names.split()}"/>
    <xacro:if value="${len(ur5_joints) != 6 or [ur5_joints.count(n) for n in ur5_joints] != [1] * 6}">
      <xacro:property name="ur5_joints_error"
                      value="${xacro.fatal('ur5.xacro: joint_names must be 6 distinct names, got ' + joint_names)}"/>
      <link name="${ur5_joints_error}"/>
    </xacro:if>
    <joint name="world_joint" type="fixed">
      <parent link="${parent}"/>
      <child link="link0"/>
      <xacro:insert_block name="origin"/>
    </joint>

    <link name="link0">
      <xacro:ur5_cylinder radius="0.076" length="0.045" xyz="0 0 0.0225" rpy="${along_z}" material="ur5_dark"/>
      <xacro:ur5_inertial mass="10.0" xyz="0 0 0" ixx="0.004433" iyy="0.00443333" izz="0.0072"/>
    </link>

    <xacro:ur5_revolute name="${ur5_joints[0]}" parent="link0" child="link1" xyz="0 0 ${ur5_d1}" rpy="0 0 0" axis="0 0 1"
                        effort="${ur5_tau_big}" damping="${ur5_damping_big}"/>
    <link name="link1">
      <!-- joint 1 housing (vertical) and the joint 2 motor (along y) -->
      <xacro:ur5_cylinder radius="0.060" length="0.104" xyz="0 0 0.008" rpy="${along_z}" material="ur5_blue"/>
      <xacro:ur5_cylinder radius="0.060" length="0.075" xyz="0 0.0375 0" rpy="${along_y}" material="ur5_grey"/>
      <xacro:ur5_inertial mass="3.7" xyz="0 0.00193 -0.02561" ixx="0.0102675" iyy="0.0102675" izz="0.00666"/>
    </link>

    <xacro:ur5_revolute name="${ur5_joints[1]}" parent="link1" child="link2" xyz="0 ${ur5_shoulder_offset} 0" rpy="0 ${pi/2} 0"
                        axis="0 1 0" effort="${ur5_tau_big}" damping="${ur5_damping_big}"/>
    <link name="link2">
      <!-- shoulder output, upper-arm tube, elbow motor -->
      <xacro:ur5_cylinder radius="0.060" length="0.120" xyz="0 0 0" rpy="${along_y}" material="ur5_blue"/>
      <xacro:ur5_cylinder radius="0.045" length="0.315" xyz="0 0 0.2125" rpy="${along_z}" material="ur5_grey"/>
      <xacro:ur5_cylinder radius="0.050" length="0.110" xyz="0 -0.005 ${-ur5_a2}" rpy="${along_y}" material="ur5_blue"/>
      <xacro:ur5_inertial mass="8.393" xyz="0 -0.024201 0.2125" ixx="0.2268907" iyy="0.2268907" izz="0.0151074"/>
    </link>

    <xacro:ur5_revolute name="${ur5_joints[2]}" parent="link2" child="link3" xyz="0 ${ur5_elbow_offset} ${-ur5_a2}" rpy="0 0 0"
                        axis="0 1 0" effort="${ur5_tau_big}" damping="${ur5_damping_big}"/>
    <link name="link3">
      <!-- elbow output, forearm tube -->
      <xacro:ur5_cylinder radius="0.050" length="0.110" xyz="0 0.0048 0" rpy="${along_y}" material="ur5_blue"/>
      <xacro:ur5_cylinder radius="0.038" length="0.300" xyz="0 0 0.200" rpy="${along_z}" material="ur5_grey"/>
      <xacro:ur5_inertial mass="2.33" xyz="0 0.0265 0.11993" ixx="0.0494433" iyy="0.0494433" izz="0.004095"/>
    </link>

    <xacro:ur5_revolute name="${ur5_joints[3]}" parent="link3" child="link4" xyz="0 0 ${-ur5_a3}" rpy="0 ${pi/2} 0"
                        axis="0 1 0" effort="${ur5_tau_small}" damping="${ur5_damping_small}"/>
    <link name="link4">
      <!-- wrist 1 housing -->
      <xacro:ur5_cylinder radius="0.045" length="0.098" xyz="0 -0.001 0" rpy="${along_y}" material="ur5_blue"/>
      <xacro:ur5_inertial mass="1.219" xyz="0 0.110949 0.01634" ixx="0.1111728" iyy="0.1111728" izz="0.21942"/>
    </link>

    <xacro:ur5_revolute name="${ur5_joints[4]}" parent="link4" child="link5" xyz="0 ${ur5_wrist2_offset} 0" rpy="0 0 0"
                        axis="0 0 1" effort="${ur5_tau_small}" damping="${ur5_damping_small}"/>
    <link name="link5">
      <!-- wrist 2 housing -->
      <xacro:ur5_cylinder radius="0.045" length="0.095" xyz="0 0 0.0025" rpy="${along_z}" material="ur5_blue"/>
      <xacro:ur5_inertial mass="1.219" xyz="0 0.0018 0.11099" ixx="0.1111728" iyy="0.1111728" izz="0.21942"/>
    </link>

    <xacro:ur5_revolute name="${ur5_joints[5]}" parent="link5" child="link6" xyz="0 0 ${ur5_d5}" rpy="0 0 0"
                        axis="0 1 0" effort="${ur5_tau_small}" damping="${ur5_damping_small}"/>
    <link name="link6">
      <!-- wrist 3 housing and tool flange (diameter 63 mm) -->
      <xacro:ur5_cylinder radius="0.045" length="0.115" xyz="0 0.0125 0" rpy="${along_y}" material="ur5_blue"/>
      <xacro:ur5_cylinder radius="0.0315" length="0.0123" xyz="0 ${ur5_d6 - 0.00615} 0" rpy="${along_y}"
                          material="ur5_dark"/>
      <xacro:ur5_inertial mass="0.1879" xyz="0 0.001159 0" ixx="0.0171365" iyy="0.0171365" izz="0.033822"/>
    </link>

    <!-- flange frame: approach axis +y -->
    <joint name="joint_ee" type="fixed">
      <parent link="link6"/>
      <child link="ee"/>
      <origin xyz="0 ${ur5_d6} 0" rpy="0 0 0"/>
    </joint>
    <xacro:massless_link name="ee"/>
  </xacro:macro>
</robot>
