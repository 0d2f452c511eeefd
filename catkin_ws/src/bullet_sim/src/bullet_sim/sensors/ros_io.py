"""ROS adapter of the simulated sensors: message conversion, publishers, static tf and the ``SensorRig``.

This is the only module of ``bullet_sim.sensors`` that imports rospy. Topic names are relative, so a node in the
root namespace publishes /camera/image_raw, /kinect/depth/points, ... and a namespaced one stays inside its namespace.

Threading: the simulator calls ``rig.update(sim_time_s)`` from its physics loop; ``rig.capture`` may come from a
service thread. Every render runs under ``lock``; pass the lock that guards your pybullet client (pybullet is not
thread-safe) so a capture never renders while physics steps.
"""

import threading
from typing import Callable, Dict, List, Optional

import numpy as np
import rospy
from geometry_msgs.msg import TransformStamped
from ros_utils import transforms
from sensor_msgs.msg import CameraInfo, Image, PointCloud2, PointField
from std_msgs.msg import Header

from bullet_sim.sensors.camera import LINK_T_OPTICAL, Intrinsics
from bullet_sim.sensors.config import SENSOR_NAMES, SensorRigConfig
from bullet_sim.sensors.errors import SensorError, UnknownSensorError
from bullet_sim.sensors.suite import RateSchedule, SensorSuite

TOPICS = {
    "camera": {"image": ("camera/image_raw", Image), "info": ("camera/camera_info", CameraInfo)},
    "kinect": {"color": ("kinect/color/image_raw", Image), "color_info": ("kinect/color/camera_info", CameraInfo),
               "depth": ("kinect/depth/image_raw", Image), "depth_info": ("kinect/depth/camera_info", CameraInfo),
               "points": ("kinect/depth/points", PointCloud2),
               # the OpenNI driver's coloured cloud (XYZRGB, organised), in the Kinect's own namespace
               "registered_points": ("kinect/depth_registered/points", PointCloud2)},
    "stereo": {"left": ("stereo/left/image_raw", Image), "left_info": ("stereo/left/camera_info", CameraInfo),
               "right": ("stereo/right/image_raw", Image), "right_info": ("stereo/right/camera_info", CameraInfo)},
}


# --- message conversion ------------------------------------------------------------------------------------------
def make_header(stamp_s: float, frame_id: str) -> Header:
    return Header(stamp=rospy.Time.from_sec(float(stamp_s)), frame_id=frame_id)


def image_msg(array: np.ndarray, header: Header) -> Image:
    """sensor_msgs/Image from (H, W, 3) uint8 (rgb8) or (H, W) float32 (32FC1, metres)."""
    a = np.asarray(array)
    if a.ndim == 3 and a.shape[2] == 3 and a.dtype == np.uint8:
        encoding, channels_bytes = "rgb8", 3
    elif a.ndim == 2 and a.dtype == np.float32:
        encoding, channels_bytes = "32FC1", 4
    else:
        raise SensorError(f"image_msg: need (H, W, 3) uint8 or (H, W) float32, got {a.shape} {a.dtype}")
    a = np.ascontiguousarray(a)
    if a.dtype.byteorder == ">":
        a = a.astype(a.dtype.newbyteorder("<"))
    return Image(header=header, height=a.shape[0], width=a.shape[1], encoding=encoding, is_bigendian=0,
                 step=a.shape[1] * channels_bytes, data=a.tobytes())


def camera_info_msg(intrinsics: Intrinsics, header: Header, baseline_tx_m: float = 0.0) -> CameraInfo:
    """sensor_msgs/CameraInfo of a distortion-free camera; P[3] = -fx * baseline_tx_m (ROS: Tx = -fx' B)."""
    k = intrinsics
    return CameraInfo(
        header=header, height=k.height, width=k.width, distortion_model="plumb_bob", D=[0.0] * 5,
        K=[k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0],
        R=[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        P=[k.fx, 0.0, k.cx, -k.fx * float(baseline_tx_m), 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0])


_XYZ_FIELDS = [PointField(name=n, offset=4 * i, datatype=PointField.FLOAT32, count=1) for i, n in enumerate("xyz")]


def pointcloud2_msg(points: np.ndarray, header: Header) -> PointCloud2:
    """PointCloud2 with float32 x y z from (H, W, 3) (organised, NaN allowed) or (N, 3) points, straight from
    the numpy buffer (little-endian)."""
    p = np.asarray(points)
    if p.ndim == 2 and p.shape[1] == 3:
        height, width = 1, p.shape[0]
    elif p.ndim == 3 and p.shape[2] == 3:
        height, width = p.shape[0], p.shape[1]
    else:
        raise SensorError(f"pointcloud2_msg: need (N, 3) or (H, W, 3) points, got shape {p.shape}")
    p = np.ascontiguousarray(p, dtype="<f4")
    return PointCloud2(header=header, height=height, width=width, fields=list(_XYZ_FIELDS), is_bigendian=False,
                       point_step=12, row_step=12 * width, data=p.tobytes(), is_dense=bool(np.isfinite(p).all()))


# The OpenNI driver's (depth_image_proc's) XYZRGB layout: x y z, 4 bytes of padding, rgb at 16, 32 bytes a point.
_XYZRGB_FIELDS = _XYZ_FIELDS + [PointField(name="rgb", offset=16, datatype=PointField.FLOAT32, count=1)]
_XYZRGB_POINT_STEP = 32


def pointcloud2_xyzrgb_msg(points: np.ndarray, rgb: np.ndarray, header: Header) -> PointCloud2:
    """Organised XYZRGB PointCloud2 as the OpenNI driver publishes depth_registered/points: (H, W, 3) float32
    points (NaN where there is no depth; the pixel keeps its colour) and (H, W, 3) uint8 rgb of the same pixels;
    ``rgb`` is the float32 whose bits are 0x00RRGGBB (PCL's packing, little-endian)."""
    p, c = np.asarray(points), np.asarray(rgb)
    if p.ndim != 3 or p.shape[2] != 3 or c.shape != p.shape or c.dtype != np.uint8:
        raise SensorError(f"pointcloud2_xyzrgb_msg: need (H, W, 3) points and (H, W, 3) uint8 rgb, got shapes "
                          f"{p.shape} and {c.shape} {c.dtype}")
    height, width = p.shape[:2]
    # eight 4-byte words a point: x y z, padding, rgb, padding (a structured array's field writes are slower)
    words = np.zeros((height, width, 8), dtype="<u4")
    words[..., :3] = np.asarray(p, dtype="<f4").view("<u4")
    bgr0 = words[..., 4:5].view(np.uint8)              # rgb's 4 bytes, little-endian: b g r 0
    bgr0[..., 0], bgr0[..., 1], bgr0[..., 2] = c[..., 2], c[..., 1], c[..., 0]
    return PointCloud2(header=header, height=height, width=width, fields=list(_XYZRGB_FIELDS), is_bigendian=False,
                       point_step=_XYZRGB_POINT_STEP, row_step=_XYZRGB_POINT_STEP * width,
                       data=words.tobytes(), is_dense=bool(np.isfinite(p).all()))


def transform_msg(parent_T_child: np.ndarray, parent: str, child: str, stamp_s: float = 0.0) -> TransformStamped:
    return transforms.to_transform_stamped(parent_T_child, parent, child, rospy.Time.from_sec(float(stamp_s)))


def static_transforms(config: SensorRigConfig, world_frame: str = "world") -> List[TransformStamped]:
    """world -> <sensor>_link -> <sensor>_optical_frame for every sensor (and the stereo right camera)."""
    c = config
    s_link, s_left = c.stereo.side_frames("left")
    r_link, r_optical = c.stereo.side_frames("right")
    return [
        transform_msg(c.camera.world_T_link, world_frame, c.camera.link_frame),
        transform_msg(LINK_T_OPTICAL, c.camera.link_frame, c.camera.optical_frame),
        transform_msg(c.kinect.world_T_link, world_frame, c.kinect.link_frame),
        transform_msg(LINK_T_OPTICAL, c.kinect.link_frame, c.kinect.optical_frame),
        transform_msg(c.stereo.world_T_link, world_frame, s_link),
        transform_msg(LINK_T_OPTICAL, s_link, s_left),
        transform_msg(c.stereo.left_T_right_link, s_link, r_link),
        transform_msg(LINK_T_OPTICAL, r_link, r_optical),
        transform_msg(c.projector.world_T_link, world_frame, f"{c.projector.name}_link"),
        transform_msg(LINK_T_OPTICAL, f"{c.projector.name}_link", f"{c.projector.name}_optical_frame"),
    ]


# --- the rig ----------------------------------------------------------------------------------------------------
class SensorRig:
    """Publishes the workcell sensors on demand, in sim time.

    ``update(sim_time_s)`` (every physics step) renders a sensor only when its rate slot is due *and* one of its
    topics has a subscriber (a new subscriber is served from the next slot); ``capture(name)`` renders and
    publishes at once. The rig never steps physics.

    ``publisher_factory(topic, msg_class, queue_size=...)`` defaults to rospy.Publisher and ``tf_broadcaster`` to a
    tf2_ros.StaticTransformBroadcaster; tests inject fakes. If the node already owns a static broadcaster, pass
    ``publish_static_tf=False`` and send ``static_transforms(config)`` together with its own transforms: rospy keeps
    only the last latched /tf_static message of one process.
    """

    def __init__(self, client_id: int, config: Optional[SensorRigConfig] = None,
                 publisher_factory: Optional[Callable] = None, tf_broadcaster=None, publish_static_tf: bool = True,
                 lock=None, world_frame: str = "world", queue_size: int = 1):
        self.suite = SensorSuite(client_id, config)
        self.config = self.suite.config
        self.lock = threading.RLock() if lock is None else lock
        factory = rospy.Publisher if publisher_factory is None else publisher_factory
        self._pubs: Dict[str, Dict[str, object]] = {
            sensor: {key: factory(topic, cls, queue_size=queue_size) for key, (topic, cls) in topics.items()}
            for sensor, topics in TOPICS.items()}
        self._schedules = {name: RateSchedule(self.config.sensor(name).rate_hz) for name in SENSOR_NAMES}
        self._render = {"camera": self._publish_camera, "kinect": self._publish_kinect,
                        "stereo": self._publish_stereo}
        self.sim_time_s = 0.0
        if publish_static_tf:
            if tf_broadcaster is None:
                import tf2_ros
                tf_broadcaster = tf2_ros.StaticTransformBroadcaster()
            tf_broadcaster.sendTransform(static_transforms(self.config, world_frame))

    def _connections(self, sensor: str) -> int:
        return sum(p.get_num_connections() for p in self._pubs[sensor].values())

    def update(self, sim_time_s: float) -> List[str]:
        """Render and publish the sensors that are due and watched; returns their names (usually none)."""
        self.sim_time_s = float(sim_time_s)
        rendered = []
        for name in SENSOR_NAMES:
            schedule = self._schedules[name]
            if not schedule.due(self.sim_time_s):
                continue
            # The slot is used up either way: connections are counted once per slot, not once per physics step.
            schedule.mark(self.sim_time_s)
            if self._connections(name) > 0:
                self._render[name](self.sim_time_s, full=False)
                rendered.append(name)
        return rendered

    def capture(self, sensor_name: str) -> Header:
        """Render ``sensor_name`` ('camera', 'kinect' or 'stereo') now, publish all its topics, return the header
        (stamp = the last sim time given to update, frame = the sensor's (left) optical frame)."""
        if sensor_name not in self._render:
            raise UnknownSensorError(f"capture: unknown sensor {sensor_name!r}; known: {SENSOR_NAMES}")
        return self._render[sensor_name](self.sim_time_s, full=True)

    def set_projector(self, on: bool) -> None:
        with self.lock:
            self.suite.set_projector(on)

    def set_scene_noise(self, kinect_depth_sigma_m: float, camera_intensity_sigma: float, seed: int,
                        kinect_dropout_ratio: float = 0.0, kinect_edge_sigma_m: float = 0.0) -> None:
        """A trial's sensor noise for the published frames (``SensorSuite.set_scene_noise``)."""
        with self.lock:
            self.suite.set_scene_noise(kinect_depth_sigma_m, camera_intensity_sigma, seed, kinect_dropout_ratio,
                                       kinect_edge_sigma_m)

    @property
    def projector_on(self) -> bool:
        return self.suite.projector.enabled

    def _publish_camera(self, t_s: float, full: bool) -> Header:
        with self.lock:
            img = self.suite.render_camera(stamp_s=t_s)
        header = make_header(t_s, self.config.camera.optical_frame)
        pubs = self._pubs["camera"]
        pubs["image"].publish(image_msg(img.rgb, header))
        pubs["info"].publish(camera_info_msg(img.intrinsics, header))
        return header

    def _publish_kinect(self, t_s: float, full: bool) -> Header:
        pubs = self._pubs["kinect"]
        # each cloud is built only for its subscribers (the pipeline reads the plain one)
        with_cloud = full or pubs["points"].get_num_connections() > 0
        with_registered = full or pubs["registered_points"].get_num_connections() > 0
        with self.lock:
            frame = self.suite.render_kinect(with_cloud=with_cloud, stamp_s=t_s,
                                             with_registered_cloud=with_registered)
        header = make_header(t_s, self.config.kinect.optical_frame)
        info = camera_info_msg(frame.intrinsics, header)
        pubs["color"].publish(image_msg(frame.rgb, header))
        pubs["color_info"].publish(info)
        pubs["depth"].publish(image_msg(frame.depth_m, header))
        pubs["depth_info"].publish(info)
        if with_cloud:
            pubs["points"].publish(pointcloud2_msg(frame.points_optical, header))
        if with_registered:
            pubs["registered_points"].publish(
                pointcloud2_xyzrgb_msg(frame.registered_points_optical, frame.rgb, header))
        return header

    def _publish_stereo(self, t_s: float, full: bool) -> Header:
        with self.lock:
            frame = self.suite.render_stereo(stamp_s=t_s)
        # Both sides in the LEFT optical frame, as Gazebo's multicamera plugin does: the right P's
        # Tx = -fx * baseline is the right camera's offset from that frame (stereo_image_proc and image_geometry's
        # StereoCameraModel require one frame). stereo_right_optical_frame stays in tf for whoever wants it.
        header = make_header(t_s, self.config.stereo.side_frames("left")[1])
        pubs = self._pubs["stereo"]
        pubs["left"].publish(image_msg(frame.left_rgb, header))
        pubs["left_info"].publish(camera_info_msg(frame.intrinsics, header))
        pubs["right"].publish(image_msg(frame.right_rgb, header))
        pubs["right_info"].publish(camera_info_msg(frame.intrinsics, header, baseline_tx_m=frame.baseline_m))
        return header
