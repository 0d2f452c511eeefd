"""Sensor timings for the simulator benchmark (wall-clock compute time of rendering, not sim time)."""

import time
from typing import Dict, Optional

import numpy as np

from bullet_sim.sensors.config import SensorRigConfig
from bullet_sim.sensors.errors import SensorError
from bullet_sim.sensors.render import renderer_of
from bullet_sim.sensors.suite import SensorSuite


def _stats_ms(samples_s) -> Dict[str, float]:
    ms = 1e3 * np.asarray(samples_s, dtype=float)
    return {"mean": float(ms.mean()), "median": float(np.median(ms)), "min": float(ms.min()),
            "max": float(ms.max()), "n": int(ms.size)}


def _time(fn, repeats: int, warmup: int):
    """Wall-clock statistics plus ``cpu_median`` (this thread's CPU time, which a loaded machine inflates less)."""
    for _ in range(warmup):
        fn()
    wall, cpu = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.thread_time()
        fn()
        cpu.append(time.thread_time() - c0)
        wall.append(time.perf_counter() - t0)
    out = _stats_ms(wall)
    out["cpu_median"] = float(1e3 * np.median(cpu))
    return out


def benchmark_sensors(client_id: int, config: Optional[SensorRigConfig] = None, repeats: int = 10,
                      warmup: int = 1, include_messages: bool = True, include_projector: bool = True) -> dict:
    """Time every sensor on the scene currently loaded in ``client_id`` (load the workcell first).

    Returns a JSON-ready dict: per item {"mean", "median", "min", "max", "n", "cpu_median"} in milliseconds (wall
    clock; cpu_median = CPU time of the rendering thread), plus the resolutions.
    ``kinect_rgbd_cloud_ms`` is one Kinect frame (render RGB + depth, linearise, range cut, cloud);
    ``kinect_ros_messages_ms`` the conversion of that frame to Image/Image/PointCloud2 (needs the ROS Python
    messages), ``kinect_xyzrgb_message_ms`` to the coloured cloud of depth_registered/points (on top);
    ``camera_ms`` one top-camera frame; ``stereo_pair_ms`` both stereo images; ``*_projector_ms`` the
    same frames with the projector on (shadow map included).
    """
    if not isinstance(repeats, int) or repeats < 1 or not isinstance(warmup, int) or warmup < 0:
        raise SensorError(f"benchmark_sensors: need repeats >= 1 and warmup >= 0, got {repeats!r}, {warmup!r}")
    suite = SensorSuite(client_id, config)
    suite.set_projector(False)
    k, c, s = suite.kinect.intrinsics, suite.camera.intrinsics, suite.stereo_left.intrinsics
    result = {
        "renderer": renderer_of(int(client_id)),
        "resolution": {"kinect": [k.width, k.height], "camera": [c.width, c.height], "stereo": [s.width, s.height]},
        "repeats": repeats,
        "kinect_rgbd_cloud_ms": _time(lambda: suite.render_kinect(with_cloud=True), repeats, warmup),
        "kinect_rgbd_ms": _time(lambda: suite.render_kinect(with_cloud=False), repeats, warmup),
        "camera_ms": _time(suite.render_camera, repeats, warmup),
        "stereo_pair_ms": _time(suite.render_stereo, repeats, warmup),
    }
    frame = suite.render_kinect(with_cloud=True, with_registered_cloud=True)
    result["kinect_valid_points"] = int(np.isfinite(frame.depth_m).sum())
    if include_messages:
        from bullet_sim.sensors import ros_io  # imports the ROS message modules (no master needed)

        def convert():
            header = ros_io.make_header(0.0, suite.config.kinect.optical_frame)
            ros_io.image_msg(frame.rgb, header)
            ros_io.image_msg(frame.depth_m, header)
            ros_io.pointcloud2_msg(frame.points_optical, header)
        result["kinect_ros_messages_ms"] = _time(convert, repeats, warmup)
        header = ros_io.make_header(0.0, suite.config.kinect.optical_frame)
        result["kinect_xyzrgb_message_ms"] = _time(
            lambda: ros_io.pointcloud2_xyzrgb_msg(frame.registered_points_optical, frame.rgb, header),
            repeats, warmup)
    if include_projector:
        suite.set_projector(True)
        result["kinect_rgbd_cloud_projector_ms"] = _time(lambda: suite.render_kinect(with_cloud=True),
                                                          repeats, warmup)
        result["camera_projector_ms"] = _time(suite.render_camera, repeats, warmup)
        suite.set_projector(False)
    return result


def _load_scene(kind: str):
    """A pybullet client with the scene to time: 'workcell' (bullet_sim.Simulator with the rovi_models world, the
    default objects and the UR5 + WSG50) or 'primitive' (bullet_sim.sensors.scene boxes and cylinders)."""
    import pybullet
    if kind == "primitive":
        from bullet_sim.sensors import scene
        client_id = pybullet.connect(pybullet.DIRECT)
        scene.load_primitive_workcell(client_id)
        return client_id, (lambda: pybullet.disconnect(client_id))
    from bullet_sim.simulator import Simulator
    import ur5_description
    sim = Simulator({"objects": True}, ur5_description.urdf_xml())
    return sim.client_id, sim.close


def main(argv=None) -> int:
    import argparse
    import json
    import os
    import platform

    parser = argparse.ArgumentParser(
        prog="python -m bullet_sim.sensors",
        description="Time the simulated sensors (Kinect RGB + depth + cloud, top camera, stereo pair, projector) "
                    "on the workcell and write DIR/summary.json.")
    parser.add_argument("--out", required=True, help="output folder (created if missing)")
    parser.add_argument("--scene", choices=("workcell", "primitive"), default="workcell",
                        help="workcell: the rovi_models world with objects and robot (default); primitive: boxes")
    parser.add_argument("--repeats", type=int, default=10, help="timed frames per item (default 10)")
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error("--repeats must be >= 1")
    os.makedirs(args.out, exist_ok=True)
    client_id, close = _load_scene(args.scene)
    try:
        load_before = os.getloadavg()
        result = benchmark_sensors(client_id, repeats=args.repeats)
        result.update(scene=args.scene, machine={"cpus": os.cpu_count(), "platform": platform.platform(),
                                                 "loadavg_1min_before": load_before[0],
                                                 "loadavg_1min_after": os.getloadavg()[0]},
                      targets_ms={"kinect_rgbd_cloud_ms": 150.0})
        result["kinect_meets_target"] = result["kinect_rgbd_cloud_ms"]["median"] <= 150.0
    finally:
        close()
    path = os.path.join(args.out, "summary.json")
    with open(path, "w") as f:
        json.dump(result, f, indent=2)
    k, c = result["kinect_rgbd_cloud_ms"], result["camera_ms"]
    xyzrgb = result.get("kinect_xyzrgb_message_ms", {}).get("median", float("nan"))
    print(f"kinect rgb+depth+cloud: median {k['median']:.1f} ms (cpu {k['cpu_median']:.1f}); "
          f"xyzrgb message: median {xyzrgb:.1f} ms; camera: median {c['median']:.1f} ms; wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
