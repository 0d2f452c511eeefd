"""ROS conversions of the pose-estimation service (message modules only; no rospy, no master needed). The node
(``ros_pose_estimation``) and the client (``ros_client``) share them, so both ends read and write the same fields:
an ``estimators.EstimatorResult`` <-> rovi_msgs/EstimatePose's response, and world-frame clouds as PointCloud2."""
from __future__ import annotations

import math

import numpy as np

from ros_utils import transforms as tf
from rovi_vision.estimators import EstimateStatus, EstimatorResult

_NAN_POSE = np.full((4, 4), np.nan)


def to_response(result: EstimatorResult, world_frame: str, stamp, input_stamp):
    """rovi_msgs/EstimatePoseResponse (error OK) of an estimate."""
    from rovi_msgs.srv import EstimatePoseResponse

    res = EstimatePoseResponse(success=True, error=EstimatePoseResponse.OK, status=int(result.status),
                               status_name=result.status.name, cloud_points=int(result.cloud_points),
                               input_stamp=input_stamp, cpu_s=result.cpu_s, rmse_m=result.rmse_m,
                               noise_sigma_m=result.noise_sigma_m)
    res.status_message = "found" if result.found else f"not found: {result.reason or result.status.name}"
    e = res.estimate
    e.header.frame_id, e.header.stamp = world_frame, stamp
    e.model_name, e.method, e.found, e.reason = result.model_name, result.method, result.found, result.reason
    e.fitness, e.runtime_s = result.score, result.runtime_s
    if result.found:
        e.pose = tf.to_pose_msg(result.world_T_obj)
        e.x, e.y, e.yaw = (float(result.world_T_obj[0, 3]), float(result.world_T_obj[1, 3]),
                           tf.yaw_of(result.world_T_obj))
    else:
        e.pose = tf.to_pose_msg(np.eye(4))
        e.x = e.y = e.yaw = math.nan
    return res


def error_response(error: int, message: str, model_name: str, method: str, world_frame: str, stamp,
                   known_models=()):
    """rovi_msgs/EstimatePoseResponse for a request that did not run (``error`` one of its codes)."""
    from rovi_msgs.srv import EstimatePoseResponse

    res = EstimatePoseResponse(success=False, error=error, status_message=message,
                               status=int(EstimateStatus.empty_input), status_name=EstimateStatus.empty_input.name,
                               known_models=list(known_models), rmse_m=math.nan, noise_sigma_m=math.nan)
    e = res.estimate
    e.header.frame_id, e.header.stamp = world_frame, stamp
    e.model_name, e.method, e.found, e.reason = model_name, method, False, message
    e.pose = tf.to_pose_msg(np.eye(4))
    e.x = e.y = e.yaw = math.nan
    return res


def from_response(res) -> EstimatorResult:
    """The EstimatorResult of a successful response (raw: the response itself; world_T_obj NaN unless found)."""
    e = res.estimate
    status = EstimateStatus(res.status)
    pose = tf.from_pose_msg(e.pose, "estimate.pose") if status == EstimateStatus.found else _NAN_POSE.copy()
    return EstimatorResult(e.method, e.model_name, status, e.reason, pose, e.fitness, e.runtime_s, res.cpu_s,
                           rmse_m=res.rmse_m, noise_sigma_m=res.noise_sigma_m, cloud_points=res.cloud_points,
                           raw=res)


def cloud_msg(points_xyz, frame_id: str, stamp):
    """An unorganised sensor_msgs/PointCloud2 (float32 x, y, z) of (N, 3) points."""
    from sensor_msgs.msg import PointCloud2, PointField

    points = np.ascontiguousarray(np.asarray(points_xyz, dtype="<f4").reshape(-1, 3))
    fields = [PointField(name=n, offset=4 * i, datatype=PointField.FLOAT32, count=1) for i, n in enumerate("xyz")]
    msg = PointCloud2(height=1, width=len(points), fields=fields, is_bigendian=False, point_step=12,
                      row_step=12 * len(points), data=points.tobytes(), is_dense=bool(np.isfinite(points).all()))
    msg.header.frame_id, msg.header.stamp = frame_id, stamp
    return msg


def detections_msg(detections, method: str, world_frame: str, stamp, runtime_s: float = math.nan):
    """rovi_msgs/PoseEstimateArray of identification detections (rovi_vision.depth.identify.Detection or the
    LineMod equivalent: label, world_T_obj, score). An "unknown" one has found false, its pose at the centroid of
    what was seen, yaw NaN."""
    from rovi_msgs.msg import PoseEstimate, PoseEstimateArray

    out = PoseEstimateArray()
    out.header.frame_id, out.header.stamp = world_frame, stamp
    for d in detections:
        e = PoseEstimate()
        e.header = out.header
        T = np.asarray(d.world_T_obj, float)
        known = d.label != "unknown"
        e.model_name, e.method, e.found = d.label, method, known
        e.reason = "" if known else (f"no model scores >= the threshold; best "
                                     f"{max(d.scores_by_model.items(), key=lambda kv: kv[1], default=('-', 0.0))}")
        e.pose = tf.to_pose_msg(T)
        e.x, e.y = float(T[0, 3]), float(T[1, 3])
        e.yaw = tf.yaw_of(T) if known else math.nan
        e.fitness, e.runtime_s = float(d.score), float(runtime_s)
        out.estimates.append(e)
    return out


def detections_from_msg(msg):
    """(label, world_T_obj, score) per estimate of a PoseEstimateArray."""
    return [(e.model_name, tf.from_pose_msg(e.pose, "estimate.pose"), e.fitness) for e in msg.estimates]
