"""Rigid transforms: numpy 4x4 <-> geometry_msgs Pose/Transform <-> xyz + rpy / quaternion.

Naming rule (the report's): ``a_T_b`` maps coordinates expressed in frame b into frame a, so
``a_T_b @ b_T_c == a_T_c``. Every quaternion in this project is stored x, y, z, w (ROS and pybullet
order); this is the only module that converts between quaternions and matrices.

rpy is the URDF/ROS fixed-axis convention: R = Rz(yaw) @ Ry(pitch) @ Rx(roll).
"""
from __future__ import annotations

import numpy as np

RIGID_TOLERANCE = 1e-6
UNIT_QUATERNION_TOLERANCE = 1e-3


class TransformError(ValueError):
    """A matrix, quaternion or vector that is not a valid rigid transform input."""


def _vector(value, size: int, what: str) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.shape != (size,):
        raise TransformError(f"{what}: expected {size} values, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise TransformError(f"{what}: contains NaN or inf: {array.tolist()}")
    return array


def check_rigid(T, what: str = "transform", tol: float = RIGID_TOLERANCE) -> np.ndarray:
    """Return T as a float 4x4 array, or raise TransformError saying why it is not rigid."""
    T = np.asarray(T, dtype=float)
    if T.shape != (4, 4):
        raise TransformError(f"{what}: expected a 4x4 matrix, got shape {T.shape}")
    if not np.all(np.isfinite(T)):
        raise TransformError(f"{what}: contains NaN or inf")
    if not np.allclose(T[3], (0.0, 0.0, 0.0, 1.0), atol=tol):
        raise TransformError(f"{what}: last row is {T[3].tolist()}, expected [0, 0, 0, 1]")
    R = T[:3, :3]
    orthogonality = np.abs(R.T @ R - np.eye(3)).max()
    if orthogonality > tol:
        raise TransformError(f"{what}: rotation is not orthonormal (|R^T R - I| = {orthogonality:.2e})")
    if np.linalg.det(R) < 0.0:
        raise TransformError(f"{what}: rotation has det -1 (a reflection, not a rotation)")
    return T


def check_unit_quaternion(quat_xyzw, what: str = "quaternion",
                          tol: float = UNIT_QUATERNION_TOLERANCE) -> np.ndarray:
    """Return the quaternion (x, y, z, w) normalised, or raise if it is not unit within tol."""
    q = _vector(quat_xyzw, 4, what)
    norm = np.linalg.norm(q)
    if abs(norm - 1.0) > tol:
        raise TransformError(f"{what}: not a unit quaternion (norm {norm:.6f}): {q.tolist()}")
    return q / norm


def quat_to_matrix(quat_xyzw) -> np.ndarray:
    """3x3 rotation matrix of a unit quaternion (x, y, z, w)."""
    x, y, z, w = check_unit_quaternion(quat_xyzw)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def matrix_to_quat(R) -> np.ndarray:
    """Unit quaternion (x, y, z, w), w >= 0, of a 3x3 rotation matrix (Shepperd's method)."""
    R = np.asarray(R, dtype=float)
    if R.shape != (3, 3):
        raise TransformError(f"rotation: expected 3x3, got shape {R.shape}")
    trace = np.trace(R)
    if trace > 0.0:
        s = 2.0 * np.sqrt(trace + 1.0)
        q = [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s]
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = [0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s, (R[2, 1] - R[1, 2]) / s]
    elif R[1, 1] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        q = [(R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s, (R[0, 2] - R[2, 0]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        q = [(R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s, (R[1, 0] - R[0, 1]) / s]
    q = np.asarray(q)
    q /= np.linalg.norm(q)
    return -q if q[3] < 0.0 else q


def rpy_to_matrix(rpy) -> np.ndarray:
    """3x3 rotation of fixed-axis roll, pitch, yaw [rad]: Rz(yaw) Ry(pitch) Rx(roll)."""
    roll, pitch, yaw = _vector(rpy, 3, "rpy")
    cr, sr, cp, sp, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def matrix_to_rpy(R) -> np.ndarray:
    """Fixed-axis roll, pitch, yaw [rad] of a 3x3 rotation (pitch in [-pi/2, pi/2])."""
    R = np.asarray(R, dtype=float)
    pitch = np.arctan2(-R[2, 0], np.hypot(R[0, 0], R[1, 0]))
    if np.hypot(R[0, 0], R[1, 0]) < 1e-12:  # gimbal lock: put everything in yaw
        return np.array([0.0, pitch, np.arctan2(-R[0, 1], R[1, 1])])
    return np.array([np.arctan2(R[2, 1], R[2, 2]), pitch, np.arctan2(R[1, 0], R[0, 0])])


def make_transform(xyz=(0.0, 0.0, 0.0), rpy=None, quat_xyzw=None, R=None) -> np.ndarray:
    """4x4 transform from a translation and at most one of rpy, quaternion (x, y, z, w) or 3x3 R."""
    if sum(v is not None for v in (rpy, quat_xyzw, R)) > 1:
        raise TransformError("make_transform: give at most one of rpy, quat_xyzw, R")
    T = np.eye(4)
    T[:3, 3] = _vector(xyz, 3, "xyz")
    if rpy is not None:
        T[:3, :3] = rpy_to_matrix(rpy)
    elif quat_xyzw is not None:
        T[:3, :3] = quat_to_matrix(quat_xyzw)
    elif R is not None:
        T[:3, :3] = np.asarray(R, dtype=float)
        check_rigid(T, "make_transform(R=...)")
    return T


def translation(x: float = 0.0, y: float = 0.0, z: float = 0.0) -> np.ndarray:
    return make_transform((x, y, z))


def rot_x(angle_rad: float) -> np.ndarray:
    return make_transform(rpy=(angle_rad, 0.0, 0.0))


def rot_y(angle_rad: float) -> np.ndarray:
    return make_transform(rpy=(0.0, angle_rad, 0.0))


def rot_z(angle_rad: float) -> np.ndarray:
    return make_transform(rpy=(0.0, 0.0, angle_rad))


def invert(T) -> np.ndarray:
    """Inverse of a rigid transform (R^T, -R^T t), exact and cheaper than np.linalg.inv."""
    T = np.asarray(T, dtype=float)
    inv = np.eye(4)
    inv[:3, :3] = T[:3, :3].T
    inv[:3, 3] = -T[:3, :3].T @ T[:3, 3]
    return inv


def to_xyz_quat(T):
    """(xyz (3,), quat_xyzw (4,)) of a rigid 4x4 transform."""
    T = check_rigid(T)
    return T[:3, 3].copy(), matrix_to_quat(T[:3, :3])


def to_xyz_rpy(T):
    """(xyz (3,), rpy (3,)) of a rigid 4x4 transform."""
    T = check_rigid(T)
    return T[:3, 3].copy(), matrix_to_rpy(T[:3, :3])


def yaw_of(T) -> float:
    """Rotation about world z of the transform's x axis [rad], in (-pi, pi]."""
    T = np.asarray(T, dtype=float)
    return float(np.arctan2(T[1, 0], T[0, 0]))


def rotation_angle(R) -> float:
    """Angle [rad] of a 3x3 rotation (the geodesic distance to identity)."""
    R = np.asarray(R, dtype=float)
    return float(np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)))


def wrap_angle(angle_rad):
    """Wrap angles to [-pi, pi)."""
    return (np.asarray(angle_rad) + np.pi) % (2.0 * np.pi) - np.pi


# --- geometry_msgs conversions (imported lazily so the numpy part needs no ROS) -------------------

def to_pose_msg(T):
    """geometry_msgs/Pose of a rigid 4x4 transform."""
    from geometry_msgs.msg import Point, Pose, Quaternion
    xyz, q = to_xyz_quat(T)
    return Pose(position=Point(*xyz), orientation=Quaternion(*q))


def _from_vector_quaternion_msgs(vector, quaternion, vector_what: str, quaternion_what: str) -> np.ndarray:
    """4x4 transform of a geometry_msgs Point/Vector3 and Quaternion, each checked (TransformError naming it)."""
    return make_transform(_vector((vector.x, vector.y, vector.z), 3, vector_what),
                          quat_xyzw=check_unit_quaternion((quaternion.x, quaternion.y, quaternion.z, quaternion.w),
                                                          quaternion_what))


def from_pose_msg(pose, what: str = "pose") -> np.ndarray:
    """4x4 transform of a geometry_msgs/Pose; raises TransformError on NaN or a non-unit quaternion."""
    return _from_vector_quaternion_msgs(pose.position, pose.orientation, f"{what}.position", f"{what}.orientation")


def to_transform_msg(T):
    """geometry_msgs/Transform of a rigid 4x4 transform."""
    from geometry_msgs.msg import Quaternion, Transform, Vector3
    xyz, q = to_xyz_quat(T)
    return Transform(translation=Vector3(*xyz), rotation=Quaternion(*q))


def from_transform_msg(transform, what: str = "transform") -> np.ndarray:
    """4x4 transform of a geometry_msgs/Transform."""
    return _from_vector_quaternion_msgs(transform.translation, transform.rotation, f"{what}.translation",
                                        f"{what}.rotation")


def to_transform_stamped(T, parent_frame: str, child_frame: str, stamp=None):
    """geometry_msgs/TransformStamped parent_T_child."""
    from geometry_msgs.msg import TransformStamped
    msg = TransformStamped()
    msg.header.frame_id = parent_frame
    if stamp is not None:
        msg.header.stamp = stamp
    msg.child_frame_id = child_frame
    msg.transform = to_transform_msg(T)
    return msg
