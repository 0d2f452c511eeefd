"""Pinhole camera model of the workcell's top camera (spec section 2) and its pixel <-> world maths.

Frames: ``world`` (z up) and the camera's optical frame (z forward, x right, y down).
``world_T_optical`` maps optical-frame coordinates into the world frame.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from ros_utils import transforms as tf

from .exceptions import LinemodParamError

@dataclasses.dataclass(frozen=True)
class PinholeCamera:
    """An undistorted pinhole camera: intrinsics [px] and its pose in the world."""

    width_px: int
    height_px: int
    fx_px: float
    fy_px: float
    cx_px: float
    cy_px: float
    world_T_optical: np.ndarray
    near_m: float = 0.02
    far_m: float = 300.0

    def __post_init__(self):
        if self.width_px <= 0 or self.height_px <= 0:
            raise LinemodParamError(f"PinholeCamera: image size must be positive, got "
                                    f"{self.width_px}x{self.height_px}")
        if not (self.fx_px > 0 and self.fy_px > 0):
            raise LinemodParamError(f"PinholeCamera: focal lengths must be > 0, got fx={self.fx_px}, fy={self.fy_px}")
        if not 0 < self.near_m < self.far_m:
            raise LinemodParamError(f"PinholeCamera: need 0 < near < far, got {self.near_m}, {self.far_m}")
        object.__setattr__(self, "world_T_optical", tf.check_rigid(self.world_T_optical, "PinholeCamera.world_T_optical"))

    @classmethod
    def from_hfov(cls, width_px: int, height_px: int, hfov_rad: float, world_T_optical, near_m=0.02, far_m=300.0):
        """Camera with f = (w/2)/tan(hfov/2) and the principal point at the image centre (the Gazebo convention)."""
        if not 0.0 < hfov_rad < math.pi:
            raise LinemodParamError(f"PinholeCamera.from_hfov: hfov_rad must be in (0, pi), got {hfov_rad}")
        f = (width_px / 2.0) / math.tan(hfov_rad / 2.0)
        return cls(width_px, height_px, f, f, width_px / 2.0, height_px / 2.0, np.asarray(world_T_optical, float),
                   near_m, far_m)

    @property
    def K(self) -> np.ndarray:
        return np.array([[self.fx_px, 0.0, self.cx_px], [0.0, self.fy_px, self.cy_px], [0.0, 0.0, 1.0]])

    @property
    def optical_T_world(self) -> np.ndarray:
        return tf.invert(self.world_T_optical)

    def with_pose(self, world_T_optical) -> "PinholeCamera":
        return dataclasses.replace(self, world_T_optical=np.asarray(world_T_optical, float))

    def project(self, points_world) -> tuple[np.ndarray, np.ndarray]:
        """Pixel coordinates (N,2) [u right, v down] and depths (N,) [m] of world points (N,3)."""
        p = np.asarray(points_world, float).reshape(-1, 3)
        T = self.optical_T_world
        pc = p @ T[:3, :3].T + T[:3, 3]
        z = pc[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = np.stack([self.fx_px * pc[:, 0] / z + self.cx_px, self.fy_px * pc[:, 1] / z + self.cy_px], axis=1)
        return uv, z

    def pixel_to_plane(self, uv, plane_z_m: float) -> np.ndarray:
        """World points (N,3) where the rays through pixels uv (N,2) meet the horizontal plane z = plane_z_m."""
        uv = np.asarray(uv, float).reshape(-1, 2)
        rays_c = np.stack([(uv[:, 0] - self.cx_px) / self.fx_px, (uv[:, 1] - self.cy_px) / self.fy_px,
                           np.ones(len(uv))], axis=1)
        R, c = self.world_T_optical[:3, :3], self.world_T_optical[:3, 3]
        rays_w = rays_c @ R.T
        if np.any(np.abs(rays_w[:, 2]) < 1e-9):
            raise LinemodParamError("PinholeCamera.pixel_to_plane: a ray is parallel to the plane")
        s = (plane_z_m - c[2]) / rays_w[:, 2]
        if np.any(s <= 0):
            raise LinemodParamError(f"PinholeCamera.pixel_to_plane: plane z = {plane_z_m} m is behind the camera")
        return c + s[:, None] * rays_w


def top_camera(world=None) -> PinholeCamera:
    """The workcell's top camera as the world file places it (``rovi_models.load_world()``, or ``world``): spec §2,
    640x480, hfov 1.2 rad, f = 467.74 px."""
    import rovi_models  # pylint: disable=import-outside-toplevel
    sensor = (world or rovi_models.load_world()).sensor("camera")
    return PinholeCamera.from_hfov(sensor.width, sensor.height, sensor.hfov_rad, sensor.world_T_optical(),
                                   sensor.near_m, sensor.far_m)


def look_at(eye_world, target_world, up_world=(0.0, 0.0, 1.0), roll_rad: float = 0.0) -> np.ndarray:
    """world_T_optical of a camera at ``eye`` whose optical axis points at ``target``, rotated by ``roll`` about it.

    With roll 0 the image's down direction (optical y) is the projection of -up.
    """
    eye, target, up = (np.asarray(v, float) for v in (eye_world, target_world, up_world))
    z = target - eye
    if np.linalg.norm(z) < 1e-12:
        raise LinemodParamError("look_at: eye and target coincide")
    z /= np.linalg.norm(z)
    x = np.cross(z, up)  # right = forward x up (optical y = down)
    if np.linalg.norm(x) < 1e-9:  # looking along up: pick any right vector
        x = np.cross(z, np.array([0.0, 1.0, 0.0]) if abs(z[1]) < 0.9 else np.array([1.0, 0.0, 0.0]))
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    R = np.stack([x, y, z], axis=1) @ tf.rot_z(roll_rad)[:3, :3]
    return tf.make_transform(eye, R=R)
