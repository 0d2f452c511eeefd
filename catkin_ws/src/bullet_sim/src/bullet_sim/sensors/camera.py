"""Pinhole camera model: intrinsics, link/optical frames and the pybullet view/projection matrices.

Frames: the sensor *link* frame has x along the optical axis, y left, z up (Gazebo camera convention); the *optical*
frame (REP 103) has z forward, x right, y down, so ``link_T_optical = LINK_T_OPTICAL``. Pixel coordinates follow ROS:
(u, v) = (0, 0) is the centre of the top-left pixel, so the image centre is ((w - 1) / 2, (h - 1) / 2).

pybullet's TinyRenderer samples pixel column i at NDC x = -1 + 2 i / w and image row v at NDC y = 1 - 2 (v + 1) / h
(measured; see the depth tests); OpenGL (the EGL plugin) samples pixel centres, half a pixel off in u and v.
``projection_matrix_gl(renderer)`` compensates, so a rendered image has exactly the intrinsics ``K`` reported in
its camera_info with either renderer.
"""

import math
from dataclasses import dataclass

import numpy as np

from bullet_sim.sensors.config import CameraConfig, check_rigid
from bullet_sim.sensors.errors import SensorError

#: Maps optical-frame coordinates (z forward, x right, y down) into the link frame (x forward, y left, z up).
LINK_T_OPTICAL = np.array([[0.0, 0.0, 1.0, 0.0],
                           [-1.0, 0.0, 0.0, 0.0],
                           [0.0, -1.0, 0.0, 0.0],
                           [0.0, 0.0, 0.0, 1.0]])

#: Maps optical coordinates into the OpenGL eye frame (x right, y up, looking along -z).
_GL_T_OPTICAL = np.diag([1.0, -1.0, -1.0, 1.0])


def focal_from_hfov(width_px: int, hfov_rad: float) -> float:
    """f = (w / 2) / tan(hfov / 2), in pixels."""
    if not (width_px > 0 and 0.0 < hfov_rad < math.pi):
        raise SensorError(f"focal_from_hfov: need width > 0 and 0 < hfov < pi, got {width_px!r}, {hfov_rad!r}")
    return (width_px / 2.0) / math.tan(hfov_rad / 2.0)


@dataclass(frozen=True)
class Intrinsics:
    """Distortion-free pinhole intrinsics in pixels (ROS pixel convention)."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    @classmethod
    def from_hfov(cls, width: int, height: int, hfov_rad: float) -> "Intrinsics":
        """Square pixels, f from the horizontal fov, principal point at the image centre."""
        f = focal_from_hfov(width, hfov_rad)
        return cls(int(width), int(height), f, f, (width - 1) / 2.0, (height - 1) / 2.0)

    @property
    def K(self) -> np.ndarray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def hfov_rad(self) -> float:
        return 2.0 * math.atan((self.width / 2.0) / self.fx)

    @property
    def vfov_rad(self) -> float:
        """Vertical fov, the angle pybullet's computeProjectionMatrixFOV takes: 2 atan((h / 2) / fy)."""
        return 2.0 * math.atan((self.height / 2.0) / self.fy)


class PinholeCamera:
    """A camera at a pose in the world, with the matrices pybullet.getCameraImage needs.

    ``world_T_link`` uses the link convention (x forward); ``world_T_optical`` = world_T_link @ LINK_T_OPTICAL.
    """

    def __init__(self, intrinsics: Intrinsics, world_T_link, near_m: float, far_m: float):
        if not (0.0 < near_m < far_m and math.isfinite(far_m)):
            raise SensorError(f"PinholeCamera: need 0 < near_m < far_m, got {near_m!r}, {far_m!r}")
        self.intrinsics = intrinsics
        self.near_m = float(near_m)
        self.far_m = float(far_m)
        self.world_T_link = check_rigid(world_T_link, "PinholeCamera.world_T_link")
        self._rays = None

    @classmethod
    def from_config(cls, config: CameraConfig, link_T_camera_link=None) -> "PinholeCamera":
        """The camera of ``config``; ``link_T_camera_link`` offsets it (e.g. the right camera of a stereo pair)."""
        world_T_link = config.world_T_link if link_T_camera_link is None else config.world_T_link @ link_T_camera_link
        return cls(Intrinsics.from_hfov(config.width, config.height, config.hfov_rad), world_T_link,
                   config.near_m, config.far_m)

    @property
    def world_T_optical(self) -> np.ndarray:
        return self.world_T_link @ LINK_T_OPTICAL

    @property
    def optical_axis_world(self) -> np.ndarray:
        """Unit vector of the optical z axis in world coordinates."""
        return self.world_T_optical[:3, 2].copy()

    def view_matrix_gl(self) -> list:
        """OpenGL view matrix (world -> eye), column-major, as getCameraImage(viewMatrix=...) takes it."""
        gl_T_world = _GL_T_OPTICAL @ np.linalg.inv(self.world_T_optical)
        return gl_T_world.T.reshape(-1).tolist()

    # Where each renderer samples pixel (u, v), in pixels from the ROS convention (pixel centres at integers),
    # measured with the depth tests: TinyRenderer samples 0 px off in u and 1 px in v; OpenGL (the EGL plugin)
    # samples pixel centres, half a pixel off in both.
    SAMPLING_OFFSET_PX = {"tiny": (0.0, 1.0), "egl": (0.5, 0.5)}

    def projection_matrix_gl(self, renderer: str = "tiny") -> list:
        """OpenGL projection matrix, column-major, reproducing K exactly in ``renderer`` ("tiny" or "egl").

        For the centred principal point this is the symmetric frustum of vfov = 2 atan((h / 2) / fy), shifted by the
        renderer's sampling offsets (SAMPLING_OFFSET_PX).
        """
        try:
            du, dv = self.SAMPLING_OFFSET_PX[renderer]
        except KeyError:
            raise SensorError(f"unknown renderer {renderer!r} (known: {sorted(self.SAMPLING_OFFSET_PX)})") from None
        k = self.intrinsics
        n, f = self.near_m, self.far_m
        P = np.zeros((4, 4))
        P[0, 0] = 2.0 * k.fx / k.width
        P[1, 1] = 2.0 * k.fy / k.height
        P[0, 2] = 1.0 - 2.0 * (k.cx + du) / k.width
        P[1, 2] = 2.0 * (k.cy + dv) / k.height - 1.0
        P[2, 2] = -(f + n) / (f - n)
        P[2, 3] = -2.0 * f * n / (f - n)
        P[3, 2] = -1.0
        return P.T.reshape(-1).tolist()

    def rays(self) -> np.ndarray:
        """(H, W, 2) float32 normalised image coordinates ((u - cx) / fx, (v - cy) / fy), cached."""
        if self._rays is None:
            k = self.intrinsics
            u = (np.arange(k.width, dtype=np.float64) - k.cx) / k.fx
            v = (np.arange(k.height, dtype=np.float64) - k.cy) / k.fy
            rays = np.empty((k.height, k.width, 2), dtype=np.float32)
            rays[..., 0] = u[None, :]
            rays[..., 1] = v[:, None]
            self._rays = rays
        return self._rays

    def project(self, points_world: np.ndarray):
        """Project (N, 3) world points: returns (u, v, z_optical) arrays; z <= 0 means behind the camera."""
        p = np.asarray(points_world, dtype=float)
        if p.ndim != 2 or p.shape[1] != 3:
            raise SensorError(f"project: need (N, 3) points, got shape {p.shape}")
        optical_T_world = np.linalg.inv(self.world_T_optical)
        q = p @ optical_T_world[:3, :3].T + optical_T_world[:3, 3]
        z = q[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            u = self.intrinsics.fx * q[:, 0] / z + self.intrinsics.cx
            v = self.intrinsics.fy * q[:, 1] / z + self.intrinsics.cy
        return u, v, z
