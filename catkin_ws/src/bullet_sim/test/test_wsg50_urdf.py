"""The WSG50's links in the robot's generated URDF (ur5_description includes the wsg50 xacro): masses, box
inertias, tip pads. Here because the URDF is ur5_description's, a package above wsg50."""
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import ur5_description

MASSES = {"wsg50_base": 1.0, "wsg50_slider_l": 0.3, "wsg50_slider_r": 0.3, "wsg50_finger_l": 0.1,
          "wsg50_finger_r": 0.1, "wsg50_tip_l": 0.05, "wsg50_tip_r": 0.05}


@pytest.fixture(scope="module")
def gripper_links():
    root = ET.fromstring(ur5_description.URDF_PATH.read_text(encoding="utf-8"))
    return {link.get("name"): link for link in root.findall("link") if link.get("name") in MASSES}


def test_masses_and_box_inertias(gripper_links):
    assert set(gripper_links) == set(MASSES)
    for name, link in gripper_links.items():
        mass = float(link.find("inertial/mass").get("value"))
        assert mass == MASSES[name]
        size = np.array([float(v) for v in link.find("collision/geometry/box").get("size").split()])
        inertia = link.find("inertial/inertia")
        diag = np.array([float(inertia.get(k)) for k in ("ixx", "iyy", "izz")])
        expected = mass / 12.0 * (np.sum(size ** 2) - size ** 2)  # solid box about its centre
        np.testing.assert_allclose(diag, expected, rtol=1e-12)
        # the inertia sits at the box centre (collision and inertial origins agree)
        assert link.find("inertial/origin").get("xyz") == link.find("collision/origin").get("xyz")


def test_tip_pads_match_spec(gripper_links):
    for side in ("l", "r"):
        size = [float(v) for v in gripper_links[f"wsg50_tip_{side}"].find("collision/geometry/box").get("size").split()]
        np.testing.assert_allclose(size, [0.0113, 0.053, 0.0194])


def test_grasp_geometry_of_the_config_is_the_urdfs(gripper_links):
    """wsg50.yaml's pad and housing sizes (the grasp synthesis reads them) are those of the URDF's boxes."""
    import wsg50

    def box(name):
        return [float(v) for v in gripper_links[name].find("collision/geometry/box").get("size").split()]
    for side in ("l", "r"):
        _, length, height = box(f"wsg50_tip_{side}")
        assert (length, height) == (wsg50.PAD_LENGTH_M, wsg50.PAD_HEIGHT_M)
    _, depth, height = box("wsg50_base")
    assert (depth, height / 2) == (wsg50.HOUSING_DEPTH_M, wsg50.HOUSING_HALF_HEIGHT_M)
    # the pads end 0.1704 m from the flange along the approach (workcell-spec 3.4), the TCP at 0.1507
    assert wsg50.EE_T_TCP[1, 3] + wsg50.PAD_TIP_REACH_M == pytest.approx(0.1704, abs=1e-9)
