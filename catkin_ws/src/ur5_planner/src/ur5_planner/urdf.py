"""URDF -> kinematic tree and collision primitives (xml.etree; no ROS).

``parse_robot(urdf_xml)`` gives the robot below ``link0`` (the base frame) with its arm joints, passive joints,
collision shapes and ``world_T_base`` (the origin of the joint from ``world`` to ``link0``). The arm joints are the
URDF's chain link0 -> tcp in order (``ur5_description.arm_joint_names``), whatever the URDF calls them.
``parse_model_shapes(urdf_path)`` gives the collision shapes of a workcell model in its model frame.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
import ur5_description
from ros_utils.transforms import make_transform

from . import _core
from .exceptions import UrdfError

ARM_JOINT_NAMES = ur5_description.ARM_JOINT_NAMES      # robot.yaml's default names (a URDF may use others)
BASE_LINK = ur5_description.BASE_LINK
TIP_LINK = ur5_description.TCP_LINK


@dataclass
class Shape:
    """A collision primitive: kind box (size = full sides), cylinder (radius, length), sphere (radius),
    convex (vertices (N, 3)); origin = owner_T_shape (4x4)."""
    kind: str
    size: Tuple[float, ...] = ()
    origin: np.ndarray = field(default_factory=lambda: np.eye(4))
    vertices: Optional[np.ndarray] = None

    def to_core(self) -> "_core.ShapeSpec":
        spec = _core.ShapeSpec()
        kinds = {"box": _core.ShapeType.Box, "cylinder": _core.ShapeType.Cylinder,
                 "sphere": _core.ShapeType.Sphere, "capsule": _core.ShapeType.Capsule,
                 "convex": _core.ShapeType.ConvexHull}
        if self.kind not in kinds:
            raise UrdfError(f"shape kind {self.kind!r} unknown; valid kinds: {sorted(kinds)}")
        spec.type = kinds[self.kind]
        size = list(self.size) + [0.0] * (3 - len(self.size))
        spec.size = np.asarray(size[:3], dtype=float)
        spec.origin = np.asarray(self.origin, dtype=float)
        if self.vertices is not None:
            spec.vertices = np.asarray(self.vertices, dtype=float).reshape(-1, 3)
        return spec


@dataclass
class RobotDescription:
    """The robot below link0: links in topological order, collision shapes per link, limits."""
    links: List["_core.LinkSpec"]
    shapes: Dict[str, List[Shape]]
    world_T_base: np.ndarray
    q_min_rad: np.ndarray
    q_max_rad: np.ndarray
    qd_max_rad_s: np.ndarray
    passive_joints: Dict[str, Tuple[float, float]]     # name -> (lower, upper)
    link_names: List[str]
    arm_joint_names: Tuple[str, ...] = ARM_JOINT_NAMES  # the URDF's arm joints, base to tcp (the q order)

    def kinematic_model(self) -> "_core.KinematicModel":
        return _core.KinematicModel(self.links)

    def core_shapes(self) -> List[List["_core.ShapeSpec"]]:
        return [[s.to_core() for s in self.shapes.get(name, [])] for name in self.link_names]


def _floats(text: Optional[str], count: int, where: str, default: Sequence[float]) -> List[float]:
    if text is None:
        return list(default)
    try:
        values = [float(v) for v in text.split()]
    except ValueError as error:
        raise UrdfError(f"{where}: not numbers: {text!r}") from error
    if len(values) != count or not all(math.isfinite(v) for v in values):
        raise UrdfError(f"{where}: expected {count} finite numbers, got {text!r}")
    return values


def _origin(element: Optional[ET.Element], where: str) -> np.ndarray:
    if element is None:
        return np.eye(4)
    return make_transform(_floats(element.get("xyz"), 3, f"{where} origin xyz", (0, 0, 0)),
                          rpy=_floats(element.get("rpy"), 3, f"{where} origin rpy", (0, 0, 0)))


def _shape(collision: ET.Element, where: str, base_dir: Optional[Path]) -> Shape:
    origin = _origin(collision.find("origin"), where)
    geometry = collision.find("geometry")
    if geometry is None or len(geometry) != 1:
        raise UrdfError(f"{where}: <collision> needs exactly one <geometry> child")
    g = geometry[0]
    if g.tag == "box":
        return Shape("box", tuple(_floats(g.get("size"), 3, f"{where} box size", ())), origin)
    if g.tag == "cylinder":
        return Shape("cylinder", (float(g.get("radius")), float(g.get("length"))), origin)
    if g.tag == "sphere":
        return Shape("sphere", (float(g.get("radius")),), origin)
    if g.tag == "mesh":
        filename = g.get("filename", "")
        if base_dir is None or filename.startswith("package://"):
            raise UrdfError(f"{where}: mesh {filename!r} cannot be resolved (only paths relative to the URDF)")
        path = (base_dir / filename).resolve()
        scale = np.asarray(_floats(g.get("scale"), 3, f"{where} mesh scale", (1, 1, 1)))
        return Shape("convex", (), origin, _read_obj_vertices(path, where) * scale)
    raise UrdfError(f"{where}: unsupported collision geometry <{g.tag}>")


def _read_obj_vertices(path: Path, where: str) -> np.ndarray:
    """Vertices of an OBJ mesh; its convex hull is the collision shape."""
    if path.suffix.lower() != ".obj":
        raise UrdfError(f"{where}: collision mesh {path} is not an OBJ file")
    try:
        lines = path.read_text().splitlines()
    except OSError as error:
        raise UrdfError(f"{where}: cannot read collision mesh {path}: {error}") from error
    vertices = [[float(v) for v in line.split()[1:4]] for line in lines if line.startswith("v ")]
    if len(vertices) < 4:
        raise UrdfError(f"{where}: collision mesh {path} has fewer than 4 vertices")
    return np.asarray(vertices)


def _parse(urdf_xml: str, where: str):
    try:
        root = ET.fromstring(urdf_xml)
    except ET.ParseError as error:
        raise UrdfError(f"{where}: invalid XML: {error}") from error
    if root.tag != "robot":
        raise UrdfError(f"{where}: the root element is <{root.tag}>, expected <robot>")
    links = {link.get("name"): link for link in root.findall("link")}
    joints = {}
    for joint in root.findall("joint"):
        parent, child = joint.find("parent"), joint.find("child")
        if parent is None or child is None:
            raise UrdfError(f"{where}: joint {joint.get('name')!r} lacks <parent> or <child>")
        joints[child.get("link")] = joint
    return root, links, joints


def _tree_order(root_link: str, links, joints) -> List[str]:
    children: Dict[str, List[str]] = {}
    for child, joint in joints.items():
        children.setdefault(joint.find("parent").get("link"), []).append(child)
    order, stack = [], [root_link]
    while stack:
        name = stack.pop()
        order.append(name)
        stack.extend(reversed(children.get(name, [])))
    return order


def parse_robot(urdf_xml: str, where: str = "robot URDF") -> RobotDescription:
    """The kinematic tree below link0 with the six arm joints (the chain link0 -> tcp, in order: q[i] is the i-th),
    and every link's collision shapes."""
    _, links, joints = _parse(urdf_xml, where)
    if BASE_LINK not in links:
        raise UrdfError(f"{where}: no link {BASE_LINK!r}")
    try:
        arm_names = ur5_description.arm_joint_names(urdf_xml, BASE_LINK, TIP_LINK)
    except ValueError as error:
        raise UrdfError(f"{where}: {error}") from error
    if len(arm_names) != 6:
        raise UrdfError(f"{where}: the chain {BASE_LINK!r} -> {TIP_LINK!r} has {len(arm_names)} movable joints "
                        f"{list(arm_names)}, expected the arm's 6")
    world_T_base = np.eye(4)
    if BASE_LINK in joints:
        world_T_base = _origin(joints[BASE_LINK].find("origin"), f"{where} joint {joints[BASE_LINK].get('name')}")
    order = _tree_order(BASE_LINK, links, joints)
    index = {name: i for i, name in enumerate(order)}
    specs, shapes = [], {}
    q_min, q_max, qd_max = np.zeros(6), np.zeros(6), np.zeros(6)
    passive = {}
    found = set()
    for name in order:
        spec = _core.LinkSpec()
        spec.name = name
        if name != BASE_LINK:
            joint = joints[name]
            jname, jtype = joint.get("name"), joint.get("type")
            jwhere = f"{where} joint {jname!r}"
            spec.parent = index[joint.find("parent").get("link")]
            spec.joint_name = jname
            spec.parent_T_joint = _origin(joint.find("origin"), jwhere)
            axis = joint.find("axis")
            spec.axis = np.asarray(_floats(axis.get("xyz") if axis is not None else None, 3, f"{jwhere} axis",
                                           (1, 0, 0)))
            types = {"fixed": _core.JointType.Fixed, "revolute": _core.JointType.Revolute,
                     "continuous": _core.JointType.Revolute, "prismatic": _core.JointType.Prismatic}
            if jtype not in types:
                raise UrdfError(f"{jwhere}: unsupported joint type {jtype!r}")
            spec.joint_type = types[jtype]
            limit = joint.find("limit")
            lower = float(limit.get("lower", -math.pi)) if limit is not None else -math.pi
            upper = float(limit.get("upper", math.pi)) if limit is not None else math.pi
            if jname in arm_names:
                j = arm_names.index(jname)
                spec.arm_index = j
                q_min[j], q_max[j] = lower, upper
                qd_max[j] = float(limit.get("velocity", math.pi)) if limit is not None else math.pi
                found.add(jname)
            elif jtype != "fixed":
                passive[jname] = (lower, upper)
        specs.append(spec)
        base_dir = None
        shapes[name] = [_shape(c, f"{where} link {name!r} collision {i}", base_dir)
                        for i, c in enumerate(links[name].findall("collision"))]
    missing = sorted(set(arm_names) - found)
    if missing:
        raise UrdfError(f"{where}: arm joints {missing} not found below {BASE_LINK!r}")
    return RobotDescription(specs, shapes, world_T_base, q_min, q_max, qd_max, passive, order, arm_names)


def parse_model_shapes(urdf_path, where: Optional[str] = None) -> List[Shape]:
    """Collision shapes of a (static) model URDF in its root link frame; fixed joints only."""
    path = Path(urdf_path)
    where = where or str(path)
    try:
        text = path.read_text()
    except OSError as error:
        raise UrdfError(f"{where}: cannot read: {error}") from error
    _, links, joints = _parse(text, where)
    roots = [name for name in links if name not in joints]
    if len(roots) != 1:
        raise UrdfError(f"{where}: expected one root link, found {roots}")
    poses = {roots[0]: np.eye(4)}
    out = []
    for name in _tree_order(roots[0], links, joints):
        if name in joints:
            joint = joints[name]
            if joint.get("type") != "fixed":
                raise UrdfError(f"{where}: joint {joint.get('name')!r} is not fixed; models must be rigid")
            poses[name] = poses[joint.find("parent").get("link")] @ _origin(joint.find("origin"), where)
        for i, collision in enumerate(links[name].findall("collision")):
            shape = _shape(collision, f"{where} link {name!r} collision {i}", path.parent)
            shape.origin = poses[name] @ shape.origin
            out.append(shape)
    if not out:
        raise UrdfError(f"{where}: no collision elements")
    return out
