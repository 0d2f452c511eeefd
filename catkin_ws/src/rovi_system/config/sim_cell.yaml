# The cell's names as the simulator serves them (the default profile; rovi_system.pipeline.ros_workcell.load_profile).
# Only names: every key is a RosWorkcellConfig field; what is not here keeps its default.
arm_action: /ur5_joint_position_controller/follow_joint_trajectory        # control_msgs/FollowJointTrajectory
arm_state_topic: /ur5_joint_position_controller/state                     # control_msgs/JointTrajectoryControllerState
arm_joint_names: [joint1, joint2, joint3, joint4, joint5, joint6]          # ur5_description.ARM_JOINT_NAMES
gripper_action: /wsg50_joint_effort_controller/gripper_cmd                # control_msgs/GripperCommand
gripper_services_ns: /wsg_50_driver                                       # move, grasp, release (wsg_50_common/Move)
joint_states_topic: /joint_states
cloud_topic: /kinect/depth/points                                         # sensor_msgs/PointCloud2
image_topic: /camera/image_raw                                            # the top camera
camera_info_topic: /camera/camera_info
world_frame: world
