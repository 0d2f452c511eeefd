"""Every model: files resolve, metadata and mass properties are the spec's, clouds lie on the surface.

How the URDFs load in pybullet (mass, inertia, contact bounds, rays, optical frames) is checked in
bullet_sim/test/test_models_in_pybullet.py: pybullet is the independent reference there, and only bullet_sim
imports it.
"""
import math

import numpy as np
import pytest

import rovi_models
from rovi_models.mesh import point_mesh_distance
from rovi_models.testing import OBJECTS, SENSORS, SPEC_BBOX


def test_list_models_names_the_contract_models():
    assert set(rovi_models.list_models()) == set(OBJECTS + SENSORS)
    for name in rovi_models.list_models():
        folder = rovi_models.model_path(name)
        assert (folder / "model.urdf").is_file() and (folder / "model.yaml").is_file()
        assert rovi_models.model_urdf(name) == str(folder / "model.urdf")
        assert rovi_models.model_info(name)["name"] == name


@pytest.mark.parametrize("bad", ["../milk", "milk/../table", "/etc/passwd", "..", ".", "", "milk\\x", "Milk",
                                 "spoon", None, 3])
def test_bad_names_fail_cleanly(bad):
    for function in (rovi_models.model_path, rovi_models.model_urdf, rovi_models.model_cloud, rovi_models.model_info):
        with pytest.raises(ValueError, match="known models: table, milk"):
            function(bad)


def test_sensor_models_have_no_cloud():
    with pytest.raises(rovi_models.UnknownModelError, match="no model cloud"):
        rovi_models.model_cloud("kinect")


@pytest.mark.parametrize("name", OBJECTS)
def test_inertia_is_physical(name):
    info = rovi_models.model_info(name)
    I = info["inertia_kgm2"]
    tensor = np.array([[I["ixx"], I["ixy"], I["ixz"]], [I["ixy"], I["iyy"], I["iyz"]], [I["ixz"], I["iyz"], I["izz"]]])
    moments = np.linalg.eigvalsh(tensor)
    assert np.all(moments > 0)
    assert moments[0] + moments[1] >= moments[2] * (1 - 1e-9)   # triangle inequality of principal moments
    # No moment exceeds what the whole mass at the bounding box's farthest corner would give.
    lo, hi = np.array(info["bbox_m"]["min"]), np.array(info["bbox_m"]["max"])
    reach = np.max(np.abs(np.vstack([lo, hi]) - info["com_m"]), axis=0)
    assert moments[2] <= info["mass_kg"] * float(reach @ reach)


def test_bottle_inertia_is_a_thin_shell_and_not_the_original():
    info = rovi_models.model_info("bottle")
    I, m, r, h = info["inertia_kgm2"], 0.1, 0.040, 0.198
    assert I["ixx"] == pytest.approx(I["iyy"], rel=1e-6)
    # A shell of radius r has izz <= m r² (all mass at r); the base, neck and cap bring it below that.
    assert 0.5 * m * r * r < I["izz"] < m * r * r
    # Against a plain cylindrical shell with base, m = 0.1 (about its own COM): within 25 %.
    side, base = 2 * math.pi * r * h, math.pi * r * r
    m_side, m_base = m * side / (side + base), m * base / (side + base)
    zc = (m_side * h / 2) / m
    ixx_plain = (m_side * (r * r / 2 + h * h / 12) + m_side * (h / 2 - zc) ** 2 + m_base * (r * r / 4) + m_base * zc ** 2)
    assert I["ixx"] == pytest.approx(ixx_plain, rel=0.25)
    assert I["ixx"] < 0.002436 / 5 and I["izz"] < 0.001604 / 5   # the original's values were far too large
    assert info["inertia_source"].startswith("computed: thin-walled shell")


def test_milk_mass_properties_are_the_specs():
    info = rovi_models.model_info("milk")
    assert info["com_m"] == pytest.approx([0.0, 0.0, 0.10188])
    I = info["inertia_kgm2"]
    assert (I["ixx"], I["iyy"], I["izz"], I["iyz"]) == pytest.approx((0.0038364, 0.0038256, 0.00083722, -9.42e-7))
    assert info["friction"] == {**info["friction"], "mu": 1.0, "mu2": 1.5}
    assert info["symmetry"]["type"] == "discrete" and info["symmetry"]["order"] == 2
    assert rovi_models.model_info("bottle")["symmetry"]["type"] == "continuous"


@pytest.mark.parametrize("name", OBJECTS)
def test_cloud_spans_the_object_and_lies_on_its_surface(name):
    cloud = rovi_models.model_cloud(name)
    info = rovi_models.model_info(name)
    spacing = info["cloud"]["spacing_m"]
    assert cloud.shape == (info["cloud"]["points"], 3) and cloud.dtype == np.float64
    spec_lo, spec_hi = (np.array(v) for v in SPEC_BBOX[name])
    assert np.allclose(cloud.min(axis=0), spec_lo, atol=1e-3 + spacing / 2)
    assert np.allclose(cloud.max(axis=0), spec_hi, atol=1e-3 + spacing / 2)
    vertices, faces = rovi_models.model_visual_mesh(name)
    rng = np.random.default_rng(0)
    subset = cloud[rng.choice(len(cloud), size=min(len(cloud), 1000), replace=False)]
    # Within float32 rounding plus the chord error of the 48-gon meshes of round objects.
    assert point_mesh_distance(subset, vertices, faces).max() < 2.5e-4
    # Even density: about one point per spacing² of the outer surface (area from the mesh, hidden faces aside).
    from scipy.spatial import cKDTree
    nearest, _ = cKDTree(cloud).query(cloud, k=2)
    assert 0.4 * spacing < np.median(nearest[:, 1]) < 0.9 * spacing
    assert nearest[:, 1].max() < 2.0 * spacing


def test_milk_cloud_is_on_the_carton_faces():
    cloud = rovi_models.model_cloud("milk")
    x, y, z = cloud.T
    a, h, ridge = 0.0355, 0.1895, 0.2205
    tol = 1e-6
    on_side = ((np.abs(np.abs(x) - a) < tol) | (np.abs(np.abs(y) - a) < tol)) & (z <= h + tol)
    on_bottom = np.abs(z) < tol
    on_slope = (z >= h - tol) & (np.abs(z - (ridge - (ridge - h) * np.abs(x) / a)) < tol)
    on_gable_end = (np.abs(np.abs(y) - a) < tol) & (z >= h - tol) & (z <= ridge - (ridge - h) * np.abs(x) / a + tol)
    assert np.all(on_side | on_bottom | on_slope | on_gable_end)
    assert np.all(np.abs(x) <= a + tol) and np.all(np.abs(y) <= a + tol)
    # Density per face: the bottom (71 x 71 mm) holds its share of the points.
    area_total = 4 * 0.071 * h + 0.071 ** 2 + 2 * 0.071 * math.hypot(a, ridge - h) + 0.071 * (ridge - h)
    assert on_bottom.sum() / len(cloud) == pytest.approx(0.071 ** 2 / area_total, rel=0.05)


def test_table_cloud_has_no_hidden_faces():
    cloud = rovi_models.model_cloud("table")
    # Under the pick pad the plate's top (z = 0.10) is hidden, and so are the pad's underside and leg tops.
    under_pad = ((np.abs(cloud[:, 2] - 0.10) < 1e-4) & (cloud[:, 1] > 0.3018 + 1e-3) & (cloud[:, 1] < 0.599)
                 & (np.abs(cloud[:, 0]) < 0.399))
    assert not under_pad.any()
    # Between the feet and the plate there are only the legs (centres at x ±0.36, y ±0.56) and the rails.
    middle = cloud[(cloud[:, 2] > -0.59 + 1e-4) & (cloud[:, 2] < 0.09 - 1e-4)]
    near_leg = (np.abs(np.abs(middle[:, 0]) - 0.36) <= 0.02 + 1e-6) & (np.abs(np.abs(middle[:, 1]) - 0.56) <= 0.02 + 1e-6)
    z_world = middle[:, 2] + 0.64
    on_rail = ((z_world >= 0.657 - 1e-6) & (z_world <= 0.673 + 1e-6)) | ((z_world >= 0.707 - 1e-6) & (z_world <= 0.723 + 1e-6))
    assert len(middle) > 100 and np.all(near_leg | on_rail)
    # The pads' tops are there, at 0.11.
    assert np.sum(np.abs(cloud[:, 2] - 0.11) < 1e-4) > 1000


def test_sensor_metadata_intrinsics():
    assert rovi_models.model_info("camera")["focal_length_px"] == pytest.approx(467.74, abs=0.01)
    assert rovi_models.model_info("kinect")["focal_length_px"] == pytest.approx(554.26, abs=0.01)
    assert rovi_models.model_info("stereo_camera")["focal_length_px"] == pytest.approx(732.2, abs=0.1)
    kinect = rovi_models.model_info("kinect")
    assert (kinect["cloud_min_m"], kinect["cloud_max_m"], kinect["rate_hz"]) == (0.5, 3.0, 1.0)
    assert kinect["noise"]["depth_stddev_m"] == 0.0 and kinect["noise"]["depth_quantization"] is False
    projector = rovi_models.model_info("projector")
    assert (rovi_models.model_path("projector") / projector["pattern"]["file"]).is_file()
