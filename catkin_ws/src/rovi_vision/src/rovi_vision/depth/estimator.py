"""The depth pose estimator: the C++ pipeline (preprocessing, normals, descriptors, RANSAC, ICP)
plus symmetry handling, with models from an injectable source."""
from __future__ import annotations

import dataclasses
import math
import time
from typing import Dict, Optional

import numpy as np

from rovi_vision import _core
from rovi_vision.depth import models as _models
from rovi_vision.depth import symmetry
from rovi_vision.depth.params import DepthPoseParams

_NAN_POSE = np.full((4, 4), np.nan)


@dataclasses.dataclass(frozen=True)
class PoseEstimate:
    """An object pose in the world frame. world_T_obj, x_m, y_m and yaw_rad are NaN unless found;
    candidate_world_T_obj holds the rejected best guess of a low-score result (else NaN).
    yaw_rad is canonical for the model's symmetry (the milk: [-pi/2, pi/2)). noise_sigma_m is the
    noise estimated on the support plane (NaN without one) and inlier_distance_m the noise-adapted
    inlier distance used for RANSAC and the score."""

    model_name: str
    found: bool
    status: str
    reason: str
    world_T_obj: np.ndarray
    x_m: float
    y_m: float
    yaw_rad: float
    tilt_rad: float
    fitness: float
    scene_inlier_ratio: float
    inlier_rmse_m: float
    inliers: int
    scene_points: int
    correspondences: int
    ransac_iterations: int
    ransac_scored: int
    icp_converged: bool
    runtime_s: float
    timings_s: Dict[str, float]
    symmetry_order: int
    noise_sigma_m: float = math.nan
    inlier_distance_m: float = math.nan
    candidate_world_T_obj: np.ndarray = dataclasses.field(default_factory=lambda: _NAN_POSE.copy())
    frame_id: str = "world"
    clusters: int = 0
    cluster_points: int = 0
    hypothesis: str = ""


def as_cloud(cloud_xyz, what: str = "cloud") -> np.ndarray:
    """(N,3) float32 C-contiguous view/copy of an (N,3) or organised (H,W,3) array."""
    array = np.asarray(cloud_xyz)
    if array.dtype.kind not in "fiu":
        raise ValueError(f"{what}: expected a numeric array, got dtype {array.dtype}")
    if array.ndim == 3 and array.shape[2] == 3:
        array = array.reshape(-1, 3)
    if array.ndim != 2 or array.shape[1] != 3:
        raise ValueError(f"{what}: expected shape (N,3) or (H,W,3), got {array.shape}")
    return np.ascontiguousarray(array, dtype=np.float32)


class PoseEstimator:
    """Estimates poses of known models in world-frame clouds. Each model is prepared once (voxel
    grid, normals, descriptors, the finer ICP cloud) on first use and reused."""

    def __init__(self, params: Optional[DepthPoseParams] = None, model_source: Optional[_models.ModelSource] = None):
        self.params = params if params is not None else DepthPoseParams()
        self._core_params = self.params.to_core()  # validates
        self._source = model_source
        self._prepared: Dict[str, _core.DepthPoseEstimator] = {}
        self.preparation_time_s: Dict[str, float] = {}

    @property
    def model_source(self) -> _models.ModelSource:
        if self._source is None:
            self._source = _models.RoviModelsSource()
        return self._source

    def symmetry_order(self, model_name: str) -> int:
        if self.params.symmetry_order is not None:
            return self.params.symmetry_order
        return _models.SYMMETRY_ORDER.get(model_name, 1)

    def prepare(self, model_name: str) -> _core.DepthPoseEstimator:
        """The C++ estimator of a model (built on first use). UnknownModelError for a bad name."""
        if model_name not in self._prepared:
            cloud = _models.load_model_cloud(self.model_source, model_name)
            start = time.perf_counter()
            core_params = self.params.to_core()
            # The yaw search covers one symmetry period; a continuous symmetry needs one start only.
            order = self.symmetry_order(model_name)
            core_params.upright.yaw_search_period_rad = 2.0 * math.pi / max(1, order)
            if order == 0:
                core_params.upright.yaw_search_starts = min(1, core_params.upright.yaw_search_starts)
            self._prepared[model_name] = _core.DepthPoseEstimator(as_cloud(cloud, f"model {model_name!r}"),
                                                                 core_params)
            self.preparation_time_s[model_name] = time.perf_counter() - start
        return self._prepared[model_name]

    def estimate(self, cloud_xyz_world, model_name: str) -> PoseEstimate:
        """Pose of model_name in an (N,3) or (H,W,3) world-frame cloud (NaN points allowed)."""
        core = self.prepare(model_name)
        cloud = as_cloud(cloud_xyz_world, "cloud_xyz_world")
        start = time.perf_counter()
        result = core.estimate(cloud)
        runtime_s = time.perf_counter() - start
        return self._to_estimate(result, model_name, runtime_s)

    def _to_estimate(self, result, model_name: str, runtime_s: float) -> PoseEstimate:
        order = self.symmetry_order(model_name)
        has_pose = result.status in (_core.Status.found, _core.Status.low_score)
        pose = symmetry.canonical_pose(result.world_T_obj, order) if has_pose else _NAN_POSE.copy()
        found = bool(result.found)
        world_T_obj = pose if found else _NAN_POSE.copy()
        return PoseEstimate(
            model_name=model_name,
            found=found,
            status=_core.status_name(result.status),
            reason=result.reason,
            world_T_obj=world_T_obj,
            x_m=float(world_T_obj[0, 3]),
            y_m=float(world_T_obj[1, 3]),
            yaw_rad=symmetry.yaw_of(world_T_obj) if found else math.nan,
            tilt_rad=symmetry.tilt_of(world_T_obj) if found else math.nan,
            fitness=result.fitness,
            scene_inlier_ratio=result.scene_inlier_ratio,
            inlier_rmse_m=result.inlier_rmse_m,
            inliers=result.inliers,
            scene_points=result.scene_points,
            correspondences=result.correspondences,
            ransac_iterations=result.ransac_iterations,
            ransac_scored=result.ransac_scored,
            icp_converged=result.icp_converged,
            runtime_s=runtime_s,
            timings_s=dict(result.timings_s),
            symmetry_order=order,
            noise_sigma_m=float(result.noise_sigma_m),
            inlier_distance_m=float(result.inlier_distance_m),
            candidate_world_T_obj=pose if (has_pose and not found) else _NAN_POSE.copy(),
            clusters=int(result.clusters),
            cluster_points=int(result.cluster_points),
            hypothesis=str(result.hypothesis),
        )


def estimate_pose(cloud_xyz_world, model_name: str, params: Optional[DepthPoseParams] = None,
                  model_source: Optional[_models.ModelSource] = None) -> PoseEstimate:
    """One-shot pose estimate of model_name in a world-frame cloud. Prepares the model on every call;
    use PoseEstimator for repeated estimates."""
    return PoseEstimator(params, model_source).estimate(cloud_xyz_world, model_name)


def kabsch(src, dst) -> np.ndarray:
    """dst_T_src (4,4) float64: the proper rigid transform (det R = +1) that best maps the (N,3)
    points src onto dst in the least-squares sense (N >= 3, not all collinear)."""
    src = np.asarray(src, dtype=float)
    dst = np.asarray(dst, dtype=float)
    for what, a in (("src", src), ("dst", dst)):
        if a.ndim != 2 or a.shape[1] != 3:
            raise ValueError(f"kabsch: {what} must have shape (N,3), got {a.shape}")
    return _core.kabsch(np.ascontiguousarray(src), np.ascontiguousarray(dst))


def preprocess(cloud_xyz_world, params: Optional[DepthPoseParams] = None):
    """Run only the preprocessing chain: (cloud (M,3) float32, {stage: seconds})."""
    params = params if params is not None else DepthPoseParams()
    out, timings = _core.preprocess(as_cloud(cloud_xyz_world, "cloud_xyz_world"), params.to_core().preprocess)
    return out, dict(timings)
