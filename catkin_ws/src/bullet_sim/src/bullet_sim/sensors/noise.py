"""Kinect depth noise (seeded): Gaussian on depth, extra Gaussian at depth edges, Kinect-like disparity
quantisation, random dropout."""

import numpy as np

from bullet_sim.sensors.config import KinectNoiseConfig
from bullet_sim.sensors.errors import SensorError


def quantise_depth(depth_m: np.ndarray, focal_px: float, baseline_m: float, disparity_step_px: float) -> np.ndarray:
    """Round the disparity d = f B / z to multiples of ``disparity_step_px`` and convert back to depth (float32).

    NaN stays NaN; a depth whose disparity rounds to zero becomes NaN (out of the sensor's reach).
    """
    if not (focal_px > 0 and baseline_m > 0 and disparity_step_px > 0):
        raise SensorError(f"quantise_depth: need positive focal, baseline and step, got "
                          f"{focal_px!r}, {baseline_m!r}, {disparity_step_px!r}")
    fb = float(focal_px) * float(baseline_m)
    z = np.asarray(depth_m, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        steps = np.round(fb / z / disparity_step_px)
        out = fb / (steps * disparity_step_px)
    out[~(steps > 0)] = np.nan
    return out.astype(np.float32)


def add_image_noise(rgb: np.ndarray, mean: float, stddev: float, rng: np.random.Generator) -> np.ndarray:
    """Gazebo-style image noise: add N(mean, stddev^2) per channel on intensities in [0, 1], clip, back to uint8."""
    if not (np.isfinite(mean) and np.isfinite(stddev) and stddev >= 0):
        raise SensorError(f"add_image_noise: need finite mean and stddev >= 0, got {mean!r}, {stddev!r}")
    noisy = np.asarray(rgb, dtype=np.float32) + 255.0 * rng.normal(mean, stddev, size=np.shape(rgb)).astype(np.float32)
    return np.clip(np.rint(noisy), 0, 255).astype(np.uint8)


def depth_edges(depth_m: np.ndarray, threshold_m: float) -> np.ndarray:
    """(H, W) bool: the valid pixels whose depth differs from a 4-neighbour's by more than ``threshold_m`` [m], or
    that have a 4-neighbour without depth (NaN: nothing in range), i.e. both sides of every silhouette."""
    if not threshold_m > 0:
        raise SensorError(f"depth_edges: need threshold_m > 0, got {threshold_m!r}")
    z = np.asarray(depth_m, dtype=np.float64)
    valid = np.isfinite(z)
    edges = np.zeros(z.shape, dtype=bool)
    for axis in (0, 1):
        a = [slice(None)] * 2
        b = [slice(None)] * 2
        a[axis], b[axis] = slice(1, None), slice(None, -1)
        a, b = tuple(a), tuple(b)
        with np.errstate(invalid="ignore"):
            jump = ~(np.abs(z[a] - z[b]) <= threshold_m)      # NaN on either side counts as a jump
        edges[a] |= jump
        edges[b] |= jump
    return edges & valid


class KinectNoise:
    """Stateful noise source: the same seed gives the same sequence of noisy frames.

    ``apply`` adds N(0, depth_sigma_m^2) to every valid depth and N(0, edge_sigma_m^2) more at depth edges
    (``depth_edges`` of the clean depth), quantises the disparity if ``quantise``, then drops each valid pixel (NaN)
    with probability ``dropout_ratio``. Each term draws for every pixel only when it is on, so a frame's depth noise
    is the same with or without the others.
    """

    def __init__(self, config: KinectNoiseConfig, focal_px: float):
        if not isinstance(config, KinectNoiseConfig):
            raise SensorError(f"KinectNoise: need a KinectNoiseConfig, got {type(config).__name__}")
        if not focal_px > 0:
            raise SensorError(f"KinectNoise: need focal_px > 0, got {focal_px!r}")
        self.config = config
        self.focal_px = float(focal_px)
        self._rng = np.random.default_rng(config.seed)

    def reset(self, seed=None):
        """Restart the random sequence (from ``seed``, or the configured one)."""
        self._rng = np.random.default_rng(self.config.seed if seed is None else seed)

    def apply(self, depth_m: np.ndarray) -> np.ndarray:
        """Noisy copy of ``depth_m`` (float32); returns an unchanged copy when the noise is disabled."""
        c = self.config
        depth = np.array(depth_m, dtype=np.float32, copy=True)
        if not c.enabled:
            return depth
        edges = depth_edges(depth, c.edge_threshold_m) if c.edge_sigma_m > 0 else None
        if c.depth_sigma_m > 0:
            # Draw for every pixel (not only valid ones) so the sequence does not depend on the scene content.
            depth += self._rng.normal(0.0, c.depth_sigma_m, size=depth.shape).astype(np.float32)
        if edges is not None:
            extra = self._rng.normal(0.0, c.edge_sigma_m, size=depth.shape).astype(np.float32)
            depth[edges] += extra[edges]
        if c.quantise:
            depth = quantise_depth(depth, self.focal_px, c.baseline_m, c.disparity_step_px)
        if c.dropout_ratio > 0:
            depth[self._rng.random(size=depth.shape) < c.dropout_ratio] = np.nan
        return depth
