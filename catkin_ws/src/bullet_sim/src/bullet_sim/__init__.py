"""bullet_sim: the ROVI workcell in pybullet, standing in for Gazebo.

- :class:`Simulator` (``bullet_sim.simulator``): world, robot, fixed-step physics, ground-truth model states.
- ``bullet_sim.hardware``: joint handles and the effort interface seen by controllers.
- ``bullet_sim.controller_interface`` / ``bullet_sim.controller_manager``: the ros_control-style controller lifecycle.
- ``bullet_sim.sensors``: simulated cameras, Kinect, stereo pair and projector.

Library modules never import rospy; the node ``scripts/bullet_sim_node`` and ``bullet_sim.ros_bridge`` do the ROS side.
"""
from .config import ContactConfig, SimConfig
from .exceptions import BulletSimError, ControllerError, ModelError
from .simulator import Simulator, config_dir, load_workcell

__all__ = ["Simulator", "load_workcell", "config_dir", "SimConfig", "ContactConfig", "BulletSimError", "ControllerError", "ModelError"]
