# Overrides of controllers.yaml that make the simulator serve a real cell's names (rovi_system/config/real_cell.yaml):
# ur_robot_driver's arm (scaled_pos_joint_traj_controller/follow_joint_trajectory, state, command; the UR joint
# names) and the WSG50 driver's services (/wsg_50_driver/move|grasp|release, as by default). Load it after
# controllers.yaml (a launch file's second <rosparam command="load"> merges it key by key; in Python
# bullet_sim.config.load_controller_configs("controllers_real_names.yaml")), with a robot_description made with the
# same joint names (ur5_description's xacro arg arm_joint_names, ur5_description.UR_ARM_JOINT_NAMES).
ur5_joint_position_controller:
  joint_names: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint]
  ros_namespace: scaled_pos_joint_traj_controller
wsg50_joint_effort_controller:
  wsg_50_namespace: /wsg_50_driver
