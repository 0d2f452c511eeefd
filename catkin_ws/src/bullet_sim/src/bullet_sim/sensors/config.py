"""Sensor configuration: one dataclass per sensor, defaults from workcell-spec §2.

Poses are ``world_T_link`` (4x4, metres), where the *link* frame follows the Gazebo camera convention: x along the
optical axis, y left, z up. The optical frame (REP 103: z forward, x right, y down) is derived from it, see
``bullet_sim.sensors.camera.LINK_T_OPTICAL``.
"""

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Optional, Tuple

import numpy as np
from scipy.spatial.transform import Rotation

from bullet_sim.sensors.errors import SensorError

SENSOR_NAMES = ("camera", "kinect", "stereo")


def pose_matrix(xyz_m, rpy_rad) -> np.ndarray:
    """4x4 transform from a translation and Gazebo/URDF roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll))."""
    xyz = np.asarray(xyz_m, dtype=float).reshape(-1)
    rpy = np.asarray(rpy_rad, dtype=float).reshape(-1)
    if xyz.shape != (3,) or rpy.shape != (3,) or not (np.all(np.isfinite(xyz)) and np.all(np.isfinite(rpy))):
        raise SensorError(f"pose_matrix: need finite xyz (3,) and rpy (3,), got {xyz_m!r} and {rpy_rad!r}")
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("xyz", rpy).as_matrix()  # extrinsic x-y-z = Rz @ Ry @ Rx
    T[:3, 3] = xyz
    return T


def check_rigid(T, what: str) -> np.ndarray:
    """Return T as a float64 (4, 4) array, or raise SensorError if it is not a finite rigid transform."""
    T = np.asarray(T, dtype=float)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise SensorError(f"{what}: need a finite 4x4 transform, got shape {T.shape}")
    R = T[:3, :3]
    if (not np.allclose(R @ R.T, np.eye(3), atol=1e-6) or abs(np.linalg.det(R) - 1.0) > 1e-6
            or not np.allclose(T[3], (0, 0, 0, 1))):
        raise SensorError(f"{what}: not a rigid transform (rotation not orthonormal or bottom row not 0 0 0 1)")
    return T


def _check_positive(value, what: str, integer: bool = False):
    ok = isinstance(value, (int, np.integer)) and not isinstance(value, bool) if integer else \
        isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
    if not ok or not math.isfinite(value) or value <= 0:
        kind = "a positive integer" if integer else "a positive finite number"
        raise SensorError(f"{what}: need {kind}, got {value!r}")


@dataclass
class CameraConfig:
    """A pinhole RGB camera (the top camera by default: spec §2 "camera")."""

    name: str = "camera"
    world_T_link: np.ndarray = field(
        default_factory=lambda: pose_matrix((0.4, 1.0, 1.70), (0.0, 1.57, -1.570168)))
    width: int = 640
    height: int = 480
    hfov_rad: float = 1.2
    near_m: float = 0.02
    far_m: float = 300.0
    rate_hz: float = 30.0

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise SensorError(f"CameraConfig.name: need an identifier-like name, got {self.name!r}")
        self.world_T_link = check_rigid(self.world_T_link, f"{self.name}.world_T_link")
        _check_positive(self.width, f"{self.name}.width", integer=True)
        _check_positive(self.height, f"{self.name}.height", integer=True)
        _check_positive(self.hfov_rad, f"{self.name}.hfov_rad")
        if self.hfov_rad >= math.pi:
            raise SensorError(f"{self.name}.hfov_rad: must be < pi, got {self.hfov_rad!r}")
        _check_positive(self.near_m, f"{self.name}.near_m")
        _check_positive(self.far_m, f"{self.name}.far_m")
        if self.far_m <= self.near_m:
            raise SensorError(f"{self.name}: far_m ({self.far_m}) must exceed near_m ({self.near_m})")
        _check_positive(self.rate_hz, f"{self.name}.rate_hz")

    @property
    def link_frame(self) -> str:
        return f"{self.name}_link"

    @property
    def optical_frame(self) -> str:
        return f"{self.name}_optical_frame"


@dataclass
class KinectNoiseConfig:
    """Depth noise of the Kinect: additive Gaussian on depth, then disparity quantisation. Off by default.

    Quantisation follows the structured-light principle d = f * B / z: the disparity d [px] is rounded to multiples of
    ``disparity_step_px`` (1/8 px on a Kinect v1), so the depth step grows as z^2 / (f B) * step.
    """

    enabled: bool = False
    depth_sigma_m: float = 0.002
    quantise: bool = True
    baseline_m: float = 0.075
    disparity_step_px: float = 0.125
    seed: int = 0

    def __post_init__(self):
        if not isinstance(self.enabled, bool) or not isinstance(self.quantise, bool):
            raise SensorError(f"kinect.noise: enabled/quantise must be bool, got {self.enabled!r}/{self.quantise!r}")
        if not math.isfinite(self.depth_sigma_m) or self.depth_sigma_m < 0:
            raise SensorError(f"kinect.noise.depth_sigma_m: need >= 0, got {self.depth_sigma_m!r}")
        _check_positive(self.baseline_m, "kinect.noise.baseline_m")
        _check_positive(self.disparity_step_px, "kinect.noise.disparity_step_px")
        if not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise SensorError(f"kinect.noise.seed: need a non-negative integer, got {self.seed!r}")


@dataclass
class KinectConfig(CameraConfig):
    """The Kinect (RGB-D) of spec §2: colour, depth and a point cloud within [range_min_m, range_max_m]."""

    name: str = "kinect"
    world_T_link: np.ndarray = field(
        default_factory=lambda: pose_matrix((0.4, 1.96, 1.28), (0.014188, 0.690494, -1.570168)))
    width: int = 640
    height: int = 480
    hfov_rad: float = 1.047198
    near_m: float = 0.05
    far_m: float = 3.0
    rate_hz: float = 5.0
    range_min_m: float = 0.5
    range_max_m: float = 3.0
    organised_cloud: bool = True
    noise: KinectNoiseConfig = field(default_factory=KinectNoiseConfig)

    def __post_init__(self):
        super().__post_init__()
        _check_positive(self.range_min_m, "kinect.range_min_m")
        _check_positive(self.range_max_m, "kinect.range_max_m")
        if self.range_max_m <= self.range_min_m:
            raise SensorError(f"kinect: range_max_m ({self.range_max_m}) must exceed range_min_m ({self.range_min_m})")
        if isinstance(self.noise, dict):
            self.noise = _from_dict(KinectNoiseConfig, self.noise, "kinect.noise")
        if not isinstance(self.noise, KinectNoiseConfig):
            raise SensorError(f"kinect.noise: need a KinectNoiseConfig, got {type(self.noise).__name__}")


@dataclass
class StereoConfig(CameraConfig):
    """The stereo pair: the left camera at ``world_T_link``, the right one at (0, -baseline_m, 0) in the left link."""

    name: str = "stereo"
    world_T_link: np.ndarray = field(
        default_factory=lambda: pose_matrix((0.4, 1.0, 1.70), (0.0, 1.57, -1.570168)))
    width: int = 800
    height: int = 800
    hfov_rad: float = 1.0
    near_m: float = 0.02
    far_m: float = 300.0
    rate_hz: float = 30.0
    baseline_m: float = 0.08

    def __post_init__(self):
        super().__post_init__()
        _check_positive(self.baseline_m, "stereo.baseline_m")

    @property
    def left_T_right_link(self) -> np.ndarray:
        T = np.eye(4)
        T[1, 3] = -self.baseline_m
        return T

    def side_frames(self, side: str) -> Tuple[str, str]:
        """(link frame, optical frame) of side 'left' or 'right'."""
        if side == "left":
            return self.link_frame, f"{self.name}_left_optical_frame"
        if side == "right":
            return f"{self.name}_right_link", f"{self.name}_right_optical_frame"
        raise SensorError(f"stereo side: need 'left' or 'right', got {side!r}")


@dataclass
class ProjectorConfig:
    """The structured-light projector of spec §2 (texture projector, fov 0.8 rad, clip 0.1/1.5 m), off by default.

    The pattern is procedural (``pattern`` = "dots" or "stripes", seeded) or a PNG path. Each lit pixel of a target
    camera becomes rgb * (1 - a) + a * colour, with a = intensity * pattern value. With ``shadows`` the projector's own
    depth map (``shadow_map_px`` square) keeps the pattern off surfaces that the projector cannot see.
    """

    name: str = "projector"
    world_T_link: np.ndarray = field(
        default_factory=lambda: pose_matrix((0.4, 1.0, 1.5), (0.0, 1.5707, 0.0)))
    fov_rad: float = 0.8
    near_m: float = 0.1
    far_m: float = 1.5
    enabled: bool = False
    pattern: str = "dots"
    pattern_px: int = 512
    dot_fraction: float = 0.08
    stripe_period_px: int = 16
    seed: int = 0
    colour_rgb: Tuple[float, float, float] = (1.0, 0.0, 0.0)
    intensity: float = 0.8
    shadows: bool = True
    shadow_map_px: int = 256
    shadow_bias_m: float = 0.005
    targets: Tuple[str, ...] = SENSOR_NAMES

    def __post_init__(self):
        self.world_T_link = check_rigid(self.world_T_link, "projector.world_T_link")
        _check_positive(self.fov_rad, "projector.fov_rad")
        if self.fov_rad >= math.pi:
            raise SensorError(f"projector.fov_rad: must be < pi, got {self.fov_rad!r}")
        _check_positive(self.near_m, "projector.near_m")
        _check_positive(self.far_m, "projector.far_m")
        if self.far_m <= self.near_m:
            raise SensorError(f"projector: far_m ({self.far_m}) must exceed near_m ({self.near_m})")
        if not isinstance(self.pattern, str) or not self.pattern:
            raise SensorError(f"projector.pattern: need 'dots', 'stripes' or a PNG path, got {self.pattern!r}")
        _check_positive(self.pattern_px, "projector.pattern_px", integer=True)
        _check_positive(self.stripe_period_px, "projector.stripe_period_px", integer=True)
        _check_positive(self.shadow_map_px, "projector.shadow_map_px", integer=True)
        if not 0.0 < self.dot_fraction < 1.0:
            raise SensorError(f"projector.dot_fraction: need 0 < f < 1, got {self.dot_fraction!r}")
        if not 0.0 <= self.intensity <= 1.0:
            raise SensorError(f"projector.intensity: need 0 <= intensity <= 1, got {self.intensity!r}")
        colour = np.asarray(self.colour_rgb, dtype=float)
        if colour.shape != (3,) or np.any(colour < 0) or np.any(colour > 1):
            raise SensorError(f"projector.colour_rgb: need 3 values in [0, 1], got {self.colour_rgb!r}")
        self.colour_rgb = tuple(float(c) for c in colour)
        if not self.shadow_bias_m >= 0:
            raise SensorError(f"projector.shadow_bias_m: need >= 0, got {self.shadow_bias_m!r}")
        self.targets = tuple(self.targets)
        for t in self.targets:
            if t not in SENSOR_NAMES:
                raise SensorError(f"projector.targets: unknown sensor {t!r}; known: {SENSOR_NAMES}")


@dataclass
class SensorRigConfig:
    """All sensors of the workcell."""

    camera: CameraConfig = field(default_factory=CameraConfig)
    kinect: KinectConfig = field(default_factory=KinectConfig)
    stereo: StereoConfig = field(default_factory=StereoConfig)
    projector: ProjectorConfig = field(default_factory=ProjectorConfig)

    def __post_init__(self):
        for key, cls in _RIG_FIELDS.items():
            value = getattr(self, key)
            if isinstance(value, dict):
                setattr(self, key, _from_dict(cls, value, key))
            elif not isinstance(value, cls):
                raise SensorError(f"SensorRigConfig.{key}: need a {cls.__name__}, got {type(value).__name__}")

    def sensor(self, name: str) -> CameraConfig:
        if name not in SENSOR_NAMES:
            raise SensorError(f"unknown sensor {name!r}; known: {SENSOR_NAMES}")
        return getattr(self, name)

    @classmethod
    def from_dict(cls, values: Optional[dict]) -> "SensorRigConfig":
        """Build from nested dicts (e.g. ROS parameters); unknown keys raise SensorError.

        A pose may be given as ``world_T_link`` (4x4 nested list) or as ``xyz_m`` plus ``rpy_rad``.
        Example: ``{"kinect": {"rate_hz": 1.0, "noise": {"enabled": True}}, "projector": {"enabled": True}}``.
        """
        return _from_dict(cls, values or {}, "sensors")


_RIG_FIELDS = {"camera": CameraConfig, "kinect": KinectConfig, "stereo": StereoConfig, "projector": ProjectorConfig}


def _from_dict(cls, values: dict, where: str):
    if not isinstance(values, dict):
        raise SensorError(f"{where}: need a mapping, got {type(values).__name__}")
    values = dict(values)
    names = {f.name for f in dataclasses.fields(cls)}
    if "xyz_m" in values or "rpy_rad" in values:
        if "world_T_link" not in names or "world_T_link" in values:
            raise SensorError(f"{where}: give either world_T_link or xyz_m + rpy_rad")
        values["world_T_link"] = pose_matrix(values.pop("xyz_m", (0, 0, 0)), values.pop("rpy_rad", (0, 0, 0)))
    unknown = sorted(set(values) - names)
    if unknown:
        raise SensorError(f"{where}: unknown keys {unknown}; known: {sorted(names)}")
    if cls is SensorRigConfig:
        return cls(**{k: _from_dict(_RIG_FIELDS[k], v, k) if isinstance(v, dict) else v for k, v in values.items()})
    try:
        return cls(**values)
    except TypeError as exc:
        raise SensorError(f"{where}: {exc}") from exc
