"""rovi_models' URDFs loaded in pybullet: the spec's mass and inertia, collision bounds and AABB, the table's pads
under ray tests and in colour, the sensors' optical frames.

These checks live in bullet_sim because pybullet is their independent reference (bullet_sim is the only package
that imports it); the rest of rovi_models' checks stay in rovi_models/test/test_models.py.
"""
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pybullet
import pytest

import rovi_models
from rovi_models.mesh import read_obj
from rovi_models.testing import OBJECTS, SENSORS, SPEC_BBOX

SPEC_MASS = {"table": 10.0, "milk": 1.011, "bottle": 0.1, "mug": 0.255, "coffecan": 1.424, "crate": 1.0,
             "package": 0.30, "can": 0.35}      # the last two are ours (issue 16), not the spec's


@pytest.fixture
def client():
    cid = pybullet.connect(pybullet.DIRECT)
    yield cid
    pybullet.disconnect(cid)


def _urdf_collision_bounds(name):
    """Bounds of the collision geometry declared in model.urdf (boxes, cylinders exact; meshes from their OBJ)."""
    root = ET.parse(rovi_models.model_urdf(name)).getroot()
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for collision in root.iter("collision"):
        origin = collision.find("origin")
        assert origin.get("rpy", "0 0 0") == "0 0 0"
        pos = np.array([float(v) for v in origin.get("xyz").split()])
        geometry = collision.find("geometry")[0]
        if geometry.tag == "box":
            size = np.array([float(v) for v in geometry.get("size").split()])
            corners = np.array([pos - size / 2, pos + size / 2])
        elif geometry.tag == "cylinder":
            r, half = float(geometry.get("radius")), 0.5 * float(geometry.get("length"))
            corners = np.array([pos - (r, r, half), pos + (r, r, half)])
        else:
            assert geometry.tag == "mesh"
            vertices, _ = read_obj(rovi_models.model_path(name) / geometry.get("filename"))
            corners = vertices + pos
        lo, hi = np.minimum(lo, corners.min(axis=0)), np.maximum(hi, corners.max(axis=0))
    return lo, hi


@pytest.mark.parametrize("name", OBJECTS)
def test_urdf_loads_with_spec_mass_and_bounding_box(name, client):
    body = pybullet.loadURDF(rovi_models.model_urdf(name), useFixedBase=False, flags=pybullet.URDF_USE_INERTIA_FROM_FILE,
                           physicsClientId=client)
    info = rovi_models.model_info(name)
    mass, _, inertia_diag, inertial_pos = pybullet.getDynamicsInfo(body, -1, physicsClientId=client)[:4]
    assert mass == pytest.approx(SPEC_MASS[name], rel=1e-9)
    assert info["mass_kg"] == pytest.approx(SPEC_MASS[name], rel=1e-9)
    assert np.allclose(inertial_pos, info["com_m"], atol=1e-9)
    # pybullet diagonalises the inertia: its principal moments match the yaml tensor's eigenvalues.
    I = info["inertia_kgm2"]
    tensor = np.array([[I["ixx"], I["ixy"], I["ixz"]], [I["ixy"], I["iyy"], I["iyz"]], [I["ixz"], I["iyz"], I["izz"]]])
    assert np.allclose(sorted(inertia_diag), np.linalg.eigvalsh(tensor), rtol=1e-6)
    spec_lo, spec_hi = (np.array(v) for v in SPEC_BBOX[name])
    lo, hi = _urdf_collision_bounds(name)
    assert np.allclose(lo, spec_lo, atol=1e-3) and np.allclose(hi, spec_hi, atol=1e-3), (lo, hi)
    vertices, _ = rovi_models.model_visual_mesh(name)
    assert np.allclose(vertices.min(axis=0), spec_lo, atol=1e-3) and np.allclose(vertices.max(axis=0), spec_hi, atol=1e-3)
    assert np.allclose(info["bbox_m"]["min"], spec_lo, atol=1e-3) and np.allclose(info["bbox_m"]["max"], spec_hi, atol=1e-3)
    # pybullet's AABB adds only its small collision margins. (Loaded without URDF_USE_INERTIA_FROM_FILE, so
    # the base frame is not turned to the principal axes of a tensor with products of inertia.)
    plain = pybullet.loadURDF(rovi_models.model_urdf(name), useFixedBase=True, physicsClientId=client)
    aabb_lo, aabb_hi = (np.array(v) for v in pybullet.getAABB(plain, -1, physicsClientId=client))
    assert np.all(aabb_lo <= spec_lo + 1e-3) and np.all(aabb_lo >= spec_lo - 5e-3)
    assert np.all(aabb_hi >= spec_hi - 1e-3) and np.all(aabb_hi <= spec_hi + 5e-3)


def test_table_pads_match_the_spec(client):
    info = rovi_models.model_info("table")
    origin = np.array([0.40, 0.60, 0.64])
    pick, place = info["dimensions"]["pick_pad_model"], info["dimensions"]["place_pad_model"]
    assert np.allclose(np.array(pick["lo"]) + origin, (0.0, 0.9018, 0.74), atol=1e-9)
    assert np.allclose(np.array(pick["hi"]) + origin, (0.8, 1.2, 0.75), atol=1e-9)
    assert np.allclose(np.array(place["lo"]) + origin, (0.6006, 0.0, 0.74), atol=1e-9)
    assert np.allclose(np.array(place["hi"]) + origin, (0.8, 0.2013, 0.75), atol=1e-9)
    # Ray tests in pybullet hit the main top at 0.740, the pick pad and place pad at 0.750, at the spawn pose.
    pybullet.loadURDF(rovi_models.model_urdf("table"), origin.tolist(), useFixedBase=True, physicsClientId=client)
    for (x, y), z in (((0.3, 0.6), 0.740), ((0.4, 1.05), 0.750), ((0.70, 0.10), 0.750), ((0.05, 0.05), 0.740)):
        hit = pybullet.rayTest((x, y, 2.0), (x, y, 0.5), physicsClientId=client)[0]
        assert hit[3][2] == pytest.approx(z, abs=1e-4)
    colours = {}
    for visual in pybullet.getVisualShapeData(pybullet.loadURDF(rovi_models.model_urdf("table"), useFixedBase=True,
                                                                 physicsClientId=client), physicsClientId=client):
        colours[Path(visual[4].decode()).stem] = np.round(np.array(visual[7][:3]) * 255)
    assert np.allclose(colours["pick_pad"], (197, 194, 148)) and np.allclose(colours["place_pad"], (33, 138, 33))


@pytest.mark.parametrize("name", SENSORS)
def test_sensor_urdf_has_optical_frames(name, client):
    body = pybullet.loadURDF(rovi_models.model_urdf(name), (0.1, 0.2, 0.3), useFixedBase=True, physicsClientId=client)
    assert not pybullet.getCollisionShapeData(body, -1, physicsClientId=client)   # no physics
    links = {pybullet.getJointInfo(body, j, physicsClientId=client)[12].decode(): j
             for j in range(pybullet.getNumJoints(body, physicsClientId=client))}
    info = rovi_models.model_info(name)
    assert info["frames"]["optical"] in links
    state = pybullet.getLinkState(body, links[info["frames"]["optical"]], physicsClientId=client)
    R = np.array(pybullet.getMatrixFromQuaternion(state[5])).reshape(3, 3)
    # optical z = link x (forward), optical x = link -y (right), optical y = link -z (down)
    assert np.allclose(R, [[0, 0, 1], [-1, 0, 0], [0, -1, 0]], atol=1e-9)
    if name == "stereo_camera":
        right = pybullet.getLinkState(body, links["stereo_right_optical_frame"], physicsClientId=client)
        assert np.allclose(np.subtract(right[4], state[4]), (0.0, -0.08, 0.0), atol=1e-12)
