"""Geometry for the model generator: surface patches, solids, triangle meshes, OBJ files, surface
sampling and mass properties. Everything is numpy, SI units, in the model frame (z up).

A model's outer surface is a list of patches (planar parallelograms and triangles, and bands of
surfaces of revolution about the model z axis). Each patch gives a triangle mesh (with normals and
optional texture coordinates) and samples itself with stratified ("jittered grid") sampling, which
gives an even density with about one point per spacing x spacing cell and no clumps or holes.
Where solids of one model touch or overlap, a sample is kept only if the point just outside it
(along its outward normal) lies outside every other solid, so hidden faces leave no points.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional, Sequence, Tuple

import numpy as np
from matplotlib.path import Path as PolygonPath

from .exceptions import ModelFileError


# --- triangle meshes ---------------------------------------------------------------------------------------------
@dataclass
class Mesh:
    """Triangles with per-vertex normals and optional texture coordinates (OBJ convention: v up)."""
    vertices: np.ndarray            # (V, 3) m
    normals: np.ndarray             # (V, 3) unit
    faces: np.ndarray               # (F, 3) vertex indices, counter-clockwise seen from outside
    uvs: Optional[np.ndarray] = None  # (V, 2) in [0, 1]

    @staticmethod
    def concat(meshes: Sequence["Mesh"]) -> "Mesh":
        meshes = list(meshes)
        if not meshes:
            raise ValueError("Mesh.concat: no meshes")
        offsets = np.cumsum([0] + [len(m.vertices) for m in meshes[:-1]])
        with_uv = all(m.uvs is not None for m in meshes)
        return Mesh(np.vstack([m.vertices for m in meshes]), np.vstack([m.normals for m in meshes]),
                    np.vstack([m.faces + o for m, o in zip(meshes, offsets)]),
                    np.vstack([m.uvs for m in meshes]) if with_uv else None)

    def bounds(self) -> Tuple[np.ndarray, np.ndarray]:
        return self.vertices.min(axis=0), self.vertices.max(axis=0)


def write_obj(path, mesh: Mesh, material: Optional[str] = None, comment: str = "") -> None:
    """Write a mesh as Wavefront OBJ (v, vt, vn, f v/vt/vn); `material` names a .mtl beside it."""
    path = Path(path)
    lines = [f"# {line}" for line in comment.splitlines()] if comment else []
    lines.append("# written by rovi_models.generate (units: m, z up)")
    if material is not None:
        lines += [f"mtllib {material}.mtl", f"usemtl {material}"]
    lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in mesh.vertices]
    if mesh.uvs is not None:
        lines += [f"vt {u:.6f} {v:.6f}" for u, v in mesh.uvs]
    lines += [f"vn {x:.6f} {y:.6f} {z:.6f}" for x, y, z in mesh.normals]
    if mesh.uvs is not None:
        lines += [f"f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}" for a, b, c in mesh.faces + 1]
    else:
        lines += [f"f {a}//{a} {b}//{b} {c}//{c}" for a, b, c in mesh.faces + 1]
    path.write_text("\n".join(lines) + "\n")


def write_mtl(path, name: str, rgba: Sequence[float], texture: Optional[str] = None) -> None:
    """Write a one-material .mtl file (diffuse colour, optional diffuse texture relative to it)."""
    r, g, b, a = rgba
    lines = ["# written by rovi_models.generate", f"newmtl {name}", "Ka 0.2 0.2 0.2",
             f"Kd {r:.4f} {g:.4f} {b:.4f}", "Ks 0.1 0.1 0.1", "Ns 10", f"d {a:.4f}", "illum 2"]
    if texture is not None:
        lines.append(f"map_Kd {texture}")
    Path(path).write_text("\n".join(lines) + "\n")


def read_obj(path) -> Tuple[np.ndarray, np.ndarray]:
    """Vertices (V, 3) and triangle faces (F, 3) of an OBJ file (polygons are fanned)."""
    vertices, faces = [], []
    try:
        text = Path(path).read_text()
    except OSError as error:
        raise ModelFileError(f"cannot read OBJ file {path}: {error}") from error
    for number, line in enumerate(text.splitlines(), 1):
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            vertices.append([float(x) for x in parts[1:4]])
        elif parts[0] == "f":
            try:
                index = [int(p.split("/")[0]) for p in parts[1:]]
            except ValueError as error:
                raise ModelFileError(f"{path}:{number}: bad face line {line!r}") from error
            index = [i - 1 if i > 0 else len(vertices) + i for i in index]
            faces += [[index[0], index[k], index[k + 1]] for k in range(1, len(index) - 1)]
    if not vertices or not faces:
        raise ModelFileError(f"{path}: no vertices or faces")
    return np.array(vertices), np.array(faces, dtype=int)


# --- surface patches -----------------------------------------------------------------------------------------------
class Patch:
    """A piece of a model's outer surface: gives its area, a mesh and stratified samples."""

    def area(self) -> float:
        raise NotImplementedError

    def mesh(self) -> Mesh:
        raise NotImplementedError

    def sample(self, spacing_m: float, rng: np.random.Generator) -> Tuple[np.ndarray, np.ndarray]:
        """(points (N, 3), outward normals (N, 3)), about one point per spacing_m² of area."""
        raise NotImplementedError


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


class Parallelogram(Patch):
    """origin + a*u + b*v for a, b in [0, 1]; the outward normal is u x v. `uv_rect` = (u0, v0, u1, v1)
    maps the patch onto a texture rectangle (a along texture u, b along texture v)."""

    def __init__(self, origin, u, v, uv_rect: Optional[Sequence[float]] = None):
        self.origin, self.u, self.v = (np.asarray(x, dtype=float) for x in (origin, u, v))
        self.normal = _unit(np.cross(self.u, self.v))
        self.uv_rect = uv_rect

    def area(self) -> float:
        return float(np.linalg.norm(np.cross(self.u, self.v)))

    def mesh(self) -> Mesh:
        o, u, v = self.origin, self.u, self.v
        vertices = np.array([o, o + u, o + u + v, o + v])
        uvs = None
        if self.uv_rect is not None:
            u0, v0, u1, v1 = self.uv_rect
            uvs = np.array([[u0, v0], [u1, v0], [u1, v1], [u0, v1]], dtype=float)
        return Mesh(vertices, np.tile(self.normal, (4, 1)), np.array([[0, 1, 2], [0, 2, 3]]), uvs)

    def _grid(self, spacing_m: float, rng: np.random.Generator, height: float):
        n_a = max(1, math.ceil(np.linalg.norm(self.u) / spacing_m - 1e-9))
        n_b = max(1, math.ceil(height / spacing_m - 1e-9))
        i, j = np.meshgrid(np.arange(n_a), np.arange(n_b), indexing="ij")
        a = (i.ravel() + rng.random(i.size)) / n_a
        b = (j.ravel() + rng.random(j.size)) / n_b
        return a, b

    def sample(self, spacing_m, rng):
        height = self.area() / np.linalg.norm(self.u)
        a, b = self._grid(spacing_m, rng, height)
        points = self.origin + a[:, None] * self.u + b[:, None] * self.v
        return points, np.tile(self.normal, (len(points), 1))


class Triangle(Parallelogram):
    """Triangle a, b, c (counter-clockwise seen from outside), with optional per-corner texture uvs."""

    def __init__(self, a, b, c, uvs: Optional[Sequence[Sequence[float]]] = None):
        super().__init__(a, np.subtract(b, a), np.subtract(c, a))
        self.corner_uvs = None if uvs is None else np.asarray(uvs, dtype=float)

    def area(self) -> float:
        return 0.5 * super().area()

    def mesh(self) -> Mesh:
        o = self.origin
        vertices = np.array([o, o + self.u, o + self.v])
        return Mesh(vertices, np.tile(self.normal, (3, 1)), np.array([[0, 1, 2]]), self.corner_uvs)

    def sample(self, spacing_m, rng):
        # The same grid as the parallelogram spanned by u, v (twice the area), keeping a + b <= 1.
        height = 2.0 * self.area() / np.linalg.norm(self.u)
        a, b = self._grid(spacing_m, rng, height)
        keep = a + b <= 1.0
        points = self.origin + a[keep, None] * self.u + b[keep, None] * self.v
        return points, np.tile(self.normal, (len(points), 1))


class Band(Patch):
    """The surface swept by the profile segment (r0, z0) -> (r1, z1) revolved about the model z axis.
    The outward normal is on the right of the segment in the (r, z) plane, so a profile that goes
    counter-clockwise around the solid's cross-section gives outward normals."""

    def __init__(self, r0: float, z0: float, r1: float, z1: float, n_theta: int = 48):
        self.r0, self.z0, self.r1, self.z1 = float(r0), float(z0), float(r1), float(z1)
        self.length = math.hypot(self.r1 - self.r0, self.z1 - self.z0)
        if self.length <= 0.0:
            raise ValueError(f"Band: zero-length profile segment at (r, z) = ({r0}, {z0})")
        self.n_r, self.n_z = (self.z1 - self.z0) / self.length, -(self.r1 - self.r0) / self.length
        self.n_theta = n_theta

    def area(self) -> float:
        return math.pi * (self.r0 + self.r1) * self.length

    def _points(self, r, z, theta):
        return np.column_stack([r * np.cos(theta), r * np.sin(theta), z])

    def _normals(self, theta):
        return np.column_stack([self.n_r * np.cos(theta), self.n_r * np.sin(theta), np.full_like(theta, self.n_z)])

    def mesh(self) -> Mesh:
        theta = np.linspace(0.0, 2.0 * math.pi, self.n_theta + 1)
        ring0 = self._points(np.full_like(theta, self.r0), np.full_like(theta, self.z0), theta)
        ring1 = self._points(np.full_like(theta, self.r1), np.full_like(theta, self.z1), theta)
        normals = self._normals(theta)
        n = self.n_theta + 1
        k = np.arange(self.n_theta)
        faces = np.vstack([np.column_stack([k, k + 1, n + k + 1]), np.column_stack([k, n + k + 1, n + k])])
        # Orient every triangle so that its geometric normal agrees with the outward normal.
        vertices = np.vstack([ring0, ring1])
        tri = vertices[faces]
        geometric = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        flip = np.einsum("ij,ij->i", geometric, np.vstack([normals, normals])[faces[:, 0]]) < 0.0
        faces[flip] = faces[flip][:, ::-1]
        degenerate = np.linalg.norm(geometric, axis=1) < 1e-15
        return Mesh(vertices, np.vstack([normals, normals]), faces[~degenerate])

    def sample(self, spacing_m, rng):
        n_rows = max(1, math.ceil(self.length / spacing_m - 1e-9))
        t = (np.arange(n_rows) + rng.random(n_rows)) / n_rows
        r = self.r0 + t * (self.r1 - self.r0)
        z = self.z0 + t * (self.z1 - self.z0)
        counts = np.maximum(1, np.round(2.0 * math.pi * r / spacing_m)).astype(int)
        counts[r <= 0.0] = 0
        row = np.repeat(np.arange(n_rows), counts)
        cell = np.concatenate([np.arange(c) for c in counts]) if counts.sum() else np.zeros(0)
        theta = 2.0 * math.pi * (cell + rng.random(len(row))) / np.repeat(counts, counts)
        return self._points(r[row], z[row], theta), self._normals(theta)


# --- solids ------------------------------------------------------------------------------------------------------
@dataclass
class MassProperties:
    """Mass [kg], centre of mass [m] and inertia tensor about the centre of mass [kg m²], model frame."""
    mass_kg: float
    com_m: np.ndarray
    inertia_kgm2: np.ndarray

    @staticmethod
    def combine(parts: Sequence["MassProperties"]) -> "MassProperties":
        mass = sum(p.mass_kg for p in parts)
        com = sum(p.mass_kg * p.com_m for p in parts) / mass
        inertia = np.zeros((3, 3))
        for p in parts:
            d = p.com_m - com
            inertia += p.inertia_kgm2 + p.mass_kg * (d @ d * np.eye(3) - np.outer(d, d))
        return MassProperties(mass, com, inertia)

    def scaled_to(self, mass_kg: float) -> "MassProperties":
        """The same shape with mass_kg, with round-off (|value| below 1e-12 of the scale) set to zero."""
        inertia = self.inertia_kgm2 * (mass_kg / self.mass_kg)
        inertia = np.where(np.abs(inertia) < 1e-12 * np.abs(np.diag(inertia)).max(), 0.0, inertia)
        com = np.where(np.abs(self.com_m) < 1e-12, 0.0, self.com_m)
        return MassProperties(mass_kg, com, inertia)


class Solid:
    def patches(self) -> List[Patch]:
        raise NotImplementedError

    def contains(self, points: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def volume_properties(self) -> MassProperties:
        """Mass properties at unit density (mass = volume)."""
        raise NotImplementedError


class Box(Solid):
    """Axis-aligned box given by its lower and upper corners [m]."""

    def __init__(self, lo, hi):
        self.lo, self.hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
        if np.any(self.hi <= self.lo):
            raise ValueError(f"Box: upper corner {self.hi} not above lower corner {self.lo}")

    @property
    def size(self) -> np.ndarray:
        return self.hi - self.lo

    @property
    def center(self) -> np.ndarray:
        return 0.5 * (self.hi + self.lo)

    def patches(self) -> List[Patch]:
        (x0, y0, z0), (x1, y1, z1) = self.lo, self.hi
        dx, dy, dz = self.size
        X, Y, Z = np.array([dx, 0, 0]), np.array([0, dy, 0]), np.array([0, 0, dz])
        return [Parallelogram((x0, y0, z0), Y, X), Parallelogram((x0, y0, z1), X, Y),   # -z, +z
                Parallelogram((x0, y0, z0), X, Z), Parallelogram((x0, y1, z0), Z, X),   # -y, +y
                Parallelogram((x0, y0, z0), Z, Y), Parallelogram((x1, y0, z0), Y, Z)]   # -x, +x

    def contains(self, points):
        return np.all((points > self.lo) & (points < self.hi), axis=1)

    def volume_properties(self):
        a, b, c = self.size
        volume = a * b * c
        inertia = volume / 12.0 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])
        return MassProperties(volume, self.center, inertia)


class Revolved(Solid):
    """Solid of revolution about the model z axis. `profile_rz` is a closed (r, z) polygon, listed
    counter-clockwise, that starts and ends on the axis (r = 0)."""

    def __init__(self, profile_rz, n_theta: int = 48):
        self.profile = np.asarray(profile_rz, dtype=float)
        if self.profile[0, 0] != 0.0 or self.profile[-1, 0] != 0.0:
            raise ValueError("Revolved: the profile must start and end on the axis (r = 0)")
        r, z = self.profile[:, 0], self.profile[:, 1]
        signed_area = 0.5 * np.sum(r * np.roll(z, -1) - np.roll(r, -1) * z)
        if signed_area <= 0.0:
            raise ValueError("Revolved: the profile must go counter-clockwise in the (r, z) plane")
        self.n_theta = n_theta
        self._polygon = PolygonPath(self.profile, closed=False)

    def patches(self) -> List[Patch]:
        return [Band(r0, z0, r1, z1, self.n_theta)
                for (r0, z0), (r1, z1) in zip(self.profile[:-1], self.profile[1:])
                if not (r0 == 0.0 and r1 == 0.0)]

    def contains(self, points):
        rz = np.column_stack([np.hypot(points[:, 0], points[:, 1]), points[:, 2]])
        closed = np.vstack([self.profile, self.profile[:1]])
        return PolygonPath(closed).contains_points(rz)

    def volume_properties(self, n_theta: int = 512):
        fine = Revolved(self.profile, n_theta)
        return solid_mesh_properties(Mesh.concat([p.mesh() for p in fine.patches()]))


# --- mass properties of meshes -----------------------------------------------------------------------------------
def _simplex_properties(weights: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray, vertex_count: int,
                        second_divisor: float) -> MassProperties:
    """Mass properties of a set of weighted simplices with vertices a, b, c (and the origin for a tetrahedron).

    weights: volume (tetrahedra) or area (triangles) of each simplex; vertex_count: 4 or 3 (the centroid divides
    the vertex sum by it); second_divisor: 20 or 12, from the simplex's second moment W/d (sum v v^T + s s^T) with
    s = a + b + c. Returns total weight, centroid and the inertia about the centroid (unit density).
    """
    total = weights.sum()
    s = a + b + c
    com = (weights[:, None] * s / vertex_count).sum(axis=0) / total
    second = (np.einsum("i,ij,ik->jk", weights, a, a) + np.einsum("i,ij,ik->jk", weights, b, b)
              + np.einsum("i,ij,ik->jk", weights, c, c) + np.einsum("i,ij,ik->jk", weights, s, s)) / second_divisor
    second -= total * np.outer(com, com)
    return MassProperties(total, com, np.trace(second) * np.eye(3) - second)


def solid_mesh_properties(mesh: Mesh) -> MassProperties:
    """Volume, centroid and inertia (unit density) of the solid bounded by a closed, outward-oriented
    triangle mesh (signed tetrahedra from the origin; the divergence theorem)."""
    tri = mesh.vertices[mesh.faces]
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    volumes = np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0
    if volumes.sum() <= 0.0:
        raise ValueError("solid_mesh_properties: the mesh is not closed and outward oriented")
    return _simplex_properties(volumes, a, b, c, vertex_count=4, second_divisor=20.0)


def shell_mesh_properties(mesh: Mesh) -> MassProperties:
    """Area, centroid and inertia of a thin shell of unit areal density on the mesh surface."""
    tri = mesh.vertices[mesh.faces]
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    areas = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    return _simplex_properties(areas, a, b, c, vertex_count=3, second_divisor=12.0)


# --- sampling ----------------------------------------------------------------------------------------------------
def sample_surface(patches: Sequence[Patch], spacing_m: float, seed: int,
                   occluders: Sequence[Tuple[int, Solid]] = (), owners: Optional[Sequence[int]] = None,
                   eps_m: float = 5e-4) -> np.ndarray:
    """Stratified samples of the union of patches, about one per spacing_m² of area.

    owners[i] is the id of the solid patch i belongs to; a sample is dropped when the point eps_m
    outside it lies inside any occluder solid of a different id (hidden or shared faces).
    """
    rng = np.random.default_rng(seed)
    clouds = []
    for index, patch in enumerate(patches):
        points, normals = patch.sample(spacing_m, rng)
        if occluders and len(points):
            probe = points + eps_m * normals
            hidden = np.zeros(len(points), dtype=bool)
            for owner, solid in occluders:
                if owners is None or owners[index] != owner:
                    hidden |= solid.contains(probe)
            points = points[~hidden]
        clouds.append(points)
    return np.vstack(clouds)


def point_mesh_distance(points: np.ndarray, vertices: np.ndarray, faces: np.ndarray,
                        chunk: int = 4096) -> np.ndarray:
    """Unsigned distance [m] from each point to the nearest triangle of a mesh."""
    tri = vertices[faces]
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    out = np.empty(len(points))
    for start in range(0, len(points), chunk):
        p = points[start:start + chunk, None, :]
        out[start:start + chunk] = np.sqrt(_point_triangle_sq(p, a, b, c).min(axis=1))
    return out


def _point_triangle_sq(p, a, b, c):
    """Squared distance from points p (N, 1, 3) to triangles (T, 3) (Ericson, Real-Time Collision Detection)."""
    ab, ac, ap = b - a, c - a, p - a
    d1, d2 = np.einsum("ntk,tk->nt", ap, ab), np.einsum("ntk,tk->nt", ap, ac)
    bp = p - b
    d3, d4 = np.einsum("ntk,tk->nt", bp, ab), np.einsum("ntk,tk->nt", bp, ac)
    cp = p - c
    d5, d6 = np.einsum("ntk,tk->nt", cp, ab), np.einsum("ntk,tk->nt", cp, ac)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        denom = va + vb + vc
        v = np.where(denom != 0, vb / denom, 0.0)
        w = np.where(denom != 0, vc / denom, 0.0)
        closest = a + v[..., None] * ab + w[..., None] * ac             # interior
        t_ab = np.clip(np.where(d1 - d3 != 0, d1 / (d1 - d3), 0.0), 0, 1)
        t_ac = np.clip(np.where(d2 - d6 != 0, d2 / (d2 - d6), 0.0), 0, 1)
        t_bc = np.clip(np.where((d4 - d3) + (d5 - d6) != 0, (d4 - d3) / ((d4 - d3) + (d5 - d6)), 0.0), 0, 1)
    edge_ab, edge_ac = a + t_ab[..., None] * ab, a + t_ac[..., None] * ac
    edge_bc = b + t_bc[..., None] * (c - b)
    region = [
        (d1 <= 0) & (d2 <= 0), (d3 >= 0) & (d4 <= d3), (d6 >= 0) & (d5 <= d6),
        (vc <= 0) & (d1 >= 0) & (d3 <= 0), (vb <= 0) & (d2 >= 0) & (d6 <= 0),
        (va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0),
    ]
    choice = [np.broadcast_to(a, closest.shape), np.broadcast_to(b, closest.shape),
              np.broadcast_to(c, closest.shape), edge_ab, edge_ac, edge_bc]
    for mask, value in zip(reversed(region), reversed(choice)):
        closest = np.where(mask[..., None], value, closest)
    return np.sum((p - closest) ** 2, axis=-1)
