"""Fold the links a URDF attaches by fixed joints into their parents, with exact combined inertias.

pybullet's articulated-body solver pays for every link, fixed or not: the UR5 + WSG50 description has 16 links of
which 8 only hang on fixed joints (link0, ee, tcp, the gripper base, fingers and pads). ``merge_fixed_links``
returns an equivalent URDF with one link per moving body: visuals and collisions keep their poses, masses add up,
and the inertia tensors are moved to the common centre of mass (parallel-axis theorem) and written in their
principal frame. pybullet's own URDF_MERGE_FIXED_LINKS flag is not used: it combines the inertias inexactly (the
UR5 wrist's mass matrix entry was 6 % off) and prints every merge step to stdout.
"""
import xml.etree.ElementTree as ET

import numpy as np

from ros_utils import transforms as tf


def _origin(element):
    o = element.find("origin") if element is not None else None
    xyz = [float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()]
    rpy = [float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
    return tf.make_transform(xyz, rpy=rpy)


def _set_origin(element, T):
    o = element.find("origin")
    if o is None:
        o = ET.SubElement(element, "origin")
    o.set("xyz", " ".join(repr(float(v)) for v in T[:3, 3]))
    o.set("rpy", " ".join(repr(float(v)) for v in tf.matrix_to_rpy(T[:3, :3])))


def _inertial(link):
    """(mass, link_T_com, inertia tensor about the COM in the COM frame) of a link; mass 0 if none."""
    i = link.find("inertial")
    if i is None or i.find("mass") is None:
        return 0.0, np.eye(4), np.zeros((3, 3))
    t = i.find("inertia")
    get = (lambda k: float(t.get(k, "0"))) if t is not None else (lambda k: 0.0)
    tensor = np.array([[get("ixx"), get("ixy"), get("ixz")],
                       [get("ixy"), get("iyy"), get("iyz")],
                       [get("ixz"), get("iyz"), get("izz")]])
    return float(i.find("mass").get("value")), _origin(i), tensor


def combine_inertials(parts):
    """Combine ``[(mass, carrier_T_com, inertia about com in com frame)]`` into one
    ``(mass, carrier_T_principal, principal moments (3,))``."""
    mass = sum(m for m, _, _ in parts)
    if mass <= 0.0:
        return 0.0, np.eye(4), np.zeros(3)
    com = sum(m * T[:3, 3] for m, T, _ in parts) / mass
    tensor = np.zeros((3, 3))
    for m, T, I in parts:
        R, d = T[:3, :3], T[:3, 3] - com
        tensor += R @ I @ R.T + m * (d @ d * np.eye(3) - np.outer(d, d))
    moments, axes = np.linalg.eigh(tensor)
    if np.linalg.det(axes) < 0:            # a proper rotation for the inertial frame
        axes[:, 2] *= -1.0
    frame = np.eye(4)
    frame[:3, :3], frame[:3, 3] = axes, com
    return mass, frame, moments


def carriers_of(robot, kept=None):
    """For every link of a parsed URDF ``robot``: ``(carrier name, carrier_T_link)``, the carrier being the nearest
    link at or above it in ``kept`` (default: the links whose parent joint is not fixed, i.e. what merging keeps);
    only fixed joints may lie in between. Raises ValueError for a link that hangs on a moving joint outside ``kept``."""
    links = [l.get("name") for l in robot.findall("link")]
    parent_of = {j.find("child").get("link"): j for j in robot.findall("joint")}
    if kept is None:
        kept = {name for name in links if name not in parent_of or parent_of[name].get("type") != "fixed"}
    out = {}
    for name in links:
        T, current = np.eye(4), name
        while current not in kept:
            j = parent_of.get(current)
            if j is None or j.get("type") != "fixed":
                raise ValueError(f"link '{name}' is neither kept nor fixed to a kept link")
            T = _origin(j) @ T
            current = j.find("parent").get("link")
        out[name] = (current, T)
    return out


def merge_fixed_links(urdf_xml):
    """The URDF with every fixed-joint child folded into its parent (see the module docstring)."""
    robot = ET.fromstring(urdf_xml)
    links = {l.get("name"): l for l in robot.findall("link")}
    joints = robot.findall("joint")
    frames = carriers_of(robot)
    carrier = {name: c for name, (c, _) in frames.items()}
    carrier_T = {name: T for name, (_, T) in frames.items()}
    merged = {}
    for name, link in links.items():
        merged.setdefault(carrier[name], []).append(name)
    for target, members in merged.items():
        out = links[target]
        parts = []
        for name in members:
            m, link_T_com, I = _inertial(links[name])
            parts.append((m, carrier_T[name] @ link_T_com, I))
            if name == target:
                continue
            for tag in ("visual", "collision"):
                for el in links[name].findall(tag):
                    _set_origin(el, carrier_T[name] @ _origin(el))
                    out.append(el)
        mass, frame, moments = combine_inertials(parts)
        old = out.find("inertial")
        if old is not None:
            out.remove(old)
        if mass > 0.0:
            inertial = ET.SubElement(out, "inertial")
            _set_origin(inertial, frame)
            ET.SubElement(inertial, "mass", value=repr(mass))
            ET.SubElement(inertial, "inertia", ixx=repr(float(moments[0])), ixy="0", ixz="0",
                          iyy=repr(float(moments[1])), iyz="0", izz=repr(float(moments[2])))
    for j in joints:
        if j.get("type") == "fixed":
            robot.remove(j)
            continue
        parent = j.find("parent").get("link")
        if carrier[parent] != parent:      # a moving joint on a merged link: re-anchor it on the carrier
            _set_origin(j, carrier_T[parent] @ _origin(j))
            j.find("parent").set("link", carrier[parent])
    for name in links:
        if carrier[name] != name:
            robot.remove(links[name])
    return ET.tostring(robot, encoding="unicode")
