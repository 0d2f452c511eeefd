// The depth pipeline's parameters as configured (YAML, ROS parameters, Python): one struct per stage,
// every length derived from one voxel size, DepthPoseParams::voxel_m. Fields ending in _voxels are
// multiples of it (as in Open3D's global-registration pipeline); absolute quantities (the crop box,
// the sensor viewpoint) are in metres in the world frame. validate() checks them once, with messages
// naming section, field and value; resolve() turns them into the core's EstimatorParams (metres).
// These structs are bound to Python directly as rovi_vision.DepthPoseParams, RansacParams, ...
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace rovi_vision {
namespace depth {

struct EstimatorParams;  // types.hpp: the resolved parameters (metres)
namespace config {

using Vec3 = std::array<double, 3>;

/// The pipeline's stage sections, declared once for both parameter sets: as configured (DepthPoseParams,
/// below) and as resolved for the core (EstimatorParams, types.hpp), each with its own stage structs.
template <class Preprocess, class Features, class Ransac, class Icp, class Upright, class Cluster, class Noise,
          class Acceptance>
struct StageParams {
  Preprocess preprocess;
  Features features;
  Ransac ransac;
  Icp icp;
  Upright upright;
  Cluster cluster;
  Noise noise;
  Acceptance acceptance;
};

/// Keep the world-frame points inside [min_xyz_m, max_xyz_m]. The default is the pick area (spec
/// §1.2) from 5 mm below the pad top (z 0.750 m) up to 1.5 m.
struct CropBoxParams {
  bool enabled = true;
  Vec3 min_xyz_m{0.0, 0.90, 0.745};
  Vec3 max_xyz_m{0.80, 1.40, 1.50};
};

/// Voxel-grid downsampling of the scene at one voxel (the model always uses one voxel).
struct VoxelGridParams {
  bool enabled = true;
};

/// Statistical outlier removal (report §4.1: mean_k 20, stddev multiplier 2.0).
struct OutlierParams {
  bool enabled = true;
  int mean_k = 20;
  double stddev_mul = 2.0;
};

/// RANSAC fit of the table plane (normal within eps_angle_rad of axis) and removal of the points
/// within distance_voxels of it and, if remove_below, of everything under it. The plane also gives
/// the scene's noise: sigma = 1.4826 MAD of the distances of the points within noise_band_m of it
/// (0 disables the estimate); the removal band widens to noise_distance_k * sigma when larger.
struct PlaneParams {
  bool enabled = true;
  double distance_voxels = 1.0;
  int max_iterations = 200;
  Vec3 axis{0.0, 0.0, 1.0};
  double eps_angle_rad = 10.0 * (M_PI / 180.0);  // as Python's math.radians(10.0)
  bool remove_below = true;
  int min_inliers = 50;
  double noise_band_m = 0.05;
  double noise_distance_k = 3.0;
};

/// The preprocessing chain. The default order voxelises right after the crop, so that the plane fit
/// and outlier removal run on a few thousand points instead of tens of thousands, and removes
/// outliers after the plane: on the whole voxelised scene the statistic strips the edges of thin
/// structures (a carton face seen face-on lost half its voxels); on the objects alone it only
/// removes strays.
struct PreprocessParams {
  std::vector<std::string> order{"crop_box", "voxel_grid", "plane_removal", "outlier_removal"};
  CropBoxParams crop_box;
  VoxelGridParams voxel_grid;
  OutlierParams outlier_removal;
  PlaneParams plane_removal;
};

/// Normals (scene: toward viewpoint_xyz_m, the sensor origin in the world; model: outward) and
/// descriptors: FPFH (33 bins) or spin images (153 bins, image width 8, as in the report). Scene
/// descriptors are computed at keypoints only, one per cube of keypoint_leaf_voxels (0: at every
/// point), over the whole cluster as the search surface; at most max_correspondences of them (the
/// smallest descriptor distances; 0: all) enter RANSAC.
struct FeatureParams {
  std::string descriptor = "fpfh";
  double normal_radius_voxels = 2.5;
  double feature_radius_voxels = 5.0;
  Vec3 viewpoint_xyz_m{0.4, 1.96, 1.28};
  double keypoint_leaf_voxels = 3.0;
  int max_correspondences = 100;
};

/// RANSAC on 3 descriptor correspondences per iteration: every edge-length ratio of the scene and
/// model triangles within edge_ratio_range, Kabsch, the sample consistent with its own transform,
/// the object's z axis within max_tilt_rad of up_axis (>= pi disables it), inliers by kd-tree within
/// inlier_voxels; stops at the confidence or after max_iterations. Seeded: the same seed and
/// num_threads give the same result. Under the upright prior RANSAC is one of two hypothesis sources
/// (UprightParams: the yaw search), so its budget is small; without the prior raise max_iterations.
struct RansacParams {
  int max_iterations = 2000;
  double confidence = 0.999;
  double inlier_voxels = 1.0;
  std::array<double, 2> edge_ratio_range{0.7, 1.3};
  double min_edge_voxels = 2.0;
  double max_tilt_rad = 20.0 * (M_PI / 180.0);  // as Python's math.radians(20.0)
  Vec3 up_axis{0.0, 0.0, 1.0};
  int batch_iterations = 4096;
  std::uint64_t seed = 0;
};

/// ICP refinement on finer clouds (leaf_voxels; 0 uses the registration clouds), correspondences
/// within max_correspondence_voxels, at most max_iterations. With visible_only, the ICP (coarse and
/// full) and the scene-to-model half of the ranking and score match the scene only to the model points
/// that face the sensor (features.viewpoint_xyz_m) at each hypothesis: cos(normal, direction to the
/// sensor) > visible_min_cos, above the removed plane band (the hidden faces would explain part of a
/// noise-thickened visible face). Method gaussian_mixture (types.hpp: EM on that visible model) refines
/// when the scene's noise sigma exceeds mixture_min_sigma_voxels: after max_iterations point_to_plane steps
/// (which settle the yaw; the candidates are ranked after them), at most mixture_max_iterations EM steps on the
/// winner, which only translate; below it, and for the coarse steps of the ranking, point_to_plane only. Measured
/// on the pose_estimation protocol at 12 mm (20 poses x 20 draws), 2 EM steps left +2.5 mm of mean y error, 3 left
/// +1.6 mm; 8 point-to-plane steps settle as 10 did (24 synthetic poses at 8 and 12 mm); the estimate then costs
/// about the CPU time of the old whole-model ICP. Nearest-point matches of a noisy scene are biased toward the sensor at
/// the object's edges: on the pose_estimation protocol at 12 mm noise the mean e_y was +11.3 mm with
/// point_to_plane on the whole model, about +7 mm with visible_only alone, about 1 mm with both. The culling applies
/// only where the scene's noise estimate exceeds mixture_min_sigma_voxels (or is unknown): below it the whole model
/// is as accurate and costs no culled kd-tree per hypothesis.
/// whole_model_yaw_iterations > 0 adds that many point-to-plane steps on the whole (uncut) model between the
/// culled ones and the EM: the hidden faces take the noise-thickened corners, which steadies the yaw (in the
/// pick-and-place loop at 12 mm noise: yaw error at most 11 deg instead of 18), at about 0.05 s more CPU; the EM
/// after them still sets the translation. 0 (the default) leaves them out.
struct IcpParams {
  bool enabled = true;
  std::string method = "gaussian_mixture";  // or point_to_plane, point_to_point (types.hpp: IcpMethod)
  double max_correspondence_voxels = 3.0;
  int max_iterations = 8;
  double transformation_epsilon = 1e-9;
  double leaf_voxels = 0.3;
  double normal_radius_voxels = 0.75;
  bool visible_only = true;
  double visible_min_cos = 0.0;
  double mixture_min_sigma_voxels = 0.5;
  int mixture_max_iterations = 3;
  int whole_model_yaw_iterations = 0;
};

/// The scene prior of the report (§4): the object stands upright on the support plane. Hypotheses
/// and the final pose are snapped to it and ICP solves only x, y and the yaw; ICP starts from the
/// RANSAC pose and its turns by k * yaw_start_step_rad (k < yaw_starts). Besides RANSAC each cluster
/// gets a yaw search of yaw_search_starts yaws over the model's symmetry period; every candidate
/// gets coarse_iterations of ICP (on at most coarse_max_points points; 0: all) and a cheap overlap,
/// and the refine_candidates best get the full ICP and score. yaw_search_starts 0 disables the
/// search; ransac_enabled false leaves the search alone (no descriptors).
struct UprightParams {
  bool enabled = true;
  bool on_support_plane = true;
  int yaw_starts = 2;
  double yaw_start_step_rad = M_PI / 2;
  int yaw_search_starts = 12;
  int coarse_iterations = 4;
  int coarse_max_points = 300;
  int refine_candidates = 2;
  bool ransac_enabled = true;
};

/// Euclidean clustering of the above-plane scene: points within max(tolerance_voxels * voxel,
/// tolerance_k * sigma) join a cluster; a cluster of at least min_points points is registered when its
/// spread is at most max_spread_k * sqrt(d^2 / 12 + sigma^2) (d: the model's footprint diameter) and
/// its top at most the model height + max(height_margin_m, 3 sigma) above the plane; the max_clusters
/// largest plausible ones are registered.
struct ClusterParams {
  bool enabled = true;
  double tolerance_voxels = 2.0;
  double tolerance_k = 1.0;
  int min_points = 30;
  int max_clusters = 3;
  double max_spread_k = 1.6;
  double height_margin_m = 0.03;
};

/// Thresholds scaled by the plane's noise estimate sigma: inlier distance max(inlier_voxels * voxel,
/// inlier_k * sigma), acceptance RMSE max(max_rmse_voxels * voxel, rmse_k * sigma), ICP distance
/// max(max_correspondence_voxels * voxel, icp_k * sigma), registration leaf max(voxel, leaf_k * sigma).
struct NoiseAdaptationParams {
  bool enabled = true;
  double leaf_k = 2.0;
  double inlier_k = 2.0;
  double rmse_k = 1.5;
  double icp_k = 3.0;
};

/// An estimate is found when at least min_fitness of the sensor-facing model points (cos >
/// min_view_cos) above the plane band have a finer-scene point within fitness_voxels, at least
/// min_inliers do, and the explained scene points lie within max_rmse_voxels (RMS) of the model.
struct AcceptanceParams {
  int min_scene_points = 30;
  double min_fitness = 0.75;
  double fitness_voxels = 0.5;
  int min_inliers = 30;
  double max_rmse_voxels = 0.55;
  double min_view_cos = 0.15;
};

/// All parameters of the depth pipeline. symmetry_order overrides the model's rotational symmetry
/// about z (none: the model's own, e.g. 2 for the milk; 0: continuous).
struct DepthPoseParams : StageParams<PreprocessParams, FeatureParams, RansacParams, IcpParams, UprightParams,
                                     ClusterParams, NoiseAdaptationParams, AcceptanceParams> {
  double voxel_m = 0.01;
  int num_threads = 2;
  std::optional<int> symmetry_order;
};

/// Each throws std::invalid_argument "<section>: <field> must be ..., got <value>" for the first bad field.
void validate(const CropBoxParams& p);
void validate(const VoxelGridParams& p);
void validate(const OutlierParams& p);
void validate(const PlaneParams& p);
void validate(const PreprocessParams& p);
void validate(const FeatureParams& p);
void validate(const RansacParams& p);
void validate(const IcpParams& p);
void validate(const UprightParams& p);
void validate(const ClusterParams& p);
void validate(const NoiseAdaptationParams& p);
void validate(const AcceptanceParams& p);
void validate(const DepthPoseParams& p);

/// The core's parameters with every length resolved from voxel_m (validates first; needs types.hpp).
EstimatorParams resolve(const DepthPoseParams& p);

}  // namespace config
}  // namespace depth
}  // namespace rovi_vision
