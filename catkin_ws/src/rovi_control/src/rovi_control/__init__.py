"""rovi_control: the controller layer shared by the simulator and the controllers (ros_control style).

- ``rovi_control.hardware``: :class:`HardwareInterface` (joint state/command arrays, ``handle()``), the
  :class:`JointHandle` / :class:`JointGroup` views controllers see, :class:`JointLimits`, ``EFFORT_INTERFACE``.
- ``rovi_control.controller_interface``: :class:`Controller` (guarded init -> starting -> update -> stopping
  lifecycle), :class:`CommandBuffer`, ``pop_known``.
- ``rovi_control.controller_manager``: :class:`ControllerManager`, loading controllers by type key
  (``"<package>/<ClassName>"``), switching and unloading them (ros_control's rules).
- ``rovi_control.ros_controller_manager``: its controller_manager services (controller_manager_msgs), imported only by
  a ROS node.
- ``rovi_control.joint_state_controller``: the generic :class:`JointStateController`
  (type ``rovi_control/JointStateController``).

A backend (bullet_sim, a fake in tests) implements the hardware; controllers (ur5_controllers, wsg50) implement
Controller. No rospy here: each controller names its ROS adapter (``Controller.ros_interface``), and the one for the
joint state controller lives in ``rovi_control.ros_interface``, imported only by a ROS node.
"""
from .controller_interface import (CommandBuffer, Controller, ControllerContext, ControllerState, pop_known,
                                   ros_interface_factory)
from .controller_manager import ControllerManager, controller_class
from .exceptions import ControllerError
from .hardware import EFFORT_INTERFACE, HardwareInterface, JointGroup, JointHandle, JointLimits
from .joint_state_controller import JointStateController

__all__ = ["CommandBuffer", "Controller", "ControllerContext", "ControllerState", "pop_known", "ros_interface_factory",
           "ControllerManager", "controller_class", "ControllerError", "EFFORT_INTERFACE", "HardwareInterface",
           "JointGroup", "JointHandle", "JointLimits", "JointStateController"]
