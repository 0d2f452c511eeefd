"""Unit tests of bullet_sim.sensors (no ROS): camera model, rendering accuracy, noise, projector, stereo."""

import dataclasses
import math

import numpy as np
import pybullet
import pytest
from scipy.spatial.transform import Rotation

from bullet_sim.sensors import (CameraConfig, Intrinsics, KinectConfig, KinectNoise, KinectNoiseConfig,
                                PinholeCamera, ProjectorConfig, Projector, RateSchedule, SensorError,
                                SensorRigConfig, SensorSuite, StereoConfig, apply_range, benchmark_sensors,
                                depth_to_points, focal_from_hfov, linearize_depth, make_pattern, pose_matrix,
                                quantise_depth, render, transform_points)
from bullet_sim.sensors import scene


@pytest.fixture
def client():
    cid = pybullet.connect(pybullet.DIRECT)
    yield cid
    pybullet.disconnect(cid)


def _plane(cid, centre, normal, half=3.0, rgba=(1.0, 1.0, 1.0, 1.0)):
    """A thin static box whose +z face (the one the cameras see) passes through ``centre`` with ``normal``."""
    normal = np.asarray(normal, float) / np.linalg.norm(normal)
    rot, _ = Rotation.align_vectors([normal], [[0.0, 0.0, 1.0]])
    box_centre = np.asarray(centre, float) - 0.005 * normal
    col = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[half, half, 0.005], physicsClientId=cid)
    vis = pybullet.createVisualShape(pybullet.GEOM_BOX, halfExtents=[half, half, 0.005], rgbaColor=list(rgba),
                                     physicsClientId=cid)
    pybullet.createMultiBody(0, col, vis, box_centre.tolist(), rot.as_quat().tolist(), physicsClientId=cid)
    return normal


def _camera_facing_down(width=320, height=240, hfov=1.0, z=1.0, near=0.05, far=3.0):
    """A camera at (0, 0, z) looking straight down (link x = world -z)."""
    cfg = CameraConfig(name="cam", world_T_link=pose_matrix((0, 0, z), (0, math.pi / 2, 0)), width=width,
                       height=height, hfov_rad=hfov, near_m=near, far_m=far)
    return PinholeCamera.from_config(cfg)


# --- camera model -----------------------------------------------------------------------------------------------
def test_focal_lengths_of_the_spec():
    cfg = SensorRigConfig()
    kinect = Intrinsics.from_hfov(cfg.kinect.width, cfg.kinect.height, cfg.kinect.hfov_rad)
    camera = Intrinsics.from_hfov(cfg.camera.width, cfg.camera.height, cfg.camera.hfov_rad)
    stereo = Intrinsics.from_hfov(cfg.stereo.width, cfg.stereo.height, cfg.stereo.hfov_rad)
    assert (kinect.width, kinect.height, camera.width, camera.height) == (640, 480, 640, 480)
    assert kinect.fx == pytest.approx(554.26, abs=0.01) and kinect.fy == kinect.fx
    assert camera.fx == pytest.approx(467.74, abs=0.01) and camera.fy == camera.fx
    assert stereo.fx == pytest.approx(732.2, abs=0.05) and (stereo.width, stereo.height) == (800, 800)
    assert (kinect.cx, kinect.cy) == (319.5, 239.5)
    assert math.degrees(kinect.vfov_rad) == pytest.approx(46.83, abs=0.01)
    assert math.degrees(camera.vfov_rad) == pytest.approx(54.32, abs=0.01)
    assert kinect.hfov_rad == pytest.approx(1.047198)


def test_kinect_optical_axis_and_orientation():
    kinect = PinholeCamera.from_config(KinectConfig())
    np.testing.assert_allclose(kinect.optical_axis_world, (0.0, -0.771, -0.637), atol=1e-3)
    assert math.degrees(math.asin(-kinect.optical_axis_world[2])) == pytest.approx(39.6, abs=0.05)
    # The vision code's quaternion (w, x, y, z) of the link frame.
    q_xyzw = Rotation.from_matrix(kinect.world_T_link[:3, :3]).as_quat()
    q_wxyz = np.roll(q_xyzw, 1) * np.sign(q_xyzw[3])
    np.testing.assert_allclose(q_wxyz, (0.663876, 0.243946, 0.234656, -0.666855), atol=1e-5)


def test_top_camera_looks_down_with_image_right_world_minus_x():
    cam = PinholeCamera.from_config(CameraConfig())
    world_T_opt = cam.world_T_optical
    np.testing.assert_allclose(world_T_opt[:3, 2], (0, 0, -1), atol=1e-3)   # optical z: straight down
    np.testing.assert_allclose(world_T_opt[:3, 0], (-1, 0, 0), atol=1e-3)   # image right = world -x
    np.testing.assert_allclose(-world_T_opt[:3, 1], (0, -1, 0), atol=1e-3)  # image up = world -y
    # The footprint on the table plane (z = 0.75, 0.95 m below): 1.30 m x 0.975 m.
    k = cam.intrinsics
    assert 0.95 * k.width / k.fx == pytest.approx(1.30, abs=0.01)
    assert 0.95 * k.height / k.fy == pytest.approx(0.975, abs=0.005)


@pytest.mark.parametrize("name", ["camera", "kinect", "stereo"])
def test_projection_matrix_is_pybullets_vfov_frustum_plus_the_pixel_offsets(name):
    cfg = SensorRigConfig().sensor(name)
    cam = PinholeCamera.from_config(cfg)
    k = cam.intrinsics
    ours = np.array(cam.projection_matrix_gl()).reshape(4, 4).T  # column-major -> row-major
    theirs = np.array(pybullet.computeProjectionMatrixFOV(math.degrees(k.vfov_rad), k.width / k.height,
                                                          cfg.near_m, cfg.far_m)).reshape(4, 4).T
    mask = np.ones((4, 4), bool)
    mask[0, 2] = mask[1, 2] = False
    np.testing.assert_allclose(ours[mask], theirs[mask], rtol=1e-6, atol=1e-9)
    # The only difference: the principal point ((w - 1) / 2, (h - 1) / 2) and TinyRenderer's row offset.
    assert ours[0, 2] == pytest.approx(1.0 / k.width) and ours[1, 2] == pytest.approx(1.0 / k.height)


def test_project_inverts_backprojection():
    cam = PinholeCamera.from_config(KinectConfig())
    rng = np.random.default_rng(3)
    depth = rng.uniform(0.6, 2.5, size=(480, 640)).astype(np.float32)
    pts = depth_to_points(depth, cam.intrinsics, rays=cam.rays())
    world = transform_points(cam.world_T_optical, pts.reshape(-1, 3).astype(np.float64))
    u, v, z = cam.project(world)
    vv, uu = np.mgrid[0:480, 0:640]
    np.testing.assert_allclose(u, uu.ravel(), atol=2e-3)
    np.testing.assert_allclose(v, vv.ravel(), atol=2e-3)
    np.testing.assert_allclose(z, depth.ravel(), rtol=1e-6)


# --- rendering and depth ----------------------------------------------------------------------------------------
def test_linearize_depth_inverts_the_gl_projection():
    near, far = 0.05, 3.0
    z = np.array([0.05, 0.3, 1.0, 2.999])
    ndc = ((far + near) / (far - near)) - (2 * far * near / (far - near)) / z
    d = 0.5 * ndc + 0.5
    np.testing.assert_allclose(linearize_depth(d, near, far), z, rtol=1e-6)
    assert np.isnan(linearize_depth(np.array([1.0]), near, far)).all()
    with pytest.raises(SensorError, match="near_m"):
        linearize_depth(d, 1.0, 0.5)


@pytest.mark.parametrize("distance_m", [0.6, 1.05, 2.4])
def test_depth_exact_on_a_fronto_parallel_plane(client, distance_m):
    cam = _camera_facing_down(z=distance_m + 0.75)
    _plane(client, (0, 0, 0.75), (0, 0, 1))
    depth = render(client, cam).depth_m
    assert depth.dtype == np.float32 and np.isfinite(depth).all()
    np.testing.assert_allclose(depth, distance_m, atol=2e-5 * distance_m ** 2 + 1e-6)


@pytest.mark.parametrize("width,height,hfov", [(320, 240, 1.0), (200, 300, 0.7)])
def test_backprojected_pixels_lie_on_a_tilted_plane(client, width, height, hfov):
    """The rendered depth and K agree per pixel (principal point and focal): a half-pixel error would give ~1 mm."""
    cam = _camera_facing_down(width, height, hfov, z=1.0)
    normal = _plane(client, (0.02, -0.01, 0.0), (0.35, -0.25, 1.0))
    pts = depth_to_points(render(client, cam).depth_m, cam.intrinsics, organised=False)
    assert len(pts) == width * height
    world = transform_points(cam.world_T_optical, pts.astype(np.float64))
    dist = (world - (0.02, -0.01, 0.0)) @ normal
    assert np.abs(dist).max() < 2e-5


def test_background_and_range_cutoff_give_nan(client):
    cam = _camera_facing_down(z=1.0, far=3.0)
    scene.add_box(client, (0.1, 0.1, 0.1), (0, 0, 0.05))  # top face 0.9 m below the camera, nothing else
    depth = render(client, cam).depth_m
    hit = np.isfinite(depth)
    assert 0 < hit.sum() < depth.size
    np.testing.assert_allclose(depth[hit], 0.9, atol=1e-4)
    assert np.isnan(apply_range(depth, 0.95, 3.0)).all()
    np.testing.assert_array_equal(np.isfinite(apply_range(depth, 0.5, 3.0)), hit)


def test_noiseless_kinect_cloud_of_milk_within_1mm_of_the_carton(client):
    yaw, xy = 0.3, (0.4, 1.0)
    scene.load_primitive_workcell(client, milk=False)
    scene.add_milk_box(client, *xy, yaw_rad=yaw)
    suite = SensorSuite(client)
    frame = suite.render_kinect()
    assert frame.points_optical.shape == (480, 640, 3) and frame.points_optical.dtype == np.float32
    valid = np.isfinite(frame.depth_m)
    assert np.all((frame.depth_m[valid] >= 0.5) & (frame.depth_m[valid] <= 3.0))
    world = transform_points(suite.kinect.world_T_optical, frame.points_optical[valid].astype(np.float64))
    size = np.array(scene.MILK_SIZE_M)
    near_milk = np.linalg.norm(world[:, :2] - xy, axis=1) < 0.1
    carton = world[near_milk & (world[:, 2] > scene.PAD_TOP_Z_M + 0.002)]
    assert len(carton) > 3000
    # Distance to the box surface (signed distance function in the carton frame).
    c, s = math.cos(yaw), math.sin(yaw)
    d = carton - (xy[0], xy[1], scene.PAD_TOP_Z_M + size[2] / 2)
    local = np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1], d[:, 2]], axis=1)
    q = np.abs(local) - size / 2
    sdf = np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(axis=1), 0)
    assert np.abs(sdf).max() < 1e-3
    # The Kinect sees the top and two side faces, all within 1 mm.
    on_top = np.abs(local[:, 2] - size[2] / 2) < 1e-3
    on_x = np.abs(np.abs(local[:, 0]) - size[0] / 2) < 1e-3
    on_y = np.abs(np.abs(local[:, 1]) - size[1] / 2) < 1e-3
    assert on_top.sum() > 100 and on_x.sum() > 500 and on_y.sum() > 500


# --- noise ------------------------------------------------------------------------------------------------------
def test_noise_sigma_on_a_flat_plane_and_seeding(client):
    sigma = 0.004
    cfg = KinectConfig(noise=KinectNoiseConfig(enabled=True, depth_sigma_m=sigma, quantise=False, seed=7))
    # Put a plane 1.2 m in front of the Kinect, perpendicular to its optical axis.
    cam = PinholeCamera.from_config(cfg)
    _plane(client, cam.world_T_optical[:3, 3] + 1.2 * cam.optical_axis_world, -cam.optical_axis_world)
    suite = SensorSuite(client, SensorRigConfig(kinect=cfg))
    a = suite.render_kinect(with_cloud=False).depth_m
    b = suite.render_kinect(with_cloud=False).depth_m
    err = (a - 1.2).ravel()
    assert np.isfinite(err).all()
    assert err.std() == pytest.approx(sigma, rel=0.02)
    assert abs(err.mean()) < 5 * sigma / math.sqrt(err.size)
    assert not np.array_equal(a, b)  # a new draw each frame
    again = SensorSuite(client, SensorRigConfig(kinect=cfg)).render_kinect(with_cloud=False).depth_m
    np.testing.assert_array_equal(a, again)  # same seed, same noise
    other = dataclasses.replace(cfg, noise=dataclasses.replace(cfg.noise, seed=8))
    assert not np.array_equal(a, SensorSuite(client, SensorRigConfig(kinect=other)).render_kinect().depth_m)
    off = SensorSuite(client).render_kinect(with_cloud=False).depth_m
    np.testing.assert_allclose(off, 1.2, atol=1e-4)  # off by default


def test_disparity_quantisation_is_kinect_like():
    f, baseline, step = 554.26, 0.075, 0.125
    z = np.linspace(0.6, 2.5, 5001, dtype=np.float32)
    zq = quantise_depth(z, f, baseline, step)
    steps = f * baseline / zq / step
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-3)  # on the disparity grid
    dz = z.astype(np.float64) ** 2 / (f * baseline) * step          # local depth step, ~3 mm at 1 m
    assert np.all(np.abs(zq - z) <= 0.5 * dz * 1.01 + 1e-6)
    assert 0.0028 < 1.0 / (f * baseline) * step < 0.0031
    levels = np.unique(zq[(z > 0.99) & (z < 1.01)])
    assert 5 <= len(levels) <= 8  # a 2 cm band holds about 2 cm / 3 mm levels
    assert np.isnan(quantise_depth(np.array([np.nan, 1e9]), f, baseline, step)).all()


def test_noise_disabled_returns_a_copy():
    noise = KinectNoise(KinectNoiseConfig(), 554.26)
    depth = np.full((4, 4), 1.0, dtype=np.float32)
    out = noise.apply(depth)
    np.testing.assert_array_equal(out, depth)
    assert out is not depth


# --- projector --------------------------------------------------------------------------------------------------
def test_projector_changes_only_where_the_pattern_lands(client):
    scene.load_primitive_workcell(client)
    suite = SensorSuite(client)
    base = suite.render_camera().rgb
    suite.set_projector(True)
    lit = suite.render_camera().rgb
    depth = render(client, suite.camera).depth_m
    weights = suite.projector.weights(depth, suite.camera, suite.projector.render_shadow_map(client))
    changed = np.any(lit != base, axis=2)
    assert changed.sum() > 1000
    assert not np.any(changed & (weights == 0))          # nothing changes where the pattern does not land
    np.testing.assert_array_equal(lit[weights == 0], base[weights == 0])
    # Lit pixels turn red (the pattern colour): red up, green and blue down.
    px = changed & (weights > 0.5)
    assert np.all(lit[px, 0].astype(int) >= base[px, 0]) and np.all(lit[px, 1] < base[px, 1])
    # The pattern lands only inside the projector's frustum (apex (0.4, 1.0, 1.5), half-angle 0.4 rad, straight
    # down): at the pad (0.75 m down) the footprint is 2 * 0.75 * tan(0.4) = 0.634 m wide.
    pts = depth_to_points(depth, suite.camera.intrinsics, organised=True)
    world = transform_points(suite.camera.world_T_optical, pts[weights > 0].astype(np.float64))
    half_width = (1.5 - world[:, 2]) * math.tan(0.4)
    assert np.all(np.abs(world[:, :2] - (0.4, 1.0)).max(axis=1) <= half_width + 0.004)
    on_pad = np.abs(world[:, 2] - scene.PAD_TOP_Z_M) < 1e-3
    assert np.abs(world[on_pad, :2] - (0.4, 1.0)).max() == pytest.approx(0.75 * math.tan(0.4), abs=0.005)
    suite.set_projector(False)
    np.testing.assert_array_equal(suite.render_camera().rgb, base)  # off restores the original


def test_projector_shadow_map_and_patterns():
    pcfg = ProjectorConfig(enabled=True, pattern="stripes", stripe_period_px=8, pattern_px=64)
    pattern = make_pattern(pcfg)
    assert pattern.shape == (64, 64) and set(np.unique(pattern)) == {0.0, 1.0}
    np.testing.assert_array_equal(pattern[:, 0:4], 0.0)
    np.testing.assert_array_equal(pattern[:, 4:8], 1.0)
    dots = make_pattern(ProjectorConfig(seed=1))
    assert dots.mean() == pytest.approx(0.08, abs=0.005)
    np.testing.assert_array_equal(dots, make_pattern(ProjectorConfig(seed=1)))
    assert not np.array_equal(dots, make_pattern(ProjectorConfig(seed=2)))
    # A camera looking down from the projector's position sees the whole pattern; a shadow map nearer than the
    # surface blocks it, a NaN map (nothing seen) does not.
    proj = Projector(ProjectorConfig(enabled=True, pattern="stripes"))
    cam = PinholeCamera(Intrinsics.from_hfov(160, 120, 0.6), proj.camera.world_T_link, 0.05, 3.0)
    depth = np.full((120, 160), 0.75, dtype=np.float32)
    open_ = proj.weights(depth, cam)
    assert open_.max() == pytest.approx(0.8) and 0.3 < (open_ > 0).mean() < 0.7
    n = proj.shadow_camera.intrinsics.width
    np.testing.assert_array_equal(proj.weights(depth, cam, np.full((n, n), 0.5, np.float32)), 0.0)
    np.testing.assert_array_equal(proj.weights(depth, cam, np.full((n, n), np.nan, np.float32)), open_)
    np.testing.assert_array_equal(proj.weights(np.full((120, 160), 1.6, np.float32), cam), 0.0)  # beyond far


# --- stereo -----------------------------------------------------------------------------------------------------
def test_stereo_right_camera_offset_equals_the_baseline(client):
    suite = SensorSuite(client)
    left, right = suite.stereo_left.world_T_optical, suite.stereo_right.world_T_optical
    left_T_right = np.linalg.inv(left) @ right
    np.testing.assert_allclose(left_T_right[:3, :3], np.eye(3), atol=1e-12)
    np.testing.assert_allclose(left_T_right[:3, 3], (0.08, 0.0, 0.0), atol=1e-12)  # +x of the left optical frame
    np.testing.assert_allclose(np.linalg.norm(right[:3, 3] - left[:3, 3]), 0.08, atol=1e-12)
    # Rendered: a plane 0.95 m below shifts by the disparity f B / Z between the two images.
    scene.add_box(client, (0.1, 0.1, 0.01), (0.4, 1.0, 0.745), rgba=(0.1, 0.1, 0.1, 1.0))
    _plane(client, (0.4, 1.0, 0.7), (0, 0, 1))
    frame = suite.render_stereo()
    k = frame.intrinsics
    dark_l = np.flatnonzero((frame.left_rgb[400, :, 0] < 60))
    dark_r = np.flatnonzero((frame.right_rgb[400, :, 0] < 60))
    disparity = dark_l.mean() - dark_r.mean()
    assert disparity == pytest.approx(k.fx * 0.08 / 0.95, abs=0.6)


# --- configuration, schedule, benchmark --------------------------------------------------------------------------
def test_config_validation_names_the_field():
    with pytest.raises(SensorError, match="kinect.hfov_rad"):
        KinectConfig(hfov_rad=4.0)
    with pytest.raises(SensorError, match="camera.width"):
        CameraConfig(width=0)
    with pytest.raises(SensorError, match="far_m"):
        StereoConfig(near_m=2.0, far_m=1.0)
    with pytest.raises(SensorError, match="world_T_link"):
        CameraConfig(world_T_link=np.diag([1.0, 1.0, 2.0, 1.0]))
    with pytest.raises(SensorError, match="depth_sigma_m"):
        KinectNoiseConfig(depth_sigma_m=-1.0)
    with pytest.raises(SensorError, match="targets"):
        ProjectorConfig(targets=("camera", "lidar"))
    with pytest.raises(SensorError, match="unknown keys \\['rate'\\]"):
        SensorRigConfig.from_dict({"kinect": {"rate": 5}})
    cfg = SensorRigConfig.from_dict({"kinect": {"rate_hz": 1.0, "noise": {"enabled": True}},
                                     "camera": {"xyz_m": [0, 0, 2], "rpy_rad": [0, 1.5707963, 0]}})
    assert cfg.kinect.rate_hz == 1.0 and cfg.kinect.noise.enabled and cfg.stereo.rate_hz == 30.0
    np.testing.assert_allclose(cfg.camera.world_T_link[:3, 3], (0, 0, 2))
    with pytest.raises(SensorError, match="client id"):
        SensorSuite(-1)
    assert focal_from_hfov(640, 1.2) == pytest.approx(467.7427, abs=1e-4)


def test_rate_schedule_in_sim_time():
    sched = RateSchedule(5.0)
    times = np.arange(0, 1.0, 0.001)
    fired = []
    for t in times:
        if sched.due(t):
            fired.append(round(t, 6))
            sched.mark(t)
    assert fired == [0.0, 0.2, 0.4, 0.6, 0.8]
    assert sched.due(0.0005) is True  # the clock went back (reset): due again
    with pytest.raises(SensorError):
        RateSchedule(0.0)


def test_benchmark_returns_timings(client):
    scene.load_primitive_workcell(client)
    out = benchmark_sensors(client, repeats=1, warmup=0, include_projector=False)
    for key in ("kinect_rgbd_cloud_ms", "kinect_rgbd_ms", "camera_ms", "stereo_pair_ms", "kinect_ros_messages_ms",
                "kinect_xyzrgb_message_ms"):
        assert out[key]["n"] == 1 and out[key]["mean"] > 0
    assert out["resolution"]["kinect"] == [640, 480]
    assert out["kinect_valid_points"] > 100000


# --- image noise, PNG patterns, world files ------------------------------------------------------------------------
def test_image_noise_is_gaussian_and_seeded(client):
    _plane(client, (0.4, 1.0, 0.75), (0, 0, 1), rgba=(0.5, 0.5, 0.5, 1.0))
    clean = SensorSuite(client).render_camera().rgb
    assert 40 < clean.mean() < 215  # mid-grey, so clipping does not bias the noise
    cfg = SensorRigConfig(camera=CameraConfig(image_noise_stddev=0.02, image_noise_seed=4))
    noisy = SensorSuite(client, cfg).render_camera().rgb
    diff = noisy.astype(float) - clean
    assert diff.std() == pytest.approx(0.02 * 255, rel=0.03) and abs(diff.mean()) < 0.05
    np.testing.assert_array_equal(noisy, SensorSuite(client, cfg).render_camera().rgb)


def test_png_pattern_projects_its_own_colour(tmp_path):
    import cv2
    rgb = np.zeros((40, 60, 3), np.uint8)
    rgb[10:20, 10:20] = (255, 0, 0)   # a red square
    rgb[25:30, 40:50] = (0, 128, 0)   # a half-bright green one
    path = str(tmp_path / "pattern.png")
    assert cv2.imwrite(path, rgb[..., ::-1])
    proj = Projector(ProjectorConfig(enabled=True, pattern=path, intensity=1.0, shadows=False))
    assert proj.pattern.shape == (40, 60) and proj.camera.intrinsics.width == 60
    np.testing.assert_allclose(proj.pattern[15, 15], 1.0)
    np.testing.assert_allclose(proj.pattern[27, 45], 128 / 255, atol=1e-6)
    assert proj.pattern[0, 0] == 0.0
    # A camera at the projector with the projector's intrinsics sees the texture pixel for pixel.
    cam = PinholeCamera(proj.camera.intrinsics, proj.camera.world_T_link, 0.05, 3.0)
    grey = np.full((40, 60, 3), 100, np.uint8)
    lit = proj.illuminate(grey, np.full((40, 60), 0.8, np.float32), cam)
    np.testing.assert_array_equal(lit[15, 15], (255, 0, 0))
    np.testing.assert_array_equal(lit[27, 45], np.rint(100 * (1 - 128 / 255) + (128 / 255) * np.array((0, 255, 0))))
    np.testing.assert_array_equal(lit[0, 0], (100, 100, 100))
    with pytest.raises(SensorError, match="does not exist"):
        Projector(ProjectorConfig(pattern=str(tmp_path / "missing.png")))


def _fake_world():
    from types import SimpleNamespace as NS
    noise = NS(image_mean=0.0, image_stddev=0.0, depth_stddev_m=0.0, depth_quantization=False,
               disparity_baseline_m=0.075, disparity_subpixel_px=0.125)
    kinect_noise = NS(**{**vars(noise), "depth_stddev_m": 0.003, "depth_quantization": True})
    base = dict(noise=noise, frame_id="", optical_frame_id="", baseline_m=0.0, right_optical_frame_id="",
                cloud_min_m=0.0, cloud_max_m=0.0, texture="", always_on=False)
    sensors = (
        NS(**{**base, "name": "camera", "type": "camera", "world_T_sensor": pose_matrix((0.4, 1.0, 1.7), (0, 1.57, 0)),
              "width": 320, "height": 240, "hfov_rad": 1.2, "near_m": 0.02, "far_m": 300.0, "rate_hz": 1000.0,
              "frame_id": "camera_link", "optical_frame_id": "camera_optical_frame"}),
        NS(**{**base, "name": "kinect", "type": "depth", "world_T_sensor": KinectConfig().world_T_link,
              "width": 640, "height": 480, "hfov_rad": 1.047198, "near_m": 0.05, "far_m": 3.0, "rate_hz": 1.0,
              "noise": kinect_noise, "cloud_min_m": 0.6, "cloud_max_m": 2.5, "frame_id": "kinect_link",
              "optical_frame_id": "kinect_optical_frame"}),
        NS(**{**base, "name": "stereo_camera", "type": "multicamera", "world_T_sensor": StereoConfig().world_T_link,
              "width": 800, "height": 800, "hfov_rad": 1.0, "near_m": 0.02, "far_m": 300.0, "rate_hz": 30.0,
              "baseline_m": 0.08, "frame_id": "stereo_camera_link", "optical_frame_id": "stereo_left_optical_frame",
              "right_optical_frame_id": "stereo_right_optical_frame"}),
    )
    return NS(sensors=sensors)


def test_config_from_world():
    cfg = SensorRigConfig.from_world(_fake_world(), rates_hz={"kinect": 2.0})
    assert (cfg.camera.width, cfg.camera.rate_hz) == (320, 30.0)   # Gazebo's 1000 Hz is not taken over
    assert cfg.kinect.rate_hz == 2.0 and (cfg.kinect.range_min_m, cfg.kinect.range_max_m) == (0.6, 2.5)
    assert cfg.kinect.noise.enabled and cfg.kinect.noise.quantise and cfg.kinect.noise.depth_sigma_m == 0.003
    assert cfg.stereo.link_frame == "stereo_camera_link" and cfg.stereo.name == "stereo"
    assert cfg.stereo.side_frames("right") == ("stereo_right_link", "stereo_right_optical_frame")
    assert cfg.projector.world_T_link.tolist() == ProjectorConfig().world_T_link.tolist()  # not in this world
    assert SensorRigConfig.from_world(_fake_world(), use_world_rates=True).camera.rate_hz == 1000.0
    with pytest.raises(SensorError, match="lidar"):
        SensorRigConfig.from_world(_fake_world(), rates_hz={"lidar": 1.0})
    over = SensorRigConfig.from_world(_fake_world(), overrides={"kinect": {"noise": {"seed": 3}},
                                                                "projector": {"targets": ["stereo"]}})
    assert over.kinect.noise.seed == 3 and over.kinect.noise.depth_sigma_m == 0.003  # world values kept
    assert over.projector.targets == ("stereo",) and over.kinect.range_min_m == 0.6
    with pytest.raises(SensorError, match="kinect.noise: unknown keys \\['sigma'\\]"):
        SensorRigConfig.from_world(_fake_world(), overrides={"kinect": {"noise": {"sigma": 3}}})


def test_config_from_the_rovi_models_world_file():
    rovi_models = pytest.importorskip("rovi_models")
    try:
        world = rovi_models.load_world()
    except Exception as exc:  # the world file is generated by the models package
        pytest.skip(f"rovi_models.load_world() not available: {exc}")
    cfg = SensorRigConfig.from_world(world)
    defaults = SensorRigConfig()
    for name in ("camera", "kinect", "stereo"):
        got, want = cfg.sensor(name), defaults.sensor(name)
        np.testing.assert_allclose(got.world_T_link, want.world_T_link, atol=1e-6)
        assert (got.width, got.height, got.hfov_rad) == (want.width, want.height, pytest.approx(want.hfov_rad))
    assert cfg.kinect.optical_frame == "kinect_optical_frame" and not cfg.kinect.noise.enabled
    assert (cfg.kinect.range_min_m, cfg.kinect.range_max_m) == (0.5, 3.0)
    assert cfg.stereo.baseline_m == pytest.approx(0.08)
    np.testing.assert_allclose(PinholeCamera.from_config(cfg.kinect).optical_axis_world, (0, -0.771, -0.637),
                               atol=1e-3)
    np.testing.assert_allclose(Projector(cfg.projector).camera.optical_axis_world, (0, 0, -1), atol=1e-3)


@pytest.fixture(params=["tiny", "egl"])
def any_renderer_client(request):
    """A DIRECT client rendering with TinyRenderer, or with the EGL plugin the Simulator loads by default."""
    from bullet_sim.simulator import load_egl_renderer
    cid = pybullet.connect(pybullet.DIRECT)
    if request.param == "egl":
        assert load_egl_renderer(cid) == "egl", "the EGL renderer (libEGL + Mesa, apt-packages.txt) did not load"
    yield cid
    pybullet.disconnect(cid)


def test_noiseless_kinect_cloud_of_the_milk_model_within_1mm(any_renderer_client):
    """The same acceptance check on the real workcell: rovi_models' table, obstacles and gable-top milk carton,
    with either renderer."""
    client = any_renderer_client
    rovi_models = pytest.importorskip("rovi_models")
    try:
        world = rovi_models.load_world()
        milk_urdf = rovi_models.model_urdf("milk")
    except Exception as exc:
        pytest.skip(f"rovi_models world or milk model not available: {exc}")
    for m in world.models:
        T = m.world_T_model
        pybullet.loadURDF(str(rovi_models.model_urdf(m.type)), T[:3, 3].tolist(),
                          Rotation.from_matrix(T[:3, :3]).as_quat().tolist(), useFixedBase=True,
                          physicsClientId=client)
    xy, yaw = (0.4, 1.0), 0.3
    pybullet.loadURDF(str(milk_urdf), [xy[0], xy[1], scene.PAD_TOP_Z_M], pybullet.getQuaternionFromEuler([0, 0, yaw]),
                      useFixedBase=True, physicsClientId=client)
    suite = SensorSuite(client, SensorRigConfig.from_world(world))
    frame = suite.render_kinect()
    valid = np.isfinite(frame.depth_m)
    world_pts = transform_points(suite.kinect.world_T_optical, frame.points_optical[valid].astype(np.float64))
    near = np.linalg.norm(world_pts[:, :2] - xy, axis=1) < 0.1
    carton = world_pts[near & (world_pts[:, 2] > scene.PAD_TOP_Z_M + 0.002)]
    assert len(carton) > 3000
    c, s = math.cos(yaw), math.sin(yaw)
    d = carton - (xy[0], xy[1], scene.PAD_TOP_Z_M)
    local = np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1], d[:, 2]], axis=1)
    # The carton is convex: 71 x 71 mm walls to z 0.1895, a gable ridge along y at z 0.2205. On its surface the
    # largest signed plane distance over its faces is zero.
    half, body, ridge = 0.0355, 0.1895, 0.2205
    gable = np.array([ridge - body, 0.0, half])
    gable /= np.linalg.norm(gable)
    planes = [((1, 0, 0), half), ((-1, 0, 0), half), ((0, 1, 0), half), ((0, -1, 0), half), ((0, 0, -1), 0.0),
              (tuple(gable), gable[2] * ridge), ((-gable[0], 0.0, gable[2]), gable[2] * ridge)]
    dist = np.max([local @ np.array(n) - off for n, off in planes], axis=0)
    assert np.abs(dist).max() < 1e-3
    on_gable = local[:, 2] > body + 0.002
    assert on_gable.sum() > 100  # the Kinect sees the gable faces too
