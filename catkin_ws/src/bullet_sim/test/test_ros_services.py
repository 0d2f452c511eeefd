"""The simulator's ROS conversions that need no master: the pose and twist limits and the ~contacts message
(SpawnModel's model_xml: test_model_xml.py)."""
import numpy as np
import pytest

from bullet_sim import ContactPoint, ModelError
from bullet_sim.ros_contacts import contacts_msg, robot_contact_groups
from bullet_sim.ros_services import check_pose_range, check_twist


def test_poses_beyond_the_position_limit_and_bad_twists_are_refused():
    T = np.eye(4)
    T[0, 3] = 1e6
    with pytest.raises(ModelError, match="beyond"):
        check_pose_range(T, "spawn 'm1'")
    assert check_pose_range(np.eye(4), "spawn 'm1'") is not None
    for twist in (np.full(6, np.nan), np.array([1e9, 0, 0, 0, 0, 0])):
        with pytest.raises(ModelError, match="twist"):
            check_twist(twist, "set_model_state 'm1'")


def _point(model_a, link_a, model_b, link_b, distance_m, force_n=1.0):
    return ContactPoint(model_a, link_a, model_b, link_b, distance_m, force_n, np.array([0.1, 0.2, 0.3]))


def test_contacts_group_by_link_pair_and_leave_out_the_table_and_self_contacts():
    points = [_point("ur5", "wsg50_tip_l", "milk1", "milk_link", -0.001),
              _point("ur5", "link0", "table", "table_link", -0.0001),
              _point("ur5", "link3", "ur5", "link5", -0.002),
              _point("ur5", "wsg50_tip_l", "milk1", "milk_link", 0.0, 2.5),
              _point("ur5", "link4", "crate1", "crate_link", -0.003)]
    groups = robot_contact_groups(points, "ur5", ignore_models=("table",))
    assert list(groups) == [("wsg50_tip_l", "milk1", "milk_link"), ("link4", "crate1", "crate_link")]
    msg = contacts_msg(groups, "ur5", 1.25)
    assert msg.header.stamp.to_sec() == 1.25 and msg.header.frame_id == "world"
    first, second = msg.states
    assert first.collision1_name == "ur5::wsg50_tip_l::collision"
    assert first.collision2_name == "milk1::milk_link::collision"
    assert first.depths == [0.001, 0.0] and len(first.contact_positions) == 2
    assert first.contact_positions[0].z == 0.3 and "2.500" in first.info
    assert second.collision2_name == "crate1::crate_link::collision" and second.depths == [0.003]
    assert robot_contact_groups(points[1:3], "ur5", ("table",)) == {}
