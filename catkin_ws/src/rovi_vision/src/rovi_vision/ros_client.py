"""Python client of the pose-estimation node (imports rospy: for nodes only, e.g. the orchestrator).

    estimator = RemoteEstimator("/pose_estimation")
    result = estimator.estimate("milk", "ransac", seed=0, attempt=0, newer_than_s=rospy.get_time())
    result.found, result.status, result.world_T_obj, result.score, result.reason, result.runtime_s, result.cloud_points

The result is a ``rovi_vision.estimators.EstimatorResult``, as ``DepthEstimator.estimate`` returns in process
(``raw``: the service response). Errors raise: an unknown model ``UnknownModelError`` (as in process), an unknown
method ``ConfigError``, no frame or no tf ``EstimatorInputError`` (``code``: EstimatePose's NO_INPUT or
NO_TRANSFORM), an unreachable node ``EstimatorUnavailableError``.
"""
from __future__ import annotations

from typing import Optional

from rovi_vision.estimators import EstimatorResult
from rovi_vision.exceptions import EstimatorInputError, EstimatorUnavailableError, UnknownModelError


class RemoteEstimator:
    """``~estimate_pose`` of the pose-estimation node under ``ns`` (waits up to ``timeout_wall_s`` for it)."""

    def __init__(self, ns: str = "/pose_estimation", timeout_wall_s: float = 60.0):
        import rospy
        from rovi_msgs.srv import EstimatePose

        self.service = f"{ns.rstrip('/')}/estimate_pose"
        try:
            rospy.wait_for_service(self.service, timeout=timeout_wall_s)
        except rospy.ROSException as error:
            raise EstimatorUnavailableError(f"RemoteEstimator: no service {self.service} within {timeout_wall_s} "
                                            "s") from error
        self._call = rospy.ServiceProxy(self.service, EstimatePose)

    def estimate(self, model_name: str, method: str = "ransac", seed: Optional[int] = None, attempt: int = 0,
                 newer_than_s: float = 0.0, timeout_s: float = 0.0) -> EstimatorResult:
        """Estimate ``model_name`` on the node: RANSAC seed ``seed`` (None: the parameter set's), parameter set of
        retry ``attempt``, on a frame stamped at or after ``newer_than_s`` (ROS time [s]; 0: the latest), waiting
        up to ``timeout_s`` (0: the node's default)."""
        import rospy
        from ros_utils.params import ConfigError
        from rovi_msgs.srv import EstimatePoseRequest, EstimatePoseResponse as R

        from rovi_vision.ros_messages import from_response

        request = EstimatePoseRequest(model_name=model_name, method=method, seed=-1 if seed is None else int(seed),
                                      attempt=int(attempt), newer_than=rospy.Time.from_sec(float(newer_than_s)),
                                      timeout_s=float(timeout_s))
        try:
            res = self._call(request)
        except (rospy.ServiceException, rospy.ROSException) as error:
            raise EstimatorUnavailableError(f"RemoteEstimator: {self.service}: {error}") from error
        if res.error == R.OK:
            return from_response(res)
        if res.error == R.UNKNOWN_MODEL:
            raise UnknownModelError(model_name, res.known_models)
        if res.error == R.UNKNOWN_METHOD:
            raise ConfigError(f"pose_estimation node: {res.status_message}")
        if res.error in (R.NO_INPUT, R.NO_TRANSFORM):
            raise EstimatorInputError(res.error, f"pose_estimation node: {res.status_message}")
        raise EstimatorUnavailableError(f"pose_estimation node: error code {res.error}: {res.status_message}")
