"""ur5_controllers: the UR5's in-loop controllers on rovi_control's controller interface.

- ``ur5_controllers.joint_position_controller``: :class:`JointPositionController` (type
  ``ur5_controllers/JointPositionController``), computed-torque joint control with in-loop trajectory interpolation.
- ``ur5_controllers.trajectory``: trajectory validation and interpolation (control_msgs codes), and
  ``resample_for_controller``, the one rule for the samples sent to the controller.
- ``ur5_controllers.ros_interface``: its ROS interface (set-points, FollowJointTrajectory action, state), imported
  only by a ROS node through ``JointPositionController.ros_interface``.
"""
