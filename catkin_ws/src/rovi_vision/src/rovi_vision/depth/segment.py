"""Segmentation of a world-frame cloud into the clusters above the support plane (the pick pad).

The filter steps are the depth estimator's own (the C++ core's crop box, voxel grid, RANSAC plane removal and
statistical outlier removal, in ``DepthPoseParams.preprocess.order``), run one at a time so that the plane and its
noise estimate stay available. The clusters are the Euclidean clusters of the above-plane voxels: the connected
components (scipy.sparse.csgraph) of the graph joining voxels within the tolerance (scipy's kd-tree), which is what
PCL's EuclideanClusterExtraction computes. ``Segmentation`` also
keeps the full-resolution points of each cluster and of the plane, so that each cluster can be handed to the pose
estimator alone, on its own patch of the plane (``Segmentation.subscene``).
"""
from __future__ import annotations

import dataclasses
import math
import time
from typing import Dict, List, Optional

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from rovi_vision import _core
from rovi_vision.depth.estimator import as_cloud
from rovi_vision.depth.params import DepthPoseParams


@dataclasses.dataclass
class SegmentParams:
    """Euclidean clustering of the above-plane voxels: two voxels closer than max(tolerance_voxels * voxel,
    tolerance_k * sigma) (sigma: the plane's noise estimate) join one cluster; clusters of fewer than min_points
    voxels are dropped. subscene_margin_m: the plane patch around a cluster handed to the estimator with it."""

    tolerance_voxels: float = 1.5
    tolerance_k: float = 1.0
    min_points: int = 15
    subscene_margin_m: float = 0.10

    RANGES = {"tolerance_voxels": (0.5, 10.0), "tolerance_k": (0.0, 10.0), "min_points": (1, 100000),
              "subscene_margin_m": (0.02, 1.0)}

    def validate(self) -> "SegmentParams":
        for name, (lo, hi) in self.RANGES.items():
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                    or not lo <= value <= hi:
                raise ValueError(f"SegmentParams.{name} must be in [{lo}, {hi}], got {value!r}")
        if not isinstance(self.min_points, int):
            raise ValueError(f"SegmentParams.min_points must be an integer, got {self.min_points!r}")
        return self


@dataclasses.dataclass
class Segmentation:
    """The clusters above the support plane of one cloud (world frame).

    voxels_world: the above-plane voxels (M,3); clusters: index arrays into it, largest first. plane: (a, b, c, d)
    with (a, b, c) the unit up normal (NaN without a plane); noise_sigma_m: the plane's noise estimate (NaN without
    one); band_m: the removed plane band. points_world: the finite full-resolution points inside the crop box,
    point_cluster their cluster (-1: the plane band or below, -2: above it but in no kept cluster)."""

    voxels_world: np.ndarray
    clusters: List[np.ndarray]
    plane: np.ndarray
    noise_sigma_m: float
    band_m: float
    tolerance_m: float
    points_world: np.ndarray
    point_height_m: np.ndarray
    point_cluster: np.ndarray
    margin_m: float
    timings_s: Dict[str, float]

    @property
    def has_plane(self) -> bool:
        return bool(np.all(np.isfinite(self.plane)))

    def height_m(self, points_world: np.ndarray) -> np.ndarray:
        """Signed height of points above the plane."""
        return np.asarray(points_world, float) @ self.plane[:3] + self.plane[3]

    def cluster_points(self, cluster: int) -> np.ndarray:
        """The full-resolution points of a cluster."""
        return self.points_world[self.point_cluster == cluster]

    def subscene(self, voxel_indices: np.ndarray) -> np.ndarray:
        """The full-resolution points nearest to the given voxels (within one tolerance) plus the plane band under
        and around them (within margin_m of their horizontal bounding box): what the estimator needs to see one
        object alone on the pad."""
        voxels = self.voxels_world[np.asarray(voxel_indices, int)]
        above = self.point_height_m > self.band_m
        near = np.zeros(len(self.points_world), bool)
        if len(voxels):
            d, _ = cKDTree(voxels).query(self.points_world[above], k=1, distance_upper_bound=self.tolerance_m)
            near[np.flatnonzero(above)[np.isfinite(d)]] = True
            lo = voxels[:, :2].min(axis=0) - self.margin_m
            hi = voxels[:, :2].max(axis=0) + self.margin_m
            xy = self.points_world[:, :2]
            near |= ~above & np.all((xy >= lo) & (xy <= hi), axis=1)
        return self.points_world[near]


def euclidean_clusters(points_world: np.ndarray, tolerance_m: float, min_points: int) -> List[np.ndarray]:
    """Index arrays of the clusters of at least min_points points whose neighbours lie within tolerance_m, largest
    first (ties: by the smallest index)."""
    points = np.asarray(points_world, float).reshape(-1, 3)
    if len(points) == 0:
        return []
    if not tolerance_m > 0.0:
        raise ValueError(f"euclidean_clusters: tolerance_m must be > 0, got {tolerance_m!r}")
    pairs = cKDTree(points).query_pairs(float(tolerance_m), output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(points), len(points)))
    _, label = connected_components(graph, directed=False)
    clusters = [c for c in np.split(np.argsort(label, kind="stable"), np.cumsum(np.bincount(label))[:-1])
                if len(c) >= min_points]
    return sorted(clusters, key=lambda c: (-len(c), int(c[0])))


def _plane_noise_sigma(points: np.ndarray, plane: np.ndarray, band_m: float) -> float:
    """1.4826 MAD of the signed plane distances within band_m (the core's estimate, preprocess.cpp)."""
    if band_m <= 0.0 or not np.all(np.isfinite(plane)):
        return math.nan
    d = points @ plane[:3] + plane[3]
    d = d[np.abs(d) <= band_m]
    if len(d) < 10:
        return math.nan
    return float(1.4826 * np.median(np.abs(d - np.median(d))))


def segment(cloud_xyz_world, params: Optional[DepthPoseParams] = None,
            segment_params: Optional[SegmentParams] = None) -> Segmentation:
    """The clusters of an (N,3) or (H,W,3) world-frame cloud (NaN allowed) above its support plane."""
    params = params if params is not None else DepthPoseParams()
    sp = (segment_params if segment_params is not None else SegmentParams()).validate()
    core = params.to_core()
    pre = core.preprocess
    timings: Dict[str, float] = {}
    start = time.perf_counter()
    cloud = _core.remove_non_finite(as_cloud(cloud_xyz_world, "cloud_xyz_world"))
    full = cloud
    voxels = cloud
    plane = np.full(4, np.nan)
    sigma, band = math.nan, 0.0
    for stage in pre.order:
        name = stage.name
        t0 = time.perf_counter()
        if name == "crop_box" and pre.crop_box.enabled:
            voxels = _core.crop_box(voxels, pre.crop_box)
            full = voxels
        elif name == "voxel_grid" and pre.voxel_grid.enabled:
            voxels = _core.voxel_grid(voxels, pre.voxel_grid)
        elif name == "plane_removal" and pre.plane_removal.enabled:
            before = voxels
            voxels, coefficients = _core.remove_plane(voxels, pre.plane_removal)
            plane = np.asarray(coefficients, float)
            pp = pre.plane_removal
            sigma = _plane_noise_sigma(np.asarray(before, float), plane, pp.noise_band_m)
            band = max(pp.distance_m, pp.noise_distance_k * sigma) if math.isfinite(sigma) else pp.distance_m
        elif name == "outlier_removal" and pre.outlier_removal.enabled and len(voxels):
            voxels = _core.remove_statistical_outliers(voxels, pre.outlier_removal)
        else:
            continue
        timings[name] = time.perf_counter() - t0
        if len(voxels) == 0:
            break
    voxels = np.asarray(voxels, float)
    full = np.asarray(full, float)
    t0 = time.perf_counter()
    tolerance = max(sp.tolerance_voxels * params.voxel_m, sp.tolerance_k * (sigma if math.isfinite(sigma) else 0.0))
    clusters = euclidean_clusters(voxels, tolerance, sp.min_points)
    timings["clustering"] = time.perf_counter() - t0
    has_plane = bool(np.all(np.isfinite(plane)))
    height = full @ plane[:3] + plane[3] if has_plane else np.full(len(full), np.inf)
    point_cluster = np.full(len(full), -1, int)
    if len(full):
        point_cluster[height > band] = -2
    if clusters and len(full):
        label = np.full(len(voxels), -2, int)
        for k, indices in enumerate(clusters):
            label[indices] = k
        above = np.flatnonzero(point_cluster == -2)
        d, nearest = cKDTree(voxels).query(full[above], k=1, distance_upper_bound=tolerance)
        ok = np.isfinite(d)
        point_cluster[above[ok]] = label[nearest[ok]]
    timings["total"] = time.perf_counter() - start
    return Segmentation(voxels_world=voxels, clusters=clusters, plane=plane, noise_sigma_m=sigma, band_m=band,
                        tolerance_m=tolerance, points_world=full, point_height_m=height, point_cluster=point_cluster,
                        margin_m=sp.subscene_margin_m, timings_s=timings)
