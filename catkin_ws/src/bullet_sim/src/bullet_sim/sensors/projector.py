"""Structured-light projector: a pattern projected from the projector's pose onto what a camera sees.

Per camera pixel (vectorised): back-project the camera depth to a 3-D point, express it in the projector's optical
frame, project it into the pattern, and blend the pattern colour onto the RGB. Pixels that the pattern does not
reach (outside the projector frustum, in its shadow, or on a dark pattern texel) keep their value exactly.
"""

import os
from typing import Optional

import numpy as np

from bullet_sim.sensors.camera import Intrinsics, PinholeCamera
from bullet_sim.sensors.config import ProjectorConfig
from bullet_sim.sensors.errors import SensorError
from bullet_sim.sensors.render import depth_to_points, render


def load_pattern_png(path: str):
    """A texture image as (weight (H, W) float32 in [0, 1], colour (H, W, 3) float32 in [0, 1]).

    The weight of a texel is its brightest channel, its colour the texel scaled to full brightness, so a red dot on
    black (the rovi_models pattern.png) projects red with weight 1 and black projects nothing.
    """
    import cv2  # imported here so the procedural patterns need no OpenCV
    if not os.path.isfile(path):
        raise SensorError(f"projector.pattern: PNG file {path!r} does not exist")
    img = cv2.imread(path, cv2.IMREAD_COLOR)
    if img is None:
        raise SensorError(f"projector.pattern: {path!r} is not a readable image")
    rgb = img[..., ::-1].astype(np.float32) / 255.0
    weight = rgb.max(axis=2)
    with np.errstate(invalid="ignore", divide="ignore"):
        colour = np.where(weight[..., None] > 0, rgb / weight[..., None], 0.0).astype(np.float32)
    return weight, colour


def make_pattern(config: ProjectorConfig) -> np.ndarray:
    """The projector texture weight as (H, W) float32 in [0, 1]: seeded random dots, stripes, or a PNG file."""
    s = config.pattern_px
    if config.pattern == "dots":
        rng = np.random.default_rng(config.seed)
        return (rng.random((s, s)) < config.dot_fraction).astype(np.float32)
    if config.pattern == "stripes":
        half = max(config.stripe_period_px // 2, 1)
        row = ((np.arange(s) // half) % 2).astype(np.float32)
        return np.repeat(row[None, :], s, axis=0)
    if config.pattern.lower().endswith(".png"):
        return load_pattern_png(config.pattern)[0]
    raise SensorError(f"projector.pattern: need 'dots', 'stripes' or a .png path, got {config.pattern!r}")


def write_pattern_png(config: ProjectorConfig, path: str) -> None:
    """Save the procedural pattern of ``config`` as an 8-bit greyscale PNG (usable again as ``pattern``)."""
    import cv2
    if not cv2.imwrite(path, np.round(make_pattern(config) * 255).astype(np.uint8)):
        raise SensorError(f"write_pattern_png: could not write {path!r}")


class Projector:
    """A texture projector at ``config.world_T_link`` (link x = projection axis), switched with ``enabled``."""

    CLIP_TOLERANCE_M = 1e-4

    def __init__(self, config: ProjectorConfig):
        if not isinstance(config, ProjectorConfig):
            raise SensorError(f"Projector: need a ProjectorConfig, got {type(config).__name__}")
        self.config = config
        self.enabled = bool(config.enabled)
        if config.pattern.lower().endswith(".png"):
            self.pattern, self._texel_rgb = load_pattern_png(config.pattern)
            self._texel_rgb = self._texel_rgb.reshape(-1, 3) * 255.0
        else:
            self.pattern = make_pattern(config)
            self._texel_rgb = None
        height, width = self.pattern.shape
        self.camera = PinholeCamera(Intrinsics.from_hfov(width, height, config.fov_rad), config.world_T_link,
                                    config.near_m, config.far_m)
        n = config.shadow_map_px
        self.shadow_camera = PinholeCamera(Intrinsics.from_hfov(n, max(1, round(n * height / width)),
                                                                config.fov_rad),
                                           config.world_T_link, config.near_m, config.far_m)
        self._colour = np.asarray(config.colour_rgb, dtype=np.float32) * 255.0

    def render_shadow_map(self, client_id: int) -> np.ndarray:
        """The projector's own depth image (metres, NaN = nothing within its clip range)."""
        return render(client_id, self.shadow_camera, with_depth=True).depth_m

    def weights(self, depth_m: np.ndarray, camera: PinholeCamera,
                shadow_depth_m: Optional[np.ndarray] = None) -> np.ndarray:
        """(H, W) float32 blend weight a in [0, intensity] of the pattern on ``camera``'s pixels."""
        a, _ = self._sample(depth_m, camera, shadow_depth_m)
        return a.reshape(np.shape(depth_m))

    def _sample(self, depth_m, camera, shadow_depth_m):
        """Per pixel (flattened): the weight a and the index of the pattern texel it sees (-1 where none)."""
        k = camera.intrinsics
        depth = np.asarray(depth_m, dtype=np.float32)
        if depth.shape != (k.height, k.width):
            raise SensorError(f"Projector: depth shape {depth.shape} does not match camera {k.height}x{k.width}")
        pts = depth_to_points(depth, k, organised=True, rays=camera.rays()).reshape(-1, 3)
        proj_T_cam = np.linalg.inv(self.camera.world_T_optical) @ camera.world_T_optical
        q = pts @ proj_T_cam[:3, :3].T.astype(np.float32) + proj_T_cam[:3, 3].astype(np.float32)
        z = q[:, 2]
        pk = self.camera.intrinsics
        with np.errstate(invalid="ignore", divide="ignore"):
            # A surface exactly at a clip plane (the floor lies 1.5 m = far below the projector) must not flicker
            # with float32 rounding, so the clip range is widened by CLIP_TOLERANCE_M.
            ok = (np.isfinite(z) & (z >= self.config.near_m - self.CLIP_TOLERANCE_M)
                  & (z <= self.config.far_m + self.CLIP_TOLERANCE_M))
            iu = np.rint(pk.fx * q[:, 0] / z + pk.cx)
            iv = np.rint(pk.fy * q[:, 1] / z + pk.cy)
        ok &= (iu >= 0) & (iu < pk.width) & (iv >= 0) & (iv < pk.height)
        idx = np.flatnonzero(ok)
        texel = np.full(z.shape, -1, dtype=np.intp)
        texel[idx] = iv[idx].astype(np.intp) * pk.width + iu[idx].astype(np.intp)
        value = self.pattern.reshape(-1)[texel[idx]]
        if shadow_depth_m is not None:
            sk = self.shadow_camera.intrinsics
            sz = np.asarray(shadow_depth_m, dtype=np.float32)
            if sz.shape != (sk.height, sk.width):
                raise SensorError(f"Projector: shadow map shape {sz.shape} does not match {sk.height}x{sk.width}")
            qz = z[idx]
            su = np.clip(np.rint(sk.fx * q[idx, 0] / qz + sk.cx), 0, sk.width - 1).astype(np.intp)
            sv = np.clip(np.rint(sk.fy * q[idx, 1] / qz + sk.cy), 0, sk.height - 1).astype(np.intp)
            occluded = qz > sz[sv, su] + self.config.shadow_bias_m  # NaN in the map compares False: lit
            value = np.where(occluded, 0.0, value)
        a = np.zeros(z.shape, dtype=np.float32)
        a[idx] = self.config.intensity * value
        return a, texel

    def illuminate(self, rgb: np.ndarray, depth_m: np.ndarray, camera: PinholeCamera,
                   shadow_depth_m: Optional[np.ndarray] = None) -> np.ndarray:
        """``rgb`` with the pattern blended in (a new uint8 array); unchanged copy when the projector is off."""
        out = np.array(rgb, dtype=np.uint8, copy=True)
        if not self.enabled:
            return out
        a, texel = self._sample(depth_m, camera, shadow_depth_m)
        lit = np.flatnonzero(a > 0)
        flat = out.reshape(-1, 3)
        a_lit = a[lit][:, None]
        colour = self._colour if self._texel_rgb is None else self._texel_rgb[texel[lit]]
        flat[lit] = np.clip(np.rint(flat[lit] * (1.0 - a_lit) + a_lit * colour), 0, 255).astype(np.uint8)
        return out
