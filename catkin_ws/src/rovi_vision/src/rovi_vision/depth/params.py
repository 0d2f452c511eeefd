"""Parameter dataclasses of the depth pose-estimation pipeline, one per stage.

Every length is derived from one voxel size, ``DepthPoseParams.voxel_m``: stage fields ending in
``_voxels`` are multiples of it (as in Open3D's global-registration pipeline). Absolute quantities
(the crop box, the sensor viewpoint) are in metres in the world frame. Each dataclass has
``validate()`` (raises ValueError naming the field), so ``ros_utils.params.load_config`` can fill
and check them from YAML or ROS parameters.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Optional, Tuple

from rovi_vision import _core

STAGE_NAMES = ("crop_box", "voxel_grid", "outlier_removal", "plane_removal")
DESCRIPTORS = ("fpfh", "spin_image")
ICP_METHODS = ("point_to_point", "point_to_plane")


def _require(condition: bool, message: str) -> None:
    if not condition:
        raise ValueError(message)


def _finite(*values) -> bool:
    return all(isinstance(v, (int, float)) and math.isfinite(v) for v in values)


def _require_above(section: str, params, *names: str, or_equal: bool = False) -> None:
    """Each named field of ``params`` is a finite number > 0 (``or_equal``: >= 0)."""
    for name in names:
        value = getattr(params, name)
        ok = _finite(value) and (value >= 0 if or_equal else value > 0)
        _require(ok, f"{section}: {name} must be {'>=' if or_equal else '>'} 0, got {value!r}")


@dataclasses.dataclass
class CropBoxParams:
    """Keep the world-frame points inside [min_xyz_m, max_xyz_m]. The default is the pick area
    (spec §1.2) from 5 mm below the pad top (z 0.750 m) up to 1.5 m."""

    enabled: bool = True
    min_xyz_m: Tuple[float, float, float] = (0.0, 0.90, 0.745)
    max_xyz_m: Tuple[float, float, float] = (0.80, 1.40, 1.50)

    def validate(self) -> None:
        _require(len(self.min_xyz_m) == 3 and len(self.max_xyz_m) == 3, "crop_box: min/max_xyz_m need 3 values")
        _require(_finite(*self.min_xyz_m, *self.max_xyz_m), "crop_box: min/max_xyz_m must be finite")
        _require(all(a < b for a, b in zip(self.min_xyz_m, self.max_xyz_m)),
                 f"crop_box: min_xyz_m {self.min_xyz_m} must be below max_xyz_m {self.max_xyz_m}")


@dataclasses.dataclass
class VoxelGridParams:
    """Voxel-grid downsampling of the scene at one voxel (the model always uses one voxel)."""

    enabled: bool = True

    def validate(self) -> None:
        pass


@dataclasses.dataclass
class OutlierParams:
    """Statistical outlier removal (report §4.1: mean_k 20, stddev multiplier 2.0)."""

    enabled: bool = True
    mean_k: int = 20
    stddev_mul: float = 2.0

    def validate(self) -> None:
        _require(self.mean_k >= 1, f"outlier_removal: mean_k must be >= 1, got {self.mean_k}")
        _require_above("outlier_removal", self, "stddev_mul")


@dataclasses.dataclass
class PlaneParams:
    """RANSAC fit of the table plane (normal within eps_angle_rad of axis) and removal of the points
    within distance_voxels of it and, if remove_below, of everything under it. The plane also gives
    the scene's noise: sigma = 1.4826 MAD of the distances of the points within noise_band_m of it
    (0 disables the estimate); the removal band widens to noise_distance_k * sigma when larger."""

    enabled: bool = True
    distance_voxels: float = 1.0
    max_iterations: int = 200
    axis: Tuple[float, float, float] = (0.0, 0.0, 1.0)
    eps_angle_rad: float = math.radians(10.0)
    remove_below: bool = True
    min_inliers: int = 50
    noise_band_m: float = 0.05
    noise_distance_k: float = 3.0

    def validate(self) -> None:
        _require_above("plane_removal", self, "distance_voxels")
        _require(self.max_iterations >= 1, "plane_removal: max_iterations must be >= 1")
        _require(len(self.axis) == 3 and _finite(*self.axis) and any(a != 0 for a in self.axis),
                 f"plane_removal: axis must be a finite non-zero 3-vector, got {self.axis}")
        _require(_finite(self.eps_angle_rad) and 0 <= self.eps_angle_rad < math.pi / 2,
                 f"plane_removal: eps_angle_rad must be in [0, pi/2), got {self.eps_angle_rad}")
        _require(self.min_inliers >= 3, "plane_removal: min_inliers must be >= 3")
        _require_above("plane_removal", self, "noise_band_m", "noise_distance_k", or_equal=True)


@dataclasses.dataclass
class PreprocessParams:
    """The preprocessing chain. The default order voxelises right after the crop, so that the plane
    fit and outlier removal run on a few thousand points instead of tens of thousands, and removes
    outliers after the plane: on the whole voxelised scene the statistic strips the edges of thin
    structures (a carton face seen face-on lost half its voxels); on the objects alone it only
    removes strays."""

    order: Tuple[str, ...] = ("crop_box", "voxel_grid", "plane_removal", "outlier_removal")
    crop_box: CropBoxParams = dataclasses.field(default_factory=CropBoxParams)
    voxel_grid: VoxelGridParams = dataclasses.field(default_factory=VoxelGridParams)
    outlier_removal: OutlierParams = dataclasses.field(default_factory=OutlierParams)
    plane_removal: PlaneParams = dataclasses.field(default_factory=PlaneParams)

    def validate(self) -> None:
        unknown = [s for s in self.order if s not in STAGE_NAMES]
        _require(not unknown, f"preprocess: unknown stage(s) {unknown}; stages are {list(STAGE_NAMES)}")
        _require(len(set(self.order)) == len(self.order), f"preprocess: a stage appears twice in {self.order}")
        for stage in (self.crop_box, self.voxel_grid, self.outlier_removal, self.plane_removal):
            stage.validate()


@dataclasses.dataclass
class FeatureParams:
    """Normals (scene: toward viewpoint_xyz_m, the sensor origin in the world; model: outward) and
    descriptors: FPFH (33 bins) or spin images (153 bins, image width 8, as in the report). Scene
    descriptors are computed at keypoints only, one per cube of keypoint_leaf_voxels (0: at every
    point), over the whole cluster as the search surface; at most max_correspondences of them (the
    smallest descriptor distances; 0: all) enter RANSAC. Both bound the work when noise multiplies the
    points that survive preprocessing."""

    descriptor: str = "fpfh"
    normal_radius_voxels: float = 2.5
    feature_radius_voxels: float = 5.0
    viewpoint_xyz_m: Tuple[float, float, float] = (0.4, 1.96, 1.28)
    keypoint_leaf_voxels: float = 3.0
    max_correspondences: int = 100

    def validate(self) -> None:
        _require(self.descriptor in DESCRIPTORS,
                 f"features: descriptor must be one of {list(DESCRIPTORS)}, got {self.descriptor!r}")
        _require_above("features", self, "normal_radius_voxels", "feature_radius_voxels")
        _require(len(self.viewpoint_xyz_m) == 3 and _finite(*self.viewpoint_xyz_m),
                 f"features: viewpoint_xyz_m must be 3 finite values, got {self.viewpoint_xyz_m}")
        _require_above("features", self, "keypoint_leaf_voxels", or_equal=True)
        _require(isinstance(self.max_correspondences, int) and self.max_correspondences >= 0,
                 f"features: max_correspondences must be an integer >= 0 (0: all), got {self.max_correspondences!r}")


@dataclasses.dataclass
class RansacParams:
    """RANSAC on 3 descriptor correspondences per iteration: every edge-length ratio of the scene and
    model triangles within edge_ratio_range, Kabsch, the sample consistent with its own transform,
    the object's z axis within max_tilt_rad of up_axis (the report's upright-object assumption;
    >= pi disables it), inliers by kd-tree within inlier_voxels; stops at the confidence or after
    max_iterations. Seeded: the same seed and num_threads give the same result. Under the upright
    prior RANSAC is one of two hypothesis sources (UprightParams: the yaw search), so its budget is
    small; without the prior (or with the search off) raise max_iterations (e.g. 30000)."""

    max_iterations: int = 2000
    confidence: float = 0.999
    inlier_voxels: float = 1.0
    edge_ratio_range: Tuple[float, float] = (0.7, 1.3)
    min_edge_voxels: float = 2.0
    max_tilt_rad: float = math.radians(20.0)
    up_axis: Tuple[float, float, float] = (0.0, 0.0, 1.0)
    batch_iterations: int = 4096
    seed: int = 0

    def validate(self) -> None:
        _require(self.max_iterations >= 1, "ransac: max_iterations must be >= 1")
        _require(_finite(self.confidence) and 0 < self.confidence < 1, "ransac: confidence must be in (0, 1)")
        _require_above("ransac", self, "inlier_voxels")
        lo, hi = self.edge_ratio_range
        _require(_finite(lo, hi) and 0 < lo <= 1 <= hi,
                 f"ransac: edge_ratio_range must satisfy 0 < lo <= 1 <= hi, got {self.edge_ratio_range}")
        _require_above("ransac", self, "min_edge_voxels", "max_tilt_rad", or_equal=True)
        _require(len(self.up_axis) == 3 and _finite(*self.up_axis) and any(a != 0 for a in self.up_axis),
                 f"ransac: up_axis must be a finite non-zero 3-vector, got {self.up_axis}")
        _require(self.batch_iterations >= 1, "ransac: batch_iterations must be >= 1")
        _require(0 <= self.seed < 2**64, f"ransac: seed must be in [0, 2^64), got {self.seed}")


@dataclasses.dataclass
class IcpParams:
    """ICP refinement on finer clouds (leaf_voxels; 0 uses the registration clouds), correspondences
    within max_correspondence_voxels, at most max_iterations."""

    enabled: bool = True
    method: str = "point_to_plane"
    max_correspondence_voxels: float = 3.0
    max_iterations: int = 10
    transformation_epsilon: float = 1e-9
    leaf_voxels: float = 0.3
    normal_radius_voxels: float = 0.75

    def validate(self) -> None:
        _require(self.method in ICP_METHODS, f"icp: method must be one of {list(ICP_METHODS)}, got {self.method!r}")
        _require_above("icp", self, "max_correspondence_voxels")
        _require(self.max_iterations >= 1, "icp: max_iterations must be >= 1")
        _require_above("icp", self, "transformation_epsilon", "leaf_voxels", or_equal=True)
        _require_above("icp", self, "normal_radius_voxels")


@dataclasses.dataclass
class UprightParams:
    """The scene prior of the report (§4): the object stands upright on the support plane. Every
    RANSAC hypothesis and the final pose are snapped to it (the object's z axis along the plane
    normal, or up_axis without a plane; with on_support_plane, its origin on the plane), and ICP
    then solves only x, y and the yaw (plus z without a plane). ICP starts from the RANSAC pose and
    from its turns about the object's z axis by k * yaw_start_step_rad (k < yaw_starts): for the
    milk's near-square footprint the 90-degree turn fits almost as well as the truth, so the refined
    candidate with the largest two-way overlap (explained model and scene points) is kept.

    The prior reduces the pose to x, y and the yaw, so besides RANSAC each cluster also gets a yaw
    search: yaw_search_starts yaws evenly over the model's symmetry period (360 deg / symmetry order),
    each placed so that the centroid of the model points that would face the sensor lies on the
    cluster's centroid. This finds the face-on views (one flat face and the roof visible) where
    descriptors of the flat face are uninformative and no RANSAC sample is consistent. Every candidate
    gets coarse_iterations of x/y/yaw ICP on the registration cloud (at most coarse_max_points of its
    points, an even stride; 0: all) and a cheap two-way overlap; the
    refine_candidates best distinct ones get the full ICP and score. yaw_search_starts 0 disables the
    search; ransac_enabled false leaves the search alone (no descriptors)."""

    enabled: bool = True
    on_support_plane: bool = True
    yaw_starts: int = 2
    yaw_start_step_rad: float = math.pi / 2
    yaw_search_starts: int = 12
    coarse_iterations: int = 4
    coarse_max_points: int = 300
    refine_candidates: int = 2
    ransac_enabled: bool = True

    def validate(self) -> None:
        _require(isinstance(self.yaw_starts, int) and self.yaw_starts >= 1,
                 f"upright: yaw_starts must be an integer >= 1, got {self.yaw_starts!r}")
        _require(_finite(self.yaw_start_step_rad), "upright: yaw_start_step_rad must be finite")
        for name in ("yaw_search_starts", "coarse_iterations", "coarse_max_points"):
            value = getattr(self, name)
            _require(isinstance(value, int) and value >= 0, f"upright: {name} must be an integer >= 0, got {value!r}")
        _require(isinstance(self.refine_candidates, int) and self.refine_candidates >= 1,
                 f"upright: refine_candidates must be an integer >= 1, got {self.refine_candidates!r}")


@dataclasses.dataclass
class ClusterParams:
    """Euclidean clustering of the preprocessed (above-plane) scene, so that features and registration
    see only object-sized regions. Points within max(tolerance_voxels * voxel, tolerance_k * sigma) of
    each other join a cluster (sigma: the plane's noise estimate). A cluster of at least min_points
    points is registered when its size is plausible for the model: the standard deviation of its
    points along their main horizontal axis at most max_spread_k * sqrt(d^2 / 12 + sigma^2) (d: the
    model's footprint diameter; d / sqrt(12) is the spread of a segment of length d) and its top at
    most the model height + max(height_margin_m, 3 sigma) above the plane. This rejects the noise
    slabs and strays of empty scenes. The max_clusters largest plausible clusters are registered and
    the best scoring one wins. Without a support plane the whole scene is one cluster."""

    enabled: bool = True
    tolerance_voxels: float = 2.0
    tolerance_k: float = 1.0
    min_points: int = 30
    max_clusters: int = 3
    max_spread_k: float = 1.6
    height_margin_m: float = 0.03

    def validate(self) -> None:
        _require_above("cluster", self, "tolerance_voxels")
        _require_above("cluster", self, "tolerance_k", or_equal=True)
        for name in ("min_points", "max_clusters"):
            value = getattr(self, name)
            _require(isinstance(value, int) and value >= 1, f"cluster: {name} must be an integer >= 1, got {value!r}")
        _require_above("cluster", self, "max_spread_k")
        _require_above("cluster", self, "height_margin_m", or_equal=True)


@dataclasses.dataclass
class NoiseAdaptationParams:
    """Thresholds scaled by the noise sigma estimated on the support plane (PlaneParams): the inlier
    distance of RANSAC and scoring becomes max(inlier_voxels * voxel, inlier_k * sigma), the
    acceptance RMSE limit max(max_rmse_voxels * voxel, rmse_k * sigma) and the ICP correspondence
    distance max(max_correspondence_voxels * voxel, icp_k * sigma). A clean cloud (sigma ~ 0) keeps
    the voxel-based values. Each cluster is registered (descriptors, RANSAC, ranking of the
    hypotheses) on a voxel grid of max(voxel, leaf_k * sigma): under noise the voxels of a surface
    fill a shell a few sigma thick, which multiplies the points without adding information."""

    enabled: bool = True
    leaf_k: float = 2.0
    inlier_k: float = 2.0
    rmse_k: float = 1.5
    icp_k: float = 3.0

    def validate(self) -> None:
        _require_above("noise", self, "leaf_k", "inlier_k", "rmse_k", "icp_k", or_equal=True)


@dataclasses.dataclass
class AcceptanceParams:
    """An estimate is 'found' when at least min_fitness of the model points that face the sensor
    (cos > min_view_cos) and lie above the removed plane band have a point of the finer (ICP leaf)
    scene within fitness_voxels, at least min_inliers do, and the explained registration-scene points
    lie within max_rmse_voxels (RMS) of the model. Under noise both distances grow with the plane's
    noise estimate (NoiseAdaptationParams). Measured on sim-rendered Kinect clouds of the real milk
    model: the milk scores 0.80 (face-on view) to 0.97; a bottle-sized cylinder is rejected."""

    min_scene_points: int = 30
    min_fitness: float = 0.75
    fitness_voxels: float = 0.5
    min_inliers: int = 30
    max_rmse_voxels: float = 0.55
    min_view_cos: float = 0.15

    def validate(self) -> None:
        _require(self.min_scene_points >= 3, "acceptance: min_scene_points must be >= 3")
        _require(_finite(self.min_fitness) and 0 <= self.min_fitness <= 1, "acceptance: min_fitness must be in [0, 1]")
        _require(self.min_inliers >= 0, "acceptance: min_inliers must be >= 0")
        _require_above("acceptance", self, "fitness_voxels", "max_rmse_voxels")
        _require(_finite(self.min_view_cos) and -1 <= self.min_view_cos < 1,
                 "acceptance: min_view_cos must be in [-1, 1)")


@dataclasses.dataclass
class DepthPoseParams:
    """All parameters of the depth pipeline. symmetry_order overrides the model's rotational
    symmetry about z (None: the model's own, e.g. 2 for the milk)."""

    voxel_m: float = 0.01
    num_threads: int = 2
    preprocess: PreprocessParams = dataclasses.field(default_factory=PreprocessParams)
    features: FeatureParams = dataclasses.field(default_factory=FeatureParams)
    ransac: RansacParams = dataclasses.field(default_factory=RansacParams)
    icp: IcpParams = dataclasses.field(default_factory=IcpParams)
    upright: UprightParams = dataclasses.field(default_factory=UprightParams)
    cluster: ClusterParams = dataclasses.field(default_factory=ClusterParams)
    noise: NoiseAdaptationParams = dataclasses.field(default_factory=NoiseAdaptationParams)
    acceptance: AcceptanceParams = dataclasses.field(default_factory=AcceptanceParams)
    symmetry_order: Optional[int] = None

    def validate(self) -> None:
        _require(_finite(self.voxel_m) and self.voxel_m > 0, f"voxel_m must be > 0, got {self.voxel_m}")
        _require(1 <= self.num_threads <= 256, f"num_threads must be in [1, 256], got {self.num_threads}")
        _require(self.symmetry_order is None or self.symmetry_order >= 0,
                 f"symmetry_order must be None or >= 0 (0: continuous), got {self.symmetry_order}")
        for part in (self.preprocess, self.features, self.ransac, self.icp, self.upright, self.cluster, self.noise,
                     self.acceptance):
            part.validate()

    def to_core(self) -> "_core.EstimatorParams":
        """The C++ parameters, with every radius resolved from voxel_m."""
        self.validate()
        v = self.voxel_m
        core = _core.EstimatorParams()
        core.num_threads = self.num_threads
        pre = core.preprocess
        pre.order = [getattr(_core.StageKind, name) for name in self.preprocess.order]
        p = self.preprocess
        pre.crop_box.enabled = p.crop_box.enabled
        pre.crop_box.min_m = list(p.crop_box.min_xyz_m)
        pre.crop_box.max_m = list(p.crop_box.max_xyz_m)
        pre.voxel_grid.enabled = p.voxel_grid.enabled
        pre.voxel_grid.leaf_m = v
        pre.outlier_removal.enabled = p.outlier_removal.enabled
        pre.outlier_removal.mean_k = p.outlier_removal.mean_k
        pre.outlier_removal.stddev_mul = p.outlier_removal.stddev_mul
        pl = p.plane_removal
        pre.plane_removal.enabled = pl.enabled
        pre.plane_removal.distance_m = pl.distance_voxels * v
        pre.plane_removal.max_iterations = pl.max_iterations
        pre.plane_removal.axis = list(pl.axis)
        pre.plane_removal.eps_angle_rad = pl.eps_angle_rad
        pre.plane_removal.remove_below = pl.remove_below
        pre.plane_removal.min_inliers = pl.min_inliers
        pre.plane_removal.noise_band_m = pl.noise_band_m
        pre.plane_removal.noise_distance_k = pl.noise_distance_k
        core.model_leaf_m = v
        f = self.features
        core.features.descriptor = getattr(_core.DescriptorKind, f.descriptor)
        core.features.normal_radius_m = f.normal_radius_voxels * v
        core.features.feature_radius_m = f.feature_radius_voxels * v
        core.features.viewpoint_m = list(f.viewpoint_xyz_m)
        core.features.keypoint_leaf_m = f.keypoint_leaf_voxels * v
        core.features.max_correspondences = f.max_correspondences
        r = self.ransac
        core.ransac.max_iterations = r.max_iterations
        core.ransac.confidence = r.confidence
        core.ransac.inlier_distance_m = r.inlier_voxels * v
        core.ransac.edge_ratio_min, core.ransac.edge_ratio_max = r.edge_ratio_range
        core.ransac.min_edge_m = r.min_edge_voxels * v
        core.ransac.max_tilt_rad = r.max_tilt_rad
        core.ransac.up_axis = list(r.up_axis)
        core.ransac.batch_iterations = r.batch_iterations
        core.ransac.seed = r.seed
        i = self.icp
        core.icp.enabled = i.enabled
        core.icp.method = getattr(_core.IcpMethod, i.method)
        core.icp.max_correspondence_distance_m = i.max_correspondence_voxels * v
        core.icp.max_iterations = i.max_iterations
        core.icp.transformation_epsilon = i.transformation_epsilon
        core.icp.leaf_m = i.leaf_voxels * v
        core.icp.normal_radius_m = i.normal_radius_voxels * v
        core.upright.enabled = self.upright.enabled
        core.upright.on_support_plane = self.upright.on_support_plane
        core.upright.yaw_starts = self.upright.yaw_starts
        core.upright.yaw_start_step_rad = self.upright.yaw_start_step_rad
        core.upright.yaw_search_starts = self.upright.yaw_search_starts
        core.upright.coarse_iterations = self.upright.coarse_iterations
        core.upright.coarse_max_points = self.upright.coarse_max_points
        core.upright.refine_candidates = self.upright.refine_candidates
        core.upright.ransac_enabled = self.upright.ransac_enabled
        c = self.cluster
        core.cluster.enabled = c.enabled
        core.cluster.tolerance_m = c.tolerance_voxels * v
        core.cluster.tolerance_k = c.tolerance_k
        core.cluster.min_points = c.min_points
        core.cluster.max_clusters = c.max_clusters
        core.cluster.max_spread_k = c.max_spread_k
        core.cluster.height_margin_m = c.height_margin_m
        core.noise.enabled = self.noise.enabled
        core.noise.leaf_k = self.noise.leaf_k
        core.noise.inlier_k = self.noise.inlier_k
        core.noise.rmse_k = self.noise.rmse_k
        core.noise.icp_k = self.noise.icp_k
        a = self.acceptance
        core.acceptance.min_scene_points = a.min_scene_points
        core.acceptance.min_fitness = a.min_fitness
        core.acceptance.fitness_distance_m = a.fitness_voxels * v
        core.acceptance.min_inliers = a.min_inliers
        core.acceptance.min_view_cos = a.min_view_cos
        core.acceptance.max_inlier_rmse_m = a.max_rmse_voxels * v
        _core.validate(core)
        return core
