"""Generator of the ROVI workcell models and world (run: ``rosrun rovi_models generate_models --help``).

For every object model it writes into ``<out>/<name>/``:
- ``model.urdf``: one link ``<name>_link`` with the inertial, primitive/convex collision shapes, OBJ
  visual meshes and pybullet contact friction; load static models with ``useFixedBase=True``
  (``model.yaml`` says which);
- ``meshes/*.obj`` (+ ``.mtl``, and the milk's ``milk_print.png``);
- ``<name>.pcd``: the model cloud, stratified samples of the outer surface (fixed seed), model frame;
- ``model.yaml``: mass, COM, inertia and where it comes from, friction, symmetry, dimensions, files.
For every sensor model: ``model.urdf`` (link + optical frame, visual body behind the lens, no
collision) and ``model.yaml`` (intrinsics, frames, rate, noise). Finally ``worlds/workcell.world``.
All parameters are in :mod:`rovi_models.specs`. The output is deterministic (same bytes every run).
"""
from __future__ import annotations

import argparse
import math
import sys
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
import yaml

from . import specs
from .mesh import (Box, MassProperties, Mesh, Parallelogram, Patch, Revolved, Solid, Triangle, sample_surface,
                   shell_mesh_properties, write_mtl, write_obj)
from .pcd import write_pcd
from .texture import carton_atlas, draw_carton_print, random_dot_pattern, save_png

OBJECT_MODELS = ("table", "milk", "bottle", "mug", "coffecan", "crate")
SENSOR_MODELS = ("camera", "kinect", "stereo_camera", "projector")
ALL_MODELS = OBJECT_MODELS + SENSOR_MODELS


def _seed(name: str) -> int:
    """A fixed per-model seed (independent of generation order)."""
    return zlib.crc32(name.encode()) & 0xFFFF


def _f(value) -> str:
    return f"{float(value):.9g}"


def _v(values) -> str:
    return " ".join(_f(v) for v in values)


def _clean(value):
    """numpy scalars/arrays -> plain Python, floats rounded to 9 significant digits (stable YAML)."""
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_clean(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(f"{float(value):.9g}")
    return value


# --- model descriptions --------------------------------------------------------------------------------------------
@dataclass
class Visual:
    name: str                       # file stem in meshes/, and the material name
    mesh: Mesh
    rgba: Tuple[float, float, float, float]
    texture: Optional[str] = None   # file name in meshes/


@dataclass
class Collision:
    kind: str                       # box | cylinder | mesh
    xyz: Tuple[float, float, float]
    size: Tuple[float, ...] = ()    # box: (x, y, z); cylinder: (radius, length)
    mesh: Optional[Mesh] = None
    name: str = ""


@dataclass
class ObjectModel:
    name: str
    visuals: List[Visual]
    collisions: List[Collision]
    mass: MassProperties
    inertia_source: str
    friction: Tuple[float, float]
    static: bool
    patches: List[Patch]
    cloud_spacing: float
    symmetry: Dict
    dimensions: Dict
    owners: Optional[List[int]] = None
    occluders: List[Tuple[int, Solid]] = field(default_factory=list)
    textures: Dict[str, np.ndarray] = field(default_factory=dict)
    notes: str = ""


def _mesh_of(patches: Sequence[Patch]) -> Mesh:
    return Mesh.concat([p.mesh() for p in patches])


def _inertia_from_spec(values) -> np.ndarray:
    ixx, iyy, izz, ixy, ixz, iyz = values
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def _boxes_model_parts(boxes: Sequence[Box]):
    patches, owners = [], []
    for index, box in enumerate(boxes):
        for patch in box.patches():
            patches.append(patch)
            owners.append(index)
    return patches, owners, list(enumerate(boxes))


def _rgb(rgb255) -> Tuple[float, float, float, float]:
    return tuple(c / 255.0 for c in rgb255) + (1.0,)


def build_table() -> ObjectModel:
    t = specs.TABLE
    ox, oy, oz = t["spawn_xyz"]            # world position of the model origin
    hx, hy = t["length_x"] / 2, t["width_y"] / 2
    top, plate, pad = t["top_z"], t["plate_thickness"], t["pad_thickness"]
    bottom = -oz                           # the floor in the model frame
    plate_box = Box((-hx, -hy, top - plate), (hx, hy, top))
    (px0, px1), (py0, py1) = t["pick_pad_world"]
    (qx0, qx1), (qy0, qy1) = t["place_pad_world"]
    pick = Box((px0 - ox, py0 - oy, top), (px1 - ox, py1 - oy, top + pad))
    place = Box((qx0 - ox, qy0 - oy, top), (qx1 - ox, qy1 - oy, top + pad))
    inset, foot, leg, foot_h = t["foot_inset"], t["foot_size"], t["leg_size"], t["foot_height"]
    centres_x = (-hx + inset + foot / 2, hx - inset - foot / 2)
    centres_y = (-hy + inset + foot / 2, hy - inset - foot / 2)
    frame = []
    for cx in centres_x:
        for cy in centres_y:
            frame.append(Box((cx - foot / 2, cy - foot / 2, bottom), (cx + foot / 2, cy + foot / 2, bottom + foot_h)))
            frame.append(Box((cx - leg / 2, cy - leg / 2, bottom + foot_h), (cx + leg / 2, cy + leg / 2, top - plate)))
    rail = t["rail_width"]
    for z0w, z1w in t["rails_world_z"]:
        z0, z1 = z0w - oz, z1w - oz
        for cy in centres_y:   # rails along x, between the legs
            frame.append(Box((centres_x[0] + leg / 2, cy - rail / 2, z0), (centres_x[1] - leg / 2, cy + rail / 2, z1)))
        for cx in centres_x:   # rails along y
            frame.append(Box((cx - rail / 2, centres_y[0] + leg / 2, z0), (cx + rail / 2, centres_y[1] - leg / 2, z1)))
    boxes = [plate_box, pick, place] + frame
    patches, owners, occluders = _boxes_model_parts(boxes)
    volume = MassProperties.combine([b.volume_properties() for b in boxes])
    visuals = [
        Visual("table_top", _mesh_of(plate_box.patches()), t["top_rgba"]),
        Visual("table_frame", Mesh.concat([_mesh_of(b.patches()) for b in frame]), t["frame_rgba"]),
        Visual("pick_pad", _mesh_of(pick.patches()), _rgb(t["pick_rgb"])),
        Visual("place_pad", _mesh_of(place.patches()), _rgb(t["place_rgb"])),
    ]
    collisions = [Collision("box", tuple(b.center), tuple(b.size)) for b in boxes]
    dims = dict(length_x_m=t["length_x"], width_y_m=t["width_y"], height_m=t["height"],
                top_z_m=top, pad_top_z_m=top + pad,
                pick_pad_model=dict(lo=pick.lo, hi=pick.hi), place_pad_model=dict(lo=place.lo, hi=place.hi),
                spawn_xyz_m=t["spawn_xyz"])
    notes = ("Model origin centred in xy and 0.10 m below the main top (the spec's convention): spawn at "
             "(0.40, 0.60, 0.64) and the feet stand on z = 0, the top is at z 0.740 and the pad tops at 0.750. "
             "Inertia computed for uniform density over the boxes (the spec's 0.1667 kg m² is nominal). "
             "The model cloud is coarse (10 mm) and in the model frame.")
    return ObjectModel("table", visuals, collisions, volume.scaled_to(t["mass"]), "computed: uniform solid boxes",
                       t["friction"], True, patches, t["cloud_spacing"],
                       dict(type="none", note="the pads break every symmetry"), dims, owners, occluders, notes=notes)


def build_milk() -> ObjectModel:
    m = specs.MILK
    a, b = m["width_x"] / 2, m["depth_y"] / 2
    h, ridge = m["body_height"], m["ridge_height"]
    rise = ridge - h
    slope_len = math.hypot(a, rise)
    ppm, size = m["texture_px_per_mm"], m["texture_size_px"]
    rects = carton_atlas(1000 * m["width_x"], 1000 * h, 1000 * slope_len, 1000 * rise, ppm, size)
    uv = {k: r.uv_rect(size, size) for k, r in rects.items()}
    X, Y, Z = np.array([2 * a, 0, 0]), np.array([0, 2 * b, 0]), np.array([0, 0, h])
    faces = [
        Parallelogram((a, b, 0), -X, Z, uv["side+y"]), Parallelogram((-a, b, 0), -Y, Z, uv["side-x"]),
        Parallelogram((-a, -b, 0), X, Z, uv["side-y"]), Parallelogram((a, -b, 0), Y, Z, uv["side+x"]),
        Parallelogram((a, -b, h), Y, (-a, 0, rise), uv["slope+x"]),
        Parallelogram((-a, b, h), -Y, (a, 0, rise), uv["slope-x"]),
        Parallelogram((-a, -b, 0), Y, X, uv["bottom"]),
    ]
    for face, (x0, x1, yy) in (("gable+y", (a, -a, b)), ("gable-y", (-a, a, -b))):
        u0, v0, u1, v1 = uv[face]
        faces.append(Triangle((x0, yy, h), (x1, yy, h), (0, yy, ridge),
                              uvs=[(u0, v0), (u1, v0), (0.5 * (u0 + u1), v1)]))
    gable_patches = [Parallelogram((a, -b, h), Y, (-a, 0, rise)), Parallelogram((-a, b, h), -Y, (a, 0, rise)),
                     Parallelogram((-a, -b, h), Y, X), Triangle((a, b, h), (-a, b, h), (0, b, ridge)),
                     Triangle((-a, -b, h), (a, -b, h), (0, -b, ridge))]
    texture = draw_carton_print(rects, ppm, size, _seed("milk"))
    mass = MassProperties(m["mass"], np.array(m["com"]), _inertia_from_spec(m["inertia"]))
    collisions = [Collision("box", (0.0, 0.0, h / 2), (2 * a, 2 * b, h), name="body"),
                  Collision("mesh", (0.0, 0.0, 0.0), mesh=_mesh_of(gable_patches), name="milk_gable_collision")]
    dims = dict(width_x_m=2 * a, depth_y_m=2 * b, body_height_m=h, ridge_height_m=ridge,
                ridge_axis="y", grasp_height_m=0.10)
    notes = ("Gable-top carton, ridge along y. Mass properties from the spec. The print (milk_print.png, an atlas "
             "with one panel per face) differs on every face, so the appearance has no symmetry.")
    return ObjectModel("milk", [Visual("milk", _mesh_of(faces), (1.0, 1.0, 1.0, 1.0), "milk_print.png")],
                       collisions, mass, "spec §1.5", m["friction"], False, faces, m["cloud_spacing"],
                       dict(type="discrete", axis="z", order=2, angle_rad=math.pi,
                            note="geometry only: 180 deg about z; the print has no symmetry"),
                       dims, textures={"milk_print.png": texture}, notes=notes)


def build_bottle() -> ObjectModel:
    s = specs.BOTTLE
    solid = Revolved(s["profile_rz"], n_theta=48)
    patches = solid.patches()
    cap_z = s["cap_from_z"]
    body = [p for p in patches if max(p.z0, p.z1) <= cap_z]
    cap = [p for p in patches if max(p.z0, p.z1) > cap_z]
    fine = Revolved(s["profile_rz"], n_theta=512)
    shell = shell_mesh_properties(_mesh_of(fine.patches())).scaled_to(s["mass"])
    profile = np.array(s["profile_rz"])
    cylinder_top = profile[2, 1]             # the straight body ends here
    upper = profile[profile[:, 1] >= cylinder_top]
    upper_mesh = _mesh_of(Revolved(np.vstack([[0.0, cylinder_top], upper]), n_theta=24).patches())
    collisions = [Collision("cylinder", (0.0, 0.0, cylinder_top / 2), (s["radius"], cylinder_top), name="body"),
                  Collision("mesh", (0.0, 0.0, 0.0), mesh=upper_mesh, name="bottle_neck_collision")]
    dims = dict(diameter_m=2 * s["radius"], height_m=s["height"], grasp_height_m=0.10)
    notes = ("Inertia of a thin-walled shell of uniform areal density over the whole outer surface (wall, "
             "shoulder, neck, base and cap), scaled to 0.1 kg. The original's inertia (0.002436, 0.002436, "
             "0.001604, copied from the mug) was 7-20x too large for this bottle.")
    return ObjectModel("bottle", [Visual("bottle_body", _mesh_of(body), s["body_rgba"]),
                                  Visual("bottle_cap", _mesh_of(cap), s["cap_rgba"])],
                       collisions, shell, "computed: thin-walled shell with base", s["friction"], False,
                       patches, s["cloud_spacing"], dict(type="continuous", axis="z"), dims, notes=notes)


def build_coffecan() -> ObjectModel:
    s = specs.COFFECAN
    r, h, rim, inset = s["radius"], s["height"], s["rim_height"], s["rim_inset"]
    solid = Revolved([(0, 0), (r, 0), (r, h), (r - inset, h), (r - inset, h - 0.3 * rim), (0, h - 0.3 * rim)])
    patches = solid.patches()
    body, lid = patches[:2], patches[2:]
    mass = MassProperties(s["mass"], np.array(s["com"]), _inertia_from_spec(s["inertia"]))
    dims = dict(diameter_m=2 * r, height_m=h)
    return ObjectModel("coffecan", [Visual("coffecan_body", _mesh_of(body), s["body_rgba"]),
                                    Visual("coffecan_lid", _mesh_of(lid), s["lid_rgba"])],
                       [Collision("cylinder", (0.0, 0.0, h / 2), (r, h))], mass, "spec §1.5", s["friction"], True,
                       patches, s["cloud_spacing"], dict(type="continuous", axis="z"), dims,
                       notes="Static obstacle. A plain can with a recessed lid; mass properties from the spec.")


def build_mug() -> ObjectModel:
    s = specs.MUG
    r, h, wall, base = s["radius"], s["height"], s["wall"], s["base"]
    cup = Revolved([(0, 0), (r, 0), (r, h), (r - wall, h), (r - wall, base), (0, base)])
    x_in, x_out = r - 0.5 * wall, s["handle_reach_x"]
    z0, z1 = s["handle_z"]
    t, w = s["handle_thickness"], s["handle_width_y"] / 2
    handle = [Box((x_in, -w, z1 - t), (x_out, w, z1)), Box((x_in, -w, z0), (x_out, w, z0 + t)),
              Box((x_out - t, -w, z0 + t), (x_out, w, z1 - t))]
    patches = cup.patches() + [p for b in handle for p in b.patches()]
    owners = [0] * len(cup.patches()) + [1 + i for i, b in enumerate(handle) for _ in range(6)]
    occluders = [(0, cup)] + [(1 + i, b) for i, b in enumerate(handle)]
    # Mass: the cup at unit density plus the handle outside the wall (the struts start at mid-wall).
    handle_out = [Box((r, -w, z1 - t), (x_out, w, z1)), Box((r, -w, z0), (x_out, w, z0 + t)), handle[2]]
    volume = MassProperties.combine([cup.volume_properties()] + [b.volume_properties() for b in handle_out])
    collisions = [Collision("cylinder", (0.0, 0.0, h / 2), (r, h), name="cup")]
    collisions += [Collision("box", tuple(b.center), tuple(b.size), name=f"handle{i}") for i, b in enumerate(handle)]
    dims = dict(diameter_m=2 * r, height_m=h, handle_reach_x_m=x_out, wall_m=wall)
    notes = ("Static obstacle; handle toward +x. Inertia computed for a uniform ceramic cup of the spec's mass "
             "(the spec's values are the same placeholder as the original bottle's).")
    return ObjectModel("mug", [Visual("mug", _mesh_of(patches), s["rgba"])], collisions,
                       volume.scaled_to(s["mass"]), "computed: uniform solid cup and handle", s["friction"], True,
                       patches, s["cloud_spacing"], dict(type="none", note="mirror symmetric about the xz plane"),
                       dims, owners, occluders, notes=notes)


def build_crate() -> ObjectModel:
    s = specs.CRATE
    (sx, sy, sz), t = s["size"], s["wall"]
    hx, hy = sx / 2, sy / 2
    boxes = [Box((-hx, -hy, 0), (hx, hy, t)),
             Box((-hx, -hy, t), (-hx + t, hy, sz)), Box((hx - t, -hy, t), (hx, hy, sz)),
             Box((-hx + t, -hy, t), (hx - t, -hy + t, sz)), Box((-hx + t, hy - t, t), (hx - t, hy, sz))]
    patches, owners, occluders = _boxes_model_parts(boxes)
    volume = MassProperties.combine([b.volume_properties() for b in boxes])
    collisions = [Collision("box", tuple(b.center), tuple(b.size)) for b in boxes]
    dims = dict(size_m=s["size"], wall_m=t)
    return ObjectModel("crate", [Visual("crate", _mesh_of(patches), s["rgba"])], collisions,
                       volume.scaled_to(s["mass"]), "computed: uniform walls and floor", s["friction"], True,
                       patches, s["cloud_spacing"], dict(type="discrete", axis="z", order=2, angle_rad=math.pi),
                       dims, owners, occluders, notes="Static obstacle: an open box with 8 mm walls and floor.")


OBJECT_BUILDERS = {"table": build_table, "milk": build_milk, "bottle": build_bottle, "mug": build_mug,
                   "coffecan": build_coffecan, "crate": build_crate}


# --- writing object models ---------------------------------------------------------------------------------------
def _inertial_xml(mass: MassProperties) -> str:
    I = mass.inertia_kgm2
    return (f'    <inertial>\n      <origin xyz="{_v(mass.com_m)}" rpy="0 0 0"/>\n      <mass value="{_f(mass.mass_kg)}"/>\n'
            f'      <inertia ixx="{_f(I[0, 0])}" ixy="{_f(I[0, 1])}" ixz="{_f(I[0, 2])}" iyy="{_f(I[1, 1])}" '
            f'iyz="{_f(I[1, 2])}" izz="{_f(I[2, 2])}"/>\n    </inertial>\n')


def object_urdf(model: ObjectModel) -> str:
    link = f"{model.name}_link"
    out = ['<?xml version="1.0"?>',
           f"<!-- {model.name}: generated by rovi_models.generate from rovi_models.specs; do not edit.",
           f"     Frame: z up, origin at the bottom centre{' (table: see model.yaml)' if model.name == 'table' else ''}."
           f" static: {str(model.static).lower()}.",
           f"     pybullet: loadURDF(..., useFixedBase={model.static}, flags=URDF_USE_INERTIA_FROM_FILE). -->",
           f'<robot name="{model.name}">', f'  <link name="{link}">',
           # pybullet reads lateral friction here; mu2 of the spec is in model.yaml.
           f'    <contact>\n      <lateral_friction value="{_f(model.friction[0])}"/>\n'
           f'      <rolling_friction value="0"/>\n      <spinning_friction value="0"/>\n    </contact>']
    out.append(_inertial_xml(model.mass).rstrip("\n"))
    for visual in model.visuals:
        texture = f'\n        <texture filename="meshes/{visual.texture}"/>' if visual.texture else ""
        out.append(f'    <visual name="{visual.name}">\n      <origin xyz="0 0 0" rpy="0 0 0"/>\n'
                   f'      <geometry><mesh filename="meshes/{visual.name}.obj"/></geometry>\n'
                   f'      <material name="{visual.name}">\n        <color rgba="{_v(visual.rgba)}"/>{texture}\n'
                   f'      </material>\n    </visual>')
    for index, c in enumerate(model.collisions):
        name = c.name or f"collision{index}"
        if c.kind == "box":
            geometry = f'<box size="{_v(c.size)}"/>'
        elif c.kind == "cylinder":
            geometry = f'<cylinder radius="{_f(c.size[0])}" length="{_f(c.size[1])}"/>'
        else:
            geometry = f'<mesh filename="meshes/{c.name}.obj"/>'
        out.append(f'    <collision name="{name}">\n      <origin xyz="{_v(c.xyz)}" rpy="0 0 0"/>\n'
                   f'      <geometry>{geometry}</geometry>\n    </collision>')
    out += ["  </link>", "</robot>", ""]
    return "\n".join(out)


def write_object_model(model: ObjectModel, out_dir: Path) -> Dict:
    folder = out_dir / model.name
    meshes = folder / "meshes"
    meshes.mkdir(parents=True, exist_ok=True)
    for visual in model.visuals:
        write_mtl(meshes / f"{visual.name}.mtl", visual.name, visual.rgba, visual.texture)
        write_obj(meshes / f"{visual.name}.obj", visual.mesh, material=visual.name,
                  comment=f"{model.name} visual mesh '{visual.name}'")
    for c in model.collisions:
        if c.kind == "mesh":
            write_obj(meshes / f"{c.name}.obj", c.mesh, comment=f"{model.name} convex collision piece")
    for file_name, image in model.textures.items():
        save_png(meshes / file_name, image)
    (folder / "model.urdf").write_text(object_urdf(model))
    seed = _seed(model.name)
    cloud = sample_surface(model.patches, model.cloud_spacing, seed, model.occluders, model.owners)
    write_pcd(folder / f"{model.name}.pcd", cloud)
    lo, hi = Mesh.concat([v.mesh for v in model.visuals]).bounds()
    I = model.mass.inertia_kgm2
    info = dict(
        name=model.name, kind="object", static=model.static,
        frame="z up; origin at the bottom centre" if model.name != "table"
        else "z up; origin centred in xy, 0.10 m below the main top (spawn at (0.40, 0.60, 0.64))",
        link=f"{model.name}_link",
        mass_kg=model.mass.mass_kg, com_m=model.mass.com_m,
        inertia_kgm2=dict(ixx=I[0, 0], iyy=I[1, 1], izz=I[2, 2], ixy=I[0, 1], ixz=I[0, 2], iyz=I[1, 2]),
        inertia_source=model.inertia_source,
        friction=dict(mu=model.friction[0], mu2=model.friction[1],
                      note="pybullet uses mu as lateral_friction (isotropic); mu2 is the spec's second direction"),
        symmetry=model.symmetry,
        bbox_m=dict(min=lo, max=hi), dimensions=model.dimensions,
        cloud=dict(file=f"{model.name}.pcd", points=len(cloud), spacing_m=model.cloud_spacing, seed=seed,
                   sampling="stratified (jittered grid) on the outer surface, hidden faces removed"),
        files=dict(urdf="model.urdf", visuals=[f"meshes/{v.name}.obj" for v in model.visuals],
                   collisions=[f"meshes/{c.name}.obj" for c in model.collisions if c.kind == "mesh"],
                   textures=[f"meshes/{t}" for t in model.textures]),
        notes=model.notes,
    )
    _write_yaml(folder / "model.yaml", info)
    return info


def _write_yaml(path: Path, data: Dict) -> None:
    text = yaml.safe_dump(_clean(data), sort_keys=False, default_flow_style=None, width=110, allow_unicode=True)
    path.write_text("# generated by rovi_models.generate; do not edit\n" + text)


# --- sensor models --------------------------------------------------------------------------------------------
SENSOR_SPECS = {"camera": specs.CAMERA, "kinect": specs.KINECT, "stereo_camera": specs.STEREO,
                "projector": specs.PROJECTOR}
_TINY_INERTIAL = ('    <inertial>\n      <mass value="0.001"/>\n'
                  '      <inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/>\n    </inertial>')


def sensor_frames(name: str) -> Dict[str, str]:
    """Frame names of a sensor model: its link and optical frame(s)."""
    if name == "stereo_camera":
        return dict(link="stereo_camera_link", optical="stereo_left_optical_frame",
                    right_link="stereo_right_link", right_optical="stereo_right_optical_frame")
    return dict(link=f"{name}_link", optical=f"{name}_optical_frame")


def sensor_urdf(name: str) -> str:
    s = SENSOR_SPECS[name]
    frames = sensor_frames(name)
    rpy = _v(specs.LINK_T_OPTICAL_RPY)
    out = ['<?xml version="1.0"?>',
           f"<!-- {name}: generated by rovi_models.generate; do not edit. The link frame is x forward (the viewing",
           "     direction), y left, z up; the optical frame (REP 103) is z forward, x right, y down. The visual body",
           "     sits behind the lens (x < 0) so it never shows in the sensor's own image; no collision. -->",
           f'<robot name="{name}">', f'  <link name="{frames["link"]}">', _TINY_INERTIAL]
    if "body" in s:
        bx, by, bz = s["body"]
        y_offset = 0.5 * s["right_xyz"][1] if name == "stereo_camera" else 0.0
        out.append(f'    <visual name="body">\n      <origin xyz="{_v((-bx / 2 - 0.005, y_offset, 0))}" rpy="0 0 0"/>\n'
                   f'      <geometry><box size="{_v(s["body"])}"/></geometry>\n'
                   f'      <material name="sensor_body"><color rgba="0.15 0.15 0.15 1"/></material>\n    </visual>')
    out.append("  </link>")
    out += [f'  <joint name="{frames["optical"]}_joint" type="fixed">', f'    <parent link="{frames["link"]}"/>',
            f'    <child link="{frames["optical"]}"/>', f'    <origin xyz="0 0 0" rpy="{rpy}"/>', "  </joint>",
            f'  <link name="{frames["optical"]}">', _TINY_INERTIAL, "  </link>"]
    if name == "stereo_camera":
        out += ['  <joint name="stereo_right_joint" type="fixed">', f'    <parent link="{frames["link"]}"/>',
                f'    <child link="{frames["right_link"]}"/>', f'    <origin xyz="{_v(s["right_xyz"])}" rpy="0 0 0"/>',
                "  </joint>", f'  <link name="{frames["right_link"]}">', _TINY_INERTIAL, "  </link>",
                f'  <joint name="{frames["right_optical"]}_joint" type="fixed">',
                f'    <parent link="{frames["right_link"]}"/>', f'    <child link="{frames["right_optical"]}"/>',
                f'    <origin xyz="0 0 0" rpy="{rpy}"/>', "  </joint>",
                f'  <link name="{frames["right_optical"]}">', _TINY_INERTIAL, "  </link>"]
    out += ["</robot>", ""]
    return "\n".join(out)


def sensor_info(name: str) -> Dict:
    s = SENSOR_SPECS[name]
    frames = sensor_frames(name)
    info = dict(name=name, kind="sensor", static=True, sensor_type=s["type"], frames=frames,
                link_T_optical_rpy=specs.LINK_T_OPTICAL_RPY,
                frame_convention="link: x forward (view direction), y left, z up; optical (REP 103): "
                                 "z forward, x right, y down",
                default_pose=dict(xyz=s["xyz"], rpy=s["rpy"], note="world pose of the link (spec §2)"))
    if name == "projector":
        info.update(fov_rad=s["fov"], near_m=s["near"], far_m=s["far"], rate_hz=s["rate_hz"],
                    always_on=s["always_on"], pattern=dict(file="pattern.png", width_px=s["pattern_px"],
                                                           height_px=s["pattern_px"], seed=_seed(name)),
                    notes="Projects pattern.png along the link x axis (optical z); no visual, so it never "
                          "occludes the top camera 0.2 m above it. Switched on/off by the simulator.")
        return info
    info.update(width_px=s["width"], height_px=s["height"], hfov_rad=s["hfov"],
                focal_length_px=specs.focal_length_px(s["width"], s["hfov"]),
                vfov_rad=2 * math.atan(s["height"] / 2 / specs.focal_length_px(s["width"], s["hfov"])),
                near_m=s["near"], far_m=s["far"], rate_hz=s["rate_hz"],
                noise=dict(image_stddev=s["image_noise_stddev"], image_mean=0.0))
    if name == "kinect":
        info["noise"].update(depth_stddev_m=s["depth_noise_stddev"], depth_quantization=s["depth_quantization"],
                             disparity_baseline_m=s["disparity_baseline"], disparity_subpixel_px=s["disparity_subpixel"])
        info.update(cloud_min_m=s["cloud_min"], cloud_max_m=s["cloud_max"],
                    notes="Kinect-like RGB-D sensor; noise off by default. Quantisation: disparity f*b/z rounded "
                          "to disparity_subpixel_px steps.")
    if name == "stereo_camera":
        info.update(baseline_m=-s["right_xyz"][1], right_xyz_in_left_m=s["right_xyz"],
                    notes="Left camera at the link; right camera at (0, -0.08, 0) in the left link frame "
                          "(to the right in the image).")
    return info


def write_sensor_model(name: str, out_dir: Path) -> Dict:
    folder = out_dir / name
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "model.urdf").write_text(sensor_urdf(name))
    info = sensor_info(name)
    if name == "projector":
        p = specs.PROJECTOR
        save_png(folder / "pattern.png", random_dot_pattern(p["pattern_px"], p["pattern_px"], p["dot_px"],
                                                            p["dot_density"], _seed(name), p["pattern_rgb"]))
    _write_yaml(folder / "model.yaml", info)
    return info


# --- the world ----------------------------------------------------------------------------------------------------
def _pose(xyz, rpy) -> str:
    return _v(tuple(xyz) + tuple(rpy))


def _camera_sdf(name: str, s: Dict, indent: str, pose: str = "0 0 0 0 0 0") -> str:
    return (f'{indent}<camera name="{name}">\n{indent}  <pose>{pose}</pose>\n'
            f'{indent}  <horizontal_fov>{_f(s["hfov"])}</horizontal_fov>\n'
            f'{indent}  <image><width>{s["width"]}</width><height>{s["height"]}</height><format>R8G8B8</format></image>\n'
            f'{indent}  <clip><near>{_f(s["near"])}</near><far>{_f(s["far"])}</far></clip>\n'
            f'{indent}  <noise><type>gaussian</type><mean>0</mean><stddev>{_f(s["image_noise_stddev"])}</stddev></noise>\n'
            f'{indent}</camera>\n')


def world_sdf() -> str:
    w, r = specs.WORLD, specs.ROBOT
    t = specs.TABLE
    out = ['<?xml version="1.0"?>',
           "<!-- The ROVI workcell (generated by rovi_models.generate; do not edit). SDF 1.6, the subset that",
           "     rovi_models.load_world reads. <include> uris model://<name> name models in models/<name>/.",
           "     Graspable objects are not part of the world: the launch file or the tests spawn them. -->",
           '<sdf version="1.6">', f'  <world name="{w["name"]}">',
           f'    <gravity>{_v(w["gravity"])}</gravity>',
           '    <physics name="default" type="bullet">',
           f'      <max_step_size>{_f(w["time_step"])}</max_step_size>',
           f'      <real_time_factor>{_f(w["real_time_factor"])}</real_time_factor>',
           f'      <real_time_update_rate>{_f(1.0 / w["time_step"])}</real_time_update_rate>',
           "    </physics>",
           f'    <scene><ambient>{_v(w["ambient"])}</ambient><background>{_v(w["background"])}</background>'
           "<shadows>0</shadows></scene>",
           '    <model name="ground_plane">', "      <static>true</static>", '      <link name="link">',
           '        <collision name="collision"><geometry><plane><normal>0 0 1</normal><size>20 20</size></plane>'
           "</geometry></collision>",
           '        <visual name="visual"><geometry><plane><normal>0 0 1</normal><size>20 20</size></plane>'
           "</geometry></visual>",
           "      </link>", "    </model>",
           "    <!-- table: model origin 0.10 below the main top (top at z 0.740, pads at 0.750) -->",
           "    <include>", "      <name>table</name>", "      <uri>model://table</uri>",
           f'      <pose>{_pose(t["spawn_xyz"], (0, 0, 0))}</pose>', "      <static>true</static>", "    </include>",
           "    <!-- obstacles (spec §1.4) -->"]
    for name, model, xyz, rpy in specs.OBSTACLES:
        out += ["    <include>", f"      <name>{name}</name>", f"      <uri>model://{model}</uri>",
                f"      <pose>{_pose(xyz, rpy)}</pose>", "      <static>true</static>", "    </include>"]
    out += ["    <!-- robot: the UR5 + WSG50 of ur5_description (robot_description); only its base pose is set here -->",
            "    <include>", f'      <name>{r["name"]}</name>', f'      <uri>model://{r["name"]}</uri>',
            f'      <pose>{_pose(r["xyz"], r["rpy"])}</pose>', "    </include>",
            "    <!-- sensors (spec §2): the model pose is the sensor link (x forward); optical frames per REP 103 -->"]
    cam = specs.CAMERA
    out += ['    <model name="camera">', "      <static>true</static>", f'      <pose>{_pose(cam["xyz"], cam["rpy"])}</pose>',
            '      <link name="camera_link">', '        <sensor name="camera" type="camera">',
            f'          <update_rate>{_f(cam["rate_hz"])}</update_rate>',
            _camera_sdf("camera", cam, "          ").rstrip("\n"),
            "        </sensor>", "      </link>", "    </model>"]
    k = specs.KINECT
    out += ['    <model name="kinect">', "      <static>true</static>", f'      <pose>{_pose(k["xyz"], k["rpy"])}</pose>',
            '      <link name="kinect_link">', '        <sensor name="kinect" type="depth">',
            f'          <update_rate>{_f(k["rate_hz"])}</update_rate>',
            _camera_sdf("kinect", k, "          ").rstrip("\n"),
            '          <plugin name="kinect" filename="bullet_sim">',
            f'            <point_cloud_cutoff>{_f(k["cloud_min"])}</point_cloud_cutoff>',
            f'            <point_cloud_cutoff_max>{_f(k["cloud_max"])}</point_cloud_cutoff_max>',
            f'            <depth_noise_stddev>{_f(k["depth_noise_stddev"])}</depth_noise_stddev>',
            f'            <depth_quantization>{str(k["depth_quantization"]).lower()}</depth_quantization>',
            f'            <disparity_baseline>{_f(k["disparity_baseline"])}</disparity_baseline>',
            f'            <disparity_subpixel>{_f(k["disparity_subpixel"])}</disparity_subpixel>',
            "          </plugin>", "        </sensor>", "      </link>", "    </model>"]
    st = specs.STEREO
    out += ['    <model name="stereo_camera">', "      <static>true</static>",
            f'      <pose>{_pose(st["xyz"], st["rpy"])}</pose>',
            '      <link name="stereo_camera_link">', '        <sensor name="stereo_camera" type="multicamera">',
            f'          <update_rate>{_f(st["rate_hz"])}</update_rate>',
            _camera_sdf("left", st, "          ").rstrip("\n"),
            _camera_sdf("right", st, "          ", _pose(st["right_xyz"], (0, 0, 0))).rstrip("\n"),
            "        </sensor>", "      </link>", "    </model>"]
    p = specs.PROJECTOR
    out += ['    <model name="projector">', "      <static>true</static>", f'      <pose>{_pose(p["xyz"], p["rpy"])}</pose>',
            '      <link name="projector_link">', '        <projector name="projector">',
            "          <texture>model://projector/pattern.png</texture>",
            f'          <fov>{_f(p["fov"])}</fov>', f'          <near_clip>{_f(p["near"])}</near_clip>',
            f'          <far_clip>{_f(p["far"])}</far_clip>',
            '          <plugin name="projector" filename="bullet_sim">',
            f'            <always_on>{str(p["always_on"]).lower()}</always_on>',
            f'            <update_rate>{_f(p["rate_hz"])}</update_rate>',
            "          </plugin>", "        </projector>", "      </link>", "    </model>"]
    out += ["  </world>", "</sdf>", ""]
    return "\n".join(out)


# --- entry point -------------------------------------------------------------------------------------------------
def generate(out_dir, names: Optional[Sequence[str]] = None, world: bool = True) -> Dict[str, Dict]:
    """Write the named models (default: all) and the world into out_dir; return each model's info."""
    out_dir = Path(out_dir)
    names = list(ALL_MODELS if not names else names)
    unknown = [n for n in names if n not in ALL_MODELS]
    if unknown:
        raise ValueError(f"generate: unknown models {unknown}; known: {', '.join(ALL_MODELS)}")
    out_dir.mkdir(parents=True, exist_ok=True)
    infos = {}
    for name in names:
        if name in OBJECT_BUILDERS:
            infos[name] = write_object_model(OBJECT_BUILDERS[name](), out_dir)
        else:
            infos[name] = write_sensor_model(name, out_dir)
    if world:
        (out_dir / "worlds").mkdir(exist_ok=True)
        (out_dir / "worlds" / "workcell.world").write_text(world_sdf())
    return infos


def main(argv: Optional[Sequence[str]] = None) -> int:
    from .paths import default_models_dir
    parser = argparse.ArgumentParser(
        prog="generate_models",
        description="Generate the ROVI workcell models (URDF, OBJ meshes, textures, PCD clouds, model.yaml) "
                    "and worlds/workcell.world from the parameters in rovi_models.specs.")
    parser.add_argument("--out", type=Path, default=None,
                        help="output folder (default: the repository's models/ folder)")
    parser.add_argument("--only", action="append", choices=ALL_MODELS, metavar="NAME",
                        help=f"generate only this model (repeatable); one of: {', '.join(ALL_MODELS)}")
    parser.add_argument("--no-world", action="store_true", help="do not write worlds/workcell.world")
    args = parser.parse_args(argv)
    out_dir = args.out if args.out is not None else default_models_dir()
    infos = generate(out_dir, args.only, world=not args.no_world)
    for name, info in infos.items():
        cloud = info.get("cloud")
        extra = f"{cloud['points']} cloud points at {cloud['spacing_m'] * 1000:.1f} mm" if cloud else info["sensor_type"]
        print(f"{name:14s} {extra}")
    print(f"wrote {len(infos)} models{'' if args.no_world else ' and worlds/workcell.world'} to {out_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
