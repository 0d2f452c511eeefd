"""The workcell world parses with the spec's poses and sensors; bad world files fail with clear errors.

That the sensors' URDFs agree with the world and never block a view, loaded and rendered in pybullet, is checked
in bullet_sim/test/test_world_in_pybullet.py (pybullet is the independent reference; only bullet_sim imports it).
"""
import math

import numpy as np
import pytest

import rovi_models
from ros_utils.transforms import make_transform

SPEC_POSES = {  # workcell-spec §1.2 and §1.4: name -> (type, xyz, rpy)
    "table": ("table", (0.40, 0.60, 0.64), (0.0, 0.0, 0.0)),
    "coffecan1": ("coffecan", (0.105778, 0.146090, 0.740000), (0.000015, 0.0, 0.142340)),
    "mug1": ("mug", (0.238709, 0.223757, 0.740674), (-0.012724, -0.016048, 1.954001)),
    "crate1": ("crate", (0.641959, 0.676307, 0.739943), (0.003127, -0.003012, 0.030163)),
}


@pytest.fixture(scope="module")
def world():
    return rovi_models.load_world()


def test_world_places_table_and_obstacles(world):
    assert world.name == "workcell" and world.ground_plane
    assert world.time_step_s == 0.001 and np.allclose(world.gravity_mps2, (0, 0, -9.80665))
    assert {m.name for m in world.models} == set(SPEC_POSES)
    for name, (kind, xyz, rpy) in SPEC_POSES.items():
        model = world.model(name)
        assert model.type == kind and model.static
        assert np.allclose(model.world_T_model, make_transform(xyz, rpy=rpy), atol=1e-12)


def test_world_robot_base(world):
    assert world.robot.name == "ur5"
    assert np.allclose(world.robot.world_T_base, make_transform((0.40, 0.55, 0.74)), atol=1e-12)


def test_sensor_intrinsics(world):
    camera, kinect, stereo = world.sensor("camera"), world.sensor("kinect"), world.sensor("stereo_camera")
    assert (camera.width, camera.height, camera.type) == (640, 480, "camera")
    assert camera.focal_length_px == pytest.approx(467.74, abs=0.01)
    assert (camera.near_m, camera.far_m) == (0.02, 300.0)
    assert (kinect.width, kinect.height, kinect.type) == (640, 480, "depth")
    assert kinect.focal_length_px == pytest.approx(554.26, abs=0.01)
    assert (kinect.near_m, kinect.far_m, kinect.cloud_min_m, kinect.cloud_max_m) == (0.05, 3.0, 0.5, 3.0)
    assert kinect.rate_hz == 1.0 and not kinect.noise.enabled
    assert kinect.frame_id == "kinect_link" and kinect.optical_frame_id == "kinect_optical_frame"
    assert (stereo.width, stereo.height, stereo.baseline_m, stereo.rate_hz) == (800, 800, 0.08, 30.0)
    assert stereo.hfov_rad == 1.0
    projector = world.sensor("projector")
    assert (projector.hfov_rad, projector.near_m, projector.far_m, projector.always_on) == (0.8, 0.1, 1.5, False)
    assert projector.texture.endswith("projector/pattern.png")


def test_kinect_optical_axis_looks_down_minus_y(world):
    optical = world.sensor("kinect").world_T_optical()
    assert np.allclose(optical[:3, 2], (0.0, -0.771, -0.637), atol=1e-3)
    assert np.degrees(math.asin(-optical[2, 2])) == pytest.approx(39.6, abs=0.1)
    assert np.allclose(optical[:3, 3], (0.4, 1.96, 1.28))
    # The vision code's quaternion (w, x, y, z) = (0.663876, 0.243946, 0.234656, -0.666855) is the link rotation.
    w, x, y, z = 0.663876, 0.243946, 0.234656, -0.666855
    assert np.allclose(world.sensor("kinect").world_T_sensor[:3, :3], make_transform(quat_xyzw=(x, y, z, w))[:3, :3],
                       atol=1e-4)


def test_top_camera_looks_straight_down_with_image_right_minus_x(world):
    optical = world.sensor("camera").world_T_optical()
    assert np.allclose(optical[:3, 2], (0, 0, -1), atol=1e-3)     # z forward = down
    assert np.allclose(optical[:3, 0], (-1, 0, 0), atol=1e-3)     # x = image right = world -x
    assert np.allclose(optical[:3, 1], (0, 1, 0), atol=1e-3)      # y = image down = world +y (image up = -y)
    # World (0.3, 1.0, 0.75), 0.1 m toward -x of the camera axis, appears right of the image centre.
    f = world.sensor("camera").focal_length_px
    p_optical = np.linalg.inv(optical) @ np.array([0.3, 1.0, 0.75, 1.0])
    u = 320 + f * p_optical[0] / p_optical[2]
    assert u == pytest.approx(320 + f * 0.1 / 0.95, abs=0.5)      # 49 px


def test_stereo_right_camera_is_to_the_right(world):
    stereo = world.sensor("stereo_camera")
    left, right = stereo.world_T_optical("left"), stereo.world_T_optical("right")
    offset_in_left = (np.linalg.inv(left) @ right)[:3, 3]
    assert np.allclose(offset_in_left, (0.08, 0.0, 0.0), atol=1e-12)   # +x optical = image right
    with pytest.raises(ValueError):
        world.sensor("camera").world_T_optical("right")


def test_unknown_names(world):
    with pytest.raises(ValueError, match="no model 'mug2'"):
        world.model("mug2")
    with pytest.raises(ValueError, match="no sensor 'lidar'"):
        world.sensor("lidar")


def _write(tmp_path, body):
    path = tmp_path / "bad.world"
    path.write_text(f'<?xml version="1.0"?><sdf version="1.6"><world name="w">{body}</world></sdf>')
    return path


INCLUDE = "<include><name>{name}</name><uri>model://{uri}</uri><pose>{pose}</pose></include>"


@pytest.mark.parametrize("body, message", [
    (INCLUDE.format(name="x", uri="spoon", pose="0 0 0 0 0 0"), "unknown model 'spoon'"),
    (INCLUDE.format(name="x", uri="mug", pose="0 0 0 0 0"), "needs 6 finite numbers"),
    (INCLUDE.format(name="x", uri="mug", pose="0 0 nan 0 0 0"), "needs 6 finite numbers"),
    (INCLUDE.format(name="x", uri="mug", pose="0 0 a 0 0 0"), "not numbers"),
    (INCLUDE.format(name="x", uri="mug", pose="0 0 0 0 0 0") * 2, "duplicate name"),
    ("<include><name>x</name><uri>file:///etc/mug</uri></include>", "is not model://"),
    ("<model name='camera'><link name='camera_link'/></model>", "neither a <sensor> nor a <projector>"),
    ("<model name='teapot'/>", "unknown model"),
    ("<road/>", "unsupported element <road>"),
    ("<model name='camera'><link name='l'><sensor type='camera'><update_rate>30</update_rate><camera>"
     "<horizontal_fov>1.2</horizontal_fov><image><width>640</width><height>480</height></image>"
     "<clip><near>1</near><far>0.5</far></clip></camera></sensor></link></model>", "far 0.5 must exceed near 1"),
])
def test_bad_world_files_fail_with_a_clear_message(tmp_path, body, message):
    with pytest.raises(rovi_models.WorldFormatError, match=message):
        rovi_models.load_world(_write(tmp_path, body))


def test_unreadable_world_files(tmp_path):
    with pytest.raises(ValueError, match="cannot read world file"):
        rovi_models.load_world(tmp_path / "missing.world")
    path = tmp_path / "broken.world"
    path.write_text("<sdf><world>")
    with pytest.raises(ValueError, match="not well-formed"):
        rovi_models.load_world(path)
