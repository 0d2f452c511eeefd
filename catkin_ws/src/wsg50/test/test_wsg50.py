"""wsg50: configuration values (the gripper's links in the robot's URDF are checked in bullet_sim's
test_wsg50_urdf.py: the URDF is ur5_description's, a package above wsg50)."""
import numpy as np
import pytest

import wsg50


def test_config():
    np.testing.assert_array_equal(wsg50.EE_T_TCP[:3, 3], [0, 0.1507, 0])
    np.testing.assert_array_equal(wsg50.EE_T_TCP[:3, :3], np.eye(3))
    assert wsg50.FINGER_JOINT_NAMES == ("joint_r", "joint_l")
    assert wsg50.jaw_gap_m(0, 0) == pytest.approx(0.002) and wsg50.jaw_gap_m(0.05, 0.05) == pytest.approx(0.102)
    config = wsg50.load_config()
    assert config["wsg50_joint_effort_controller"]["joint_names"] == ["joint_r", "joint_l"]
