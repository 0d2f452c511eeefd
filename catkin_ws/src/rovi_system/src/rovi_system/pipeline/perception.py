"""Object pose estimation for the pipeline: a thin adapter that captures from the Workcell and calls
rovi_vision.estimators (RANSAC + ICP on the Kinect cloud by default, LineMod on the top camera as an option),
or reads the ground truth (diagnosis only: results are labelled ``ground_truth``)."""
from __future__ import annotations

import abc
import dataclasses
import math
import time
from typing import Optional

import numpy as np

from ros_utils import transforms as tf
from ros_utils.wall_profile import charging

from .workcell import Workcell


def _status_enum():
    from rovi_vision.estimators import EstimateStatus

    return EstimateStatus


@dataclasses.dataclass
class Estimate:
    """A pose estimate of the object in the world frame (NaN pose when not found). ``status`` is
    rovi_vision.estimators.EstimateStatus (found, or why not); branch on it, not on ``reason``."""
    method: str
    model_name: str
    found: bool
    world_T_obj: np.ndarray
    fitness: float
    reason: str
    runtime_s: float                   # wall time of the estimate itself (not the capture)
    cloud_points: int = 0
    status: Optional[object] = None    # EstimateStatus; None: derived from found

    def __post_init__(self):
        if self.status is None:
            status = _status_enum()
            self.status = status.found if self.found else status.not_found

    @property
    def x_m(self) -> float:
        return float(self.world_T_obj[0, 3])

    @property
    def y_m(self) -> float:
        return float(self.world_T_obj[1, 3])

    @property
    def yaw_rad(self) -> float:
        return tf.yaw_of(self.world_T_obj) if self.found else math.nan


def from_estimator_result(result, cloud_points: int = 0) -> Estimate:
    return Estimate(result.method, result.model_name, result.found, result.world_T_obj, result.score,
                    result.reason or result.status.name, result.runtime_s, cloud_points, result.status)


class Estimator(abc.ABC):
    method = ""

    @abc.abstractmethod
    def estimate(self, workcell: Workcell, model_name: str, seed: int, attempt: int = 0) -> Estimate:
        """Capture what the method needs from the workcell and estimate the pose of ``model_name``
        (``attempt``: the retry index, a method may vary its parameters with it)."""

    def prepare(self, model_name: str) -> None:
        """Build what the method needs for ``model_name`` before the first capture (a campaign's set-up, so that
        no trial's time includes it); by default nothing."""

    def start_scene(self, scene) -> None:
        """A trial's scene starts (a ``scene.SceneSetup``); a method that needs its names keeps them. By default
        nothing: vision learns the scene from the sensors only."""


class CloudEstimator(Estimator):
    """An estimator of the Kinect's world-frame cloud: ``estimate`` captures it (kept as ``last_cloud``) and hands
    it to ``estimate_cloud``, which replays and tests call directly."""
    last_cloud = None

    @charging("vision")
    def estimate(self, workcell: Workcell, model_name: str, seed: int, attempt: int = 0) -> Estimate:
        cloud = workcell.kinect_cloud_world()
        self.last_cloud = cloud
        return self.estimate_cloud(cloud, model_name, seed, attempt)

    @abc.abstractmethod
    def estimate_cloud(self, cloud_world: np.ndarray, model_name: str, seed: int, attempt: int = 0) -> Estimate:
        """The pose of ``model_name`` in ``cloud_world`` ((N, 3) world frame [m])."""


class RansacEstimator(CloudEstimator):
    """rovi_vision's depth pipeline (RANSAC on descriptors, then ICP) on a fresh world-frame Kinect cloud.

    Attempt k (0-based, the pipeline's retry index) uses parameter set ``min(k, n - 1)`` of
    ``[vision_overrides, *retry_overrides]`` and RANSAC seed ``seed``.
    """
    method = "ransac"

    def __init__(self, vision_overrides: Optional[dict] = None, retry_overrides=()):
        from rovi_vision.estimators import DepthEstimator

        self.depth = DepthEstimator.from_overrides(vision_overrides, retry_overrides, "vision")

    def estimate_cloud(self, cloud_world: np.ndarray, model_name: str, seed: int, attempt: int = 0) -> Estimate:
        t0 = time.perf_counter()
        result = self.depth.estimate(cloud_world, model_name, attempt, seed)
        estimate = from_estimator_result(result, int(len(cloud_world)))
        estimate.runtime_s = time.perf_counter() - t0   # including the model's preparation on first use
        return estimate


class GroundTruthEstimator(Estimator):
    """DIAGNOSIS ONLY: reads the simulator's true pose. Results made with it are labelled ``ground_truth``."""
    method = "ground_truth"

    def __init__(self):
        self.instance_name = ""        # the scene's target (start_scene); else the model's first instance

    def start_scene(self, scene) -> None:
        self.instance_name = scene.object_name

    def estimate(self, workcell: Workcell, model_name: str, seed: int, attempt: int = 0) -> Estimate:
        t0 = time.perf_counter()
        T = workcell.ground_truth(self.instance_name or f"{model_name}1")
        if T is None:
            return Estimate(self.method, model_name, False, np.full((4, 4), np.nan), 0.0, "not in the scene",
                            time.perf_counter() - t0)
        return Estimate(self.method, model_name, True, T, 1.0, "", time.perf_counter() - t0)


class LinemodEstimator(Estimator):
    """rovi_vision.rgb's LineMod on the top camera image, with view-sphere templates generated offline and
    cached (per model under ``cache_dir``, default ~/.cache/rovi/linemod)."""
    method = "linemod"

    def __init__(self, cache_dir=None):
        from pathlib import Path

        from rovi_vision import estimators

        folder = Path(cache_dir) if cache_dir else Path.home() / ".cache" / "rovi" / "linemod"
        self.linemod = estimators.LinemodEstimator(estimators.LinemodParams(
            template_folder=str(folder / "{model}"), templates="offline"))

    def prepare(self, model_name: str) -> None:
        self.linemod.detector(model_name)  # generates the templates on first use, then loads them from the cache

    @charging("vision")
    def estimate(self, workcell: Workcell, model_name: str, seed: int, attempt: int = 0) -> Estimate:
        import cv2

        self.prepare(model_name)  # templates built before the capture
        image_bgr = cv2.cvtColor(workcell.camera_image(), cv2.COLOR_RGB2BGR)
        return from_estimator_result(self.linemod.estimate(image_bgr, model_name, attempt, seed))


def make_estimator(method: str, vision_overrides: Optional[dict] = None, retry_overrides=(),
                   identify=None) -> Estimator:
    """The pipeline's estimator; ``identify`` (a config.IdentifyConfig): the pad holds several objects, ransac
    identifies them (pipeline.identification)."""
    if method == "ransac" and identify is not None:
        from .identification import IdentifyingEstimator
        return IdentifyingEstimator(identify)
    if method == "ransac":
        return RansacEstimator(vision_overrides, retry_overrides)
    if method == "linemod":
        return LinemodEstimator()
    if method == "ground_truth":
        return GroundTruthEstimator()
    raise ValueError(f"unknown estimator {method!r}; use ransac, linemod or ground_truth")
