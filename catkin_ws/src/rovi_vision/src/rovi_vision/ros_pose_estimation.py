"""ROS adapter of rovi_vision.estimators for pose_estimation_node (imported by the node only: uses rospy).

``PoseEstimationNode`` serves rovi_msgs/EstimatePose on ~estimate_pose: method "ransac" (default) runs the
DepthEstimator on a cloud of ``cloud_topic`` transformed to ``world_frame`` with tf2, with the parameter set of the
request's attempt (``depth``, then ``depth_retry``; or the pipeline's ``vision``, ``vision_retry``) and its seed;
"linemod" the LinemodEstimator on an image of ``image_topic``. Each result is published on ~estimate, and the world-frame cloud it used on ~estimation_cloud
(only while someone subscribes, e.g. rosbag). Beside it, ~identify (rovi_msgs/Identify, rovi_vision.ros_identify)
labels every object on the pad and publishes the list on ~estimates (rovi_msgs/PoseEstimateArray).

Limits (docs/CONTRACTS.md "Limits"): a request with ``timeout_s`` not in [0, ``MAX_INPUT_TIMEOUT_S``], a negative
``attempt``, or a ``model_name``/``method`` longer than ``MAX_NAME_CHARS`` is malformed: the handler raises
rospy.ServiceException (the client gets "service cannot process request: <why>") before it waits for anything, so
no request holds the node (one estimate at a time) for longer than its bounded timeout.

Lazy input: a sensor that renders only while subscribed (the simulated Kinect costs ~30 ms a frame) is subscribed
when a request needs a frame and unsubscribed when it has it (``lazy_subscribe``, default true).
"""
import dataclasses
import threading
import time
from typing import List, Optional

import numpy as np

MAX_INPUT_TIMEOUT_S = 60.0    # a request's wait for its frame [s, wall]: the node serves one request at a time
MAX_NAME_CHARS = 64           # model_name, method


def request_error(req) -> Optional[str]:
    """Why an EstimatePose request is malformed (beyond the limits above), or None."""
    for field in ("model_name", "method"):
        value = getattr(req, field)
        if len(value) > MAX_NAME_CHARS:
            return f"{field} has {len(value)} characters, more than {MAX_NAME_CHARS} ({value[:40]!r}...)"
    if not 0.0 <= req.timeout_s <= MAX_INPUT_TIMEOUT_S:      # NaN fails too
        return f"timeout_s {req.timeout_s!r} is outside [0, {MAX_INPUT_TIMEOUT_S:g}] s (0: the node's default)"
    if req.attempt < 0:
        return f"attempt {req.attempt} must be >= 0 (the pipeline's retry index)"
    return None


@dataclasses.dataclass
class NodeConfig:
    """The node's private parameters (config/pose_estimation.yaml)."""

    cloud_topic: str = "/kinect/depth/points"
    image_topic: str = "/camera/image_raw"
    world_frame: str = "world"
    tf_timeout_s: float = 1.0
    input_timeout_s: float = 10.0         # wall clock: how long a request waits for its frame by default
    lazy_subscribe: bool = True
    static_tf_only: bool = True           # the sensors are fixed frames: /tf_static alone, not every /tf message
    # The depth estimator's sensor position (its visibility culling, normals) is the cloud frame's origin in the
    # world (a camera's optical frame); false, or a cloud in the world frame: features.viewpoint_xyz_m.
    viewpoint_from_cloud_frame: bool = True
    depth: dict = dataclasses.field(default_factory=dict)          # DepthPoseParams overrides of attempt 0
    depth_retry: List[dict] = dataclasses.field(default_factory=list)   # ... of attempts 1, 2, ...
    linemod: dict = dataclasses.field(default_factory=dict)
    # The pipeline's names for the same (its whole config loaded into the node's namespace): when set, they
    # replace depth and depth_retry, so the node estimates exactly as the pipeline does in process.
    vision: Optional[dict] = None
    vision_retry: Optional[List[dict]] = None
    # ~identify (several objects: rovi_vision.ros_identify.IdentifyConfig): library, params, linemod
    identify: dict = dataclasses.field(default_factory=dict)

    def validate(self):
        if not (self.tf_timeout_s >= 0 and self.input_timeout_s > 0):
            raise ValueError("tf_timeout_s must be >= 0 and input_timeout_s > 0")

    def depth_sets(self):
        """(overrides of attempt 0, overrides of attempts 1, 2, ...): vision / vision_retry where set, else
        depth / depth_retry."""
        return (self.depth if self.vision is None else self.vision,
                self.depth_retry if self.vision_retry is None else self.vision_retry)


class LatestInput:
    """The latest message of one topic, subscribed always or (lazy) only while a request waits for a frame."""

    def __init__(self, topic: str, msg_class, buff_size: int, lazy: bool):
        self.topic, self.msg_class, self.buff_size, self.lazy = topic, msg_class, buff_size, lazy
        self.cond = threading.Condition()
        self.msg, self.sub = None, None
        if not lazy:
            self._subscribe()

    def _subscribe(self):
        import rospy

        if self.sub is None:
            self.sub = rospy.Subscriber(self.topic, self.msg_class, self._on_msg, queue_size=1,
                                        buff_size=self.buff_size)

    def _on_msg(self, msg):
        with self.cond:
            self.msg = msg
            self.cond.notify_all()

    def _usable(self, newer_than) -> bool:
        return self.msg is not None and (newer_than.is_zero() or self.msg.header.stamp >= newer_than)

    def wait(self, newer_than, timeout_s: float):
        """The latest message stamped at or after ``newer_than`` (zero: any, the stored one first), or None when
        none arrives within ``timeout_s`` (wall clock: sim time may be paused)."""
        import rospy

        with self.cond:
            if self._usable(newer_than):
                return self.msg
        self._subscribe()
        deadline = time.monotonic() + timeout_s
        try:
            with self.cond:
                while not self._usable(newer_than):
                    left = deadline - time.monotonic()
                    if left <= 0 or rospy.is_shutdown():
                        return None
                    self.cond.wait(min(left, 0.1))
                return self.msg
        finally:
            if self.lazy and self.sub is not None:
                self.sub.unregister()
                self.sub = None


class PoseEstimationNode:
    def __init__(self, config: NodeConfig):
        import rospy
        import tf2_ros
        from rovi_msgs.msg import PoseEstimate
        from rovi_msgs.srv import EstimatePose
        from sensor_msgs.msg import Image, PointCloud2

        from rovi_vision import estimators

        self.config, self.lock = config, threading.Lock()
        self.viewpoint_world_m = None   # the last cloud's sensor position (world frame), see _input
        self.estimators = {
            "ransac": estimators.DepthEstimator.from_overrides(*config.depth_sets(), where="~depth"),
            "linemod": estimators.LinemodEstimator.from_overrides(config.linemod, "~linemod")}
        self.inputs = {"ransac": LatestInput(config.cloud_topic, PointCloud2, 2 ** 24, config.lazy_subscribe),
                       "linemod": LatestInput(config.image_topic, Image, 2 ** 22, config.lazy_subscribe)}
        self.tf_buffer = tf2_ros.Buffer()
        from ros_utils.static_tf import transform_listener
        self.tf_listener = transform_listener(self.tf_buffer, config.static_tf_only)
        self.pub = rospy.Publisher("~estimate", PoseEstimate, queue_size=10)
        self.cloud_pub = rospy.Publisher("~estimation_cloud", PointCloud2, queue_size=1)
        self.srv = rospy.Service("~estimate_pose", EstimatePose, self.handle)
        from ros_utils.params import load_config
        from rovi_vision.ros_identify import IdentifyConfig, IdentifyService
        self.identify = IdentifyService(self, load_config(IdentifyConfig, dict(config.identify), "~identify"))

    def _input(self, method, msg):
        """The message as the estimator's input: a world-frame (N,3) cloud or a BGR image; None without tf.
        For a cloud, self.viewpoint_world_m becomes its frame's origin in the world (None: the configured one)."""
        import rospy
        from ros_utils import transforms as tf
        from ros_utils.sim_client import cloud_to_array, image_to_array

        if method == "linemod":
            return np.ascontiguousarray(image_to_array(msg)[..., ::-1])
        try:
            ts = self.tf_buffer.lookup_transform(self.config.world_frame, msg.header.frame_id, msg.header.stamp,
                                                 rospy.Duration(self.config.tf_timeout_s))
        except tf2_errors() as error:
            rospy.logwarn_throttle(5.0, f"pose_estimation: no transform {self.config.world_frame} <- "
                                        f"{msg.header.frame_id}: {error}")
            return None
        world_T_cloud, points = tf.from_transform_msg(ts.transform), cloud_to_array(msg)
        sensor_frame = (self.config.viewpoint_from_cloud_frame
                        and msg.header.frame_id.lstrip("/") != self.config.world_frame)
        self.viewpoint_world_m = world_T_cloud[:3, 3].copy() if sensor_frame else None
        return points @ world_T_cloud[:3, :3].T + world_T_cloud[:3, 3] if len(points) else points

    def handle(self, req):
        import rospy

        error = request_error(req)
        if error is not None:             # before the lock: a malformed request never waits behind others
            rospy.logwarn_throttle(5.0, f"pose_estimation: malformed request: {error}")
            raise rospy.ServiceException(error)
        with self.lock:      # one estimate at a time: the estimators are not shared between threads
            return self._handle(req)

    def _handle(self, req):
        import rospy
        from rovi_msgs.srv import EstimatePoseResponse as R

        from rovi_vision import UnknownModelError
        from rovi_vision.ros_messages import cloud_msg, error_response, to_response

        method, model = req.method or "ransac", req.model_name
        seed = None if req.seed < 0 else int(req.seed)

        def fail(code, message, known=()):
            rospy.logwarn_throttle(5.0, f"pose_estimation: {method} {model}: {message}")
            return error_response(code, message, model, method, self.config.world_frame, rospy.Time.now(), known)

        if method not in self.estimators:
            return fail(R.UNKNOWN_METHOD, f"unknown method {method!r}; methods: {sorted(self.estimators)}")
        estimator = self.estimators[method]
        try:   # a bad model name fails before any waiting; the model is prepared before its frame is taken
            # (with the last cloud's sensor position: a fixed sensor's next cloud has the same)
            if method == "ransac":
                estimator.prepare(model, req.attempt, seed, self.viewpoint_world_m)
            else:
                estimator.detector(model)
        except UnknownModelError as error:
            return fail(R.UNKNOWN_MODEL, str(error), error.known)
        timeout_s = req.timeout_s if req.timeout_s > 0 else self.config.input_timeout_s
        msg = self.inputs[method].wait(req.newer_than, timeout_s)
        if msg is None:
            return fail(R.NO_INPUT, f"no message on {self.inputs[method].topic} stamped at or after "
                                    f"{req.newer_than.to_sec():.3f} s within {timeout_s:g} s")
        data = self._input(method, msg)
        if data is None:
            return fail(R.NO_TRANSFORM, f"no transform {self.config.world_frame} <- {msg.header.frame_id} at "
                                        f"{msg.header.stamp.to_sec():.3f} s")
        result = (estimator.estimate(data, model, req.attempt, seed, self.viewpoint_world_m) if method == "ransac"
                  else estimator.estimate(data, model, req.attempt, seed))
        out = to_response(result, self.config.world_frame, rospy.Time.now(), msg.header.stamp)
        self.pub.publish(out.estimate)
        if method == "ransac" and self.cloud_pub.get_num_connections() > 0:
            self.cloud_pub.publish(cloud_msg(data, self.config.world_frame, msg.header.stamp))
        return out


def tf2_errors():
    """tf2's lookup, connectivity and extrapolation errors (a tuple for ``except``)."""
    import tf2_ros

    return (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException,
            tf2_ros.InvalidArgumentException, tf2_ros.TimeoutException)
