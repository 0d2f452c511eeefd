"""Object pose estimation behind one small interface: RANSAC + ICP on the Kinect cloud (default), LineMod on the
top camera (option), or the ground truth (diagnosis only: results are labelled ``ground_truth``)."""
from __future__ import annotations

import abc
import dataclasses
import math
import time
from typing import Optional

import numpy as np

from ros_utils import transforms as tf

from .workcell import Workcell


@dataclasses.dataclass
class Estimate:
    """A pose estimate of the object in the world frame (NaN pose when not found)."""
    method: str
    model_name: str
    found: bool
    world_T_obj: np.ndarray
    fitness: float
    reason: str
    runtime_s: float                   # wall time of the estimate itself (not the capture)
    cloud_points: int = 0

    @property
    def x_m(self) -> float:
        return float(self.world_T_obj[0, 3])

    @property
    def y_m(self) -> float:
        return float(self.world_T_obj[1, 3])

    @property
    def yaw_rad(self) -> float:
        return tf.yaw_of(self.world_T_obj) if self.found else math.nan


class Estimator(abc.ABC):
    method = ""

    @abc.abstractmethod
    def estimate(self, workcell: Workcell, model_name: str, seed: int, attempt: int = 0) -> Estimate:
        """Capture what the method needs from the workcell and estimate the pose of ``model_name``
        (``attempt``: the retry index, a method may vary its parameters with it)."""


class RansacEstimator(Estimator):
    """rovi_vision's depth pipeline (RANSAC on descriptors, then ICP) on a fresh world-frame Kinect cloud.

    Attempt k (0-based, the pipeline's retry index) uses parameter set ``min(k, n - 1)`` of
    ``[vision_overrides, *retry_overrides]`` and RANSAC seed ``seed``.
    """
    method = "ransac"

    def __init__(self, vision_overrides: Optional[dict] = None, retry_overrides=()):
        import rovi_vision
        from ros_utils.params import load_config

        self._params = [load_config(rovi_vision.DepthPoseParams, dict(o or {}), f"vision[{i}]")
                        for i, o in enumerate([vision_overrides, *retry_overrides])]
        self._estimators = {}
        self._rovi_vision = rovi_vision
        self.last_cloud = None

    def _estimator(self, attempt: int, seed: int):
        key = (min(attempt, len(self._params) - 1), seed)
        if key not in self._estimators:       # prepared once per parameter set and seed
            params = self._params[key[0]]
            params = dataclasses.replace(params, ransac=dataclasses.replace(params.ransac, seed=seed))
            self._estimators[key] = self._rovi_vision.PoseEstimator(params)
        return self._estimators[key]

    def estimate(self, workcell: Workcell, model_name: str, seed: int, attempt: int = 0) -> Estimate:
        cloud = workcell.kinect_cloud_world()
        self.last_cloud = cloud
        return self.estimate_cloud(cloud, model_name, seed, attempt)

    def estimate_cloud(self, cloud_world: np.ndarray, model_name: str, seed: int, attempt: int = 0) -> Estimate:
        t0 = time.perf_counter()
        result = self._estimator(attempt, seed).estimate(cloud_world, model_name)
        return Estimate(self.method, model_name, bool(result.found), np.asarray(result.world_T_obj, dtype=float),
                        float(result.fitness), result.reason or result.status, time.perf_counter() - t0,
                        int(len(cloud_world)))


class GroundTruthEstimator(Estimator):
    """DIAGNOSIS ONLY: reads the simulator's true pose. Results made with it are labelled ``ground_truth``."""
    method = "ground_truth"

    def estimate(self, workcell: Workcell, model_name: str, seed: int, attempt: int = 0) -> Estimate:
        t0 = time.perf_counter()
        T = workcell.ground_truth(f"{model_name}1")
        if T is None:
            return Estimate(self.method, model_name, False, np.full((4, 4), np.nan), 0.0, "not in the scene",
                            time.perf_counter() - t0)
        return Estimate(self.method, model_name, True, T, 1.0, "", time.perf_counter() - t0)


class LinemodEstimator(Estimator):
    """rovi_vision.rgb's LineMod on the top camera image, with templates generated offline and cached."""
    method = "linemod"

    def __init__(self, cache_dir=None):
        from pathlib import Path
        self._cache_dir = Path(cache_dir) if cache_dir else Path.home() / ".cache" / "rovi" / "linemod"
        self._detectors = {}

    def _detector(self, model_name: str):
        if model_name not in self._detectors:
            from rovi_vision import rgb
            obj = rgb.object_model(model_name)
            camera = rgb.top_camera()
            params = rgb.ViewSphereParams()
            key = {"object": model_name, "camera": "top", "view_sphere": dataclasses.asdict(params)}
            templates = rgb.cached_templates(self._cache_dir / model_name, key, lambda: rgb.generate_offline(
                rgb.PybulletObjectRenderer(obj), camera, obj, params))
            model = rgb.LinemodTrainer(rgb.TrainerParams()).train(templates)
            self._detectors[model_name] = rgb.LinemodDetector(model, rgb.DetectorParams(), obj=obj)
        return self._detectors[model_name]

    def estimate(self, workcell: Workcell, model_name: str, seed: int, attempt: int = 0) -> Estimate:
        import cv2
        detector = self._detector(model_name)
        image_bgr = cv2.cvtColor(workcell.camera_image(), cv2.COLOR_RGB2BGR)
        t0 = time.perf_counter()
        result = detector.estimate_pose(image_bgr)
        T = np.asarray(result.world_T_obj, dtype=float) if result.found else np.full((4, 4), np.nan)
        return Estimate(self.method, model_name, bool(result.found), T, float(result.score), result.reason,
                        time.perf_counter() - t0)


def make_estimator(method: str, vision_overrides: Optional[dict] = None, retry_overrides=()) -> Estimator:
    if method == "ransac":
        return RansacEstimator(vision_overrides, retry_overrides)
    if method == "linemod":
        return LinemodEstimator()
    if method == "ground_truth":
        return GroundTruthEstimator()
    raise ValueError(f"unknown estimator {method!r}; use ransac, linemod or ground_truth")
