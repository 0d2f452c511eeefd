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
from ros_utils import transforms

from bullet_sim.sensors.errors import SensorError

SENSOR_NAMES = ("camera", "kinect", "stereo")


def pose_matrix(xyz_m, rpy_rad) -> np.ndarray:
    """4x4 transform from a translation and URDF/SDF roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll))."""
    try:
        return transforms.make_transform(xyz_m, rpy=rpy_rad)
    except transforms.TransformError as exc:
        raise SensorError(f"pose_matrix: {exc}") from exc


def check_rigid(T, what: str) -> np.ndarray:
    """Return T as a float64 (4, 4) array, or raise SensorError (naming ``what``) if it is not rigid."""
    try:
        return transforms.check_rigid(T, what)
    except transforms.TransformError as exc:
        raise SensorError(str(exc)) from exc


def _check_positive(value, what: str, integer: bool = False):
    ok = isinstance(value, (int, np.integer)) and not isinstance(value, bool) if integer else \
        isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
    if not ok or not math.isfinite(value) or value <= 0:
        kind = "a positive integer" if integer else "a positive finite number"
        raise SensorError(f"{what}: need {kind}, got {value!r}")


def _check_frustum(where: str, fov_key: str, fov_rad, near_m, far_m):
    """A field of view in (0, pi) and clip planes 0 < near_m < far_m, or SensorError naming ``where``."""
    _check_positive(fov_rad, f"{where}.{fov_key}")
    if fov_rad >= math.pi:
        raise SensorError(f"{where}.{fov_key}: must be < pi, got {fov_rad!r}")
    _check_positive(near_m, f"{where}.near_m")
    _check_positive(far_m, f"{where}.far_m")
    if far_m <= near_m:
        raise SensorError(f"{where}: far_m ({far_m}) must exceed near_m ({near_m})")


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
    image_noise_mean: float = 0.0
    image_noise_stddev: float = 0.0
    image_noise_seed: int = 0
    frame_id: str = ""
    optical_frame_id: str = ""

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise SensorError(f"CameraConfig.name: need an identifier-like name, got {self.name!r}")
        self.world_T_link = check_rigid(self.world_T_link, f"{self.name}.world_T_link")
        _check_positive(self.width, f"{self.name}.width", integer=True)
        _check_positive(self.height, f"{self.name}.height", integer=True)
        _check_frustum(self.name, "hfov_rad", self.hfov_rad, self.near_m, self.far_m)
        _check_positive(self.rate_hz, f"{self.name}.rate_hz")
        if not (math.isfinite(self.image_noise_mean) and math.isfinite(self.image_noise_stddev)
                and self.image_noise_stddev >= 0):
            raise SensorError(f"{self.name}: image noise (intensity in [0, 1]) needs finite mean and stddev >= 0, "
                              f"got {self.image_noise_mean!r}, {self.image_noise_stddev!r}")
        if not isinstance(self.image_noise_seed, (int, np.integer)) or self.image_noise_seed < 0:
            raise SensorError(f"{self.name}.image_noise_seed: need a non-negative integer, "
                              f"got {self.image_noise_seed!r}")
        for key in ("frame_id", "optical_frame_id"):
            if not isinstance(getattr(self, key), str):
                raise SensorError(f"{self.name}.{key}: need a string, got {getattr(self, key)!r}")

    @property
    def image_noise_enabled(self) -> bool:
        """Gazebo-style Gaussian image noise on intensities in [0, 1] (off when mean = stddev = 0)."""
        return self.image_noise_stddev > 0 or self.image_noise_mean != 0

    @property
    def link_frame(self) -> str:
        return self.frame_id or f"{self.name}_link"

    @property
    def optical_frame(self) -> str:
        return self.optical_frame_id or f"{self.name}_optical_frame"


@dataclass
class KinectNoiseConfig:
    """Depth noise of the Kinect: additive Gaussian on depth, extra Gaussian at depth edges, then disparity
    quantisation, then dropout. Off by default.

    Quantisation follows the structured-light principle d = f * B / z: the disparity d [px] is rounded to multiples of
    ``disparity_step_px`` (1/8 px on a Kinect v1), so the depth step grows as z^2 / (f B) * step. Edge noise: real
    Kinects are worst at silhouettes, where the projected pattern straddles two depths; a pixel is an edge when its
    clean depth differs from a 4-neighbour's by more than ``edge_threshold_m``, or a 4-neighbour has no depth, and it
    gets N(0, edge_sigma_m^2) on top. Dropout: each valid pixel is lost (NaN) with probability ``dropout_ratio``.
    """

    enabled: bool = False
    depth_sigma_m: float = 0.002
    quantise: bool = True
    baseline_m: float = 0.075
    disparity_step_px: float = 0.125
    seed: int = 0
    dropout_ratio: float = 0.0
    edge_sigma_m: float = 0.0
    edge_threshold_m: float = 0.02

    def __post_init__(self):
        if not isinstance(self.enabled, bool) or not isinstance(self.quantise, bool):
            raise SensorError(f"kinect.noise: enabled/quantise must be bool, got {self.enabled!r}/{self.quantise!r}")
        if not math.isfinite(self.depth_sigma_m) or self.depth_sigma_m < 0:
            raise SensorError(f"kinect.noise.depth_sigma_m: need >= 0, got {self.depth_sigma_m!r}")
        _check_positive(self.baseline_m, "kinect.noise.baseline_m")
        _check_positive(self.disparity_step_px, "kinect.noise.disparity_step_px")
        if not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise SensorError(f"kinect.noise.seed: need a non-negative integer, got {self.seed!r}")
        if not (math.isfinite(self.dropout_ratio) and 0.0 <= self.dropout_ratio < 1.0):
            raise SensorError(f"kinect.noise.dropout_ratio: need a fraction in [0, 1), got {self.dropout_ratio!r}")
        if not math.isfinite(self.edge_sigma_m) or self.edge_sigma_m < 0:
            raise SensorError(f"kinect.noise.edge_sigma_m: need >= 0, got {self.edge_sigma_m!r}")
        _check_positive(self.edge_threshold_m, "kinect.noise.edge_threshold_m")


def _camera_defaults(**defaults):
    """Class decorator, under @dataclass: the named CameraConfig fields get other defaults (a value or a field()).

    The fields keep their place and type, so a subclass states only how it differs from the top camera.
    """
    types = {f.name: f.type for f in dataclasses.fields(CameraConfig)}
    unknown = sorted(set(defaults) - set(types))
    if unknown:
        raise TypeError(f"_camera_defaults: {unknown} are not CameraConfig fields")

    def redeclare(cls):
        cls.__annotations__ = {**{name: types[name] for name in defaults}, **cls.__dict__.get("__annotations__", {})}
        for name, default in defaults.items():
            setattr(cls, name, default)
        return cls
    return redeclare


@dataclass
@_camera_defaults(name="kinect",
                  world_T_link=field(
                      default_factory=lambda: pose_matrix((0.4, 1.96, 1.28), (0.014188, 0.690494, -1.570168))),
                  hfov_rad=1.047198, near_m=0.05, far_m=3.0, rate_hz=5.0)
class KinectConfig(CameraConfig):
    """The Kinect (RGB-D) of spec §2: colour, depth and a point cloud within [range_min_m, range_max_m]."""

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
            self.noise = _override(KinectNoiseConfig(), self.noise, "kinect.noise")
        if not isinstance(self.noise, KinectNoiseConfig):
            raise SensorError(f"kinect.noise: need a KinectNoiseConfig, got {type(self.noise).__name__}")


@dataclass
@_camera_defaults(name="stereo", width=800, height=800, hfov_rad=1.0)
class StereoConfig(CameraConfig):
    """The stereo pair: the left camera at ``world_T_link``, the right one at (0, -baseline_m, 0) in the left link."""

    baseline_m: float = 0.08
    right_frame_id: str = ""
    right_optical_frame_id: str = ""

    def __post_init__(self):
        super().__post_init__()
        _check_positive(self.baseline_m, "stereo.baseline_m")

    @property
    def optical_frame(self) -> str:
        return self.side_frames("left")[1]

    @property
    def left_T_right_link(self) -> np.ndarray:
        T = np.eye(4)
        T[1, 3] = -self.baseline_m
        return T

    def side_frames(self, side: str) -> Tuple[str, str]:
        """(link frame, optical frame) of side 'left' or 'right'."""
        if side == "left":
            return self.link_frame, self.optical_frame_id or f"{self.name}_left_optical_frame"
        if side == "right":
            return (self.right_frame_id or f"{self.name}_right_link",
                    self.right_optical_frame_id or f"{self.name}_right_optical_frame")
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
        _check_frustum("projector", "fov_rad", self.fov_rad, self.near_m, self.far_m)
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
                setattr(self, key, _override(cls(), value, key))
            elif not isinstance(value, cls):
                raise SensorError(f"SensorRigConfig.{key}: need a {cls.__name__}, got {type(value).__name__}")

    def sensor(self, name: str) -> CameraConfig:
        if name not in SENSOR_NAMES:
            raise SensorError(f"unknown sensor {name!r}; known: {SENSOR_NAMES}")
        return getattr(self, name)

    @classmethod
    def from_world(cls, world, rates_hz: Optional[dict] = None, use_world_rates: bool = False,
                   overrides: Optional[dict] = None) -> "SensorRigConfig":
        """Sensor poses, intrinsics, clip planes, noise, cutoffs and frame names from a ``rovi_models.World``.

        Sensors are matched by type (camera, depth, multicamera, projector); a type the world lacks keeps its
        default. Rates come from the defaults (30 / 5 / 30 Hz) or ``rates_hz`` ({"camera": 30.0, ...}), not from
        the world, unless ``use_world_rates`` (Gazebo's rates were artefacts: the top camera's was 1000 Hz).
        ``overrides`` (nested dicts, e.g. the node's ``~sensors`` parameter) is applied last, see with_overrides.
        """
        rates = dict(rates_hz or {})
        unknown = sorted(set(rates) - set(SENSOR_NAMES))
        if unknown:
            raise SensorError(f"from_world: unknown sensors in rates_hz: {unknown}; known: {SENSOR_NAMES}")
        slots = {"camera": "camera", "depth": "kinect", "multicamera": "stereo", "projector": "projector"}
        found = {}
        for sensor in getattr(world, "sensors", ()):
            slot = slots.get(sensor.type)
            if slot is None:
                raise SensorError(f"from_world: sensor {sensor.name!r} has unsupported type {sensor.type!r}")
            if slot in found:
                raise SensorError(f"from_world: two sensors of type {sensor.type!r}: {found[slot].name!r}, "
                                  f"{sensor.name!r}")
            found[slot] = sensor
        defaults = cls()
        out = {}
        for slot in SENSOR_NAMES:
            base = getattr(defaults, slot)
            s = found.get(slot)
            if s is None:
                out[slot] = dataclasses.replace(base, rate_hz=rates.get(slot, base.rate_hz))
                continue
            rate = s.rate_hz if use_world_rates else base.rate_hz
            kw = dict(world_T_link=np.asarray(s.world_T_sensor, dtype=float), width=int(s.width),
                      height=int(s.height), hfov_rad=float(s.hfov_rad), near_m=float(s.near_m),
                      far_m=float(s.far_m), rate_hz=float(rates.get(slot, rate)),
                      image_noise_mean=float(s.noise.image_mean), image_noise_stddev=float(s.noise.image_stddev),
                      frame_id=s.frame_id, optical_frame_id=s.optical_frame_id)
            if slot == "kinect":
                n = s.noise
                kw.update(range_min_m=float(s.cloud_min_m), range_max_m=float(s.cloud_max_m),
                          noise=KinectNoiseConfig(enabled=bool(n.depth_stddev_m > 0 or n.depth_quantization),
                                                  depth_sigma_m=float(n.depth_stddev_m),
                                                  quantise=bool(n.depth_quantization),
                                                  baseline_m=float(n.disparity_baseline_m),
                                                  disparity_step_px=float(n.disparity_subpixel_px),
                                                  seed=base.noise.seed))
            if slot == "stereo":
                kw.update(baseline_m=float(s.baseline_m), right_optical_frame_id=s.right_optical_frame_id)
            out[slot] = dataclasses.replace(base, **kw)
        proj = found.get("projector")
        if proj is None:
            out["projector"] = defaults.projector
        else:
            out["projector"] = dataclasses.replace(
                defaults.projector, world_T_link=np.asarray(proj.world_T_sensor, dtype=float),
                fov_rad=float(proj.hfov_rad), near_m=float(proj.near_m), far_m=float(proj.far_m),
                enabled=bool(proj.always_on), pattern=proj.texture or defaults.projector.pattern)
        return cls(**out).with_overrides(overrides)

    @classmethod
    def from_dict(cls, values: Optional[dict]) -> "SensorRigConfig":
        """The defaults with ``values`` applied (see ``with_overrides``)."""
        return cls().with_overrides(values)

    def with_overrides(self, values: Optional[dict]) -> "SensorRigConfig":
        """A copy with nested dict values (e.g. ROS parameters) applied; unknown keys raise SensorError.

        A pose may be given as ``world_T_link`` (4x4 nested list) or as ``xyz_m`` plus ``rpy_rad``.
        Example: ``{"kinect": {"rate_hz": 1.0, "noise": {"enabled": True}}, "projector": {"enabled": True}}``.
        """
        values = {} if values is None else values
        _check_keys(values, _RIG_FIELDS, "sensors")
        return SensorRigConfig(**{key: _override(getattr(self, key), values.get(key, {}), key)
                                  for key in _RIG_FIELDS})


_RIG_FIELDS = {"camera": CameraConfig, "kinect": KinectConfig, "stereo": StereoConfig, "projector": ProjectorConfig}


def _check_keys(values, known, where: str):
    if not isinstance(values, dict):
        raise SensorError(f"{where}: need a mapping, got {type(values).__name__}")
    unknown = sorted(set(values) - set(known))
    if unknown:
        raise SensorError(f"{where}: unknown keys {unknown}; known: {sorted(known)}")


def _override(config, values: dict, where: str):
    """dataclasses.replace(config, **values) with nested dataclasses, poses as xyz_m + rpy_rad, and validation."""
    names = {f.name for f in dataclasses.fields(config)}
    if not isinstance(values, dict):
        raise SensorError(f"{where}: need a mapping, got {type(values).__name__}")
    values = dict(values)
    if "xyz_m" in values or "rpy_rad" in values:
        if "world_T_link" not in names or "world_T_link" in values:
            raise SensorError(f"{where}: give either world_T_link or xyz_m + rpy_rad")
        values["world_T_link"] = pose_matrix(values.pop("xyz_m", (0, 0, 0)), values.pop("rpy_rad", (0, 0, 0)))
    _check_keys(values, names, where)
    for key, value in values.items():
        current = getattr(config, key)
        if dataclasses.is_dataclass(current) and isinstance(value, dict):
            values[key] = _override(current, value, f"{where}.{key}")
        elif isinstance(current, tuple) and isinstance(value, list):
            values[key] = tuple(value)
    try:
        return dataclasses.replace(config, **values)
    except TypeError as exc:
        raise SensorError(f"{where}: {exc}") from exc
