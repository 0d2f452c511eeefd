"""ROS adapter of the multi-object identification for pose_estimation_node (imported by the node only: uses rospy).

``IdentifyService`` serves rovi_msgs/Identify on ~identify beside the node's ~estimate_pose (which it leaves as it
is): method "ransac" runs rovi_vision.depth.identify's Identifier on the node's latest world-frame cloud, "linemod"
the multi-model LineMod (rovi_vision.rgb.identify) on the latest top-camera image; the library is the request's
(empty: ``~identify/library``, empty there too: the graspable models). Each result is published on ~estimates
(rovi_msgs/PoseEstimateArray). The request limits are ~estimate_pose's (timeout_s in [0, 60] s, names <= 64
characters, at most MAX_LIBRARY models): a malformed request is a service error before any wait.
"""
from __future__ import annotations

import dataclasses
import time
from typing import Dict, List, Optional, Tuple

MAX_LIBRARY = 32


@dataclasses.dataclass
class IdentifyConfig:
    """The node's ~identify parameters."""

    library: List[str] = dataclasses.field(default_factory=list)   # default library (empty: the graspable models)
    params: dict = dataclasses.field(default_factory=dict)         # rovi_vision.depth.identify.IdentifyParams
    linemod: dict = dataclasses.field(default_factory=dict)        # rovi_vision.rgb.identify.MultiLinemodParams


def request_error(req) -> Optional[str]:
    """Why an Identify request is malformed, or None."""
    from rovi_vision.ros_pose_estimation import MAX_INPUT_TIMEOUT_S, MAX_NAME_CHARS

    if len(req.method) > MAX_NAME_CHARS:
        return f"method has {len(req.method)} characters, more than {MAX_NAME_CHARS}"
    if len(req.library) > MAX_LIBRARY:
        return f"library lists {len(req.library)} models, more than {MAX_LIBRARY}"
    for name in req.library:
        if len(name) > MAX_NAME_CHARS:
            return f"library name has {len(name)} characters, more than {MAX_NAME_CHARS} ({name[:40]!r}...)"
    if not 0.0 <= req.timeout_s <= MAX_INPUT_TIMEOUT_S:
        return f"timeout_s {req.timeout_s!r} is outside [0, {MAX_INPUT_TIMEOUT_S:g}] s (0: the node's default)"
    return None


class IdentifyService:
    """~identify and ~estimates of the pose-estimation node (``node``: its inputs, tf and lock)."""

    def __init__(self, node, config: IdentifyConfig):
        import rospy
        from rovi_msgs.msg import PoseEstimateArray
        from rovi_msgs.srv import Identify

        self.node, self.config = node, config
        self._identifiers: Dict[Tuple[str, Tuple[str, ...], Optional[tuple]], object] = {}
        self.pub = rospy.Publisher("~estimates", PoseEstimateArray, queue_size=10)
        self.srv = rospy.Service("~identify", Identify, self.handle)

    def identifier(self, method: str, library: Tuple[str, ...], viewpoint):
        """The method's identifier for this library (and, for depth, sensor position), built once."""
        from ros_utils.params import load_config

        key = (method, library, None if viewpoint is None else tuple(round(float(v), 3) for v in viewpoint))
        if key not in self._identifiers:
            if method == "ransac":
                from rovi_vision.depth import identify
                depth = self.node.estimators["ransac"].estimator(0, None, viewpoint).params
                params = load_config(identify.IdentifyParams, dict(self.config.params), "~identify/params")
                self._identifiers[key] = identify.Identifier(library or None, params, depth)
            else:
                from rovi_vision.rgb import identify as rgb_identify
                params = load_config(rgb_identify.MultiLinemodParams, dict(self.config.linemod), "~identify/linemod")
                self._identifiers[key] = rgb_identify.MultiLinemod(self.node.estimators["linemod"],
                                                                   library or None, params)
        return self._identifiers[key]

    def handle(self, req):
        import rospy

        error = request_error(req)
        if error is not None:
            rospy.logwarn_throttle(5.0, f"pose_estimation: malformed identify request: {error}")
            raise rospy.ServiceException(error)
        with self.node.lock:
            return self._handle(req)

    def _handle(self, req):
        import rospy
        from rovi_msgs.srv import IdentifyResponse as R

        from rovi_vision import UnknownModelError
        from rovi_vision.ros_messages import detections_msg

        method = req.method or "ransac"
        library = tuple(req.library) or tuple(self.config.library)
        frame = self.node.config.world_frame

        def fail(code, message, known=()):
            rospy.logwarn_throttle(5.0, f"pose_estimation: identify {method}: {message}")
            res = R(success=False, error=code, status_message=message, known_models=list(known))
            res.estimates.header.frame_id, res.estimates.header.stamp = frame, rospy.Time.now()
            return res

        if method not in self.node.inputs:
            return fail(R.UNKNOWN_METHOD, f"unknown method {method!r}; methods: {sorted(self.node.inputs)}")
        try:
            identifier = self.identifier(method, library, self.node.viewpoint_world_m)
            identifier.prepare()
        except UnknownModelError as error:
            return fail(R.UNKNOWN_MODEL, str(error), error.known)
        timeout_s = req.timeout_s if req.timeout_s > 0 else self.node.config.input_timeout_s
        msg = self.node.inputs[method].wait(req.newer_than, timeout_s)
        if msg is None:
            return fail(R.NO_INPUT, f"no message on {self.node.inputs[method].topic} stamped at or after "
                                    f"{req.newer_than.to_sec():.3f} s within {timeout_s:g} s")
        data = self.node._input(method, msg)
        if data is None:
            return fail(R.NO_TRANSFORM, f"no transform {frame} <- {msg.header.frame_id}")
        if method == "ransac" and self.node.viewpoint_world_m is not None:
            identifier = self.identifier(method, library, self.node.viewpoint_world_m)
        start = time.perf_counter()
        detections = identifier.identify(data)
        runtime_s = time.perf_counter() - start
        res = R(success=True, error=R.OK, status_message=f"{len(detections)} object(s)", input_stamp=msg.header.stamp,
                runtime_s=runtime_s)
        res.estimates = detections_msg(detections, method, frame, msg.header.stamp, runtime_s)
        self.pub.publish(res.estimates)
        return res
