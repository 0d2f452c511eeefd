# The names a real cell uses (a profile for rovi_system.pipeline.ros_workcell.load_profile; every key is a
# RosWorkcellConfig field, the rest keep their defaults):
#   - the UR5 through ur_robot_driver: its scaled_pos_joint_traj_controller and the UR joint names (the URDF must use
#     them too: ur5_description xacro arg arm_joint_names, ur5_description.UR_ARM_JOINT_NAMES);
#   - the WSG50 through its ROS driver (github.com/nalt/wsg50-ros-pkg): /wsg_50_driver/move|grasp|release
#     (wsg_50_common/Move, width mm, speed mm/s). The driver has no GripperCommand action: gripper_action names the
#     one a GripperCommand bridge (or ros_control's gripper_action_controller) would serve;
#   - the Kinect through openni_launch / freenect_launch (camera:=camera): the registered cloud;
#   - the top camera through its own driver (usb_cam, pointgrey_camera_driver, ...) in the namespace top_camera, so
#     that it does not collide with the Kinect's camera/ namespace.
# The simulator serves these names with bullet_sim/config/controllers_real_names.yaml (arm namespace and joint
# names), a robot_description with the UR joint names, and its sensor topics remapped
# (/kinect/depth/points -> /camera/depth_registered/points, /camera/image_raw -> /top_camera/image_raw,
# /camera/camera_info -> /top_camera/camera_info). A cell without a simulator also sets gazebo_namespace,
# sim_namespace and contacts_topic to "" (no model services, no simulator extras).
arm_action: /scaled_pos_joint_traj_controller/follow_joint_trajectory
arm_state_topic: /scaled_pos_joint_traj_controller/state
arm_joint_names: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint]
gripper_action: /wsg50_joint_effort_controller/gripper_cmd
gripper_services_ns: /wsg_50_driver
joint_states_topic: /joint_states
cloud_topic: /camera/depth_registered/points
image_topic: /top_camera/image_raw
camera_info_topic: /top_camera/camera_info
world_frame: world
