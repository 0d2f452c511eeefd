"""The object models of the workcell (table, milk, bottle, mug, coffee can, crate, package, can): their description from
:mod:`rovi_models.specs` (meshes, collision shapes, mass properties, cloud sampling) and their files (model.urdf,
meshes/, <name>.pcd, model.yaml). Part of the generator, :mod:`rovi_models.generate`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import specs
from .generated import model_seed, num, nums, write_yaml
from .mesh import (Box, MassProperties, Mesh, Parallelogram, Patch, Revolved, Solid, Triangle, sample_surface,
                   shell_mesh_properties, write_mtl, write_obj)
from .pcd import write_pcd
from .texture import carton_atlas, draw_carton_print, save_png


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
    texture = draw_carton_print(rects, ppm, size, model_seed("milk"))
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


def build_package() -> ObjectModel:
    s = specs.PACKAGE
    sx, sy, sz = s["size"]
    box = Box((-sx / 2, -sy / 2, 0.0), (sx / 2, sy / 2, sz))
    patches = box.patches()
    dims = dict(width_x_m=sx, depth_y_m=sy, height_m=sz)
    notes = ("A closed carton box, not of square section: grasped across x it is 55 mm wide, across y 85 mm. "
             "Inertia of a uniform solid box. No grasp table names it: its grasps come from its shape.")
    return ObjectModel("package", [Visual("package", _mesh_of(patches), s["rgba"])],
                       [Collision("box", tuple(box.center), tuple(box.size), name="body")],
                       box.volume_properties().scaled_to(s["mass"]), "computed: uniform solid box", s["friction"],
                       False, patches, s["cloud_spacing"], dict(type="discrete", axis="z", order=2, angle_rad=math.pi),
                       dims, notes=notes)


def build_can() -> ObjectModel:
    s = specs.CAN
    r, h = s["radius"], s["height"]
    solid = Revolved([(0, 0), (r, 0), (r, h), (0, h)], n_theta=48)
    patches = solid.patches()
    body, lid = patches[:2], patches[2:]
    dims = dict(diameter_m=2 * r, height_m=h)
    notes = ("A plain drink can. Inertia of a uniform solid cylinder (a filled can). No grasp table names it: its "
             "grasps come from its shape.")
    return ObjectModel("can", [Visual("can_body", _mesh_of(body), s["body_rgba"]),
                               Visual("can_lid", _mesh_of(lid), s["lid_rgba"])],
                       [Collision("cylinder", (0.0, 0.0, h / 2), (r, h), name="body")],
                       solid.volume_properties().scaled_to(s["mass"]), "computed: uniform solid cylinder",
                       s["friction"], False, patches, s["cloud_spacing"], dict(type="continuous", axis="z"), dims,
                       notes=notes)


OBJECT_BUILDERS = {"table": build_table, "milk": build_milk, "bottle": build_bottle, "mug": build_mug,
                   "coffecan": build_coffecan, "crate": build_crate, "package": build_package, "can": build_can}


# --- writing object models ---------------------------------------------------------------------------------------
def _inertial_xml(mass: MassProperties) -> str:
    I = mass.inertia_kgm2
    return (f'    <inertial>\n      <origin xyz="{nums(mass.com_m)}" rpy="0 0 0"/>\n'
            f'      <mass value="{num(mass.mass_kg)}"/>\n'
            f'      <inertia ixx="{num(I[0, 0])}" ixy="{num(I[0, 1])}" ixz="{num(I[0, 2])}" iyy="{num(I[1, 1])}" '
            f'iyz="{num(I[1, 2])}" izz="{num(I[2, 2])}"/>\n    </inertial>\n')


def object_urdf(model: ObjectModel) -> str:
    link = f"{model.name}_link"
    table_note = " (table: see model.yaml)" if model.name == "table" else ""
    out = ['<?xml version="1.0"?>',
           f"<!-- {model.name}: generated by rovi_models.generate from rovi_models.specs; do not edit.",
           f"     Frame: z up, origin at the bottom centre{table_note}."
           f" static: {str(model.static).lower()}.",
           f"     pybullet: loadURDF(..., useFixedBase={model.static}, flags=URDF_USE_INERTIA_FROM_FILE). -->",
           f'<robot name="{model.name}">', f'  <link name="{link}">',
           # pybullet reads lateral friction here; mu2 of the spec is in model.yaml.
           f'    <contact>\n      <lateral_friction value="{num(model.friction[0])}"/>\n'
           f'      <rolling_friction value="0"/>\n      <spinning_friction value="0"/>\n    </contact>']
    out.append(_inertial_xml(model.mass).rstrip("\n"))
    for visual in model.visuals:
        texture = f'\n        <texture filename="meshes/{visual.texture}"/>' if visual.texture else ""
        out.append(f'    <visual name="{visual.name}">\n      <origin xyz="0 0 0" rpy="0 0 0"/>\n'
                   f'      <geometry><mesh filename="meshes/{visual.name}.obj"/></geometry>\n'
                   f'      <material name="{visual.name}">\n        <color rgba="{nums(visual.rgba)}"/>{texture}\n'
                   f'      </material>\n    </visual>')
    for index, c in enumerate(model.collisions):
        name = c.name or f"collision{index}"
        if c.kind == "box":
            geometry = f'<box size="{nums(c.size)}"/>'
        elif c.kind == "cylinder":
            geometry = f'<cylinder radius="{num(c.size[0])}" length="{num(c.size[1])}"/>'
        else:
            geometry = f'<mesh filename="meshes/{c.name}.obj"/>'
        out.append(f'    <collision name="{name}">\n      <origin xyz="{nums(c.xyz)}" rpy="0 0 0"/>\n'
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
    seed = model_seed(model.name)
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
    write_yaml(folder / "model.yaml", info)
    return info
