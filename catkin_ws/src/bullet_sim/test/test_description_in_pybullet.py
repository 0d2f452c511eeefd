"""ur5_description's committed URDF loaded in pybullet: at the spec's home pose (workcell-spec 1.3) the TCP is where the
spec puts it, and the gripper's jaw gap follows the finger joints with the TCP centred between the pads.

This check lives in bullet_sim because pybullet's forward kinematics is its independent reference and bullet_sim is
the only package that imports pybullet; the URDF's own checks stay in ur5_description/test/test_description.py
(which also checks HOME_Q_RAD against the spec).
"""
import numpy as np
import pybullet as p
import pytest

import ur5_description


@pytest.fixture()
def pybullet_robot():
    client = p.connect(p.DIRECT)
    body = p.loadURDF(str(ur5_description.URDF_PATH), useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE,
                      physicsClientId=client)
    info = [p.getJointInfo(body, i, physicsClientId=client) for i in range(p.getNumJoints(body, physicsClientId=client))]
    joints = {row[1].decode(): row[0] for row in info}
    links = {row[12].decode(): row[0] for row in info}
    yield client, body, joints, links
    p.disconnect(client)


def _position(client, body, link):
    return np.array(p.getLinkState(body, link, computeForwardKinematics=1, physicsClientId=client)[4])


def test_home_pose_and_jaw_gap_in_pybullet(pybullet_robot):
    client, body, joints, links = pybullet_robot
    for k, value in enumerate(ur5_description.HOME_Q_RAD):
        p.resetJointState(body, joints[f"joint{k + 1}"], value, physicsClientId=client)
    # workcell-spec 1.3: home TCP in world
    np.testing.assert_allclose(_position(client, body, links["tcp"]), [0.2909, 0.8482, 1.0211], atol=2e-4)
    pad_thickness = 0.0113
    for q_finger, gap in ((0.0, 0.002), (0.05, 0.102), (0.02, 0.042)):
        p.resetJointState(body, joints["joint_r"], q_finger, physicsClientId=client)
        p.resetJointState(body, joints["joint_l"], q_finger, physicsClientId=client)
        tip_r = _position(client, body, links["wsg50_tip_r"])
        tip_l = _position(client, body, links["wsg50_tip_l"])
        assert np.linalg.norm(tip_r - tip_l) - pad_thickness == pytest.approx(gap, abs=1e-6)
        # the tcp lies on the centre line between the pads, within the pads' length along the approach axis
        tcp = _position(client, body, links["tcp"])
        offset = tcp - (tip_r + tip_l) / 2
        assert abs(np.dot(offset, tip_r - tip_l)) < 1e-6
        assert np.linalg.norm(offset) < 0.053 / 2
