"""Simulated sensors: cameras, RGB-D, stereo and a structured-light projector.

The core modules (no rospy): ``config`` (dataclasses, spec §2 defaults), ``camera`` (intrinsics, frames, pybullet
matrices), ``render`` (TinyRenderer, depth, clouds), ``noise`` (Kinect noise), ``projector`` and ``suite``
(``SensorSuite``). The ROS adapter with ``SensorRig`` is ``bullet_sim.sensors.ros_io`` (import it explicitly).
"""

from bullet_sim.sensors.benchmark import benchmark_sensors
from bullet_sim.sensors.camera import LINK_T_OPTICAL, Intrinsics, PinholeCamera, focal_from_hfov
from bullet_sim.sensors.config import (SENSOR_NAMES, CameraConfig, KinectConfig, KinectNoiseConfig,
                                       ProjectorConfig, SensorRigConfig, StereoConfig, pose_matrix)
from bullet_sim.sensors.errors import SensorError, UnknownSensorError
from bullet_sim.sensors.noise import KinectNoise, add_image_noise, quantise_depth
from bullet_sim.sensors.projector import Projector, load_pattern_png, make_pattern, write_pattern_png
from bullet_sim.sensors.render import Frame, apply_range, depth_to_points, linearize_depth, render, transform_points
from bullet_sim.sensors.suite import CameraImage, KinectFrame, RateSchedule, SensorSuite, StereoFrame

__all__ = [
    "benchmark_sensors", "LINK_T_OPTICAL", "Intrinsics", "PinholeCamera", "focal_from_hfov", "SENSOR_NAMES",
    "CameraConfig", "KinectConfig", "KinectNoiseConfig", "ProjectorConfig", "SensorRigConfig", "StereoConfig",
    "pose_matrix", "SensorError", "UnknownSensorError", "KinectNoise", "add_image_noise", "quantise_depth",
    "Projector", "load_pattern_png", "make_pattern", "write_pattern_png", "Frame", "apply_range", "depth_to_points",
    "linearize_depth", "render", "transform_points", "CameraImage", "KinectFrame", "RateSchedule", "SensorSuite",
    "StereoFrame",
]
