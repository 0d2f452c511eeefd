"""What a SpawnModel request's ``model_xml`` asks for, as Gazebo reads it (no rospy, no pybullet).

:func:`parse_model_xml` gives a :class:`ModelXml`: one of our model types (``urdf`` None), or a URDF text to load
as it is (a URDF, or a single-link SDF converted by :func:`sdf_to_urdf`). Gazebo spawns the text's geometry; we do
that too, except where the text *is* one of our models, which then keeps its tuned contact settings and meshes:

- a plain name (``milk``): that model type;
- a URDF or SDF with no geometry (no ``<inertial>``, ``<collision>`` or ``<visual>``) named after a model type,
  e.g. ``<robot name="milk"><gazebo><static>true</static></gazebo></robot>``: that model type (our short form);
- the URDF of a model in models/ (element for element, ``<gazebo>`` blocks aside), as rovi_system sends it: that
  model type;
- any other URDF, or an SDF model with one link: its own links, geometry, inertia and ``<contact>`` settings.

``static``: True/False from a ``<static>`` element (a URDF's ``<gazebo>`` block or the SDF model's), None if none.
``spawn_T_model``: the SDF model's ``<pose>`` (Gazebo puts the model at initial_pose composed with it); identity for
a URDF.
"""
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from ros_utils import transforms as tf

from .exceptions import ModelError

MAX_MODEL_XML_BYTES = 1 << 20             # a spawn request's model_xml (our models' URDFs are a few kB)
GEOMETRY_TAGS = ("inertial", "collision", "visual")


@dataclass(frozen=True)
class ModelXml:
    name: str                             # the model name in the text, or the plain type name
    static: Optional[bool] = None
    urdf: Optional[str] = None            # None: our model type ``name``; else the URDF text to load
    kind: str = "type"                    # "type", "urdf" or "sdf": where it came from (for messages)
    spawn_T_model: np.ndarray = field(default_factory=lambda: np.eye(4), compare=False)

    @property
    def model_type(self):
        """The Simulator's model type: ours, or ``urdf:<name>`` / ``sdf:<name>`` (never one of ours, so none of
        our per-type contact settings applies to a foreign geometry)."""
        return self.name if self.urdf is None else f"{self.kind}:{self.name}"


def _static_flag(root, where):
    flags = [e.text.strip().lower() for e in root.iter("static") if e.text]
    if any(f not in ("true", "false", "1", "0") for f in flags):
        raise ModelError(f"{where}: <static> must be true or false, got {flags}")
    return any(f in ("true", "1") for f in flags) if flags else None


def _has_geometry(model):
    return any(next(model.iter(tag), None) is not None for tag in GEOMETRY_TAGS)


def _canonical(robot):
    """The URDF element as canonical XML text, ``<gazebo>`` blocks and whitespace aside."""
    copy = ET.fromstring(ET.tostring(robot))
    for g in copy.findall("gazebo"):
        copy.remove(g)
    return ET.canonicalize(ET.tostring(copy, encoding="unicode"), strip_text=True)


def _our_model_urdf(name):
    """The URDF text of our model type ``name``, or None if there is no such model."""
    import rovi_models
    if name not in rovi_models.list_models():
        return None
    with open(rovi_models.model_urdf(name), encoding="utf-8") as f:
        return f.read()


def parse_model_xml(model_xml, where="model_xml", our_model_urdf=_our_model_urdf):
    """The :class:`ModelXml` of a SpawnModel ``model_xml`` (see the module doc); ModelError naming ``where`` if
    it is empty, too long, not XML, has entity declarations, or is neither a URDF nor an SDF model.
    ``our_model_urdf(name)``: the URDF text of our model type ``name``, or None (rovi_models by default)."""
    if len(model_xml or "") > MAX_MODEL_XML_BYTES:
        raise ModelError(f"{where} has {len(model_xml)} characters, more than the limit of {MAX_MODEL_XML_BYTES}")
    text = (model_xml or "").strip()
    if not text:
        raise ModelError(f"{where} is empty: give a URDF or SDF, or the type name of a model in models/")
    if not text.startswith("<"):
        return ModelXml(text)
    if "<!ENTITY" in text:      # no model file needs entities; refusing them rules out entity-expansion bombs
        raise ModelError(f"{where}: XML entity declarations (<!ENTITY) are not accepted")
    try:
        root = ET.fromstring(text)
    except ET.ParseError as e:
        raise ModelError(f"{where} is not valid XML: {e}") from None
    model = root if root.tag in ("robot", "model") else root.find("model")
    if model is None or not model.get("name"):
        raise ModelError(f"{where}: no <robot name=...> or <sdf><model name=...> (root <{root.tag}>)")
    name, static = model.get("name"), _static_flag(root, where)
    if not _has_geometry(model):
        return ModelXml(name, static)                              # the short form: a model type by name
    if model.tag == "robot":
        ours = our_model_urdf(name)
        if ours is not None and _canonical(ET.fromstring(ours)) == _canonical(model):
            return ModelXml(name, static)
        return ModelXml(name, static, ET.tostring(model, encoding="unicode"), "urdf")
    urdf, model_T = sdf_to_urdf(model, where)
    return ModelXml(name, static, urdf, "sdf", model_T)


# --- SDF -> URDF (one link) -----------------------------------------------------------------------------------
def _floats(text, n, where):
    try:
        values = [float(v) for v in (text or "").split()]
    except ValueError:
        raise ModelError(f"{where}: expected {n} numbers, got {text!r}") from None
    if len(values) != n or not np.all(np.isfinite(values)):
        raise ModelError(f"{where}: expected {n} finite numbers, got {text!r}")
    return values


def _pose(elem, where):
    """parent_T_elem of an SDF element's ``<pose>`` (x y z roll pitch yaw); identity if it has none."""
    p = elem.find("pose")
    if p is None:
        return np.eye(4)
    if p.get("relative_to") or p.get("frame"):
        raise ModelError(f"{where}: <pose relative_to=...> is not supported (poses are relative to the parent)")
    v = _floats(p.text, 6, f"{where} <pose>")
    return tf.make_transform(v[:3], rpy=v[3:])


def _origin(T):
    xyz, rpy = tf.to_xyz_rpy(T)
    return ET.Element("origin", xyz=" ".join(f"{v:.9g}" for v in xyz), rpy=" ".join(f"{v:.9g}" for v in rpy))


def _geometry(geom, where):
    out = ET.Element("geometry")
    shapes = [g for g in geom] if geom is not None else []
    if len(shapes) != 1:
        raise ModelError(f"{where}: <geometry> needs exactly one shape, got {[g.tag for g in shapes]}")
    g = shapes[0]
    if g.tag == "box":
        ET.SubElement(out, "box", size=" ".join(map(str, _floats(g.findtext("size"), 3, f"{where} box size"))))
    elif g.tag == "cylinder":
        ET.SubElement(out, "cylinder", radius=str(_floats(g.findtext("radius"), 1, f"{where} radius")[0]),
                      length=str(_floats(g.findtext("length"), 1, f"{where} length")[0]))
    elif g.tag == "sphere":
        ET.SubElement(out, "sphere", radius=str(_floats(g.findtext("radius"), 1, f"{where} radius")[0]))
    elif g.tag == "mesh":
        uri = (g.findtext("uri") or "").strip()
        if uri.startswith("model://") or not uri:
            raise ModelError(f"{where}: mesh uri {uri!r}: give a package:// URI or an absolute path "
                             f"(model:// needs GAZEBO_MODEL_PATH, which this simulator has not)")
        mesh = ET.SubElement(out, "mesh", filename=uri[len("file://"):] if uri.startswith("file://") else uri)
        if g.find("scale") is not None:
            mesh.set("scale", " ".join(map(str, _floats(g.findtext("scale"), 3, f"{where} mesh scale"))))
    else:
        raise ModelError(f"{where}: geometry <{g.tag}> is not supported (box, cylinder, sphere, mesh)")
    return out


def sdf_to_urdf(model, where="model_xml"):
    """``(urdf_text, spawn_T_model)`` of an SDF ``<model>`` with exactly one ``<link>``: the link's pose folds into
    its inertial, collision and visual origins (the URDF's link frame is the SDF model frame); the inertia and
    mass are the SDF's, the first collision's ODE friction ``mu`` becomes the link's lateral friction."""
    links = model.findall("link")
    if len(links) != 1 or model.findall("joint") or model.findall("model") or model.findall("include"):
        raise ModelError(f"{where}: only an SDF <model> with exactly one <link> (no joints, nested models or "
                         f"includes) is supported, got {len(links)} links; give a URDF for articulated models")
    link = links[0]
    lname = link.get("name") or "link"
    model_T_link = _pose(link, f"{where} link '{lname}'")
    robot = ET.Element("robot", name=model.get("name"))
    out = ET.SubElement(robot, "link", name=lname)
    inertial = link.find("inertial")
    if inertial is not None:
        i_out = ET.SubElement(out, "inertial")
        i_out.append(_origin(model_T_link @ _pose(inertial, f"{where} inertial")))
        ET.SubElement(i_out, "mass", value=str(_floats(inertial.findtext("mass", "1"), 1, f"{where} mass")[0]))
        inertia = inertial.find("inertia")
        keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
        values = {k: _floats(inertia.findtext(k, "0") if inertia is not None else "0", 1, f"{where} {k}")[0]
                  for k in keys}
        ET.SubElement(i_out, "inertia", {k: str(v) for k, v in values.items()})
    mu = None
    for tag in ("collision", "visual"):
        for k, e in enumerate(link.findall(tag)):
            e_where = f"{where} {tag} '{e.get('name', k)}'"
            e_out = ET.SubElement(out, tag, name=e.get("name", f"{tag}{k}"))
            e_out.append(_origin(model_T_link @ _pose(e, e_where)))
            e_out.append(_geometry(e.find("geometry"), e_where))
            if tag == "collision" and mu is None and e.find("surface/friction/ode/mu") is not None:
                mu = _floats(e.findtext("surface/friction/ode/mu"), 1, f"{e_where} mu")[0]
    if mu is not None:
        contact = ET.Element("contact")
        ET.SubElement(contact, "lateral_friction", value=str(mu))
        out.insert(0, contact)
    return ET.tostring(robot, encoding="unicode"), _pose(model, f"{where} model")
