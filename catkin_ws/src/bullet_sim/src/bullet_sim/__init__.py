"""bullet_sim: the ROVI workcell in pybullet, standing in for Gazebo.

- :class:`Simulator` (``bullet_sim.simulator``): world, robot, fixed-step physics, ground-truth model states, and the
  only door to physics for other packages: contacts / closest points / AABBs (``queries``), friction-anchor
  switching and state snapshots (``state``).
- :class:`TrajectoryRunner` (``bullet_sim.trajectory_runner``): executes and measures a joint trajectory.
- ``bullet_sim.pybullet_hardware``: the robot's joints as a rovi_control hardware interface (effort control); the
  controller base class, handles and manager are rovi_control's (the layer below the simulator and the controllers).
- ``bullet_sim.sensors``: simulated cameras, Kinect, stereo pair and projector.

Library modules never import rospy; the node ``scripts/bullet_sim_node`` and ``bullet_sim.ros_bridge`` do the ROS side.
"""
from .config import ARM_CONTROLLER, GRIPPER_CONTROLLER, ContactConfig, SimConfig
from .exceptions import BulletSimError, ControllerError, ModelError
from .queries import ContactPoint, TimedContact
from .simulator import Simulator, config_dir, load_workcell
from .trajectory_runner import RunResult, TrajectoryRunner

__all__ = ["Simulator", "load_workcell", "config_dir", "SimConfig", "ContactConfig", "BulletSimError",
           "ControllerError", "ModelError", "ContactPoint", "TimedContact", "TrajectoryRunner", "RunResult",
           "ARM_CONTROLLER", "GRIPPER_CONTROLLER"]
