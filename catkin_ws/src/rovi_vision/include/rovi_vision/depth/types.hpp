// Types shared by the depth-based pose estimation core: clouds, stage parameters, results.
// Eigen only (no PCL, ROS or Python), SI units, frames in the names.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "rovi_vision/depth/params.hpp"

namespace rovi_vision {
namespace depth {

/// An (N,3) point cloud, row major, so that it maps onto a C-contiguous float32 numpy array.
using Cloud = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// An (N,D) descriptor matrix, one row per point.
using Descriptors = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// ----------------------------------------------------------------------------------------------
// Preprocessing stages (all lengths in m; every stage can be switched off).

/// Keep the points inside an axis-aligned box of the cloud's frame (the world frame in the pipeline).
struct CropBoxParams {
  bool enabled = true;
  Eigen::Vector3f min_m{0.0f, 0.90f, 0.745f};
  Eigen::Vector3f max_m{0.80f, 1.40f, 1.50f};
};

// The core's stage parameters are the configured structs (params.hpp: the fields as configured, lengths in
// voxels) plus the fields resolve() derives from them: lengths in metres, names as enums. The core reads
// the derived field where both exist; the plane axis, the RANSAC up axis and tilt it reads as configured,
// converted to float where read (to_vector3f, static_cast<float>).

/// A configured 3-vector as the core's float vector (what resolve() and the core use).
inline Eigen::Vector3f to_vector3f(const config::Vec3& v) {
  return Eigen::Vector3f(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]));
}

/// An enum's values under their configured names (params.hpp), in enum order: the one table that
/// validation, resolve() and the Python bindings use.
template <class Enum>
using EnumNames = std::vector<std::pair<std::string, Enum>>;

/// Replace the points in each cubic voxel by their centroid.
struct VoxelGridParams : config::VoxelGridParams {
  float leaf_m = 0.01f;
};

/// Statistical outlier removal (mean_k neighbours, stddev_mul): configured and used as is (params.hpp).
using OutlierParams = config::OutlierParams;

/// RANSAC fit of the support plane (normal within eps_angle_rad of axis, in the cloud's frame) and removal
/// of its inliers and, if remove_below, of every point below the plane plus distance_m. Noise estimate:
/// sigma = 1.4826 MAD of the signed distances of the points within noise_band_m of the fitted plane
/// (0 disables it); the removal band is then max(distance_m, noise_distance_k sigma). Fewer than
/// min_inliers inliers: no plane is removed (PCL's RANSAC uses a fixed seed).
struct PlaneParams : config::PlaneParams {
  double distance_m = 0.01;
};

enum class StageKind { crop_box = 0, voxel_grid = 1, outlier_removal = 2, plane_removal = 3 };
inline const EnumNames<StageKind> kStageKinds{{"crop_box", StageKind::crop_box},
                                              {"voxel_grid", StageKind::voxel_grid},
                                              {"outlier_removal", StageKind::outlier_removal},
                                              {"plane_removal", StageKind::plane_removal}};

struct PreprocessParams {
  // Outlier removal after the plane: on 1 cm voxels of the whole scene it strips the edges of thin
  // structures such as a carton's face seen face-on; on the isolated objects it only removes strays.
  std::vector<StageKind> order{StageKind::crop_box, StageKind::voxel_grid, StageKind::plane_removal,
                               StageKind::outlier_removal};
  CropBoxParams crop_box;
  VoxelGridParams voxel_grid;
  OutlierParams outlier_removal;
  PlaneParams plane_removal;
};

// ----------------------------------------------------------------------------------------------
// Features.

enum class DescriptorKind { fpfh = 0, spin_image = 1 };
inline const EnumNames<DescriptorKind> kDescriptorKinds{{"fpfh", DescriptorKind::fpfh},
                                                        {"spin_image", DescriptorKind::spin_image}};

/// Scene normals are flipped toward viewpoint_m (the sensor origin, in the scene's frame). Scene
/// descriptors are computed only at keypoints, one per cubic cell of keypoint_leaf_m (the point nearest
/// the cell's first point in cloud order), over the whole cluster as the search surface; <= 0: every
/// point is a keypoint. At most max_correspondences (the smallest descriptor distances; 0: all) enter RANSAC.
struct FeatureParams : config::FeatureParams {
  DescriptorKind descriptor_kind = DescriptorKind::fpfh;
  float normal_radius_m = 0.025f;
  float feature_radius_m = 0.05f;
  int spin_image_width = 8;  // 8 gives PCL's 153-bin spin image
  Eigen::Vector3f viewpoint_m{0.4f, 1.96f, 1.28f};
  float keypoint_leaf_m = 0.0f;
};

// ----------------------------------------------------------------------------------------------
// Registration.

/// max_iterations caps all threads; stops early once the confidence of an all-inlier sample is reached.
/// Triangle similarity: scene/model edge-length ratios in [edge_ratio_min, edge_ratio_max], edges of at
/// least min_edge_m (near-degenerate samples are rejected). Scene prior (report §4: the object stands
/// upright): hypotheses whose object z axis is tilted from up_axis by more than max_tilt_rad are rejected
/// (>= pi disables the check). batch_iterations per chunk (own seeded generator); 8 chunks per round.
struct RansacParams : config::RansacParams {
  float inlier_distance_m = 0.01f;
  float edge_ratio_min = 0.7f;
  float edge_ratio_max = 1.3f;
  float min_edge_m = 0.02f;
};

/// gaussian_mixture (under the upright prior; else PCL's point-to-point): EM on the visible model as a
/// Gaussian mixture of the scene's noise sigma, each model point weighted by the sampling density the
/// sensor gives its surface (cos of the view angle); each scene point is matched to the weighted mean of the
/// model points within 3 sigma. Nearest-point matches of a noisy scene are biased at convex edges (the points
/// that noise pushes inside go to the other face, those pushed outside stay), which moves the estimate
/// toward the sensor by a third of sigma and more.
enum class IcpMethod { point_to_point = 0, point_to_plane = 1, gaussian_mixture = 2 };
inline const EnumNames<IcpMethod> kIcpMethods{{"point_to_point", IcpMethod::point_to_point},
                                              {"point_to_plane", IcpMethod::point_to_plane},
                                              {"gaussian_mixture", IcpMethod::gaussian_mixture}};

/// The upright prior and the yaw search as configured (params.hpp), plus the model's symmetry period, which
/// the yaw search covers (set per model by the Python estimator: 2 pi / symmetry order).
struct UprightParams : config::UprightParams {
  double yaw_search_period_rad = 2.0 * M_PI;
};

/// Euclidean clustering of the preprocessed (above-plane) scene before features and registration:
/// points closer than max(tolerance_m, tolerance_k sigma) join a cluster. A cluster is a candidate
/// when it has at least min_points points and its size is plausible for the model: the standard
/// deviation of its points along their main horizontal axis at most
/// max_spread_k sqrt(d^2 / 12 + sigma^2) (d: the model's footprint diameter), and its top at most
/// the model height + max(height_margin_m, 3 sigma) above the plane. The largest max_clusters
/// candidates are registered; the best scoring one wins. Needs a support plane (else skipped).
struct ClusterParams : config::ClusterParams {
  float tolerance_m = 0.02f;
};

/// Noise-aware thresholds from the support-plane noise estimate, as configured (params.hpp).
using NoiseAdaptationParams = config::NoiseAdaptationParams;

/// Refinement on finer scene and model clouds of leaf_m (<= 0: the registration clouds), normals of
/// normal_radius_m on the finer model cloud (point-to-plane).
struct IcpParams : config::IcpParams {
  IcpMethod method_kind = IcpMethod::gaussian_mixture;
  float max_correspondence_distance_m = 0.03f;
  float leaf_m = 0.003f;
  float normal_radius_m = 0.0075f;
  double mixture_min_sigma_m = 0.005;
};

/// min_scene_points after preprocessing; min_fitness: the share of the sensor-facing model points (cos
/// (normal, direction to the viewpoint) > min_view_cos) explained by a point of the finer (ICP leaf)
/// scene within fitness_distance_m (scaled like the inlier distance under noise); max_inlier_rmse_m:
/// the RMS distance of the explained scene points to the model.
struct AcceptanceParams : config::AcceptanceParams {
  double fitness_distance_m = 0.005;
  double max_inlier_rmse_m = 0.0055;
};

struct EstimatorParams : config::StageParams<PreprocessParams, FeatureParams, RansacParams, IcpParams, UprightParams,
                                             ClusterParams, NoiseAdaptationParams, AcceptanceParams> {
  int num_threads = 2;             // normals, descriptors and RANSAC; results depend on seed and this
  float model_leaf_m = 0.01f;      // model voxel leaf (the same voxel as the scene)
};

// ----------------------------------------------------------------------------------------------
// Results.

/// KDL-style codes: 0 success, negative failure.
enum class Status {
  found = 0,
  empty_input = -1,
  no_finite_points = -2,
  empty_crop = -3,
  too_few_points = -4,
  no_hypothesis = -5,
  low_score = -6,
};

const char* status_name(Status status);

struct PoseResult {
  Status status = Status::no_hypothesis;
  std::string reason;
  Eigen::Matrix4d world_T_obj = Eigen::Matrix4d::Identity();  // proper rigid transform (det R = +1)
  /// Share of the sensor-facing model points above the removed plane band with a scene point within
  /// the (noise-adapted) inlier distance.
  double fitness = 0.0;
  double scene_inlier_ratio = 0.0; // share of preprocessed scene points within one voxel of the model
  double inlier_rmse_m = 0.0;
  int inliers = 0;
  int scene_points = 0;            // after preprocessing
  int correspondences = 0;
  int ransac_iterations = 0;
  int ransac_scored = 0;           // hypotheses that passed every check and were scored by kd-tree
  double ransac_correspondence_inlier_ratio = 0.0;
  bool icp_converged = false;
  /// Support plane (a, b, c, d), n = (a, b, c) unit along the plane axis; NaN if none was found.
  Eigen::Vector4d support_plane = Eigen::Vector4d::Constant(std::numeric_limits<double>::quiet_NaN());
  double noise_sigma_m = std::numeric_limits<double>::quiet_NaN();  // from the plane fit; NaN if none
  double inlier_distance_m = 0.0;  // the effective (noise-adapted) inlier distance
  int clusters = 0;                // candidate clusters registered (0 without clustering)
  int cluster_points = 0;          // points of the winning cluster (the whole scene without clustering)
  std::string hypothesis = "";     // where the winning pose came from: "ransac" or "yaw_search"
  std::vector<std::pair<std::string, double>> timings_s;  // stage name, wall time

  bool found() const { return status == Status::found; }
};

}  // namespace depth
}  // namespace rovi_vision
