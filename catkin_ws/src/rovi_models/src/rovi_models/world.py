"""Loading the workcell world file (the SDF 1.6 subset that rovi_models.generate writes).

What is read:
- ``<world name>``, ``<gravity>``, ``<physics><max_step_size>``, ``<physics><real_time_factor>``;
- ``<include>`` with ``<name>``, ``<uri>model://<model></uri>``, ``<pose>`` and ``<static>``: a placed
  model, or the robot when the uri is ``model://ur5``;
- ``<model name="ground_plane">`` (a plane at z = 0);
- sensor ``<model>``s: a ``<link>`` holding a ``<sensor type="camera|depth|multicamera">`` (with
  ``<camera>`` elements and an optional ``<plugin>`` of depth parameters) or a ``<projector>``.
Poses are SDF ``x y z roll pitch yaw`` (rpy fixed axes, R = Rz Ry Rx). Anything else is an error
naming the file and the element, so a typo never goes unnoticed.
"""
from __future__ import annotations

import copy
import functools
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Optional, Tuple

import numpy as np
from ros_utils.transforms import make_transform

from .exceptions import WorldFormatError
from .paths import MODEL_NAMES, default_models_dir
from .specs import LINK_T_OPTICAL_RPY

ROBOT_MODELS = ("ur5",)
LINK_T_OPTICAL = make_transform((0.0, 0.0, 0.0), rpy=LINK_T_OPTICAL_RPY)


@dataclass(frozen=True)
class SensorNoise:
    """Sensor noise; everything off by default. Image noise is on intensities in [0, 1]. Depth noise:
    Gaussian of depth_stddev_m, then (if depth_quantization) Kinect-like disparity quantisation."""
    image_mean: float = 0.0
    image_stddev: float = 0.0
    depth_stddev_m: float = 0.0
    depth_quantization: bool = False
    disparity_baseline_m: float = 0.075
    disparity_subpixel_px: float = 0.125

    @property
    def enabled(self) -> bool:
        return self.image_stddev > 0.0 or self.depth_stddev_m > 0.0 or self.depth_quantization

    def depth_step_m(self, depth_m, focal_length_px: float):
        """Depth resolution [m] of the quantisation at depth_m: z² * subpixel / (f * baseline)."""
        return np.square(depth_m) * self.disparity_subpixel_px / (focal_length_px * self.disparity_baseline_m)


@dataclass(frozen=True, eq=False)
class Sensor:
    """A sensor placed in the world. world_T_sensor is the pose of its link frame (x forward = the
    viewing direction, y left, z up); world_T_optical() gives the REP 103 optical frame."""
    name: str
    type: str                       # camera | depth | multicamera | projector
    world_T_sensor: np.ndarray
    width: int
    height: int
    hfov_rad: float
    near_m: float
    far_m: float
    rate_hz: float
    noise: SensorNoise = field(default_factory=SensorNoise)
    frame_id: str = ""
    optical_frame_id: str = ""
    baseline_m: float = 0.0         # multicamera: the right camera sits at (0, -baseline, 0) in the link frame
    right_optical_frame_id: str = ""
    cloud_min_m: float = 0.0        # depth: point-cloud cutoffs
    cloud_max_m: float = 0.0
    texture: str = ""               # projector: pattern image (absolute path)
    always_on: bool = True

    @property
    def focal_length_px(self) -> float:
        """f = (width / 2) / tan(hfov / 2) [px], square pixels."""
        return 0.5 * self.width / math.tan(0.5 * self.hfov_rad)

    def world_T_optical(self, camera: str = "left") -> np.ndarray:
        """Pose of the optical frame (z forward, x right, y down); camera 'right' for a stereo pair."""
        if camera not in ("left", "right"):
            raise ValueError(f"sensor {self.name}: camera must be 'left' or 'right', got {camera!r}")
        world_T_link = self.world_T_sensor
        if camera == "right":
            if self.type != "multicamera":
                raise ValueError(f"sensor {self.name} ({self.type}) has no right camera")
            world_T_link = world_T_link @ make_transform((0.0, -self.baseline_m, 0.0))
        return world_T_link @ LINK_T_OPTICAL


@dataclass(frozen=True, eq=False)
class Model:
    """A model placed in the world: name (instance, e.g. 'mug1'), type (the model in models/, e.g. 'mug')."""
    name: str
    type: str
    world_T_model: np.ndarray
    static: bool = True


@dataclass(frozen=True, eq=False)
class Robot:
    name: str
    world_T_base: np.ndarray        # pose of link0 in world
    description: str = "ur5_description"


@dataclass(frozen=True, eq=False)
class World:
    name: str
    models: Tuple[Model, ...]
    sensors: Tuple[Sensor, ...]
    robot: Optional[Robot]
    gravity_mps2: np.ndarray
    time_step_s: float
    real_time_factor: float
    ground_plane: bool
    path: str = ""

    def model(self, name: str) -> Model:
        for m in self.models:
            if m.name == name:
                return m
        raise ValueError(f"world {self.name}: no model {name!r}; models: {[m.name for m in self.models]}")

    def sensor(self, name: str) -> Sensor:
        for s in self.sensors:
            if s.name == name:
                return s
        raise ValueError(f"world {self.name}: no sensor {name!r}; sensors: {[s.name for s in self.sensors]}")


# --- parsing -------------------------------------------------------------------------------------------------
class _Reader:
    def __init__(self, path: Path):
        self.path = path

    def error(self, where: str, message: str) -> WorldFormatError:
        return WorldFormatError(f"{self.path}: {where}: {message}")

    def text(self, element: ET.Element, tag: str, where: str, default: Optional[str] = None) -> str:
        child = element.find(tag)
        if child is None or child.text is None or not child.text.strip():
            if default is not None:
                return default
            raise self.error(where, f"missing <{tag}>")
        return child.text.strip()

    def floats(self, element, tag, where, count, default=None) -> np.ndarray:
        raw = self.text(element, tag, where, default)
        try:
            values = np.array([float(v) for v in raw.split()])
        except ValueError:
            raise self.error(where, f"<{tag}> is not numbers: {raw!r}") from None
        if values.shape != (count,) or not np.all(np.isfinite(values)):
            raise self.error(where, f"<{tag}> needs {count} finite numbers, got {raw!r}")
        return values

    def number(self, element, tag, where, default=None, positive=False) -> float:
        value = float(self.floats(element, tag, where, 1, default)[0])
        if positive and value <= 0.0:
            raise self.error(where, f"<{tag}> must be positive, got {value}")
        return value

    def boolean(self, element, tag, where, default=None) -> bool:
        raw = self.text(element, tag, where, default).lower()
        if raw in ("true", "1"):
            return True
        if raw in ("false", "0"):
            return False
        raise self.error(where, f"<{tag}> is not a boolean: {raw!r}")

    def pose(self, element, where) -> np.ndarray:
        xyzrpy = self.floats(element, "pose", where, 6, "0 0 0 0 0 0")
        return make_transform(xyzrpy[:3], rpy=xyzrpy[3:])


def _camera(reader: _Reader, camera: ET.Element, where: str):
    image = camera.find("image")
    if image is None:
        raise reader.error(where, "<camera> lacks <image>")
    width = int(reader.number(image, "width", where, positive=True))
    height = int(reader.number(image, "height", where, positive=True))
    hfov = reader.number(camera, "horizontal_fov", where, positive=True)
    if hfov >= math.pi:
        raise reader.error(where, f"<horizontal_fov> {hfov} rad must be below pi")
    clip = camera.find("clip")
    if clip is None:
        raise reader.error(where, "<camera> lacks <clip>")
    near, far = reader.number(clip, "near", where, positive=True), reader.number(clip, "far", where, positive=True)
    if far <= near:
        raise reader.error(where, f"clip far {far} must exceed near {near}")
    noise = camera.find("noise")
    mean = stddev = 0.0
    if noise is not None:
        mean, stddev = reader.number(noise, "mean", where, "0"), reader.number(noise, "stddev", where, "0")
        if stddev < 0.0:
            raise reader.error(where, f"noise stddev {stddev} is negative")
    return dict(width=width, height=height, hfov_rad=hfov, near_m=near, far_m=far), (mean, stddev)


def _sensor_model(reader: _Reader, model: ET.Element, name: str, models_dir: Path) -> Sensor:
    where = f"model {name!r}"
    world_T_model = reader.pose(model, where)
    link = model.find("link")
    if link is None:
        raise reader.error(where, "a sensor model needs a <link>")
    world_T_link = world_T_model @ reader.pose(link, where + " link")
    frame_id = link.get("name") or f"{name}_link"
    optical = f"{name}_optical_frame"
    projector = link.find("projector")
    if projector is not None:
        where += " projector"
        fov = reader.number(projector, "fov", where, positive=True)
        near = reader.number(projector, "near_clip", where, positive=True)
        far = reader.number(projector, "far_clip", where, positive=True)
        uri = reader.text(projector, "texture", where)
        texture = str(models_dir / uri[len("model://"):]) if uri.startswith("model://") else uri
        plugin = projector.find("plugin")
        always_on = reader.boolean(plugin, "always_on", where, "false") if plugin is not None else False
        rate = reader.number(plugin, "update_rate", where, "60", positive=True) if plugin is not None else 60.0
        try:
            from PIL import Image
            with Image.open(texture) as image:
                width, height = image.size
        except OSError as error:
            raise reader.error(where, f"cannot read the projector texture {texture}: {error}") from None
        return Sensor(name, "projector", world_T_link @ reader.pose(projector, where), width, height, fov, near, far,
                      rate, SensorNoise(), frame_id, optical, texture=texture, always_on=always_on)
    sensor = link.find("sensor")
    if sensor is None:
        raise reader.error(where, "the link holds neither a <sensor> nor a <projector>")
    kind = sensor.get("type", "")
    where += f" sensor type {kind!r}"
    if kind not in ("camera", "depth", "multicamera"):
        raise reader.error(where, "sensor type must be camera, depth or multicamera")
    rate = reader.number(sensor, "update_rate", where, positive=True)
    cameras = sensor.findall("camera")
    if not cameras or (kind == "multicamera") != (len(cameras) == 2):
        raise reader.error(where, f"has {len(cameras)} <camera> elements (multicamera needs 2, others 1)")
    params, (mean, stddev) = _camera(reader, cameras[0], where)
    world_T_sensor = world_T_link @ reader.pose(sensor, where) @ reader.pose(cameras[0], where)
    extra: Dict = {}
    if kind == "multicamera":
        params_right, _ = _camera(reader, cameras[1], where + " right")
        if params_right != params:
            raise reader.error(where, "the two cameras of a stereo pair must have the same intrinsics")
        left_T_right = np.linalg.inv(reader.pose(cameras[0], where)) @ reader.pose(cameras[1], where)
        offset = left_T_right[:3, 3]
        if not np.allclose(left_T_right[:3, :3], np.eye(3)) or abs(offset[0]) > 1e-9 or abs(offset[2]) > 1e-9 \
                or offset[1] >= 0.0:
            raise reader.error(where, f"the right camera must sit at (0, -b, 0) in the left frame, got {offset}")
        optical = "stereo_left_optical_frame"
        extra.update(baseline_m=float(-offset[1]), right_optical_frame_id="stereo_right_optical_frame")
    noise = SensorNoise(image_mean=mean, image_stddev=stddev)
    plugin = sensor.find("plugin")
    if kind == "depth":
        if plugin is None:
            raise reader.error(where, "a depth sensor needs a <plugin> with its cloud cutoffs")
        cloud_min = reader.number(plugin, "point_cloud_cutoff", where)
        cloud_max = reader.number(plugin, "point_cloud_cutoff_max", where)
        if not 0.0 <= cloud_min < cloud_max:
            raise reader.error(where, f"point cloud cutoffs {cloud_min}..{cloud_max} are not an interval")
        depth_stddev = reader.number(plugin, "depth_noise_stddev", where, "0")
        if depth_stddev < 0.0:
            raise reader.error(where, f"depth_noise_stddev {depth_stddev} is negative")
        noise = SensorNoise(mean, stddev, depth_stddev,
                            reader.boolean(plugin, "depth_quantization", where, "false"),
                            reader.number(plugin, "disparity_baseline", where, "0.075", positive=True),
                            reader.number(plugin, "disparity_subpixel", where, "0.125", positive=True))
        extra.update(cloud_min_m=cloud_min, cloud_max_m=cloud_max)
    return Sensor(name, kind, world_T_sensor, rate_hz=rate, noise=noise, frame_id=frame_id,
                  optical_frame_id=optical, **params, **extra)


def load_world(path=None) -> World:
    """Parse a world file (default: models/worlds/workcell.world) into a World.

    A file is parsed once per process while it is unchanged (keyed by path, size and mtime), and every caller gets
    its own copy, so a campaign does not re-read the world on every trial and no caller sees another's edits.
    """
    path = Path(path) if path is not None else default_models_dir() / "worlds" / "workcell.world"
    try:
        stat = path.stat()
    except OSError as error:
        raise WorldFormatError(f"cannot read world file {path}: {error}") from None
    return copy.deepcopy(_parse_world(str(path.resolve()), stat.st_size, stat.st_mtime_ns))


@functools.lru_cache(maxsize=8)
def _parse_world(path: str, size: int, mtime_ns: int) -> World:  # pylint: disable=unused-argument
    models_dir = default_models_dir()
    path = Path(path)
    reader = _Reader(path)
    try:
        root = ET.parse(path).getroot()
    except OSError as error:
        raise WorldFormatError(f"cannot read world file {path}: {error}") from None
    except ET.ParseError as error:
        raise WorldFormatError(f"{path}: not well-formed XML: {error}") from None
    if root.tag != "sdf":
        raise reader.error("root", f"expected <sdf>, got <{root.tag}>")
    world = root.find("world")
    if world is None:
        raise reader.error("sdf", "no <world>")
    world_name = world.get("name", "default")
    gravity = reader.floats(world, "gravity", "world", 3, "0 0 -9.8")
    physics = world.find("physics")
    time_step = real_time_factor = None
    if physics is not None:
        time_step = reader.number(physics, "max_step_size", "physics", "0.001", positive=True)
        real_time_factor = reader.number(physics, "real_time_factor", "physics", "1")
    models, sensors, robot, ground = [], [], None, False
    names = set()
    for element in world:
        if element.tag in ("gravity", "physics", "scene", "light"):
            continue
        if element.tag == "include":
            where = f"include #{len(models) + 1}"
            uri = reader.text(element, "uri", where)
            if not uri.startswith("model://"):
                raise reader.error(where, f"uri {uri!r} is not model://<name>")
            kind = uri[len("model://"):]
            name = reader.text(element, "name", where, kind)
            where = f"include {name!r}"
            pose = reader.pose(element, where)
            if kind in ROBOT_MODELS:
                robot = Robot(name, pose)
            elif kind in MODEL_NAMES:
                models.append(Model(name, kind, pose, reader.boolean(element, "static", where, "false")))
            else:
                raise reader.error(where, f"unknown model {kind!r}; known: {', '.join(MODEL_NAMES + ROBOT_MODELS)}")
        elif element.tag == "model":
            name = element.get("name", "")
            if name == "ground_plane":
                ground = True
                continue
            if name not in MODEL_NAMES:
                raise reader.error(f"model {name!r}", f"unknown model; known: {', '.join(MODEL_NAMES)}")
            sensors.append(_sensor_model(reader, element, name, models_dir))
        else:
            raise reader.error("world", f"unsupported element <{element.tag}>")
        if name in names:
            raise reader.error(f"{element.tag} {name!r}", "duplicate name")
        names.add(name)
    return World(world_name, tuple(models), tuple(sensors), robot, gravity,
                 time_step if time_step is not None else 0.001,
                 real_time_factor if real_time_factor is not None else 1.0, ground, str(path))
