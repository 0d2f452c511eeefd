"""The ROVI UR5 (+ WSG50) robot description.

- ``URDF_PATH``: the committed URDF generated with the default arguments (ee wsg50, base at (0.40, 0.55, 0.74) in
  world, yaw 0). Load it directly when those defaults are what you need (pybullet, KDL).
- ``urdf_xml(ee, base_xyz, base_yaw, arm_joint_names)``: run xacro on ``urdf/ur5.urdf.xacro`` for other arguments
  (e.g. ``UR_ARM_JOINT_NAMES``, the names ur_robot_driver uses).
- ``ARM_JOINT_NAMES``, ``HOME_Q_RAD``, ``BASE_LINK``, ``FLANGE_LINK``, ``TCP_LINK``: from ``config/robot.yaml``;
  ``joint_limits(joint_names)``: position, velocity and effort limits from the URDF.
- ``arm_joint_names(urdf)``: the arm's joints as a URDF names them, base to tcp: the one rule for code that must not
  assume the default names (``HOME_Q_RAD`` and every joint vector are in this order).

Frames: world, link0 (base), link1..link6, ee (flange; approach axis +y), tcp (ee translated by ``EE_T_TCP``).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Dict, NamedTuple, Sequence, Tuple

from ros_utils.packages import package_root
from ros_utils.params import load_yaml_file

__all__ = ["PACKAGE_PATH", "XACRO_PATH", "URDF_PATH", "ROBOT_CONFIG_PATH", "END_EFFECTORS", "DEFAULT_BASE_XYZ",
           "DEFAULT_BASE_YAW", "ARM_JOINT_NAMES", "UR_ARM_JOINT_NAMES", "HOME_Q_RAD", "BASE_LINK",
           "FLANGE_LINK", "TCP_LINK", "JointLimits", "joint_limits", "arm_joint_names", "urdf_xml"]


PACKAGE_PATH: Path = package_root("ur5_description", globals().get("__path__", []), "urdf")
XACRO_PATH: Path = PACKAGE_PATH / "urdf" / "ur5.urdf.xacro"
URDF_PATH: Path = PACKAGE_PATH / "urdf" / "ur5_wsg50.urdf"

END_EFFECTORS = ("wsg50", "none")
DEFAULT_BASE_XYZ = (0.40, 0.55, 0.74)
DEFAULT_BASE_YAW = 0.0
ROBOT_CONFIG_PATH: Path = PACKAGE_PATH / "config" / "robot.yaml"


def _robot_config() -> dict:
    data = load_yaml_file(ROBOT_CONFIG_PATH, what="robot config")
    for key in ("arm_joint_names", "ur_arm_joint_names", "home_q_rad"):
        if len(data[key]) != 6 or (key != "home_q_rad" and len(set(data[key])) != 6):
            raise ValueError(f"{ROBOT_CONFIG_PATH}: {key} needs 6 (distinct) entries, got {data[key]}")
    return data


_ROBOT = _robot_config()
ARM_JOINT_NAMES = tuple(str(name) for name in _ROBOT["arm_joint_names"])
UR_ARM_JOINT_NAMES = tuple(str(name) for name in _ROBOT["ur_arm_joint_names"])
HOME_Q_RAD = tuple(float(q) for q in _ROBOT["home_q_rad"])
BASE_LINK = str(_ROBOT["base_link"])
FLANGE_LINK = str(_ROBOT["flange_link"])
TCP_LINK = str(_ROBOT["tcp_link"])
del _ROBOT




class JointLimits(NamedTuple):
    """Limits of a group of joints, one entry per joint in the order asked for (URDF <limit>)."""

    lower: Tuple[float, ...]        # position, rad (m for a prismatic joint)
    upper: Tuple[float, ...]
    velocity: Tuple[float, ...]     # rad/s (m/s)
    effort: Tuple[float, ...]       # N m (N)


def joint_limits(joint_names: Sequence[str] = ARM_JOINT_NAMES, urdf: str = "") -> JointLimits:
    """The URDF's <limit> of each joint in joint_names (default the arm's), in that order.

    urdf: the URDF as an XML string; empty means the committed URDF_PATH (the limits do not depend on the xacro
    arguments). Raises ValueError naming the joint when one is missing or has no complete <limit>.
    """
    import xml.etree.ElementTree as ET  # pylint: disable=import-outside-toplevel
    root = ET.fromstring(urdf) if urdf else ET.parse(URDF_PATH).getroot()
    source = "urdf" if urdf else str(URDF_PATH)
    limits: Dict[str, Dict[str, float]] = {}
    for joint in root.findall("joint"):
        element = joint.find("limit")
        if element is not None:
            limits[joint.get("name")] = {key: float(value) for key, value in element.attrib.items()}
    rows = []
    for name in joint_names:
        entry = limits.get(name, {})
        missing = [key for key in JointLimits._fields if key not in entry]
        if missing:
            raise ValueError(f"joint_limits: joint {name!r} in {source} has no <limit> {'/'.join(missing)}")
        rows.append(tuple(entry[key] for key in JointLimits._fields))
    return JointLimits(*(tuple(column) for column in zip(*rows)))


def arm_joint_names(urdf: str = "", base_link: str = BASE_LINK, tip_link: str = TCP_LINK) -> Tuple[str, ...]:
    """The movable joints on the URDF's chain from ``base_link`` to ``tip_link`` (default link0 -> tcp), base first.

    urdf: the URDF as an XML string; empty means the committed URDF_PATH. Raises ValueError naming the link when a
    link is missing or the tip is not below the base.
    """
    import xml.etree.ElementTree as ET  # pylint: disable=import-outside-toplevel
    root = ET.fromstring(urdf) if urdf else ET.parse(URDF_PATH).getroot()
    links = {link.get("name") for link in root.findall("link")}
    for link in (base_link, tip_link):
        if link not in links:
            raise ValueError(f"arm_joint_names: the URDF has no link {link!r}")
    joint_of_child = {joint.find("child").get("link"): joint for joint in root.findall("joint")}
    chain, link = [], tip_link
    while link != base_link:
        joint = joint_of_child.get(link)
        if joint is None:
            raise ValueError(f"arm_joint_names: link {tip_link!r} is not below {base_link!r}")
        if joint.get("type") != "fixed":
            chain.append(joint.get("name"))
        link = joint.find("parent").get("link")
    return tuple(reversed(chain))


def urdf_xml(ee: str = "wsg50", base_xyz: Sequence[float] = DEFAULT_BASE_XYZ,
             base_yaw: float = DEFAULT_BASE_YAW, arm_joint_names: Sequence[str] = ARM_JOINT_NAMES) -> str:
    """Return the robot's URDF as an XML string.

    ee: end effector at the flange, "wsg50" or "none".
    base_xyz: position of link0 in world, m. base_yaw: rotation of link0 about world z, rad.
    arm_joint_names: the six arm joints, base to flange (default config/robot.yaml's; ``UR_ARM_JOINT_NAMES`` for
    ur_robot_driver's). Raises ValueError on an unknown ee, a non-finite base pose or bad joint names.
    """
    if ee not in END_EFFECTORS:
        raise ValueError(f"urdf_xml: unknown ee {ee!r}, expected one of {END_EFFECTORS}")
    xyz = [float(v) for v in base_xyz]
    if len(xyz) != 3 or not all(math.isfinite(v) for v in xyz + [float(base_yaw)]):
        raise ValueError(f"urdf_xml: base_xyz must be 3 finite numbers and base_yaw finite, "
                         f"got base_xyz={base_xyz!r}, base_yaw={base_yaw!r}")
    names = [str(n) for n in arm_joint_names]
    if len(names) != 6 or len(set(names)) != 6 or any(not n or n.split() != [n] for n in names):
        raise ValueError(f"urdf_xml: arm_joint_names must be 6 distinct names without spaces, got {arm_joint_names!r}")
    import xacro  # pylint: disable=import-outside-toplevel  (xacro is slow to import; only needed here)
    mappings = {"ee": ee, "x": repr(xyz[0]), "y": repr(xyz[1]), "z": repr(xyz[2]), "yaw": repr(float(base_yaw)),
                "arm_joint_names": " ".join(names)}
    document = xacro.process_file(str(XACRO_PATH), mappings=mappings)
    # xacro's banner names the absolute path of the source; replace it by a checkout-independent one
    for node in list(document.childNodes):
        if node.nodeType == node.COMMENT_NODE:
            document.removeChild(node)
    arguments = " ".join(f"{key}:={value!r}" if " " in value else f"{key}:={value}" for key, value in mappings.items())
    banner = document.createComment(f" generated by xacro from ur5_description/urdf/ur5.urdf.xacro {arguments}; "
                                    "do not edit (rosrun ur5_description generate_urdf) ")
    document.insertBefore(banner, document.documentElement)
    return document.toprettyxml(indent="  ")
