"""ur5_description: the committed URDF is fresh, parses, has the contract's frames and the spec's numbers.

Its home TCP and jaw gaps, computed by pybullet from the URDF, are checked in
bullet_sim/test/test_description_in_pybullet.py (pybullet is the independent reference; only bullet_sim imports it).
"""
import shutil
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import ur5_description
import wsg50

ARM_LINKS = ["world", "link0", "link1", "link2", "link3", "link4", "link5", "link6", "ee", "tcp"]
GRIPPER_LINKS = ["wsg50_base", "wsg50_slider_l", "wsg50_slider_r", "wsg50_finger_l", "wsg50_finger_r",
                 "wsg50_tip_l", "wsg50_tip_r"]
HOME_Q = (1.57, -1.57, 1.57, 1.57, 1.57, 0.0)    # workcell-spec 1.3


def test_robot_constants_match_the_spec():
    assert ur5_description.HOME_Q_RAD == HOME_Q
    assert ur5_description.ARM_JOINT_NAMES == tuple(f"joint{k}" for k in range(1, 7))
    assert (ur5_description.BASE_LINK, ur5_description.FLANGE_LINK, ur5_description.TCP_LINK) == ("link0", "ee", "tcp")


def test_joint_limits_read_from_the_urdf(default_xml):
    committed = ur5_description.joint_limits()
    assert committed == ur5_description.joint_limits(ur5_description.ARM_JOINT_NAMES, urdf=default_xml)
    assert committed.lower == (-np.pi,) * 6 and committed.upper == (np.pi,) * 6
    assert committed.velocity == (np.pi,) * 6 and committed.effort == (112.0,) * 3 + (28.0,) * 3
    fingers = ur5_description.joint_limits(wsg50.FINGER_JOINT_NAMES)
    assert (fingers.lower, fingers.upper) == ((0.0, 0.0), (0.05, 0.05))
    with pytest.raises(ValueError, match="joint_tcp"):
        ur5_description.joint_limits(["joint1", "joint_tcp"])
    with pytest.raises(ValueError, match="nobody"):
        ur5_description.joint_limits(["nobody"])


@pytest.fixture(scope="module")
def default_xml():
    return ur5_description.urdf_xml()


def test_committed_urdf_equals_fresh_xacro_output(default_xml):
    assert ur5_description.URDF_PATH.read_text(encoding="utf-8") == default_xml, \
        "urdf/ur5_wsg50.urdf is stale: run `rosrun ur5_description generate_urdf`"


@pytest.mark.skipif(shutil.which("check_urdf") is None, reason="check_urdf (liburdfdom-tools) is not installed")
@pytest.mark.parametrize("kwargs", [{}, {"ee": "none"}, {"base_xyz": (0.1, 0.5, 0.74), "base_yaw": 0.3}])
def test_check_urdf_passes(tmp_path, kwargs):
    path = tmp_path / "robot.urdf"
    path.write_text(ur5_description.urdf_xml(**kwargs), encoding="utf-8")
    completed = subprocess.run(["check_urdf", str(path)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               text=True, check=False, timeout=120)
    assert completed.returncode == 0, completed.stdout
    assert "Successfully Parsed XML" in completed.stdout


def test_links_joints_and_limits(default_xml):
    root = ET.fromstring(default_xml)
    links = {link.get("name") for link in root.findall("link")}
    assert set(ARM_LINKS + GRIPPER_LINKS) <= links
    joints = {joint.get("name"): joint for joint in root.findall("joint")}
    for k in range(1, 7):
        joint = joints[f"joint{k}"]
        assert joint.get("type") == "revolute"
        limit = joint.find("limit")
        assert float(limit.get("lower")) == pytest.approx(-np.pi) and float(limit.get("upper")) == pytest.approx(np.pi)
        assert float(limit.get("velocity")) == pytest.approx(np.pi)
        assert float(limit.get("effort")) == (112.0 if k <= 3 else 28.0)
        assert float(joint.find("dynamics").get("damping")) == (2.0 if k <= 3 else 0.3)
    for name in ("joint_r", "joint_l"):
        joint = joints[name]
        assert joint.get("type") == "prismatic"
        limit = joint.find("limit")
        assert (float(limit.get("lower")), float(limit.get("upper"))) == (0.0, 0.05)
    tcp = joints["joint_tcp"]
    assert tcp.find("parent").get("link") == "ee"
    np.testing.assert_allclose([float(v) for v in tcp.find("origin").get("xyz").split()], [0, 0.1507, 0])
    base = joints["world_joint"].find("origin")
    np.testing.assert_allclose([float(v) for v in base.get("xyz").split()], [0.40, 0.55, 0.74])


def test_every_link_with_geometry_has_positive_inertia(default_xml):
    for link in ET.fromstring(default_xml).findall("link"):
        if link.find("collision") is None:
            continue
        inertia = link.find("inertial/inertia")
        diag = np.array([float(inertia.get(k)) for k in ("ixx", "iyy", "izz")])
        assert float(link.find("inertial/mass").get("value")) > 0 and np.all(diag > 0), link.get("name")
        # principal moments of a real body obey the triangle inequality
        assert np.all(2 * diag <= diag.sum() + 1e-12), link.get("name")


def test_ee_none_has_no_gripper():
    root = ET.fromstring(ur5_description.urdf_xml(ee="none"))
    links = {link.get("name") for link in root.findall("link")}
    assert set(ARM_LINKS) <= links and not links & set(GRIPPER_LINKS)


@pytest.mark.parametrize("kwargs", [{"ee": "robotiq"}, {"base_xyz": (0.0, 1.0)}, {"base_yaw": float("nan")}])
def test_bad_arguments_raise(kwargs):
    with pytest.raises(ValueError):
        ur5_description.urdf_xml(**kwargs)


def test_arm_joint_names_follow_the_chain_base_to_tcp(default_xml):
    assert ur5_description.arm_joint_names(default_xml) == ur5_description.ARM_JOINT_NAMES
    assert ur5_description.arm_joint_names() == ur5_description.ARM_JOINT_NAMES          # the committed URDF
    assert ur5_description.arm_joint_names(ur5_description.urdf_xml(ee="none")) == ur5_description.ARM_JOINT_NAMES
    with pytest.raises(ValueError, match="no link 'nowhere'"):
        ur5_description.arm_joint_names(default_xml, tip_link="nowhere")
    with pytest.raises(ValueError, match="not below"):
        ur5_description.arm_joint_names(default_xml, base_link="tcp", tip_link="link0")


def test_ur_joint_names_rename_only_the_arm_joints(default_xml):
    ur = ur5_description.UR_ARM_JOINT_NAMES
    assert ur == ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint",
                  "wrist_3_joint")
    xml = ur5_description.urdf_xml(arm_joint_names=ur)
    assert ur5_description.arm_joint_names(xml) == ur
    # the same robot: renaming the six joints is the only change
    renamed = default_xml
    for old, new in zip(ur5_description.ARM_JOINT_NAMES, ur):
        renamed = renamed.replace(f'name="{old}"', f'name="{new}"')
    strip = [line for line in renamed.splitlines() if "generated by xacro" not in line]
    assert strip == [line for line in xml.splitlines() if "generated by xacro" not in line]
    assert ur5_description.joint_limits(ur, urdf=xml) == ur5_description.joint_limits()


def test_the_xacro_and_launch_default_names_are_robot_yaml_s():
    root = ET.parse(ur5_description.XACRO_PATH).getroot()
    default = [a.get("default") for a in root.iter("{http://www.ros.org/wiki/xacro}arg")
               if a.get("name") == "arm_joint_names"]
    launch = ET.parse(ur5_description.PACKAGE_PATH / "launch" / "description.launch").getroot()
    default += [a.get("default") for a in launch.iter("arg") if a.get("name") == "arm_joint_names"]
    assert default == [" ".join(ur5_description.ARM_JOINT_NAMES)] * 2


@pytest.mark.parametrize("names", [("a",) * 6, ("a", "b"), ("a b", "c", "d", "e", "f", "g")])
def test_bad_joint_names_raise(names):
    with pytest.raises(ValueError, match="arm_joint_names"):
        ur5_description.urdf_xml(arm_joint_names=names)
