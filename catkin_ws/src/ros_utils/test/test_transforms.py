"""ros_utils.transforms: round trips, conventions and bad input."""
import numpy as np
import pytest

from ros_utils import transforms as tf


def random_transforms(n, seed=1):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        q = rng.normal(size=4)
        yield tf.make_transform(rng.uniform(-2, 2, 3), quat_xyzw=q / np.linalg.norm(q))


def test_quaternion_matrix_round_trip():
    for T in random_transforms(500):
        xyz, q = tf.to_xyz_quat(T)
        np.testing.assert_allclose(tf.make_transform(xyz, quat_xyzw=q), T, atol=1e-12)
        assert q[3] >= 0.0


def test_rpy_round_trip_and_convention():
    for T in random_transforms(500, seed=2):
        xyz, rpy = tf.to_xyz_rpy(T)
        np.testing.assert_allclose(tf.make_transform(xyz, rpy=rpy), T, atol=1e-10)
    # URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll)
    r, p, y = 0.3, -0.4, 1.1
    expected = tf.rot_z(y)[:3, :3] @ tf.rot_y(p)[:3, :3] @ tf.rot_x(r)[:3, :3]
    np.testing.assert_allclose(tf.rpy_to_matrix((r, p, y)), expected, atol=1e-14)
    # A rotation of +90 deg about z maps x to y.
    np.testing.assert_allclose(tf.rot_z(np.pi / 2)[:3, :3] @ [1, 0, 0], [0, 1, 0], atol=1e-15)


def test_quaternion_order_is_xyzw():
    # 90 deg about z: (x, y, z, w) = (0, 0, sin 45, cos 45)
    q = tf.matrix_to_quat(tf.rot_z(np.pi / 2)[:3, :3])
    np.testing.assert_allclose(q, [0, 0, np.sqrt(0.5), np.sqrt(0.5)], atol=1e-15)


def test_invert_and_composition_rule():
    a_T_b, b_T_c = list(random_transforms(2, seed=3))
    np.testing.assert_allclose(tf.invert(a_T_b) @ a_T_b, np.eye(4), atol=1e-12)
    point_c = np.array([0.1, 0.2, 0.3, 1.0])
    np.testing.assert_allclose((a_T_b @ b_T_c) @ point_c, a_T_b @ (b_T_c @ point_c), atol=1e-12)


def test_bad_input_is_rejected_with_a_reason():
    with pytest.raises(tf.TransformError, match="unit quaternion"):
        tf.make_transform(quat_xyzw=(0, 0, 0, 2))
    with pytest.raises(tf.TransformError, match="NaN"):
        tf.make_transform((np.nan, 0, 0))
    reflection = np.diag([1.0, 1.0, -1.0, 1.0])
    with pytest.raises(tf.TransformError, match="reflection"):
        tf.check_rigid(reflection)
    sheared = np.eye(4)
    sheared[0, 1] = 0.1
    with pytest.raises(tf.TransformError, match="orthonormal"):
        tf.check_rigid(sheared)
    with pytest.raises(tf.TransformError, match="4x4"):
        tf.check_rigid(np.eye(3))


def test_pose_msg_round_trip():
    pytest.importorskip("geometry_msgs")
    for T in random_transforms(50, seed=4):
        np.testing.assert_allclose(tf.from_pose_msg(tf.to_pose_msg(T)), T, atol=1e-12)
        np.testing.assert_allclose(tf.from_transform_msg(tf.to_transform_msg(T)), T, atol=1e-12)
    msg = tf.to_pose_msg(np.eye(4))
    msg.orientation.w = 0.5
    with pytest.raises(tf.TransformError, match="orientation"):
        tf.from_pose_msg(msg)


def test_wrap_angle():
    np.testing.assert_allclose(tf.wrap_angle([np.pi, -np.pi, 3 * np.pi / 2, 0.1]),
                               [-np.pi, -np.pi, -np.pi / 2, 0.1], atol=1e-15)
