# The UR5's constants: the one source of them (ur5_description.ARM_JOINT_NAMES, HOME_Q_RAD, ...).
# Limits and link geometry live in the URDF (urdf/ur5.xacro); the WSG50's in wsg50/config/wsg50.yaml.
arm_joint_names: [joint1, joint2, joint3, joint4, joint5, joint6]   # the default (xacro arg arm_joint_names)
# the same joints as ur_robot_driver (and a real cell) names them: urdf_xml(arm_joint_names=UR_ARM_JOINT_NAMES)
ur_arm_joint_names: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint]
base_link: link0            # the robot base frame (REP 103: x forward, z up)
flange_link: ee             # the tool flange; the gripper's approach axis is its +y
tcp_link: tcp               # the gripper's tool centre point (wsg50 EE_T_TCP from the flange)
home_q_rad: [1.57, -1.57, 1.57, 1.57, 1.57, 0.0]   # workcell-spec: the report's home configuration
