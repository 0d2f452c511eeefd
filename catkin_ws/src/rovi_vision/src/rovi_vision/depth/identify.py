"""Identification of several objects on the pick pad: segment the cloud above the pad into clusters, estimate a pose
for each cluster against every model of a library (the depth estimator, each model prepared once), score each pose
and label the cluster with the best model, or ``UNKNOWN`` when none scores at least ``IdentifyParams.min_score``.

The score of a model at a pose is two-way and occlusion-aware (the Kinect sees the objects from one side, so they
hide each other):
  * fitness: the share of the model points the sensor should see that the cluster explains (a cluster point within
    the inlier distance). A model point is expected visible when it lies above the plane band, is the model's own
    nearest point along its ray from the sensor (an angular z-buffer) and no measured point lies in front of it along
    that ray by more than the occlusion distance (a neighbour hides it);
  * coverage: the share of the cluster's voxels inside the model's footprint column (its horizontal outline, grown
    by a margin, at any height) that the model explains. Objects stand on the pad, so whatever is in that column
    belongs to the object: a taller unknown object loses its top, a wider one its sides;
  * score = min(fitness, coverage): a model with score >= min_score is accepted; the accepted model with the best
    match (the same two-way overlap with a Gaussian kernel of the noise sigma instead of the hard inlier distance:
    at 8 mm noise a similar-sized wrong model is explained within the inlier distance too) labels the cluster, none
    accepted: UNKNOWN. The RMSE of the explained points is reported.
Touching objects form one Euclidean cluster; it is split by fitting and removing: the label's model takes the voxels
it explains and those in its column, and the rest is clustered again and identified in turn (a rest of fewer than
min_unknown_voxels that no model explains is dropped). When no model scores split_score on the whole cluster (its
centroid lies between the objects), the cluster's k-means pieces (k = 2 .. split_max_k, seeded) seed more estimates,
each scored against the whole cluster; the winner of a cluster with a rest is estimated again on what it explains.
"""
from __future__ import annotations

import dataclasses
import math
import time
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
from scipy import ndimage
from scipy.cluster.vq import kmeans2
from scipy.spatial import cKDTree

from rovi_vision import _core
from rovi_vision.depth import models as _models
from rovi_vision.depth import params as _params
from rovi_vision.depth.estimator import PoseEstimate, PoseEstimator
from rovi_vision.depth.params import DepthPoseParams
from rovi_vision.depth.segment import Segmentation, SegmentParams, euclidean_clusters, segment

#: The label of a cluster that no model of the library explains well enough.
UNKNOWN = "unknown"


@dataclasses.dataclass
class IdentifyParams:
    """Identification settings (lengths in voxels of DepthPoseParams.voxel_m, or k times the plane's noise sigma,
    whichever is larger). min_score: the label threshold, in [0, 1]."""

    min_score: float = 0.8
    split_score: float = 0.9            # below it on the whole cluster, k-means pieces seed more estimates
    inlier_voxels: float = 1.0          # a point is explained within max(inlier_voxels * voxel, inlier_k * sigma)
    inlier_k: float = 2.5
    occlusion_voxels: float = 2.5       # hidden: a measured point nearer along the ray by max(this * voxel, k sigma)
    occlusion_k: float = 4.0
    column_margin_voxels: float = 1.5   # the footprint column's margin: max(this * voxel, column_k * sigma)
    column_k: float = 2.0
    min_visible_points: int = 30        # fewer expected-visible model points: the pose is not scored (score 0)
    model_spacing_m: float = 0.004      # the scoring model cloud's voxel
    view_cell_rad: float = 0.01         # the angular z-buffer's cell
    split_max_k: int = 3                # k-means pieces tried on a cluster that no model fits whole (1: none)
    max_objects_per_cluster: int = 6
    min_unknown_voxels: int = 40        # a smaller unexplained rest of a split cluster is dropped, not "unknown"
    seed: int = 0

    RANGES = {"min_score": (0.0, 1.0), "split_score": (0.0, 1.0), "min_unknown_voxels": (1, 100000), "inlier_voxels": (0.1, 10.0), "inlier_k": (0.0, 10.0),
              "occlusion_voxels": (0.1, 20.0), "occlusion_k": (0.0, 20.0), "column_margin_voxels": (0.0, 10.0),
              "column_k": (0.0, 10.0), "min_visible_points": (1, 100000), "model_spacing_m": (0.001, 0.05),
              "view_cell_rad": (0.001, 0.1), "split_max_k": (1, 8), "max_objects_per_cluster": (1, 64),
              "seed": (0, 2**32 - 1)}
    INTEGERS = ("min_visible_points", "split_max_k", "max_objects_per_cluster", "min_unknown_voxels", "seed")

    def validate(self) -> "IdentifyParams":
        for name, (lo, hi) in self.RANGES.items():
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"IdentifyParams.{name} must be a finite number, got {value!r}")
            if name in self.INTEGERS and not isinstance(value, int):
                raise ValueError(f"IdentifyParams.{name} must be an integer, got {value!r}")
            if not lo <= value <= hi:
                raise ValueError(f"IdentifyParams.{name} must be in [{lo}, {hi}], got {value!r}")
        return self


@dataclasses.dataclass(frozen=True)
class Detection:
    """One object found on the pad. label: a model name or UNKNOWN; world_T_obj: the model's pose (for UNKNOWN:
    the cluster's centroid on the plane, unrotated); score: the label's score (for UNKNOWN: the best model's);
    cluster_size: the cluster's voxels; scores_by_model: every library model's score on the cluster."""

    label: str
    world_T_obj: np.ndarray
    score: float
    cluster_size: int
    scores_by_model: Dict[str, float]
    fitness: float = math.nan
    coverage: float = math.nan
    match: float = math.nan                   # the label's soft two-way overlap (PoseScore.match)
    rmse_m: float = math.nan
    visible_points: int = 0
    centroid_world_m: np.ndarray = dataclasses.field(default_factory=lambda: np.full(3, np.nan))
    estimate: Optional[PoseEstimate] = None   # the label's depth estimate (None for UNKNOWN)

    @property
    def known(self) -> bool:
        return self.label != UNKNOWN


@dataclasses.dataclass(frozen=True)
class PoseScore:
    """A model's score at one pose: score = min(fitness, coverage) decides the label (>= min_score); match, the
    same two-way overlap with a Gaussian kernel of the noise sigma instead of the hard inlier distance, ranks the
    accepted models (at high noise a similar-sized wrong model is explained within the inlier distance too)."""

    score: float
    fitness: float
    coverage: float
    match: float
    rmse_m: float
    visible_points: int
    explained: np.ndarray        # bool per voxel of the scored set
    in_column: np.ndarray        # bool per voxel of the scored set


@dataclasses.dataclass
class _Model:
    """A library model as the scoring needs it: its cloud on model_spacing_m (object frame) and footprint mask."""

    name: str
    points_obj: np.ndarray
    grid_lo: np.ndarray
    grid_cell_m: float
    footprint: np.ndarray      # bool grid (cells of grid_cell_m from grid_lo) of the model's filled outline
    footprint_radius_m: float  # of the outline about the object's z axis
    _grown: Dict[int, np.ndarray] = dataclasses.field(default_factory=dict)

    def column(self, xy_obj: np.ndarray, margin_m: float) -> np.ndarray:
        """Whether each (x, y) (object frame) lies within margin_m of the outline."""
        cells = max(0, int(math.ceil(margin_m / self.grid_cell_m)))
        if cells not in self._grown:
            self._grown[cells] = (self.footprint if cells == 0
                                  else ndimage.binary_dilation(self.footprint, iterations=cells))
        mask = self._grown[cells]
        ij = np.floor((xy_obj - self.grid_lo) / self.grid_cell_m).astype(int)
        ok = np.all((ij >= 0) & (ij < np.array(mask.shape)), axis=1)
        out = np.zeros(len(xy_obj), bool)
        out[ok] = mask[ij[ok, 0], ij[ok, 1]]
        return out


def _library_model(name: str, cloud_obj: np.ndarray, spacing_m: float, margin_cells: int = 16) -> _Model:
    """The scoring model: the cloud on a spacing_m voxel grid and its filled outline, with room for margin_cells."""
    points = np.asarray(_core.voxel_grid(np.ascontiguousarray(cloud_obj, np.float32), _voxel_params(spacing_m)),
                        float)
    cell = spacing_m
    lo = points[:, :2].min(axis=0) - (margin_cells + 1) * cell
    hi = points[:, :2].max(axis=0) + (margin_cells + 1) * cell
    shape = np.ceil((hi - lo) / cell).astype(int) + 1
    grid = np.zeros(shape, bool)
    ij = np.floor((points[:, :2] - lo) / cell).astype(int)
    grid[ij[:, 0], ij[:, 1]] = True
    grid = ndimage.binary_closing(grid, iterations=2)
    grid = ndimage.binary_fill_holes(grid)
    return _Model(name, points, lo, cell, grid, float(np.max(np.hypot(points[:, 0], points[:, 1]))))


def _voxel_params(leaf_m: float):
    p = _core.VoxelGridParams()
    p.leaf_m = float(leaf_m)
    return p


class _ViewBuffer:
    """An angular z-buffer about the sensor origin: range per cell of (azimuth, elevation)."""

    def __init__(self, viewpoint: np.ndarray, cell_rad: float):
        self.viewpoint = np.asarray(viewpoint, float)
        self.cell_rad = float(cell_rad)

    def cells_and_range(self, points: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        d = np.asarray(points, float) - self.viewpoint
        r = np.linalg.norm(d, axis=1)
        azimuth = np.arctan2(d[:, 0], -d[:, 1])       # the sensor looks along -y
        elevation = np.arcsin(np.clip(d[:, 2] / np.maximum(r, 1e-9), -1.0, 1.0))
        ia = np.floor(azimuth / self.cell_rad).astype(np.int64)
        ie = np.floor(elevation / self.cell_rad).astype(np.int64)
        return ia * 100003 + ie, r


def _group_quantile(keys: np.ndarray, values: np.ndarray, q: float):
    """(unique keys sorted, the q-quantile of values per key)."""
    if len(keys) == 0:
        return np.zeros(0, np.int64), np.zeros(0)
    order = np.lexsort((values, keys))
    k, v = keys[order], values[order]
    uniq, start, count = np.unique(k, return_index=True, return_counts=True)
    return uniq, v[start + np.floor(q * (count - 1)).astype(int)]


def _lookup(uniq: np.ndarray, table: np.ndarray, keys: np.ndarray, missing: float) -> np.ndarray:
    if len(uniq) == 0:
        return np.full(len(keys), missing)
    pos = np.clip(np.searchsorted(uniq, keys), 0, len(uniq) - 1)
    return np.where(uniq[pos] == keys, table[pos], missing)


class Identifier:
    """Identifies the objects of a library in world-frame clouds. The depth estimator's models (descriptors, ICP
    clouds) and the scoring clouds are built once per model, on first use.

    library: model names (default: the model source's graspable models); params: IdentifyParams; depth_params:
    the estimator's DepthPoseParams (its own clustering is switched off: the identifier clusters)."""

    def __init__(self, library: Optional[Sequence[str]] = None, params: Optional[IdentifyParams] = None,
                 depth_params: Optional[DepthPoseParams] = None, segment_params: Optional[SegmentParams] = None,
                 model_source: Optional[_models.ModelSource] = None):
        self.params = (params if params is not None else IdentifyParams()).validate()
        self.segment_params = (segment_params if segment_params is not None else SegmentParams()).validate()
        depth = depth_params if depth_params is not None else DepthPoseParams()
        depth = _params.replace(depth, cluster=_params.replace(depth.cluster, enabled=False))
        self.depth_params = depth
        self.estimator = PoseEstimator(depth, model_source)
        source = self.estimator.model_source
        names = list(library) if library is not None else _models.graspable_models(source)
        if not names:
            raise ValueError("Identifier: the library is empty")
        if len(set(names)) != len(names):
            raise ValueError(f"Identifier: the library lists a model twice: {names}")
        known = set(source.list_models())
        for name in names:
            if name not in known:
                from rovi_vision.exceptions import UnknownModelError
                raise UnknownModelError(name, sorted(known))
        self.library: Tuple[str, ...] = tuple(names)
        self._models: Dict[str, _Model] = {}
        self.last_timings_s: Dict[str, float] = {}

    # --- models ---------------------------------------------------------------------------------------------
    def prepare(self) -> None:
        """Build every library model now (else on first use)."""
        for name in self.library:
            self._model(name)

    def _model(self, name: str) -> _Model:
        if name not in self._models:
            self.estimator.prepare(name)
            cloud = _models.load_model_cloud(self.estimator.model_source, name)
            self._models[name] = _library_model(name, cloud, self.params.model_spacing_m)
        return self._models[name]

    # --- the pipeline -----------------------------------------------------------------------------------------
    def segment(self, cloud_xyz_world) -> Segmentation:
        return segment(cloud_xyz_world, self.depth_params, self.segment_params)

    def identify(self, cloud_xyz_world) -> List[Detection]:
        """The detections in an (N,3) or (H,W,3) world-frame cloud (NaN allowed), largest cluster first."""
        start = time.perf_counter()
        self.prepare()
        seg = self.segment(cloud_xyz_world)
        timings = {"segmentation": time.perf_counter() - start}
        detections: List[Detection] = []
        if not seg.has_plane or not seg.clusters:
            self.last_timings_s = {**timings, "total": time.perf_counter() - start}
            return detections
        ctx = _ScoringContext.make(seg, cloud_xyz_world, self.params, self.depth_params)
        found = []
        for cluster in seg.clusters:
            found.extend(self._explain(seg, ctx, np.asarray(cluster, int)))
        detections = [d for d, _ in self._regroup(seg, ctx, found)]
        timings["total"] = time.perf_counter() - start
        self.last_timings_s = timings
        return detections

    def _regroup(self, seg: Segmentation, ctx: "_ScoringContext", found):
        """An object partly hidden behind another is seen as several clusters (its parts either side of the
        occluder): an unknown part mostly inside a known detection's footprint column is dropped (it is that
        object's); unknown parts within the library's largest footprint diameter of each other are identified
        together; of two known detections closer than half their footprint radii summed, the lower score goes."""
        known = [(d, v) for d, v in found if d.known]
        unknown = [(d, v) for d, v in found
                   if not d.known and not any(ctx.score(self._model(k.label), k.world_T_obj, v).in_column.mean() >= 0.5
                                              for k, _ in known)]
        reach = 2.0 * max(self._model(name).footprint_radius_m for name in self.library)
        group = list(range(len(unknown)))
        for i in range(len(unknown)):
            for j in range(i):
                if np.hypot(*(unknown[i][0].centroid_world_m[:2] - unknown[j][0].centroid_world_m[:2])) <= reach:
                    gi, gj = group[i], group[j]
                    group = [gj if g == gi else g for g in group]
        out = list(known)
        for g in sorted(set(group)):
            members = [unknown[i] for i in range(len(unknown)) if group[i] == g]
            if len(members) > 1:
                voxels = np.concatenate([v for _, v in members])
                best, scores = self._best_fit(seg, ctx, voxels)
                if best is not None:
                    out.append((self._detection(seg, voxels, best, scores), voxels))
                    continue
            out.extend(members)
        kept = []
        for d, v in sorted(out, key=lambda dv: (not dv[0].known, -dv[0].score)):
            if d.known and any(k.known and np.hypot(*(d.world_T_obj[:2, 3] - k.world_T_obj[:2, 3])) <
                               0.5 * (self._model(d.label).footprint_radius_m + self._model(k.label).footprint_radius_m)
                               for k, _ in kept):
                continue
            kept.append((d, v))
        order = {id(d): i for i, (d, _) in enumerate(found)}
        return sorted(kept, key=lambda dv: order.get(id(dv[0]), len(order)))

    def _explain(self, seg: Segmentation, ctx: "_ScoringContext", cluster: np.ndarray):
        """Fit and remove: the detections of one Euclidean cluster (one object or several touching ones), each with
        its voxels."""
        out = []
        queue = [(cluster, True)]
        while queue and len(out) < self.params.max_objects_per_cluster:
            voxels, whole = queue.pop(0)
            best, scores = self._best_fit(seg, ctx, voxels)
            if best is None:
                if whole or len(voxels) >= self.params.min_unknown_voxels:
                    out.append((self._unknown(seg, voxels, scores), voxels))
                continue
            taken = best[1].explained | best[1].in_column
            out.append((self._detection(seg, voxels, best, scores), voxels[taken]))
            rest = voxels[~taken]
            if len(rest) >= self.segment_params.min_points:
                pieces = euclidean_clusters(seg.voxels_world[rest], seg.tolerance_m, self.segment_params.min_points)
                queue.extend((rest[p], False) for p in pieces)
        return out

    def _fits(self, seg: Segmentation, ctx: "_ScoringContext", piece: np.ndarray, voxels: np.ndarray,
              names: Optional[Sequence[str]] = None):
        """The models (default: the library) estimated on the subscene of ``piece``, scored against ``voxels``."""
        subscene = seg.subscene(piece)
        out = []
        for name in self.library if names is None else names:
            estimate = self.estimator.estimate(subscene, name)
            pose = _pose_of(estimate)
            if np.all(np.isfinite(pose)):
                out.append((name, ctx.score(self._model(name), pose, voxels), estimate))
        return out

    def _best_fit(self, seg: Segmentation, ctx: "_ScoringContext", voxels: np.ndarray):
        """(name, PoseScore, PoseEstimate) of the best accepted model on these voxels (None: none accepted) and every
        model's best score. The whole cluster seeds the estimates first; below split_score, its k-means pieces too;
        the winner of a cluster with a rest is estimated again on what it explains."""
        p = self.params
        fits = self._fits(seg, ctx, voxels, voxels)
        for k in range(2, p.split_max_k + 1):
            if max((f[1].score for f in fits), default=0.0) >= p.split_score:
                break
            if len(voxels) < k * self.segment_params.min_points:
                break
            for piece in _kmeans_pieces(seg.voxels_world[voxels], k, p.seed):
                if len(piece) >= self.segment_params.min_points:
                    fits.extend(self._fits(seg, ctx, voxels[piece], voxels))
        scores = {name: 0.0 for name in self.library}
        for name, score, _ in fits:
            scores[name] = max(scores[name], float(score.score))
        accepted = [f for f in fits if f[1].score >= p.min_score]
        if not accepted:
            return None, scores
        best = max(accepted, key=lambda f: f[1].match)
        taken = best[1].explained | best[1].in_column
        if (~taken).sum() >= self.segment_params.min_points and taken.sum() >= self.segment_params.min_points:
            again = self._fits(seg, ctx, voxels[taken], voxels, [best[0]])
            if again and again[0][1].score >= p.min_score and again[0][1].match > best[1].match:
                best = again[0]
                scores[best[0]] = max(scores[best[0]], float(best[1].score))
        return best, scores

    @staticmethod
    def _detection(seg: Segmentation, voxels: np.ndarray, best, scores: Dict[str, float]) -> Detection:
        name, score, estimate = best
        taken = score.explained | score.in_column
        return Detection(label=name, world_T_obj=_pose_of(estimate), score=score.score, cluster_size=int(taken.sum()),
                         scores_by_model=scores, fitness=score.fitness, coverage=score.coverage, match=score.match,
                         rmse_m=score.rmse_m,
                         visible_points=score.visible_points,
                         centroid_world_m=seg.voxels_world[voxels[taken]].mean(axis=0), estimate=estimate)

    def _unknown(self, seg: Segmentation, voxels: np.ndarray, scores: Dict[str, float]) -> Detection:
        centroid = seg.voxels_world[voxels].mean(axis=0)
        n = seg.plane[:3]
        on_plane = centroid - (centroid @ n + seg.plane[3]) * n
        T = np.eye(4)
        T[:3, 3] = on_plane
        return Detection(label=UNKNOWN, world_T_obj=T, score=max(scores.values()) if scores else 0.0,
                         cluster_size=int(len(voxels)), scores_by_model=scores, centroid_world_m=centroid)


def _pose_of(estimate: PoseEstimate) -> np.ndarray:
    """The estimate's pose: the accepted one, else the estimator's rejected best guess (NaN without one)."""
    return estimate.world_T_obj if estimate.found else estimate.candidate_world_T_obj


def _kmeans_pieces(points: np.ndarray, k: int, seed: int) -> List[np.ndarray]:
    """Index arrays of k seeded k-means pieces of the points' horizontal positions."""
    _, label = kmeans2(points[:, :2], k, minit="++", seed=np.random.default_rng(seed))
    return [np.flatnonzero(label == j) for j in range(k)]


@dataclasses.dataclass
class _ScoringContext:
    """What scoring needs of one scene: the voxels, the scene's angular z-buffer and the distances."""

    seg: Segmentation
    view: _ViewBuffer
    scene_cells: np.ndarray
    scene_range: np.ndarray
    inlier_m: float
    occlusion_m: float
    self_occlusion_m: float
    column_m: float
    kernel_m: float
    min_visible: int
    voxel_tree: cKDTree

    @classmethod
    def make(cls, seg: Segmentation, cloud_xyz_world, params: IdentifyParams, depth: DepthPoseParams):
        sigma = seg.noise_sigma_m if math.isfinite(seg.noise_sigma_m) else 0.0
        voxel = depth.voxel_m
        view = _ViewBuffer(np.asarray(depth.features.viewpoint_xyz_m, float), params.view_cell_rad)
        cloud = np.asarray(cloud_xyz_world, float).reshape(-1, 3)
        cloud = cloud[np.all(np.isfinite(cloud), axis=1)]
        cells, r = view.cells_and_range(cloud)
        uniq, near = _group_quantile(cells, r, 0.25)
        return cls(seg=seg, view=view, scene_cells=uniq, scene_range=near,
                   inlier_m=max(params.inlier_voxels * voxel, params.inlier_k * sigma),
                   occlusion_m=max(params.occlusion_voxels * voxel, params.occlusion_k * sigma),
                   self_occlusion_m=max(voxel, 2.0 * params.model_spacing_m),
                   column_m=max(params.column_margin_voxels * voxel, params.column_k * sigma),
                   kernel_m=max(0.5 * voxel, sigma),
                   min_visible=params.min_visible_points, voxel_tree=cKDTree(seg.voxels_world))

    def score(self, model: _Model, world_T_obj: np.ndarray, voxels: np.ndarray) -> PoseScore:
        """The model's score at world_T_obj against the cluster voxels (indices into seg.voxels_world)."""
        T = np.asarray(world_T_obj, float)
        model_w = model.points_obj @ T[:3, :3].T + T[:3, 3]
        above = self.seg.height_m(model_w) > self.seg.band_m
        model_w = model_w[above]
        cells, r = self.view.cells_and_range(model_w)
        m_uniq, m_near = _group_quantile(cells, r, 0.0)
        own_front = _lookup(m_uniq, m_near, cells, np.inf)
        scene_front = _lookup(self.scene_cells, self.scene_range, cells, np.inf)
        visible = (r <= own_front + self.self_occlusion_m) & (r <= scene_front + self.occlusion_m)
        points = self.seg.voxels_world[voxels]
        obj_T_world = np.linalg.inv(T)
        local = points @ obj_T_world[:3, :3].T + obj_T_world[:3, 3]
        in_column = model.column(local[:, :2], self.column_m)
        n_visible = int(visible.sum())
        empty = np.zeros(len(voxels), bool)
        if n_visible < self.min_visible or len(model_w) == 0:
            return PoseScore(0.0, 0.0, 0.0, 0.0, math.nan, n_visible, empty, in_column)
        d_model, _ = cKDTree(points).query(model_w[visible], k=1, distance_upper_bound=self.inlier_m)
        fitness = float(np.isfinite(d_model).mean())
        d_scene, _ = cKDTree(model_w).query(points, k=1, distance_upper_bound=self.inlier_m)
        explained = np.isfinite(d_scene)
        n_column = int(in_column.sum())
        coverage = float((explained & in_column).sum() / n_column) if n_column else 0.0
        rmse = float(np.sqrt(np.mean(d_scene[explained] ** 2))) if explained.any() else math.nan
        kernel = lambda d: np.where(np.isfinite(d), np.exp(-0.5 * (d / self.kernel_m) ** 2), 0.0)  # noqa: E731
        soft_fitness = float(kernel(d_model).mean())
        soft_coverage = float(kernel(d_scene[in_column]).mean()) if n_column else 0.0
        return PoseScore(min(fitness, coverage), fitness, coverage, math.sqrt(soft_fitness * soft_coverage), rmse,
                         n_visible, explained, in_column)


def identify(cloud_xyz_world, library: Optional[Sequence[str]] = None, params: Optional[IdentifyParams] = None,
             depth_params: Optional[DepthPoseParams] = None,
             model_source: Optional[_models.ModelSource] = None) -> List[Detection]:
    """One-shot identification (prepares every model on each call; use Identifier for repeated scenes)."""
    return Identifier(library, params, depth_params, model_source=model_source).identify(cloud_xyz_world)
