"""Sensor timings for the simulator benchmark (wall-clock compute time of rendering, not sim time)."""

import time
from typing import Dict, Optional

import numpy as np

from bullet_sim.sensors.config import SensorRigConfig
from bullet_sim.sensors.errors import SensorError
from bullet_sim.sensors.suite import SensorSuite


def _stats_ms(samples_s) -> Dict[str, float]:
    ms = 1e3 * np.asarray(samples_s, dtype=float)
    return {"mean": float(ms.mean()), "median": float(np.median(ms)), "min": float(ms.min()),
            "max": float(ms.max()), "n": int(ms.size)}


def _time(fn, repeats: int, warmup: int):
    for _ in range(warmup):
        fn()
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    return _stats_ms(samples)


def benchmark_sensors(client_id: int, config: Optional[SensorRigConfig] = None, repeats: int = 10,
                      warmup: int = 1, include_messages: bool = True, include_projector: bool = True) -> dict:
    """Time every sensor on the scene currently loaded in ``client_id`` (load the workcell first).

    Returns a JSON-ready dict: per item {"mean", "median", "min", "max", "n"} in milliseconds, plus the resolutions.
    ``kinect_rgbd_cloud_ms`` is one Kinect frame (render RGB + depth, linearise, range cut, cloud);
    ``kinect_ros_messages_ms`` the conversion of that frame to Image/Image/PointCloud2 (needs the ROS Python
    messages); ``camera_ms`` one top-camera frame; ``stereo_pair_ms`` both stereo images; ``*_projector_ms`` the
    same frames with the projector on (shadow map included).
    """
    if not isinstance(repeats, int) or repeats < 1 or not isinstance(warmup, int) or warmup < 0:
        raise SensorError(f"benchmark_sensors: need repeats >= 1 and warmup >= 0, got {repeats!r}, {warmup!r}")
    suite = SensorSuite(client_id, config)
    suite.set_projector(False)
    k, c, s = suite.kinect.intrinsics, suite.camera.intrinsics, suite.stereo_left.intrinsics
    result = {
        "resolution": {"kinect": [k.width, k.height], "camera": [c.width, c.height], "stereo": [s.width, s.height]},
        "repeats": repeats,
        "kinect_rgbd_cloud_ms": _time(lambda: suite.render_kinect(with_cloud=True), repeats, warmup),
        "kinect_rgbd_ms": _time(lambda: suite.render_kinect(with_cloud=False), repeats, warmup),
        "camera_ms": _time(suite.render_camera, repeats, warmup),
        "stereo_pair_ms": _time(suite.render_stereo, repeats, warmup),
    }
    frame = suite.render_kinect(with_cloud=True)
    result["kinect_valid_points"] = int(np.isfinite(frame.depth_m).sum())
    if include_messages:
        from bullet_sim.sensors import ros_io  # imports the ROS message modules (no master needed)

        def convert():
            header = ros_io.make_header(0.0, suite.config.kinect.optical_frame)
            ros_io.image_msg(frame.rgb, header)
            ros_io.image_msg(frame.depth_m, header)
            ros_io.pointcloud2_msg(frame.points_optical, header)
        result["kinect_ros_messages_ms"] = _time(convert, repeats, warmup)
    if include_projector:
        suite.set_projector(True)
        result["kinect_rgbd_cloud_projector_ms"] = _time(lambda: suite.render_kinect(with_cloud=True),
                                                          repeats, warmup)
        result["camera_projector_ms"] = _time(suite.render_camera, repeats, warmup)
        suite.set_projector(False)
    return result
