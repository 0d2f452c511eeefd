"""The workcell world (rovi_models.load_world) against its models' URDFs loaded in pybullet: the Kinect URDF's optical
frame is the world's, and with every model and sensor loaded each camera sees the workcell, never a sensor body.

These checks live in bullet_sim because pybullet (its kinematics and TinyRenderer) is their independent reference
and bullet_sim is the only package that imports it; the world file's own checks stay in
rovi_models/test/test_world.py.
"""
import math

import numpy as np
import pybullet
import pytest

import rovi_models


@pytest.fixture(scope="module")
def world():
    return rovi_models.load_world()


def test_sensor_urdf_frames_agree_with_world(world):
    cid = pybullet.connect(pybullet.DIRECT)
    try:
        sensor = world.sensor("kinect")
        T = sensor.world_T_sensor
        from ros_utils.transforms import matrix_to_quat
        body = pybullet.loadURDF(rovi_models.model_urdf("kinect"), T[:3, 3].tolist(),
                                 matrix_to_quat(T[:3, :3]).tolist(), useFixedBase=True, physicsClientId=cid)
        state = pybullet.getLinkState(body, 0, physicsClientId=cid)
        R = np.array(pybullet.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        assert np.allclose(R, sensor.world_T_optical()[:3, :3], atol=1e-6)
    finally:
        pybullet.disconnect(cid)


def test_sensor_bodies_never_block_a_view(world):
    """With every world model and sensor loaded, each camera's view is of the workcell, not of a sensor body."""
    from ros_utils.transforms import matrix_to_quat
    cid = pybullet.connect(pybullet.DIRECT)
    try:
        def load(name, T, fixed=True):
            return pybullet.loadURDF(rovi_models.model_urdf(name), T[:3, 3].tolist(), matrix_to_quat(T[:3, :3]).tolist(),
                                     useFixedBase=fixed, physicsClientId=cid)
        scene = {load(m.type, m.world_T_model): m.name for m in world.models}
        plane = pybullet.createCollisionShape(pybullet.GEOM_PLANE, physicsClientId=cid)
        visual = pybullet.createVisualShape(pybullet.GEOM_BOX, halfExtents=(5, 5, 0.001), physicsClientId=cid)
        scene[pybullet.createMultiBody(0, plane, visual, physicsClientId=cid)] = "ground_plane"
        sensors = {load(s.name, s.world_T_sensor): s.name for s in world.sensors}
        for sensor in world.sensors:
            if sensor.type == "projector":
                continue
            for camera in (("left", "right") if sensor.type == "multicamera" else ("left",)):
                optical = sensor.world_T_optical(camera)
                eye = optical[:3, 3]
                view = pybullet.computeViewMatrix(eye.tolist(), (eye + optical[:3, 2]).tolist(), (-optical[:3, 1]).tolist())
                w, h = sensor.width // 8, sensor.height // 8
                vfov = np.degrees(2 * math.atan(h / 2 / (sensor.focal_length_px / 8)))
                projection = pybullet.computeProjectionMatrixFOV(vfov, w / h, sensor.near_m, 10.0)
                seg = np.reshape(pybullet.getCameraImage(w, h, view, projection, renderer=pybullet.ER_TINY_RENDERER,
                                                         physicsClientId=cid)[4], (h, w))
                seen = set(np.unique(seg).tolist())
                assert not seen & set(sensors), f"{sensor.name} {camera} sees {[sensors[b] for b in seen & set(sensors)]}"
                assert seg[h // 2, w // 2] in scene, f"{sensor.name} {camera} centre sees {seg[h // 2, w // 2]}"
    finally:
        pybullet.disconnect(cid)
