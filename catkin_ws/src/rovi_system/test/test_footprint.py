"""rovi_system.footprint: every model's footprint agrees with its collision geometry; the 2-D tests are right."""
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import rovi_models
import ur5_description
from rovi_models.mesh import read_obj
from rovi_models.paths import OBJECT_MODEL_NAMES, SENSOR_MODEL_NAMES
from ros_utils import transforms as tf
from rovi_system.footprint import (ROBOT_BASE_RADIUS_M, Footprint, FootprintError, Placed, footprint_from_info,
                                   footprint_of, gap_m, margin_inside_m, yaw_of)
from rovi_system.scenario import GRASPABLE_OBJECTS, STANDARD_OBSTACLES

# the mug's handle is a 12 mm wide bar 70.7 mm out (handle_reach_x_m), so its corners reach 70.95 mm: 0.25 mm past
# the footprint circle, well inside the 5 mm clearance the scene keeps
TOLERANCE_M = 0.001


def collision_points_xy(model: str) -> np.ndarray:
    """(N, 2) points of every collision element of models/<model>/model.urdf, model frame: box corners, cylinder
    rims (axis z), mesh vertices."""
    folder = rovi_models.model_path(model)
    points = []
    for collision in ET.parse(folder / "model.urdf").getroot().iter("collision"):
        origin = collision.find("origin")
        xyz = [float(v) for v in origin.get("xyz", "0 0 0").split()] if origin is not None else [0.0] * 3
        rpy = [float(v) for v in origin.get("rpy", "0 0 0").split()] if origin is not None else [0.0] * 3
        pose = tf.make_transform(xyz, rpy=rpy)
        geometry = collision.find("geometry")[0]
        if geometry.tag == "box":
            half = np.array([float(v) for v in geometry.get("size").split()]) / 2.0
            local = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
        elif geometry.tag == "cylinder":
            assert max(abs(a) for a in rpy[:2]) < 1e-9, f"{model}: a tilted collision cylinder"
            r = float(geometry.get("radius"))
            angles = np.linspace(0.0, 2.0 * math.pi, 721)
            local = np.column_stack([r * np.cos(angles), r * np.sin(angles), np.zeros_like(angles)])
        elif geometry.tag == "mesh":
            scale = np.array([float(v) for v in geometry.get("scale", "1 1 1").split()])
            local = read_obj(folder / geometry.get("filename"))[0] * scale
        else:
            raise AssertionError(f"{model}: collision geometry {geometry.tag} not handled by this test")
        points.append((local @ pose[:3, :3].T + pose[:3, 3])[:, :2])
    assert points, f"{model}: no collision geometry"
    return np.vstack(points)


@pytest.mark.parametrize("model", OBJECT_MODEL_NAMES)
def test_footprint_holds_the_collision_geometry_tightly(model):
    footprint = footprint_of(model)
    points = collision_points_xy(model)
    placed = Placed(footprint, 0.0, 0.0)
    outside = max(placed.signed_distance_m(p) for p in points)
    assert outside <= TOLERANCE_M, f"{model}: collision geometry {outside:.4f} m outside {footprint.describe()}"
    # tight: the footprint reaches no further than the geometry (else the margin it gives is not the real one)
    if footprint.is_circle:
        assert footprint.radius_m - np.hypot(points[:, 0], points[:, 1]).max() <= TOLERANCE_M
    else:
        assert footprint.half_x_m - np.abs(points[:, 0]).max() <= TOLERANCE_M
        assert footprint.half_y_m - np.abs(points[:, 1]).max() <= TOLERANCE_M


def test_every_graspable_and_standard_obstacle_model_is_covered():
    obstacle_models = {m.type for m in rovi_models.load_world().models if m.name in STANDARD_OBSTACLES}
    assert set(GRASPABLE_OBJECTS) | obstacle_models <= set(OBJECT_MODEL_NAMES)
    for model in set(GRASPABLE_OBJECTS) | obstacle_models:
        assert footprint_of(model).bounding_radius_m > 0.0


def test_the_milk_carton_footprint_is_its_71_mm_square():
    footprint = footprint_of("milk")
    assert (footprint.half_x_m, footprint.half_y_m) == (0.0355, 0.0355)
    assert footprint.bounding_radius_m == pytest.approx(0.0502, abs=1e-4)


@pytest.mark.parametrize("model", SENSOR_MODEL_NAMES)
def test_sensor_models_have_no_footprint(model):
    with pytest.raises(FootprintError, match="has no footprint"):
        footprint_of(model)


@pytest.mark.parametrize("info, message", [
    ({"dimensions": {}}, "has no footprint"),
    ({}, "has no footprint"),
    ({"dimensions": {"diameter_m": -0.1}}, "diameter_m must be a positive number"),
    ({"dimensions": {"width_x_m": 0.1, "depth_y_m": "wide"}}, "depth_y_m must be a positive number"),
    ({"dimensions": {"size_m": [0.1, float("nan"), 0.1]}}, r"size_m\[1\] must be a positive number"),
])
def test_metadata_without_a_usable_footprint_is_an_error(info, message):
    with pytest.raises(FootprintError, match=message):
        footprint_from_info("thing", info)


def test_robot_base_radius_is_link0s_collision_cylinder():
    root = ET.parse(ur5_description.URDF_PATH).getroot()
    link0 = next(link for link in root.iter("link") if link.get("name") == ur5_description.BASE_LINK)
    radii = [float(c.get("radius")) for c in link0.iter("cylinder")]
    assert radii and max(radii) == ROBOT_BASE_RADIUS_M


def test_gaps_between_circles_and_rectangles():
    circle, square = Footprint(radius_m=0.05), Footprint(half_x_m=0.05, half_y_m=0.05)
    assert gap_m(Placed(circle, 0, 0), Placed(circle, 0.3, 0.4)) == pytest.approx(0.4)
    assert gap_m(Placed(square, 0, 0), Placed(circle, 0.2, 0)) == pytest.approx(0.1)
    assert gap_m(Placed(circle, 0.2, 0), Placed(square, 0, 0)) == pytest.approx(0.1)
    # corner to corner: squares at 45 deg point at each other
    assert gap_m(Placed(square, 0, 0, math.pi / 4), Placed(square, 0.3, 0, math.pi / 4)) == \
        pytest.approx(0.3 - 2 * 0.05 * math.sqrt(2))
    # face to face, apart and overlapping
    assert gap_m(Placed(square, 0, 0), Placed(square, 0.12, 0.03)) == pytest.approx(0.02)
    assert gap_m(Placed(square, 0, 0), Placed(square, 0.08, 0.0)) == pytest.approx(-0.02)
    # crossed rectangles overlap with no corner of either inside the other
    bar = Footprint(half_x_m=0.2, half_y_m=0.01)
    assert gap_m(Placed(bar, 0, 0), Placed(bar, 0, 0, math.pi / 2)) < 0.0


def test_margin_inside_an_area_follows_the_yaw():
    square = Footprint(half_x_m=0.05, half_y_m=0.05)
    area = (0.0, 1.0, 0.0, 1.0)
    assert margin_inside_m(Placed(square, 0.1, 0.5), area) == pytest.approx(0.05)
    assert margin_inside_m(Placed(square, 0.1, 0.5, math.pi / 4), area) == pytest.approx(0.1 - 0.05 * math.sqrt(2))
    assert margin_inside_m(Placed(Footprint(radius_m=0.2), 0.1, 0.5), area) == pytest.approx(-0.1)


def test_yaw_of_a_pose():
    assert yaw_of(tf.make_transform((1, 2, 3), rpy=(0.01, -0.02, 0.7))) == pytest.approx(0.7, abs=1e-3)
