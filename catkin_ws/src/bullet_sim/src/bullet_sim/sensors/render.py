"""Rendering (headless, DIRECT) and the depth/point-cloud conversions.

Two renderers: pybullet's TinyRenderer (always there, single-threaded) and its EGL plugin (OpenGL through Mesa,
software llvmpipe without a GPU, multi-threaded, ~2.5x faster at 640x480). ``load_egl_renderer(client)`` switches
a client to EGL; it must run before the client loads any model, as the plugin only draws visual shapes created
after it. All functions take the physics client id explicitly; none steps physics.
"""
import contextlib
import logging
import os

from dataclasses import dataclass
from typing import Optional

import numpy as np
import pybullet
from ros_utils.wall_profile import charging

from bullet_sim.sensors.camera import Intrinsics, PinholeCamera
from bullet_sim.sensors.errors import SensorError

_log = logging.getLogger("bullet_sim")
_egl_clients = set()      # client ids whose getCameraImage goes through the EGL plugin


@contextlib.contextmanager
def c_output_silenced():
    """Silence C-level stdout and stderr (the EGL plugin prints its OpenGL vendor strings there)."""
    import sys
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            os.dup2(null.fileno(), 2)
        yield
    finally:
        for fd, copy in zip((1, 2), saved):
            os.dup2(copy, fd)
            os.close(copy)


def load_egl_renderer(client_id: int) -> str:
    """Load pybullet's EGL renderer plugin into a DIRECT client; return "egl", or "tiny" when EGL is not available
    (no libEGL / Mesa), in which case the client keeps TinyRenderer. With the plugin every getCameraImage of the
    client renders through it."""
    import pkgutil
    if client_id in _egl_clients:
        return "egl"
    loader = pkgutil.get_loader("eglRenderer")
    plugin = -1
    if loader is not None:
        with c_output_silenced():
            plugin = pybullet.loadPlugin(loader.get_filename(), "_eglRendererPlugin", physicsClientId=client_id)
    if plugin < 0:
        _log.warning("bullet_sim: the EGL renderer is not available; cameras use TinyRenderer (slower)")
        return "tiny"
    _egl_clients.add(client_id)
    return "egl"


def renderer_of(client_id: int) -> str:
    """"egl" if ``load_egl_renderer`` switched the client to EGL, else "tiny"."""
    return "egl" if client_id in _egl_clients else "tiny"


def forget_client(client_id: int) -> None:
    """Call when a client disconnects (pybullet reuses client ids)."""
    _egl_clients.discard(client_id)


@dataclass
class Frame:
    """One rendered view: ``rgb`` (H, W, 3) uint8 and ``depth_m`` (H, W) float32, metres along optical z, NaN where
    nothing lies within [near, far) (or None when depth was not asked for)."""

    rgb: np.ndarray
    depth_m: Optional[np.ndarray]


def linearize_depth(zbuffer: np.ndarray, near_m: float, far_m: float) -> np.ndarray:
    """Metric depth along the optical z from an OpenGL z-buffer in [0, 1]: z = f n / (f - (f - n) d).

    Background (d >= 1, i.e. at or beyond the far plane) becomes NaN. Returns float32.
    """
    if not 0.0 < near_m < far_m:
        raise SensorError(f"linearize_depth: need 0 < near_m < far_m, got {near_m!r}, {far_m!r}")
    d = np.asarray(zbuffer, dtype=np.float64)
    depth = (far_m * near_m) / (far_m - (far_m - near_m) * d)
    depth[~(d < 1.0)] = np.nan
    return depth.astype(np.float32)


@charging("render")
def render(client_id: int, camera: PinholeCamera, with_depth: bool = True,
           light_direction=(0.3, 0.2, 1.0)) -> Frame:
    """Render ``camera``'s view of client ``client_id`` (no segmentation mask) with its renderer (``renderer_of``)."""
    if not isinstance(client_id, (int, np.integer)) or client_id < 0:
        raise SensorError(f"render: need a pybullet client id (int >= 0), got {client_id!r}")
    k = camera.intrinsics
    _, _, rgba, zbuffer, _ = pybullet.getCameraImage(
        k.width, k.height, viewMatrix=camera.view_matrix_gl(),
        projectionMatrix=camera.projection_matrix_gl(renderer_of(int(client_id))),
        lightDirection=list(light_direction), shadow=0, renderer=pybullet.ER_TINY_RENDERER,
        flags=pybullet.ER_NO_SEGMENTATION_MASK, physicsClientId=int(client_id))
    rgba = np.asarray(rgba, dtype=np.uint8).reshape(k.height, k.width, 4)
    rgb = np.ascontiguousarray(rgba[..., :3])
    depth = None
    if with_depth:
        depth = linearize_depth(np.asarray(zbuffer, dtype=np.float32).reshape(k.height, k.width),
                                camera.near_m, camera.far_m)
    return Frame(rgb=rgb, depth_m=depth)


def apply_range(depth_m: np.ndarray, range_min_m: float, range_max_m: float) -> np.ndarray:
    """Copy of ``depth_m`` with NaN outside [range_min_m, range_max_m] (the Kinect's 0.5-3.0 m cutoff)."""
    if not 0.0 <= range_min_m < range_max_m:
        raise SensorError(f"apply_range: need 0 <= min < max, got {range_min_m!r}, {range_max_m!r}")
    out = np.array(depth_m, dtype=np.float32, copy=True)
    with np.errstate(invalid="ignore"):
        out[~((out >= range_min_m) & (out <= range_max_m))] = np.nan
    return out


def depth_to_points(depth_m: np.ndarray, intrinsics: Intrinsics, organised: bool = True,
                    rays: Optional[np.ndarray] = None) -> np.ndarray:
    """Back-project a depth image into the optical frame.

    Returns (H, W, 3) float32 with NaN rows where depth is NaN (``organised``), or (N, 3) float32 of the valid
    points in row-major pixel order. ``rays`` (H, W, 2) may pass cached normalised coordinates.
    """
    depth = np.asarray(depth_m, dtype=np.float32)
    if depth.shape != (intrinsics.height, intrinsics.width):
        raise SensorError(f"depth_to_points: depth shape {depth.shape} does not match intrinsics "
                          f"{intrinsics.height}x{intrinsics.width}")
    if rays is None:
        rays = PinholeCamera(intrinsics, np.eye(4), 1.0, 2.0).rays()
    points = np.empty(depth.shape + (3,), dtype=np.float32)
    np.multiply(rays[..., 0], depth, out=points[..., 0])
    np.multiply(rays[..., 1], depth, out=points[..., 1])
    points[..., 2] = depth
    if organised:
        return points
    return points[np.isfinite(depth)]


def transform_points(a_T_b: np.ndarray, points_b: np.ndarray) -> np.ndarray:
    """Apply a 4x4 transform to (..., 3) points (NaN stays NaN)."""
    p = np.asarray(points_b)
    return p @ np.asarray(a_T_b[:3, :3], dtype=p.dtype).T + np.asarray(a_T_b[:3, 3], dtype=p.dtype)
