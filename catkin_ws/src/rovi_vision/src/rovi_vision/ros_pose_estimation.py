"""ROS adapter of rovi_vision.estimators for pose_estimation_node (imported by the node only: uses rospy).

PoseEstimationNode serves rovi_msgs/EstimatePose on ~estimate_pose and publishes each result on ~estimate: method
"ransac" (default) runs the DepthEstimator on the latest cloud of config.cloud_topic, transformed to
config.world_frame with tf2; "linemod" the LinemodEstimator on the latest image of config.image_topic.
"""
import dataclasses
import threading

import numpy as np


@dataclasses.dataclass
class NodeConfig:
    """The node's private parameters (config/pose_estimation.yaml)."""

    cloud_topic: str = "/kinect/depth/points"
    image_topic: str = "/camera/image_raw"
    world_frame: str = "world"
    tf_timeout_s: float = 1.0
    depth: dict = dataclasses.field(default_factory=dict)
    linemod: dict = dataclasses.field(default_factory=dict)


class PoseEstimationNode:
    def __init__(self, config: NodeConfig):
        import rospy
        import tf2_ros
        from rovi_msgs.msg import PoseEstimate
        from rovi_msgs.srv import EstimatePose
        from sensor_msgs.msg import Image, PointCloud2

        from rovi_vision import estimators

        self.config, self.lock, self.latest = config, threading.Lock(), {}
        self.estimators = {"ransac": estimators.DepthEstimator.from_overrides(config.depth, where="~depth"),
                           "linemod": estimators.LinemodEstimator.from_overrides(config.linemod, "~linemod")}
        self.topics = {"ransac": config.cloud_topic, "linemod": config.image_topic}
        self.tf_buffer = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        self.pub = rospy.Publisher("~estimate", PoseEstimate, queue_size=10)
        rospy.Subscriber(config.cloud_topic, PointCloud2, self._store, "ransac", queue_size=1, buff_size=2 ** 24)
        rospy.Subscriber(config.image_topic, Image, self._store, "linemod", queue_size=1, buff_size=2 ** 22)
        self.srv = rospy.Service("~estimate_pose", EstimatePose, self.handle)

    def _store(self, msg, method):
        with self.lock:
            self.latest[method] = msg

    def _input(self, method, msg):
        """The message as the estimator's input: a world-frame (N,3) cloud or a BGR image."""
        import rospy
        from ros_utils import transforms as tf
        from ros_utils.sim_client import cloud_to_array, image_to_array

        if method == "linemod":
            return np.ascontiguousarray(image_to_array(msg)[..., ::-1])
        try:
            ts = self.tf_buffer.lookup_transform(self.config.world_frame, msg.header.frame_id, msg.header.stamp,
                                                 rospy.Duration(self.config.tf_timeout_s))
        except Exception as error:  # tf2's lookup, connectivity and extrapolation errors
            raise RuntimeError(f"no transform {self.config.world_frame} <- {msg.header.frame_id}: {error}")
        world_T_cloud, points = tf.from_transform_msg(ts.transform), cloud_to_array(msg)
        return points @ world_T_cloud[:3, :3].T + world_T_cloud[:3, 3] if len(points) else points

    def handle(self, req):
        import rospy
        from rovi_msgs.srv import EstimatePoseResponse

        from ros_utils import transforms as tf
        from rovi_vision import UnknownModelError

        method, out = req.method or "ransac", EstimatePoseResponse()
        e = out.estimate
        e.model_name, e.method, e.header.frame_id, e.header.stamp = req.model_name, method, self.config.world_frame, \
            rospy.Time.now()
        e.pose = tf.to_pose_msg(np.eye(4))
        if method not in self.estimators:
            out.success, out.status_message = False, f"unknown method {method!r}; methods: {sorted(self.estimators)}"
            return out
        estimator = self.estimators[method]
        try:
            (estimator.prepare if method == "ransac" else estimator.detector)(req.model_name)  # bad model first
            with self.lock:
                msg = self.latest.get(method)
            if msg is None:
                e.found, e.reason = False, f"no {'image' if method == 'linemod' else 'cloud'} received on " \
                                           f"{self.topics[method]} yet"
                e.x = e.y = e.yaw = float("nan")
            else:
                raw = estimator.estimate(self._input(method, msg), req.model_name).raw
                e.found, e.reason, e.x, e.y, e.yaw = raw.found, raw.reason, raw.x_m, raw.y_m, raw.yaw_rad
                e.fitness = raw.fitness if method == "ransac" else raw.score
                e.runtime_s = raw.runtime_s
                if raw.found:
                    e.pose = tf.to_pose_msg(raw.world_T_obj)
        except UnknownModelError as error:
            out.success, out.status_message = False, str(error)
            return out
        except RuntimeError as error:
            rospy.logwarn_throttle(5.0, f"pose_estimation: {method} {req.model_name}: {error}")
            out.success, out.status_message = False, str(error)
            return out
        out.success, out.status_message = True, "found" if e.found else f"not found: {e.reason}"
        self.pub.publish(e)
        return out
