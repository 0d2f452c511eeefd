"""rovi_models' graspable objects rest stably on its table in pybullet: dropped 1 mm above the pick pad (and the place
pad), 2 s at 1 kHz, they move < 1 mm and stay upright.

A check of the models' mass, inertia, friction and collision shapes, with pybullet as the independent reference;
it lives in bullet_sim because bullet_sim is the only package that imports pybullet.
"""
import numpy as np
import pybullet
import pytest

import rovi_models

PAD_TOP_Z = 0.750


def _link_pose(body, cid):
    """World pose of the URDF link frame (pybullet's base frame is the inertial frame)."""
    com_pos, com_orn = pybullet.getBasePositionAndOrientation(body, physicsClientId=cid)
    local_pos, local_orn = pybullet.getDynamicsInfo(body, -1, physicsClientId=cid)[3:5]
    inv_pos, inv_orn = pybullet.invertTransform(local_pos, local_orn)
    pos, orn = pybullet.multiplyTransforms(com_pos, com_orn, inv_pos, inv_orn)
    return np.array(pos), np.array(pybullet.getMatrixFromQuaternion(orn)).reshape(3, 3)


@pytest.mark.parametrize("name, xy", [("milk", (0.40, 1.05)), ("bottle", (0.15, 1.05)), ("milk", (0.70, 0.10))])
def test_object_rests_stably_on_the_table(name, xy):
    cid = pybullet.connect(pybullet.DIRECT)
    try:
        pybullet.setGravity(0, 0, -9.80665, physicsClientId=cid)
        pybullet.setTimeStep(0.001, physicsClientId=cid)
        pybullet.loadURDF(rovi_models.model_urdf("table"), (0.40, 0.60, 0.64), useFixedBase=True, physicsClientId=cid)
        start = np.array([xy[0], xy[1], PAD_TOP_Z + 0.001])
        body = pybullet.loadURDF(rovi_models.model_urdf(name), start.tolist(),
                                 flags=pybullet.URDF_USE_INERTIA_FROM_FILE, physicsClientId=cid)
        positions, tilts = [], []
        for _ in range(2000):
            pybullet.stepSimulation(physicsClientId=cid)
            pos, R = _link_pose(body, cid)
            positions.append(pos)
            tilts.append(np.degrees(np.arccos(np.clip(R[2, 2], -1, 1))))
        positions = np.array(positions)
        rest = np.array([xy[0], xy[1], PAD_TOP_Z])
        assert np.linalg.norm(positions[-1] - rest) < 1e-3          # moved < 1 mm from where it should rest
        assert np.abs(positions[:, :2] - start[:2]).max() < 1e-3    # never slid or rocked 1 mm
        assert max(tilts) < 0.5                                     # stays upright
        assert np.linalg.norm(pybullet.getBaseVelocity(body, physicsClientId=cid)[0]) < 1e-3
    finally:
        pybullet.disconnect(cid)
