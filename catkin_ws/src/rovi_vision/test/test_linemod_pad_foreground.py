"""LineMod without an image of the empty scene (the pipeline's offline templates): the pick pad's colour gives the
object's silhouette on the pad, which ranks the hypotheses and refines the best one (rgb.pad_foreground)."""
import math

import numpy as np
import pytest

from ros_utils import transforms as tf
from rovi_vision import rgb
from rovi_vision.rgb.pad_foreground import PadForeground, PadForegroundParams

POSE = (0.43, 1.07, math.radians(11.0))      # between the templates' yaws (every 22.5 deg) and positions


@pytest.fixture(scope="module")
def setup():
    obj, camera = rgb.milk_model(), rgb.top_camera()
    views = rgb.ViewSphereParams(elevation_rad=(math.radians(70.0), math.radians(90.0), math.radians(5.0)),
                                 azimuth_step_rad=math.radians(15.0), inplane_rad=(0.0, 7 * math.pi / 8, math.pi / 8),
                                 region_x_m=(0.33, 0.53), region_y_m=(0.97, 1.17))
    with rgb.PybulletObjectRenderer(obj) as renderer:
        templates = rgb.generate_offline(renderer, camera, obj, views)
    model = rgb.LinemodTrainer(rgb.TrainerParams(t_pyramid=(4, 2))).train(templates)
    scene = rgb.PybulletWorkcellCamera(camera, obj)
    yield dict(obj=obj, camera=camera, model=model, scene=scene)
    scene.close()


def _image(setup, pose, sigma=0.0):
    x, y, yaw = pose
    setup["scene"].set_object_pose(None if x is None else tf.make_transform((x, y, 0.75), rpy=(0.0, 0.0, yaw)))
    return rgb.add_gaussian_noise(setup["scene"].capture_bgr(), sigma, 4)


def _errors(setup, estimate, pose):
    x, y, yaw = pose
    return (math.hypot(estimate.x_m - x, estimate.y_m - y),
            abs(float(setup["obj"].reduce_yaw(estimate.yaw_rad - yaw))))


def test_the_pad_mask_is_the_object_on_the_pad(setup):
    pad = PadForeground(setup["camera"])
    mask, area = pad.mask(_image(setup, POSE))
    assert area > 400 and np.all(pad.valid[mask > 0] > 0)    # only pad pixels
    uv, _ = setup["camera"].project(np.array([[POSE[0], POSE[1], 0.76]]))
    u, v = np.round(uv[0]).astype(int)
    assert mask[v, u] == 255                                   # the object's foot is in it
    empty, area = pad.mask(_image(setup, (None, None, None), sigma=8.0))
    assert area < PadForegroundParams().min_area_px and not empty.any()


@pytest.mark.parametrize("sigma", [0.0, 10.0])
def test_the_pad_silhouette_refines_the_template_pose(setup, sigma):
    image = _image(setup, POSE, sigma)
    plain = rgb.DetectorParams()
    plain.pad_foreground.enabled = False
    xy_plain, yaw_plain = _errors(setup, rgb.LinemodDetector(setup["model"], plain).estimate_pose(image), POSE)
    estimate = rgb.LinemodDetector(setup["model"], rgb.DetectorParams()).estimate_pose(image)
    assert estimate.found, estimate.reason
    xy, yaw = _errors(setup, estimate, POSE)
    assert yaw_plain > math.radians(8.0)          # the nearest template is 11 deg off
    assert yaw < math.radians(2.0) and xy < 0.003 and estimate.iou > 0.8
    assert xy < xy_plain


def test_at_a_templates_yaw_the_refinement_keeps_it(setup):
    T = setup["model"].templates.world_T_obj[int(setup["model"].template_index[0])]
    pose = (T[0, 3] + 0.004, T[1, 3] - 0.003, tf.yaw_of(T))      # off the template's position, at its yaw
    estimate = rgb.LinemodDetector(setup["model"], rgb.DetectorParams()).estimate_pose(_image(setup, pose))
    assert estimate.found, estimate.reason
    xy, yaw = _errors(setup, estimate, pose)
    assert yaw < 1e-9 and xy < 0.002      # the silhouette's IoU hardly changes with the yaw: it must gain to turn
    loose = rgb.DetectorParams(pad_yaw_min_iou_gain=0.0)
    assert rgb.LinemodDetector(setup["model"], loose).estimate_pose(_image(setup, pose)).found


def test_a_blob_that_does_not_explain_the_match_keeps_linemods_pose(setup):
    image = _image(setup, POSE)
    params = rgb.DetectorParams(min_iou=0.999)     # no refined silhouette fits that well
    detector = rgb.LinemodDetector(setup["model"], params)
    estimate = detector.estimate_pose(image)
    assert estimate.found, estimate.reason
    best = estimate.detections[0]
    assert estimate.x_m == pytest.approx(best.world_T_obj[0, 3]) and estimate.iou == pytest.approx(best.iou)


def test_bad_pad_parameters_are_refused():
    with pytest.raises(rgb.LinemodParamError, match="pad_xy_m"):
        PadForegroundParams(pad_xy_m=(0.8, 0.0, 0.9, 1.2)).validate()
    with pytest.raises(rgb.LinemodParamError, match="pad_yaw_min_iou_gain"):
        rgb.DetectorParams(pad_yaw_min_iou_gain=-0.1).validate()
    with pytest.raises(rgb.LinemodParamError, match="near_px"):
        PadForegroundParams(near_px=-1).validate()
    with pytest.raises(rgb.LinemodParamError, match="not in the camera's view"):
        PadForeground(rgb.top_camera(), PadForegroundParams(pad_xy_m=(5.0, 6.0, 5.0, 6.0)))
