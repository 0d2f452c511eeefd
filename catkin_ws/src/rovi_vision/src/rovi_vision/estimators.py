"""The project's pose estimators behind one result type, for the node, the pipeline and the experiments.

* ``DepthEstimator`` ("ransac"): rovi_vision's depth pipeline (RANSAC on descriptors, the yaw search, ICP) on a
  world-frame cloud, with one parameter set per attempt (attempt k uses set ``min(k, n - 1)``) and an optional
  RANSAC seed per call.
* ``LinemodEstimator`` ("linemod"): rovi_vision.rgb's LineMod detector on a BGR image of the top camera. Its
  templates are built one way only, by ``linemod_model`` (render or reuse the cache, then train).

Both return an ``EstimatorResult`` whose ``status`` is an ``EstimateStatus``: the depth core's status codes
(``_core.Status``: found 0, failures negative) plus ``not_found`` for a detector without a match. Callers branch on
the status, never on ``reason`` (text for people). No ROS here.
"""
from __future__ import annotations

import dataclasses
import enum
import math
import os
import time
from typing import Dict, Optional, Sequence, Tuple

import numpy as np

from ros_utils.params import ConfigError, load_config
from rovi_vision import _core
from rovi_vision.depth import params as depth_params
from rovi_vision.depth.estimator import PoseEstimator
from rovi_vision.exceptions import UnknownModelError

# The depth core's codes (one source: the C++ enum) and the detector's "no match" (below every core code).
EstimateStatus = enum.IntEnum("EstimateStatus", {**{name: int(value) for name, value in
                                                    _core.Status.__members__.items()}, "not_found": -100},
                              module=__name__)
EstimateStatus.__doc__ = "Outcome of a pose estimate: found (0) or why not (negative), by name as in the C++ core."

METHODS = ("ransac", "linemod")
_NAN_POSE = np.full((4, 4), np.nan)


@dataclasses.dataclass(frozen=True)
class EstimatorResult:
    """One estimate of ``model_name`` in the world frame. world_T_obj is NaN unless found."""

    method: str
    model_name: str
    status: EstimateStatus
    reason: str                 # for people; empty when found
    world_T_obj: np.ndarray
    score: float                # depth: fitness (share of explained model points); linemod: the match score
    runtime_s: float            # wall time of the estimate itself (no capture, no template building)
    cpu_s: float                # process CPU time of the same
    rmse_m: float = math.nan    # depth: inlier RMSE
    noise_sigma_m: float = math.nan  # depth: the support plane's noise estimate
    cloud_points: int = 0       # depth: rows of the world-frame cloud it was given
    raw: object = None          # the method's own estimate (rovi_vision.PoseEstimate, rgb.PoseEstimate)

    @property
    def found(self) -> bool:
        return self.status == EstimateStatus.found


class DepthEstimator:
    """The depth pipeline with one parameter set per attempt; a PoseEstimator is prepared once per set and seed."""

    method = "ransac"

    def __init__(self, params=None, model_source=None):
        sets = [params] if params is None or isinstance(params, depth_params.DepthPoseParams) else list(params)
        self.params = [p if p is not None else depth_params.DepthPoseParams() for p in sets] or \
            [depth_params.DepthPoseParams()]
        for p in self.params:
            p.validate()
        self._model_source = model_source
        self._estimators: Dict[Tuple[int, Optional[int]], PoseEstimator] = {}

    @classmethod
    def from_overrides(cls, overrides: Optional[dict] = None, retry_overrides: Sequence[dict] = (),
                       where: str = "vision", model_source=None) -> "DepthEstimator":
        """Parameter sets from mappings: ``overrides`` for attempt 0, ``retry_overrides[k - 1]`` for attempt k."""
        sets = [depth_params.from_dict(depth_params.DepthPoseParams, dict(o or {}), f"{where}[{i}]")
                for i, o in enumerate([overrides, *retry_overrides])]
        return cls(sets, model_source)

    def estimator(self, attempt: int = 0, seed: Optional[int] = None,
                  viewpoint_world_m: Optional[Sequence[float]] = None) -> PoseEstimator:
        """The PoseEstimator of an attempt (its parameter set, RANSAC seed ``seed`` unless None, the sensor at
        ``viewpoint_world_m`` unless None: features.viewpoint_xyz_m, to the mm; each new one prepares its models)."""
        viewpoint = None
        if viewpoint_world_m is not None:
            viewpoint = tuple(round(float(v), 3) for v in viewpoint_world_m)
            if len(viewpoint) != 3 or not all(math.isfinite(v) for v in viewpoint):
                raise ValueError(f"DepthEstimator: viewpoint_world_m must be 3 finite numbers [m], got "
                                 f"{viewpoint_world_m!r}")
        key = (min(max(attempt, 0), len(self.params) - 1), seed, viewpoint)
        if key not in self._estimators:
            params = self.params[key[0]]
            if seed is not None:
                params = depth_params.replace(params, ransac=depth_params.replace(params.ransac, seed=seed))
            if viewpoint is not None:
                params = depth_params.replace(params, features=depth_params.replace(params.features,
                                                                                    viewpoint_xyz_m=viewpoint))
            self._estimators[key] = PoseEstimator(params, self._model_source)
        return self._estimators[key]

    def prepare(self, model_name: str, attempt: int = 0, seed: Optional[int] = None,
                viewpoint_world_m: Optional[Sequence[float]] = None) -> None:
        """Build the model's descriptors now (UnknownModelError for a bad name)."""
        self.estimator(attempt, seed, viewpoint_world_m).prepare(model_name)

    def model_cloud(self, model_name: str) -> np.ndarray:
        """The model's full point cloud (object frame), as the estimator loads it."""
        return np.asarray(self.estimator().model_source.model_cloud(model_name), float)

    def estimate(self, cloud_xyz_world, model_name: str, attempt: int = 0, seed: Optional[int] = None,
                 viewpoint_world_m: Optional[Sequence[float]] = None) -> EstimatorResult:
        """Estimate ``model_name`` in an (N,3) world-frame cloud (NaN rows allowed) seen from the sensor at
        ``viewpoint_world_m`` (None: the parameter set's features.viewpoint_xyz_m, the workcell's Kinect)."""
        estimator = self.estimator(attempt, seed, viewpoint_world_m)
        wall0, cpu0 = time.perf_counter(), time.process_time()
        est = estimator.estimate(cloud_xyz_world, model_name)
        wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
        return EstimatorResult(self.method, model_name, EstimateStatus[est.status], est.reason,
                               np.asarray(est.world_T_obj, float), float(est.fitness), wall, cpu,
                               rmse_m=float(est.inlier_rmse_m), noise_sigma_m=float(est.noise_sigma_m),
                               cloud_points=int(len(cloud_xyz_world)), raw=est)


@dataclasses.dataclass
class LinemodParams:
    """How LineMod templates are built and matched. ``templates``: "online" (the object moved over ``grid`` in
    the workcell and captured by the camera; masks by background subtraction) or "offline" (the object alone
    rendered from view-sphere cameras, ``views``, warped into the camera). ``full_circle``: online yaws over
    0:pi/8:15pi/8 (the milk's print is not 180-degree symmetric) instead of the original 0:pi/16:15pi/16.
    ``template_folder`` may contain ``{model}``; the cache is reused when its parameter hash matches."""

    template_folder: str = "~/.cache/rovi_vision/templates/{model}_online"
    templates: str = "online"
    t_pyramid: Tuple[int, ...] = (4, 2)
    full_circle: bool = True
    grid: dict = dataclasses.field(default_factory=dict)       # rovi_vision.rgb.GridParams overrides
    views: dict = dataclasses.field(default_factory=dict)      # rovi_vision.rgb.ViewSphereParams overrides
    detector: dict = dataclasses.field(default_factory=dict)   # rovi_vision.rgb.DetectorParams overrides

    def validate(self):
        if self.templates not in ("online", "offline"):
            raise ValueError(f"templates must be 'online' or 'offline', got {self.templates!r}")
        if not self.t_pyramid:
            raise ValueError("t_pyramid must list at least one level")


def _rgb():
    try:
        from rovi_vision import rgb
    except ImportError as error:
        raise RuntimeError(f"linemod needs rovi_vision.rgb, which cannot be imported: {error}") from error
    return rgb


def linemod_templates(model_name: str, params: Optional[LinemodParams] = None, camera=None):
    """The LineMod templates (rgb.TemplateSet) of ``model_name`` for ``camera`` (default: the top camera):
    rendered, or read from ``params.template_folder`` when its cache key matches. The one way they are built."""
    rgb = _rgb()
    params = params or LinemodParams()
    params.validate()
    try:
        obj = rgb.object_model(model_name)
    except Exception as error:  # rgb raises its own error for objects it has no model of
        raise UnknownModelError(model_name, ["milk"]) from error
    camera = camera if camera is not None else rgb.top_camera()
    folder = os.path.expanduser(params.template_folder.format(model=model_name))
    if params.templates == "online":
        grid_type = rgb.GridParams.full_circle if params.full_circle else rgb.GridParams
        grid = grid_type(**params.grid)
        key = rgb.cache_key("online", grid, camera, obj)

        def generate():
            with rgb.PybulletWorkcellCamera(camera, obj) as scene:
                return rgb.generate_online(scene, obj, grid)
    else:
        views = rgb.ViewSphereParams(**params.views)
        key = rgb.cache_key("offline", views, camera, obj)

        def generate():
            with rgb.PybulletObjectRenderer(obj) as renderer:
                return rgb.generate_offline(renderer, camera, obj, views)
    return rgb.cached_templates(folder, key, generate)


def linemod_model(model_name: str, params: Optional[LinemodParams] = None, camera=None):
    """The trained LineMod model (rgb.LinemodModel) of ``model_name``: linemod_templates, then training."""
    params = params or LinemodParams()
    templates = linemod_templates(model_name, params, camera)
    return _rgb().LinemodTrainer(_rgb().TrainerParams(t_pyramid=tuple(params.t_pyramid))).train(templates)


class LinemodEstimator:
    """LineMod on BGR images of the top camera; one trained model and detector per object."""

    method = "linemod"

    def __init__(self, params: Optional[LinemodParams] = None, camera=None):
        self.params = params or LinemodParams()
        self.params.validate()
        self.camera = camera
        self._models = {}
        self._detectors = {}

    @classmethod
    def from_overrides(cls, overrides: Optional[dict] = None, where: str = "linemod") -> "LinemodEstimator":
        return cls(load_config(LinemodParams, dict(overrides or {}), where))

    def detector(self, model_name: str, background_bgr: Optional[np.ndarray] = None):
        """The detector of ``model_name``; ``background_bgr`` (the empty scene as this camera sees it) replaces
        the templates' own background for the foreground step."""
        rgb = _rgb()
        if model_name not in self._models:
            self._models[model_name] = linemod_model(model_name, self.params, self.camera)
        if model_name not in self._detectors or background_bgr is not None:
            detector_params = load_config(rgb.DetectorParams, dict(self.params.detector), "linemod.detector")
            self._detectors[model_name] = rgb.LinemodDetector(self._models[model_name], detector_params,
                                                              background_bgr=background_bgr)
        return self._detectors[model_name]

    def estimate(self, image_bgr: np.ndarray, model_name: str, attempt: int = 0,
                 seed: Optional[int] = None) -> EstimatorResult:
        """Estimate ``model_name`` in a (H,W,3) uint8 BGR image (attempt and seed: unused, LineMod is deterministic)."""
        detector = self.detector(model_name)
        wall0, cpu0 = time.perf_counter(), time.process_time()
        est = detector.estimate_pose(image_bgr)
        wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
        status = EstimateStatus.found if est.found else EstimateStatus.not_found
        pose = np.asarray(est.world_T_obj, float) if est.found else _NAN_POSE.copy()
        return EstimatorResult(self.method, model_name, status, est.reason, pose, float(est.score), wall, cpu,
                               raw=est)


def make_estimator(method: str, params=None):
    """A DepthEstimator ("ransac"; params: DepthPoseParams or one per attempt) or LinemodEstimator ("linemod";
    params: LinemodParams)."""
    if method == "ransac":
        return DepthEstimator(params)
    if method == "linemod":
        return LinemodEstimator(params)
    raise ConfigError(f"unknown estimator {method!r}; methods are {list(METHODS)}")
