"""Synthetic depth data for tests and benchmarks: model clouds of simple shapes and a Kinect-like
ray-cast scene of the workcell table with objects on it.

Geometry (workcell spec §1.2, §1.5, §2): the table top at z 0.740 m, the raised pick pad
(x 0..0.8, y 0.9018..1.2) and place pad (x 0.6006..0.8, y 0..0.2013) at z 0.750 m, the ground at
z 0; the milk carton is a 71 x 71 mm box to z 0.1895 m with a gable ridge along y at 0.2205 m; the
Kinect sits at (0.4, 1.96, 1.28) m, rpy (0.014188, 0.690494, -1.570168), 640 x 480, hfov 60 deg,
with a point-cloud range of 0.5..3.0 m. Everything is seeded.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from ros_utils import transforms

TABLE_TOP_Z_M = 0.740
PAD_TOP_Z_M = 0.750
#: (x_min, x_max, y_min, y_max, z) of the horizontal table surfaces.
TABLE_SURFACES = (
    (0.0, 0.8, 0.0, 1.2, TABLE_TOP_Z_M),
    (0.0, 0.8, 0.9018, 1.2, PAD_TOP_Z_M),
    (0.6006, 0.8, 0.0, 0.2013, PAD_TOP_Z_M),
)


def kinect_world_T_optical(world=None) -> np.ndarray:
    """world_T_kinect_optical (4,4) as the world file places the Kinect (``rovi_models.load_world()``; spec §2)."""
    import rovi_models  # pylint: disable=import-outside-toplevel
    return (world or rovi_models.load_world()).sensor("kinect").world_T_optical()


@dataclasses.dataclass(frozen=True)
class GableBox:
    """A box of width (x) and depth (y) up to body_height_m with a gable roof whose ridge runs
    along y at ridge_height_m; object frame at the bottom centre, z up. Defaults: the milk carton."""

    width_m: float = 0.071
    depth_m: float = 0.071
    body_height_m: float = 0.1895
    ridge_height_m: float = 0.2205

    def half_spaces(self):
        """(normals (K,3), offsets (K,)) with n . p <= d inside."""
        a, b = self.width_m / 2, self.depth_m / 2
        k = (self.ridge_height_m - self.body_height_m) / a  # roof slope dz/dx
        n = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, -1], [k, 0, 1], [-k, 0, 1]], float)
        d = np.array([a, a, b, b, 0.0, self.ridge_height_m, self.ridge_height_m])
        norms = np.linalg.norm(n, axis=1)
        return n / norms[:, None], d / norms

    def sample_surface(self, spacing_m: float = 0.002, seed: int = 0) -> np.ndarray:
        """About one point per spacing_m^2 of surface, uniformly at random (seeded), (N,3) float64."""
        rng = np.random.default_rng(seed)
        a, b = self.width_m / 2, self.depth_m / 2
        h, r = self.body_height_m, self.ridge_height_m
        parts = []

        def count(area):
            return max(1, int(round(area / spacing_m**2)))

        def rect(origin, u, v):
            origin, u, v = map(np.asarray, (origin, u, v))
            m = count(np.linalg.norm(u) * np.linalg.norm(v))
            s, t = rng.random((2, m, 1))
            parts.append(origin + s * u + t * v)

        rect((-a, -b, 0), (2 * a, 0, 0), (0, 2 * b, 0))  # bottom
        rect((a, -b, 0), (0, 2 * b, 0), (0, 0, h))  # +x side
        rect((-a, -b, 0), (0, 2 * b, 0), (0, 0, h))  # -x side
        rect((-a, b, 0), (2 * a, 0, 0), (0, 0, h))  # +y side
        rect((-a, -b, 0), (2 * a, 0, 0), (0, 0, h))  # -y side
        rect((a, -b, h), (-a, 0, r - h), (0, 2 * b, 0))  # roof +x
        rect((-a, -b, h), (a, 0, r - h), (0, 2 * b, 0))  # roof -x
        for y in (-b, b):  # gable triangles
            m = count(a * (r - h))
            s, t = rng.random((2, m))
            flip = s + t > 1
            s[flip], t[flip] = 1 - s[flip], 1 - t[flip]
            p0, p1, p2 = np.array([-a, y, h]), np.array([a, y, h]), np.array([0, y, r])
            parts.append(p0 + s[:, None] * (p1 - p0) + t[:, None] * (p2 - p0))
        return np.concatenate(parts)

    def ray_interval(self, origin, direction):
        """Entry and exit distances (NaN on a miss) for rays in the object frame, (M,3) each."""
        n, d = self.half_spaces()
        nd = direction @ n.T
        no = origin @ n.T
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (d - no) / nd
        t_in = np.where(nd < 0, t, -np.inf).max(axis=1)
        t_out = np.where(nd > 0, t, np.inf).min(axis=1)
        parallel_outside = ((np.abs(nd) < 1e-15) & (no > d)).any(axis=1)
        hit = (t_in <= t_out) & ~parallel_outside
        return np.where(hit, t_in, np.nan), np.where(hit, t_out, np.nan)


@dataclasses.dataclass(frozen=True)
class Cylinder:
    """A vertical cylinder, object frame at the bottom centre. Defaults: about the bottle."""

    radius_m: float = 0.040
    height_m: float = 0.198

    def sample_surface(self, spacing_m: float = 0.002, seed: int = 0) -> np.ndarray:
        rng = np.random.default_rng(seed)
        r, h = self.radius_m, self.height_m
        m_side = int(round(2 * math.pi * r * h / spacing_m**2))
        phi = rng.random(m_side) * 2 * math.pi
        side = np.column_stack([r * np.cos(phi), r * np.sin(phi), rng.random(m_side) * h])
        m_cap = int(round(math.pi * r * r / spacing_m**2))
        caps = []
        for z in (0.0, h):
            rho = r * np.sqrt(rng.random(m_cap))
            phi = rng.random(m_cap) * 2 * math.pi
            caps.append(np.column_stack([rho * np.cos(phi), rho * np.sin(phi), np.full(m_cap, z)]))
        return np.concatenate([side] + caps)

    def ray_interval(self, origin, direction):
        r, h = self.radius_m, self.height_m
        ox, oy, oz = origin.T
        dx, dy, dz = direction.T
        qa = dx * dx + dy * dy
        qb = 2 * (ox * dx + oy * dy)
        qc = ox * ox + oy * oy - r * r
        disc = qb * qb - 4 * qa * qc
        with np.errstate(divide="ignore", invalid="ignore"):
            root = np.sqrt(np.where(disc >= 0, disc, np.nan))
            t_c_in = np.where(qa > 1e-15, (-qb - root) / (2 * qa), np.where(qc <= 0, -np.inf, np.nan))
            t_c_out = np.where(qa > 1e-15, (-qb + root) / (2 * qa), np.where(qc <= 0, np.inf, np.nan))
            t0 = (0.0 - oz) / dz
            t1 = (h - oz) / dz
        t_z_in = np.where(np.abs(dz) > 1e-15, np.minimum(t0, t1), np.where((oz >= 0) & (oz <= h), -np.inf, np.nan))
        t_z_out = np.where(np.abs(dz) > 1e-15, np.maximum(t0, t1), np.where((oz >= 0) & (oz <= h), np.inf, np.nan))
        t_in = np.maximum(t_c_in, t_z_in)
        t_out = np.minimum(t_c_out, t_z_out)
        hit = np.isfinite(t_in) & (t_in <= t_out)
        return np.where(hit, t_in, np.nan), np.where(hit, t_out, np.nan)


MILK = GableBox()


@dataclasses.dataclass(frozen=True)
class SceneObject:
    """A shape (GableBox or Cylinder) placed at world_T_obj."""

    shape: object
    world_T_obj: np.ndarray


def object_pose(x_m: float, y_m: float, yaw_rad: float, z_m: float = PAD_TOP_Z_M) -> np.ndarray:
    """world_T_obj of an upright object standing at (x, y) on the surface at z_m."""
    return transforms.make_transform((x_m, y_m, z_m), rpy=(0.0, 0.0, yaw_rad))


@dataclasses.dataclass(frozen=True)
class DepthCamera:
    """A pinhole depth camera (defaults: the workcell Kinect's point cloud)."""

    world_T_optical: np.ndarray = dataclasses.field(default_factory=kinect_world_T_optical)
    width_px: int = 640
    height_px: int = 480
    hfov_rad: float = math.radians(60.0)
    min_range_m: float = 0.5
    max_range_m: float = 3.0

    @property
    def focal_px(self) -> float:
        return (self.width_px / 2) / math.tan(self.hfov_rad / 2)

    @property
    def origin_world_m(self) -> np.ndarray:
        return self.world_T_optical[:3, 3].copy()

    def rays_world(self):
        """Unit-depth ray directions (z_optical = 1) in the world frame, (H*W, 3), and their origin."""
        f = self.focal_px
        u, v = np.meshgrid(np.arange(self.width_px), np.arange(self.height_px))
        d_opt = np.column_stack([((u - (self.width_px - 1) / 2) / f).ravel(),
                                 ((v - (self.height_px - 1) / 2) / f).ravel(),
                                 np.ones(u.size)])
        return d_opt @ self.world_T_optical[:3, :3].T, self.origin_world_m


def render_depth_scene(objects=(), camera: DepthCamera | None = None, table: bool = True, ground: bool = True,
                       noise_sigma_m: float = 0.0, seed: int = 0) -> np.ndarray:
    """Ray-cast point cloud (H*W, 3) float32 in the world frame, row-major image order, NaN where no
    surface lies within the camera's range. Isotropic Gaussian noise of noise_sigma_m is added to
    every valid point (the Monte Carlo protocol)."""
    if not noise_sigma_m >= 0.0:
        raise ValueError(f"render_depth_scene: noise_sigma_m must be >= 0, got {noise_sigma_m!r}")
    camera = camera or DepthCamera()
    direction, origin = camera.rays_world()
    m = direction.shape[0]
    t_best = np.full(m, np.inf)
    dz = direction[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        planes = list(TABLE_SURFACES) if table else []
        for x0, x1, y0, y1, z in planes:
            t = (z - origin[2]) / dz
            p = origin + t[:, None] * direction
            inside = (t > 0) & (p[:, 0] >= x0) & (p[:, 0] <= x1) & (p[:, 1] >= y0) & (p[:, 1] <= y1)
            t_best = np.where(inside & (t < t_best), t, t_best)
        if ground:
            t = (0.0 - origin[2]) / dz
            t_best = np.where((t > 0) & (t < t_best), t, t_best)
    for item in objects:
        obj_T_world = transforms.invert(item.world_T_obj)
        o_obj = obj_T_world[:3, :3] @ origin + obj_T_world[:3, 3]
        d_obj = direction @ obj_T_world[:3, :3].T
        t_in, _ = item.shape.ray_interval(np.broadcast_to(o_obj, d_obj.shape), d_obj)
        hit = np.isfinite(t_in) & (t_in > 0)
        t_best = np.where(hit & (t_in < t_best), t_in, t_best)
    # t is the optical-frame depth because the rays have unit z in the optical frame.
    valid = np.isfinite(t_best) & (t_best >= camera.min_range_m) & (t_best <= camera.max_range_m)
    points = origin + t_best[:, None] * direction
    if noise_sigma_m > 0.0:
        rng = np.random.default_rng(seed)
        points = points + rng.normal(0.0, noise_sigma_m, points.shape)
    points[~valid] = np.nan
    return points.astype(np.float32)
