"""Side grasps synthesised from a model's shape: antipodal contact pairs for the WSG50's parallel jaws.

Sampling (seeded): points on the surfaces of the model's collision primitives (``parse_model_shapes`` of
models/<name>/model.urdf: boxes, cylinders, spheres, convex meshes), area-weighted. A point whose outward normal is
near horizontal gives a jaw axis ``a`` (its normal's horizontal part, reversed); the line through it along ``a``
crosses the model, and its outermost entry and exit are the two contacts. Each pair is tried with both horizontal
approaches perpendicular to ``a`` (the pipeline's side grasp: approach and jaws horizontal, the TCP midway between
the contacts).

A pair is kept when
- its width fits the stroke with ``config.open_clearance_m`` to spare on each side, and exceeds the closed gap;
- the jaws, flat pads of ``wsg50.PAD_HEIGHT_M`` x ``PAD_LENGTH_M``, touch the model at the sampled contacts (no other
  part of the model within the pads' area reaches further out: a pad turned against a box face touches its edge);
- both contact normals lie inside the friction cone (half angle ``atan(mu)``, ``mu`` the model's lower coefficient);
- the grip force it needs is under ``config.grip_force_n`` (default the WSG50's ``MAX_GRIP_FORCE_N``): the load
  ``m (g + a_swing)`` on two Coulomb contacts, plus the torque of the load about the grasp axis (the COM off the
  axis) on two soft pads of radius ``PAD_HEIGHT_M / 2`` (torsional friction ``2/3 mu F r`` each);
- the hand clears the table (the housing's half height below the TCP, plus ``table_clearance_m``) and the model
  stops short of the palm (``EE_T_TCP`` minus ``HOUSING_DEPTH_M`` behind the TCP).

Quality, in [0, 1]: the friction-cone margin (1 - the larger contact angle / the cone's half angle) times the force
margin (1 - required / available grip force), so a pair far from the centre of mass or nearly outside the cone ranks
low. Results are in the model frame (z up, origin at the bottom centre, the table at z = 0). No ROS.
"""
from __future__ import annotations

import dataclasses
import math
from collections import Counter
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
from scipy.spatial import ConvexHull

import rovi_models
import wsg50
from rovi_models import specs as model_specs

from .urdf import Shape, parse_model_shapes

#: why a sampled pair was not kept (the keys of ``GraspSet.rejected``), in the order they are checked
REJECTIONS = ("not_horizontal", "too_narrow", "too_wide", "table", "palm", "pads_off_contacts", "friction_cone",
              "grip_force")
GRAVITY_MPS2 = -float(model_specs.WORLD["gravity"][2])
_BIG_M = 10.0          # beyond any model: a line parameter no shape reaches


@dataclasses.dataclass(frozen=True)
class GripperGeometry:
    """The parallel-jaw hand as the synthesis sees it (all from ``wsg50``'s config)."""
    min_gap_m: float = wsg50.MIN_GAP_M
    max_gap_m: float = wsg50.MAX_GAP_M
    pad_height_m: float = wsg50.PAD_HEIGHT_M
    pad_length_m: float = wsg50.PAD_LENGTH_M
    pad_tip_reach_m: float = wsg50.PAD_TIP_REACH_M
    housing_half_height_m: float = wsg50.HOUSING_HALF_HEIGHT_M
    palm_behind_tcp_m: float = float(wsg50.EE_T_TCP[1, 3]) - wsg50.HOUSING_DEPTH_M
    max_grip_force_n: float = wsg50.MAX_GRIP_FORCE_N


@dataclasses.dataclass
class SynthesisConfig:
    samples: int = 400                   # surface points drawn
    seed: int = 0
    swing_accel_mps2: float = 5.0        # the carry's acceleration on top of gravity (the grasp test's swing)
    grip_force_n: float = 0.0            # per jaw; <= 0: the gripper's max_grip_force_n
    open_clearance_m: float = 0.005      # each side, between the open jaws and the model on the slide-in
    table_clearance_m: float = 0.005     # between the hand's lowest point and the table
    palm_clearance_m: float = 0.005
    contact_tolerance_m: float = 0.0005  # how much further out than the sampled contacts a pad may meet the model
    pad_grid: Tuple[int, int] = (3, 5)   # lines across the pad: over its height, along its length
    max_normal_z: float = 0.5            # a sampled normal steeper than this gives no horizontal axis

    def validate(self):
        if self.samples < 1 or not 0 <= self.seed < 2 ** 32:
            raise ValueError(f"samples must be >= 1 and seed in [0, 2**32), got {self.samples}, {self.seed}")
        for name in ("swing_accel_mps2", "open_clearance_m", "table_clearance_m", "palm_clearance_m",
                     "contact_tolerance_m"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)}")
        if min(self.pad_grid) < 1:
            raise ValueError(f"pad_grid must be two counts >= 1, got {self.pad_grid}")


@dataclasses.dataclass(frozen=True)
class AntipodalGrasp:
    """One side grasp in the model frame: the TCP at ``center_m``, the jaws closing along ``axis`` (horizontal),
    the approach (TCP +y) along ``approach_yaw_rad`` in the model's xy plane, the jaw gap ``width_m`` on the model."""
    center_m: Tuple[float, float, float]
    axis: Tuple[float, float, float]
    approach_yaw_rad: float
    width_m: float
    cone_angle_rad: float                # the larger angle between a contact normal and the jaw axis
    cone_margin: float
    com_distance_m: float                # from the centre of mass to the grasp axis
    required_force_n: float              # per jaw
    quality: float


@dataclasses.dataclass
class GraspSet:
    """The kept grasps, best first; ``reason`` says why there are none ("" when there are)."""
    model: str
    grasps: List[AntipodalGrasp]
    samples: int
    rejected: Dict[str, int]
    reason: str = ""


# --- the model's shapes: surface samples and line intersections ----------------------------------------------------
def _convex_planes(shape: Shape) -> Tuple[np.ndarray, np.ndarray, ConvexHull]:
    hull = ConvexHull(np.asarray(shape.vertices, dtype=float))
    return hull.equations[:, :3], hull.equations[:, 3], hull


def _sample_local(shape: Shape, count: int, rng) -> Tuple[np.ndarray, np.ndarray]:
    """``count`` points on the shape's surface and their outward normals, in the shape's own frame."""
    if shape.kind == "box":
        half = 0.5 * np.asarray(shape.size, dtype=float)
        areas = np.array([half[1] * half[2], half[0] * half[2], half[0] * half[1]]).repeat(2)
        face = rng.choice(6, size=count, p=areas / areas.sum())
        axis, sign = face // 2, np.where(face % 2 == 0, 1.0, -1.0)
        points = rng.uniform(-1.0, 1.0, (count, 3)) * half
        points[np.arange(count), axis] = sign * half[axis]
        normals = np.zeros((count, 3))
        normals[np.arange(count), axis] = sign
        return points, normals
    if shape.kind == "cylinder":
        r, length = shape.size
        areas = np.array([2 * math.pi * r * length, math.pi * r * r, math.pi * r * r])
        part = rng.choice(3, size=count, p=areas / areas.sum())
        theta = rng.uniform(0, 2 * math.pi, count)
        rho = np.where(part == 0, r, r * np.sqrt(rng.random(count)))
        z = np.where(part == 0, rng.uniform(-length / 2, length / 2, count), np.where(part == 1, length / 2,
                                                                                      -length / 2))
        points = np.column_stack([rho * np.cos(theta), rho * np.sin(theta), z])
        normals = np.where((part == 0)[:, None], np.column_stack([np.cos(theta), np.sin(theta), 0 * theta]),
                           np.column_stack([0 * theta, 0 * theta, np.where(part == 1, 1.0, -1.0)]))
        return points, normals
    if shape.kind == "sphere":
        normals = rng.normal(size=(count, 3))
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        return shape.size[0] * normals, normals
    if shape.kind == "convex":
        normals_all, _, hull = _convex_planes(shape)
        tri = hull.points[hull.simplices]
        areas = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
        face = rng.choice(len(tri), size=count, p=areas / areas.sum())
        u, v = rng.random(count), rng.random(count)
        flip = u + v > 1
        u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
        t = tri[face]
        return t[:, 0] + u[:, None] * (t[:, 1] - t[:, 0]) + v[:, None] * (t[:, 2] - t[:, 0]), normals_all[face]
    raise ValueError(f"grasp synthesis: collision shape kind {shape.kind!r} is not supported")


def _shape_area(shape: Shape) -> float:
    if shape.kind == "box":
        x, y, z = shape.size
        return 2 * (x * y + y * z + x * z)
    if shape.kind == "cylinder":
        r, length = shape.size
        return 2 * math.pi * r * (r + length)
    if shape.kind == "sphere":
        return 4 * math.pi * shape.size[0] ** 2
    return float(_convex_planes(shape)[2].area)


def sample_surface(shapes: Sequence[Shape], count: int, rng) -> Tuple[np.ndarray, np.ndarray]:
    """``count`` points (model frame) on the shapes' surfaces, area-weighted, with their outward normals."""
    areas = np.array([_shape_area(s) for s in shapes])
    per_shape = np.bincount(rng.choice(len(shapes), size=count, p=areas / areas.sum()), minlength=len(shapes))
    points, normals = [], []
    for shape, n in zip(shapes, per_shape):
        if n:
            p, nrm = _sample_local(shape, int(n), rng)
            R, t = shape.origin[:3, :3], shape.origin[:3, 3]
            points.append(p @ R.T + t)
            normals.append(nrm @ R.T)
    return np.vstack(points), np.vstack(normals)


def _line_intervals_local(shape: Shape, p: np.ndarray, a: np.ndarray, planes=None):
    """Entry and exit parameters (t0, t1) of the lines p + t a (shape frame, (N, 3) each) through the shape, with
    the outward normals there (shape frame); t0 > t1 where a line misses it."""
    n = len(p)
    t0, t1 = np.full(n, -np.inf), np.full(n, np.inf)
    n0, n1 = np.zeros((n, 3)), np.zeros((n, 3))
    if shape.kind in ("box", "convex"):
        if shape.kind == "box":
            half = 0.5 * np.asarray(shape.size, dtype=float)
            normals = np.vstack([np.eye(3), -np.eye(3)])
            offsets = -np.concatenate([half, half])
        else:
            normals, offsets = planes
        for normal, offset in zip(normals, offsets):     # the half-space normal . x + offset <= 0
            rate, value = a @ normal, p @ normal + offset
            with np.errstate(divide="ignore", invalid="ignore"):
                t_cross = -value / rate
            entering, leaving = rate < -1e-12, rate > 1e-12
            later = entering & (t_cross > t0)
            t0[later], n0[later] = t_cross[later], normal
            earlier = leaving & (t_cross < t1)
            t1[earlier], n1[earlier] = t_cross[earlier], normal
            outside = (np.abs(rate) <= 1e-12) & (value > 0)
            t0[outside], t1[outside] = np.inf, -np.inf
        return t0, t1, n0, n1
    if shape.kind == "cylinder":
        r, length = shape.size
        # the caps' slab
        for normal, offset in ((np.array([0.0, 0.0, 1.0]), -length / 2), (np.array([0.0, 0.0, -1.0]), -length / 2)):
            rate, value = a @ normal, p @ normal + offset
            with np.errstate(divide="ignore", invalid="ignore"):
                t_cross = -value / rate
            later = (rate < -1e-12) & (t_cross > t0)
            t0[later], n0[later] = t_cross[later], normal
            earlier = (rate > 1e-12) & (t_cross < t1)
            t1[earlier], n1[earlier] = t_cross[earlier], normal
            outside = (np.abs(rate) <= 1e-12) & (value > 0)
            t0[outside], t1[outside] = np.inf, -np.inf
        # the side: |p_xy + t a_xy| = r
        A = a[:, 0] ** 2 + a[:, 1] ** 2
        B = 2 * (p[:, 0] * a[:, 0] + p[:, 1] * a[:, 1])
        C = p[:, 0] ** 2 + p[:, 1] ** 2 - r * r
        vertical = A < 1e-12
        t0[vertical & (C > 0)], t1[vertical & (C > 0)] = np.inf, -np.inf
        disc = B * B - 4 * A * C
        crossing = ~vertical & (disc >= 0)
        miss = ~vertical & (disc < 0)
        t0[miss], t1[miss] = np.inf, -np.inf
        root = np.sqrt(np.where(crossing, disc, 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            s0, s1 = (-B - root) / (2 * A), (-B + root) / (2 * A)
        for s, t_ref, n_ref, pick in ((s0, t0, n0, lambda s, t: s > t), (s1, t1, n1, lambda s, t: s < t)):
            use = crossing & pick(s, t_ref)
            t_ref[use] = s[use]
            xy = p[use, :2] + s[use, None] * a[use, :2]
            n_ref[use] = np.column_stack([xy / r, np.zeros(int(use.sum()))])
        return t0, t1, n0, n1
    if shape.kind == "sphere":
        r = shape.size[0]
        B = 2 * np.einsum("ij,ij->i", p, a)
        C = np.einsum("ij,ij->i", p, p) - r * r
        disc = B * B - 4 * C
        hit = disc >= 0
        root = np.sqrt(np.where(hit, disc, 0.0))
        t0, t1 = np.where(hit, (-B - root) / 2, np.inf), np.where(hit, (-B + root) / 2, -np.inf)
        n0 = (p + t0[:, None] * a) / r
        n1 = (p + t1[:, None] * a) / r
        return t0, t1, np.nan_to_num(n0), np.nan_to_num(n1)
    raise ValueError(f"grasp synthesis: collision shape kind {shape.kind!r} is not supported")


class _Model:
    """The union of a model's shapes, for line queries in the model frame."""

    def __init__(self, shapes: Sequence[Shape]):
        self.shapes = list(shapes)
        self.planes = [_convex_planes(s)[:2] if s.kind == "convex" else None for s in self.shapes]

    def extent(self, p: np.ndarray, a: np.ndarray):
        """The outermost entry and exit (t0, t1) of the lines p + t a (model frame) through the union, and the
        outward normals there; a line that misses every shape has t0 = inf, t1 = -inf."""
        n = len(p)
        t0, t1 = np.full(n, np.inf), np.full(n, -np.inf)
        n0, n1 = np.zeros((n, 3)), np.zeros((n, 3))
        for shape, planes in zip(self.shapes, self.planes):
            R, origin = shape.origin[:3, :3], shape.origin[:3, 3]
            s0, s1, m0, m1 = _line_intervals_local(shape, (p - origin) @ R, a @ R, planes)
            hit = s0 <= s1
            first, last = hit & (s0 < t0), hit & (s1 > t1)
            t0[first], n0[first] = s0[first], (m0 @ R.T)[first]
            t1[last], n1[last] = s1[last], (m1 @ R.T)[last]
        return t0, t1, n0, n1


# --- the synthesis ---------------------------------------------------------------------------------------------------
def synthesize_from_shapes(name: str, shapes: Sequence[Shape], mass_kg: float, com_m, friction: float,
                           config: Optional[SynthesisConfig] = None,
                           gripper: Optional[GripperGeometry] = None) -> GraspSet:
    """Side grasps of a model given by its collision ``shapes`` (model frame), mass [kg], centre of mass [m] and
    Coulomb friction coefficient, best first (see the module doc)."""
    config = config or SynthesisConfig()
    config.validate()
    gripper = gripper or GripperGeometry()
    if not shapes:
        raise ValueError(f"grasp synthesis of {name!r}: the model has no collision shapes")
    if not mass_kg > 0 or not friction > 0:
        raise ValueError(f"grasp synthesis of {name!r}: mass and friction must be > 0, got {mass_kg}, {friction}")
    com = np.asarray(com_m, dtype=float)
    rng = np.random.default_rng(config.seed)
    model = _Model(shapes)
    points, normals = sample_surface(shapes, config.samples, rng)
    rejected: Counter = Counter()
    horizontal = np.hypot(normals[:, 0], normals[:, 1])
    steep = np.abs(normals[:, 2]) > config.max_normal_z
    rejected["not_horizontal"] += int(steep.sum())
    points, normals, horizontal = points[~steep], normals[~steep], horizontal[~steep]
    axes = np.column_stack([-normals[:, 0] / horizontal, -normals[:, 1] / horizontal, np.zeros(len(points))])
    t0, t1, _, _ = model.extent(points, axes)
    centres = points + 0.5 * (t0 + t1)[:, None] * axes
    widths = t1 - t0
    force_n = config.grip_force_n if config.grip_force_n > 0 else gripper.max_grip_force_n
    cone_rad = math.atan(friction)
    load_n = mass_kg * (GRAVITY_MPS2 + config.swing_accel_mps2)
    pad_radius_m = 0.5 * gripper.pad_height_m
    rows, cols = config.pad_grid
    heights = np.linspace(-0.5, 0.5, rows) * gripper.pad_height_m if rows > 1 else np.zeros(1)
    narrowest = math.inf
    kept: List[AntipodalGrasp] = []
    for centre, axis, width in zip(centres, axes, widths):
        narrowest = min(narrowest, width)
        if width <= gripper.min_gap_m:
            rejected["too_narrow"] += 2
            continue
        if width + 2 * config.open_clearance_m > gripper.max_gap_m:
            rejected["too_wide"] += 2
            continue
        if centre[2] - gripper.housing_half_height_m < config.table_clearance_m:
            rejected["table"] += 2
            continue
        side = np.cross([0.0, 0.0, 1.0], axis)
        for approach in (side, -side):
            verdict = _check_approach(model, centre, axis, approach, width, heights, cols, gripper, config)
            if verdict:
                rejected[verdict] += 1
                continue
            # the contacts' normals, from the centre outwards along the jaw axis
            e0, e1, m0, m1 = model.extent(centre[None], axis[None])
            angle = max(_angle(-m0[0], axis), _angle(m1[0], axis))
            if angle > cone_rad:
                rejected["friction_cone"] += 1
                continue
            offset = com - centre
            d_h, d_v = abs(float(offset @ approach)), abs(float(offset[2]))
            torque_nm = mass_kg * (GRAVITY_MPS2 * d_h + config.swing_accel_mps2 * d_v)
            required = load_n / (2 * friction) + 3.0 * torque_nm / (4.0 * friction * pad_radius_m)
            if required > force_n:
                rejected["grip_force"] += 1
                continue
            margin = 1.0 - angle / cone_rad
            kept.append(AntipodalGrasp(tuple(float(v) for v in centre), tuple(float(v) for v in axis),
                                       float(math.atan2(approach[1], approach[0])), float(width), float(angle),
                                       float(margin), float(math.hypot(d_h, d_v)), float(required),
                                       float(margin * (1.0 - required / force_n))))
    kept.sort(key=lambda g: (-round(g.quality, 9), g.approach_yaw_rad, g.center_m))
    reason = "" if kept else _reason(name, rejected, narrowest, gripper, config)
    return GraspSet(name, kept, config.samples, {k: rejected[k] for k in REJECTIONS if rejected[k]}, reason)


def _angle(u: np.ndarray, v: np.ndarray) -> float:
    return float(math.acos(max(-1.0, min(1.0, float(u @ v) / (np.linalg.norm(u) * np.linalg.norm(v) + 1e-300)))))


def _check_approach(model: _Model, centre, axis, approach, width, heights, cols, gripper: GripperGeometry,
                    config: SynthesisConfig) -> str:
    """"" when the hand fits this approach, else the rejection's key: the palm, or pads that meet the model
    elsewhere than at the two contacts (over the pads' area, no part of the model reaches further out)."""
    u0, _, _, _ = model.extent(centre[None], approach[None])
    if -u0[0] > gripper.palm_behind_tcp_m - config.palm_clearance_m:
        return "palm"
    along = np.union1d(np.linspace(gripper.pad_tip_reach_m - gripper.pad_length_m, gripper.pad_tip_reach_m, cols),
                       [0.0])
    offsets = (along[None, :, None] * approach + heights[:, None, None] * np.array([0.0, 0.0, 1.0])).reshape(-1, 3)
    t0, t1, _, _ = model.extent(centre + offsets, np.tile(axis, (len(offsets), 1)))
    middle = np.abs(offsets @ approach) < 1e-12        # the lines through the TCP, over the pad's height
    if not np.all(t0[middle] <= t1[middle]):
        return "pads_off_contacts"                     # the pad is not on the model over its whole height
    hit = t0 <= t1
    if (-t0[hit]).max() > 0.5 * width + config.contact_tolerance_m or t1[hit].max() > 0.5 * width + \
            config.contact_tolerance_m:
        return "pads_off_contacts"
    return ""


def _reason(name: str, rejected: Counter, narrowest: float, gripper: GripperGeometry,
            config: SynthesisConfig) -> str:
    total = sum(rejected.values())
    if not total:
        return f"{name}: no surface sample gave a horizontal jaw axis"
    top = max(REJECTIONS, key=lambda k: rejected[k])
    if top == "too_wide":
        return (f"{name}: no antipodal pair fits the WSG50: the narrowest is {narrowest:.3f} m, the jaws open "
                f"{gripper.max_gap_m:.3f} m ({config.open_clearance_m:.3f} m clearance each side)")
    counts = ", ".join(f"{k} {rejected[k]}" for k in REJECTIONS if rejected[k])
    return f"{name}: no side grasp kept of {total} tried ({counts})"


def synthesize_grasps(model: str, config: Optional[SynthesisConfig] = None,
                      gripper: Optional[GripperGeometry] = None) -> GraspSet:
    """Side grasps of the generated model ``model`` (its model.urdf collisions, model.yaml mass, COM, friction)."""
    info = rovi_models.model_info(model)
    shapes = parse_model_shapes(rovi_models.model_urdf(model), where=f"model {model!r}")
    friction = min(float(info["friction"]["mu"]), float(info["friction"].get("mu2", info["friction"]["mu"])))
    return synthesize_from_shapes(model, shapes, float(info["mass_kg"]), info["com_m"], friction, config, gripper)


def best_per_approach(grasps: Sequence[AntipodalGrasp], bin_rad: float) -> List[AntipodalGrasp]:
    """The best grasp (the first of ``grasps``, which are best first) of each approach yaw bin of ``bin_rad``,
    best first."""
    seen, out = set(), []
    for g in grasps:
        key = int(round((g.approach_yaw_rad % (2 * math.pi)) / bin_rad)) % max(1, int(round(2 * math.pi / bin_rad)))
        if key not in seen:
            seen.add(key)
            out.append(g)
    return out


__all__ = ["REJECTIONS", "GripperGeometry", "SynthesisConfig", "AntipodalGrasp", "GraspSet", "sample_surface",
           "synthesize_from_shapes", "synthesize_grasps", "best_per_approach"]
