"""LineMod over the whole pick pad (issue 13): the offline views' default region is the pad, every yaw of the milk's
half-turn, the bottle (a continuous symmetry: one in-plane rotation, denser positions), and detections at the pad's
edges with no background image (as the pipeline runs it: offline templates, no foreground step)."""
import math

import numpy as np
import pytest

from ros_utils import transforms as tf
from rovi_vision import rgb
from rovi_vision.rgb.templates import view_sphere_poses

# what a model needs to stand fully on the pad: its half-width inside each edge
PAD_X0, PAD_X1, PAD_Y0, PAD_Y1 = rgb.render.PICK_PAD_XY_M


def _positions_and_yaws(views):
    xy = np.array([T[:2, 3] for T, _, _ in views])
    yaws = np.array([tf.yaw_of(T) for T, _, _ in views])
    return xy, yaws


def test_default_views_cover_the_whole_pad_and_the_half_turn():
    camera, milk = rgb.top_camera(), rgb.milk_model()
    xy, yaws = _positions_and_yaws(view_sphere_poses(camera, milk, rgb.ViewSphereParams()))
    half = 0.0355
    assert xy[:, 0].min() <= PAD_X0 + half and xy[:, 0].max() >= PAD_X1 - half
    assert xy[:, 1].min() <= PAD_Y0 + half and xy[:, 1].max() >= PAD_Y1 - half
    assert np.all((xy[:, 0] >= PAD_X0 - 1e-9) & (xy[:, 0] <= PAD_X1 + 1e-9))
    steps = np.unique(np.round(np.mod(yaws, math.pi) / (math.pi / 32)).astype(int) % 32)
    assert len(steps) == 32           # every pi/32 of the half-turn (the milk's silhouette symmetry)
    # no hole: every position where the carton stands on the pad has a view within 5 cm (its pixel shift)
    for x in np.arange(PAD_X0 + half, PAD_X1 - half, 0.02):
        for y in np.arange(PAD_Y0 + half, PAD_Y1 - half, 0.02):
            assert np.min(np.hypot(xy[:, 0] - x, xy[:, 1] - y)) < 0.05, (x, y)


def test_the_bottle_is_a_known_object_with_a_continuous_symmetry():
    bottle = rgb.object_model("bottle")
    assert bottle.continuous_yaw and bottle.name == "bottle"
    assert bottle.height_m == pytest.approx(0.198) and bottle.extent_m[0] == pytest.approx(0.08)
    np.testing.assert_array_equal(bottle.reduce_yaw([0.3, -2.0, math.pi]), 0.0)
    assert not rgb.milk_model().continuous_yaw
    camera = rgb.top_camera()
    views = view_sphere_poses(camera, bottle, rgb.ViewSphereParams())
    _, yaws = _positions_and_yaws(views)
    assert np.allclose(yaws, 0.0)           # one in-plane rotation
    sparse = view_sphere_poses(camera, bottle, rgb.ViewSphereParams(continuous_yaw_density=1))
    assert len(views) > 10 * len(sparse)    # instead, positions 4 x denser in azimuth and elevation
    with pytest.raises(rgb.LinemodParamError, match="continuous_yaw_density"):
        rgb.ViewSphereParams(continuous_yaw_density=0).validate()


@pytest.fixture(scope="module")
def bottle_detector():
    """Offline bottle templates over the whole pad (coarse, for speed), a detector without a background."""
    bottle, camera = rgb.bottle_model(), rgb.top_camera()
    views = rgb.ViewSphereParams(elevation_rad=(math.radians(60.0), math.radians(90.0), math.radians(10.0)),
                                 azimuth_step_rad=math.radians(20.0))
    with rgb.PybulletObjectRenderer(bottle) as renderer:
        templates = rgb.generate_offline(renderer, camera, bottle, views)
    model = rgb.LinemodTrainer(rgb.TrainerParams(t_pyramid=(4, 2))).train(templates)
    scene = rgb.PybulletWorkcellCamera(camera, bottle)
    yield rgb.LinemodDetector(model), scene
    scene.close()


@pytest.mark.parametrize("x, y", [(0.76, 1.06), (0.05, 1.16), (0.40, 1.16), (0.70, 0.96)])
def test_the_bottle_is_found_at_the_edges_of_the_pad(bottle_detector, x, y):
    detector, scene = bottle_detector
    scene.set_object_pose(tf.make_transform((x, y, 0.75), rpy=(0.0, 0.0, 0.7)))
    estimate = detector.estimate_pose(rgb.add_gaussian_noise(scene.capture_bgr(), 5.0, 1))
    assert estimate.found, estimate.reason
    assert math.hypot(estimate.x_m - x, estimate.y_m - y) < 0.015
    assert estimate.yaw_rad == 0.0          # not observable: reported as 0
