"""ROS-free sensor suite: renders the workcell sensors of one pybullet client on request.

The ROS adapter (``bullet_sim.sensors.ros_io``) decides *when* to render; this module decides *what*.
"""

import dataclasses
import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from bullet_sim.sensors.camera import Intrinsics, PinholeCamera
from bullet_sim.sensors.config import SENSOR_NAMES, SensorRigConfig
from bullet_sim.sensors.errors import SensorError
from bullet_sim.sensors.noise import KinectNoise, add_image_noise
from bullet_sim.sensors.projector import Projector
from bullet_sim.sensors.render import apply_range, depth_to_points, render, transform_points

# set_scene_noise's limits: far above any scene's (a Kinect's depth noise is millimetres; 255 levels is the whole
# intensity range), so that a typo (metres for millimetres) is refused instead of rendering noise only
MAX_DEPTH_SIGMA_M = 0.1
MAX_INTENSITY_SIGMA = 255.0
MAX_DROPOUT_RATIO = 0.9           # more would leave too little of a frame to be a Kinect's
MAX_EDGE_SIGMA_M = 0.1


@dataclass
class CameraImage:
    """An RGB frame of the top camera (optical frame ``camera_optical_frame``)."""

    rgb: np.ndarray
    intrinsics: Intrinsics


@dataclass
class KinectFrame:
    """Kinect output: ``rgb``, ``depth_m`` (NaN outside the range) and ``points_optical`` (organised (H, W, 3) or
    dense (N, 3) float32 in ``kinect_optical_frame``; None when not asked for). ``registered_points_optical``: the
    organised (H, W, 3) cloud whatever ``organised_cloud`` says, pixel (v, u) the point of ``rgb[v, u]`` (colour and
    depth come from one render, so they are registered by construction); None when not asked for."""

    rgb: np.ndarray
    depth_m: np.ndarray
    points_optical: Optional[np.ndarray]
    intrinsics: Intrinsics
    registered_points_optical: Optional[np.ndarray] = None


@dataclass
class StereoFrame:
    left_rgb: np.ndarray
    right_rgb: np.ndarray
    intrinsics: Intrinsics
    baseline_m: float


class RateSchedule:
    """When a sensor of rate ``rate_hz`` is next due, in sim time. Missed slots are skipped, not caught up."""

    def __init__(self, rate_hz: float):
        if not (rate_hz > 0 and math.isfinite(rate_hz)):
            raise SensorError(f"RateSchedule: need a positive rate, got {rate_hz!r}")
        self.period_s = 1.0 / rate_hz
        self.next_due_s = 0.0
        self._last_t_s = -math.inf

    def due(self, t_s: float) -> bool:
        if t_s < self._last_t_s:  # the clock went back (world reset): start over
            self.next_due_s = t_s
        self._last_t_s = t_s
        return t_s >= self.next_due_s - 1e-9

    def mark(self, t_s: float) -> None:
        """Record a render at ``t_s``: the next one is due one period after the slot just served."""
        self.next_due_s += self.period_s
        if self.next_due_s <= t_s + 1e-9:
            self.next_due_s = t_s + self.period_s


class SensorSuite:
    """The top camera, the Kinect, the stereo pair and the projector of one pybullet client (never steps physics)."""

    def __init__(self, client_id: int, config: Optional[SensorRigConfig] = None):
        if not isinstance(client_id, (int, np.integer)) or client_id < 0:
            raise SensorError(f"SensorSuite: need a pybullet client id (int >= 0), got {client_id!r}")
        self.client_id = int(client_id)
        self.config = SensorRigConfig() if config is None else config
        if not isinstance(self.config, SensorRigConfig):
            raise SensorError(f"SensorSuite: need a SensorRigConfig, got {type(self.config).__name__}")
        c = self.config
        self.camera = PinholeCamera.from_config(c.camera)
        self.kinect = PinholeCamera.from_config(c.kinect)
        self.stereo_left = PinholeCamera.from_config(c.stereo)
        self.stereo_right = PinholeCamera.from_config(c.stereo, c.stereo.left_T_right_link)
        self.kinect_noise = KinectNoise(c.kinect.noise, self.kinect.intrinsics.fx)
        self.projector = Projector(c.projector)
        self._image_rng = {name: np.random.default_rng(c.sensor(name).image_noise_seed) for name in SENSOR_NAMES}
        # a trial's camera intensity noise (set_scene_noise), on top of the configured image noise
        self._scene_image_sigma = 0.0
        self._scene_image_rng = None
        self._shadow_key = None
        self._shadow_map = None

    # --- a trial's noise -------------------------------------------------------------------------------------
    def set_scene_noise(self, kinect_depth_sigma_m: float, camera_intensity_sigma: float, seed: int,
                        kinect_dropout_ratio: float = 0.0, kinect_edge_sigma_m: float = 0.0) -> None:
        """A trial's sensor noise, from the next frame on: Gaussian Kinect depth noise of ``kinect_depth_sigma_m``
        [m], the fraction ``kinect_dropout_ratio`` of valid Kinect pixels dropped (NaN) and ``kinect_edge_sigma_m``
        [m] more Gaussian noise at depth edges (KinectNoise; all three 0: the Kinect noise off, any of them on: the
        configured disparity quantisation too), and top-camera intensity noise of ``camera_intensity_sigma``
        [levels of 0..255] (0: none beyond the configured image noise). Both sequences restart: the Kinect's from
        ``seed``, the camera's from ``seed + 1``, so a scene and its seed give the same frames in every backend.
        SensorError naming the first value out of its range."""
        values = {"kinect_depth_sigma_m": (kinect_depth_sigma_m, MAX_DEPTH_SIGMA_M),
                  "camera_intensity_sigma": (camera_intensity_sigma, MAX_INTENSITY_SIGMA),
                  "kinect_dropout_ratio": (kinect_dropout_ratio, MAX_DROPOUT_RATIO),
                  "kinect_edge_sigma_m": (kinect_edge_sigma_m, MAX_EDGE_SIGMA_M)}
        for name, (value, limit) in values.items():
            if not (math.isfinite(float(value)) and 0 <= float(value) <= limit):
                ranges = ", ".join(f"{n} in [0, {v[1]}]{' m' if n.endswith('_m') else ''}" for n, v in values.items())
                raise SensorError(f"set_scene_noise: need {ranges}; got {name} = {value!r}")
        if not isinstance(seed, (int, np.integer)) or seed < 0:
            raise SensorError(f"set_scene_noise: need a non-negative integer seed, got {seed!r}")
        depth_sigma, dropout, edge_sigma = (float(kinect_depth_sigma_m), float(kinect_dropout_ratio),
                                            float(kinect_edge_sigma_m))
        noise = self.kinect_noise
        noise.config = dataclasses.replace(noise.config, enabled=max(depth_sigma, dropout, edge_sigma) > 0,
                                           depth_sigma_m=depth_sigma, dropout_ratio=dropout, edge_sigma_m=edge_sigma)
        noise.reset(int(seed))
        self._scene_image_sigma = float(camera_intensity_sigma)
        self._scene_image_rng = np.random.default_rng(int(seed) + 1)

    # --- projector -------------------------------------------------------------------------------------------
    def set_projector(self, on: bool) -> None:
        self.projector.enabled = bool(on)

    def _projected(self, target: str) -> bool:
        return self.projector.enabled and target in self.projector.config.targets

    def _shadow(self, stamp_s: Optional[float]) -> Optional[np.ndarray]:
        if not self.projector.config.shadows:
            return None
        if stamp_s is None or self._shadow_key != stamp_s:
            self._shadow_map = self.projector.render_shadow_map(self.client_id)
            self._shadow_key = stamp_s
        return self._shadow_map

    def _render_lit(self, camera: PinholeCamera, target: str, with_depth: bool, stamp_s: Optional[float]):
        lit = self._projected(target)
        frame = render(self.client_id, camera, with_depth=with_depth or lit)
        if lit:
            frame.rgb = self.projector.illuminate(frame.rgb, frame.depth_m, camera, self._shadow(stamp_s))
        cfg = self.config.sensor(target)
        if cfg.image_noise_enabled:
            frame.rgb = add_image_noise(frame.rgb, cfg.image_noise_mean, cfg.image_noise_stddev,
                                        self._image_rng[target])
        return frame

    # --- sensors ---------------------------------------------------------------------------------------------
    def render_camera(self, stamp_s: Optional[float] = None) -> CameraImage:
        """The top camera's RGB image. ``stamp_s`` lets renders of the same instant share the projector's map."""
        frame = self._render_lit(self.camera, "camera", False, stamp_s)
        rgb = frame.rgb
        if self._scene_image_sigma > 0:
            rgb = add_image_noise(rgb, 0.0, self._scene_image_sigma / 255.0, self._scene_image_rng)
        return CameraImage(rgb, self.camera.intrinsics)

    def render_kinect(self, with_cloud: bool = True, stamp_s: Optional[float] = None,
                      with_registered_cloud: bool = False) -> KinectFrame:
        """Kinect colour, depth (noise applied if enabled, then the range cutoff) and, optionally, the cloud and
        the organised cloud registered to the colour image (the one depth image gives both)."""
        kc = self.config.kinect
        frame = self._render_lit(self.kinect, "kinect", True, stamp_s)
        depth = apply_range(self.kinect_noise.apply(frame.depth_m), kc.range_min_m, kc.range_max_m)
        points = registered = None
        if with_registered_cloud or (with_cloud and kc.organised_cloud):
            registered = depth_to_points(depth, self.kinect.intrinsics, organised=True, rays=self.kinect.rays())
        if with_cloud:
            points = registered if kc.organised_cloud else depth_to_points(
                depth, self.kinect.intrinsics, organised=False, rays=self.kinect.rays())
        return KinectFrame(frame.rgb, depth, points, self.kinect.intrinsics,
                           registered if with_registered_cloud else None)

    def render_stereo(self, stamp_s: Optional[float] = None) -> StereoFrame:
        left = self._render_lit(self.stereo_left, "stereo", False, stamp_s)
        right = self._render_lit(self.stereo_right, "stereo", False, stamp_s)
        return StereoFrame(left.rgb, right.rgb, self.stereo_left.intrinsics, self.config.stereo.baseline_m)

    # --- world-frame products --------------------------------------------------------------------------------
    def kinect_cloud_world(self, keep_invalid: bool = False, stamp_s: Optional[float] = None) -> np.ndarray:
        """The Kinect cloud (noise as configured) in the world frame, (N, 3) float32 [m].

        ``keep_invalid``: with the organised cloud (the default kinect config), one row per pixel in row-major
        order, NaN where nothing was hit in range; else only the valid points. (The valid points are transformed in float32, the full image in float64, as the two
        callers did before this method existed, so their results stay bit-identical.)
        """
        points = self.render_kinect(with_cloud=True, stamp_s=stamp_s).points_optical.reshape(-1, 3)
        world_T_optical = self.kinect.world_T_optical
        if keep_invalid:
            return transform_points(world_T_optical, points.astype(np.float64)).astype(np.float32)
        points = np.asarray(points, dtype=np.float32)
        points = points[np.isfinite(points).all(axis=1)]
        return transform_points(world_T_optical, points).astype(np.float32)

    def camera_rgb(self, stamp_s: Optional[float] = None) -> np.ndarray:
        """The top camera's RGB image, (H, W, 3) uint8 (noise and projector as configured)."""
        return self.render_camera(stamp_s=stamp_s).rgb
