"""ur5_planner.urdf takes the arm joints from the URDF's chain link0 -> tcp, whatever their names (the UR names of a
real cell give the same robot)."""
import numpy as np
import pytest

import ur5_description
from ur5_planner.exceptions import UrdfError
from ur5_planner.urdf import parse_robot


def test_ur_joint_names_give_the_same_robot():
    default = parse_robot(ur5_description.urdf_xml())
    ur = parse_robot(ur5_description.urdf_xml(arm_joint_names=ur5_description.UR_ARM_JOINT_NAMES))
    assert default.arm_joint_names == ur5_description.ARM_JOINT_NAMES
    assert ur.arm_joint_names == ur5_description.UR_ARM_JOINT_NAMES
    assert ur.link_names == default.link_names and ur.passive_joints == default.passive_joints
    for a, b in zip(default.links, ur.links):
        assert (a.name, a.parent, a.arm_index) == (b.name, b.parent, b.arm_index)
        np.testing.assert_array_equal(a.parent_T_joint, b.parent_T_joint)
    np.testing.assert_array_equal(ur.q_min_rad, default.q_min_rad)
    np.testing.assert_array_equal(ur.qd_max_rad_s, default.qd_max_rad_s)


def test_a_urdf_without_the_tcp_chain_is_an_error():
    xml = ur5_description.urdf_xml().replace('link name="tcp"', 'link name="tcp_x"')
    with pytest.raises(UrdfError, match="tcp"):
        parse_robot(xml)
