"""ur5_dynamics' forward kinematics (fwd_kin to the flange, fwd_kin_tcp to the TCP) against the link poses pybullet
computes from ur5_description's URDF, at 200 random joint positions: within 1e-6.

This check lives in bullet_sim because pybullet's forward kinematics is its independent reference and bullet_sim is
the only package that imports pybullet; ur5_dynamics' own kinematics checks (against a DH table) stay in
ur5_dynamics/test/test_kinematics.py.
"""
import numpy as np
import pybullet as p

import ur5_description
import ur5_dynamics as u


def test_fwd_kin_matches_urdf_in_pybullet():
    client = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(ur5_description.URDF_PATH), useFixedBase=True, physicsClientId=client)
        info = [p.getJointInfo(body, i, physicsClientId=client) for i in range(p.getNumJoints(body, physicsClientId=client))]
        joints = {row[1].decode(): row[0] for row in info}
        links = {row[12].decode(): row[0] for row in info}

        def pose(link):
            state = p.getLinkState(body, links[link], computeForwardKinematics=1, physicsClientId=client)
            T = np.eye(4)
            T[:3, :3] = np.reshape(p.getMatrixFromQuaternion(state[5]), (3, 3))
            T[:3, 3] = state[4]
            return T

        for q in np.random.default_rng(2).uniform(u.Q_MIN, u.Q_MAX, size=(200, 6)):
            for name, value in zip(u.JOINT_NAMES, q):
                p.resetJointState(body, joints[name], value, physicsClientId=client)
            base_T_ee = np.linalg.inv(pose("link0")) @ pose("ee")
            # pybullet keeps link world transforms in single precision (errors ~1e-7 at 1 m)
            np.testing.assert_allclose(u.fwd_kin(q), base_T_ee, atol=1e-6)
            np.testing.assert_allclose(u.fwd_kin_tcp(q), np.linalg.inv(pose("link0")) @ pose("tcp"), atol=1e-6)
    finally:
        p.disconnect(client)
