"""sim_client message conversions (no master needed; the client itself is exercised by bullet_sim's workcell.test)."""
import numpy as np
import pytest
from sensor_msgs.msg import Image, PointCloud2, PointField

from ros_utils.sim_client import SimClientError, cloud_to_array, image_to_array


def test_images_convert_to_arrays():
    rgb = np.random.default_rng(1).integers(0, 255, (4, 5, 3), dtype=np.uint8)
    msg = Image(height=4, width=5, encoding="rgb8", step=15, data=rgb.tobytes())
    np.testing.assert_array_equal(image_to_array(msg), rgb)
    msg.encoding = "bgr8"
    np.testing.assert_array_equal(image_to_array(msg), rgb[..., ::-1])
    depth = np.linspace(0.5, 3.0, 20, dtype=np.float32).reshape(4, 5)
    msg = Image(height=4, width=5, encoding="32FC1", step=20, data=depth.astype("<f4").tobytes())
    np.testing.assert_array_equal(image_to_array(msg), depth)
    with pytest.raises(SimClientError):
        image_to_array(Image(height=1, width=1, encoding="yuv422", step=2, data=b"\0\0"))


def test_clouds_convert_and_drop_nan():
    pts = np.array([[0.1, 0.2, 1.0], [np.nan, np.nan, np.nan], [0.3, -0.1, 2.0]], dtype="<f4")
    fields = [PointField(name=n, offset=4 * i, datatype=PointField.FLOAT32, count=1) for i, n in enumerate("xyz")]
    msg = PointCloud2(height=1, width=3, fields=fields, point_step=12, row_step=36, data=pts.tobytes(),
                      is_dense=False)
    np.testing.assert_allclose(cloud_to_array(msg), pts[[0, 2]], rtol=1e-6)
    assert cloud_to_array(msg, keep_nan=True).shape == (3, 3)
    msg.fields = fields[:2]
    with pytest.raises(SimClientError):
        cloud_to_array(msg)


def test_robot_clients_take_their_joint_names_from_the_caller():
    """ros_utils holds no robot constants: the arm and gripper clients check the names they are given (before
    touching ROS)."""
    from ros_utils.sim_client import Ur5, Wsg50
    for bad in ((), ("joint1", "joint1")):
        with pytest.raises(ValueError, match="Ur5: joint_names"):
            Ur5(bad, "/arm")
    with pytest.raises(ValueError, match="Wsg50: need two finger joint names"):
        Wsg50(("joint_r",), lambda q_r, q_l: q_r + q_l, "/gripper")
    with pytest.raises(ValueError, match="callable jaw_gap_m"):
        Wsg50(("joint_r", "joint_l"), 0.002, "/gripper")
