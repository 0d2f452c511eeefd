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

/// Replace the points in each cubic voxel by their centroid.
struct VoxelGridParams {
  bool enabled = true;
  float leaf_m = 0.01f;
};

/// Statistical outlier removal (mean_k neighbours, stddev_mul): configured and used as is (params.hpp).
using OutlierParams = config::OutlierParams;

/// RANSAC fit of the support plane (normal within eps_angle_rad of axis) and removal of its inliers
/// and, if remove_below, of every point below the plane plus distance_m.
struct PlaneParams {
  bool enabled = true;
  double distance_m = 0.01;
  int max_iterations = 200;
  Eigen::Vector3f axis{0.0f, 0.0f, 1.0f};
  double eps_angle_rad = 0.1745;  // 10 deg
  bool remove_below = true;
  int min_inliers = 50;           // fewer inliers: no plane is removed (PCL's RANSAC uses a fixed seed)
  /// Noise estimate: sigma = 1.4826 MAD of the signed distances of the points within noise_band_m of
  /// the fitted plane (0 disables it). The removal band is then max(distance_m, noise_distance_k sigma).
  double noise_band_m = 0.05;
  double noise_distance_k = 3.0;
};

enum class StageKind { crop_box = 0, voxel_grid = 1, outlier_removal = 2, plane_removal = 3 };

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

struct FeatureParams {
  float normal_radius_m = 0.025f;
  float feature_radius_m = 0.05f;
  DescriptorKind descriptor = DescriptorKind::fpfh;
  int spin_image_width = 8;  // 8 gives PCL's 153-bin spin image
  /// Scene normals are flipped toward this point (the sensor origin, in the scene's frame).
  Eigen::Vector3f viewpoint_m{0.4f, 1.96f, 1.28f};
  /// Scene descriptors are computed only at keypoints, one per cubic cell of this size (the point
  /// nearest the cell's first point in cloud order), over the whole cluster as the search surface.
  /// <= 0: every point is a keypoint.
  float keypoint_leaf_m = 0.0f;
  /// At most this many correspondences (the smallest descriptor distances) enter RANSAC; 0: all.
  int max_correspondences = 0;
};

// ----------------------------------------------------------------------------------------------
// Registration.

struct RansacParams {
  int max_iterations = 100000;     // cap over all threads
  double confidence = 0.999;       // early stop once this probability of an all-inlier sample is reached
  float inlier_distance_m = 0.01f;
  float edge_ratio_min = 0.7f;     // triangle similarity: scene/model edge-length ratios
  float edge_ratio_max = 1.3f;
  float min_edge_m = 0.02f;        // reject near-degenerate samples
  /// Scene prior (report §4: the object stands upright): reject hypotheses whose object z axis is
  /// tilted from up_axis by more than max_tilt_rad (>= pi disables the check).
  float max_tilt_rad = 0.35f;
  Eigen::Vector3f up_axis{0.0f, 0.0f, 1.0f};
  int batch_iterations = 4096;     // iterations per chunk (own seeded generator); 8 chunks per round
  std::uint64_t seed = 0;
};

enum class IcpMethod { point_to_point = 0, point_to_plane = 1 };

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
struct ClusterParams {
  bool enabled = true;
  float tolerance_m = 0.02f;
  double tolerance_k = 1.0;
  int min_points = 30;
  int max_clusters = 3;
  double max_spread_k = 1.6;
  double height_margin_m = 0.03;
};

/// Noise-aware thresholds from the support-plane noise estimate, as configured (params.hpp).
using NoiseAdaptationParams = config::NoiseAdaptationParams;

struct IcpParams {
  bool enabled = true;
  IcpMethod method = IcpMethod::point_to_plane;
  float max_correspondence_distance_m = 0.03f;
  int max_iterations = 10;
  double transformation_epsilon = 1e-9;
  /// Leaf of the finer scene and model clouds used for refinement (<= 0: use the registration clouds).
  float leaf_m = 0.003f;
  /// Normal radius on the finer model cloud (point-to-plane).
  float normal_radius_m = 0.0075f;
};

struct AcceptanceParams {
  int min_scene_points = 30;       // after preprocessing
  double min_fitness = 0.75;       // share of the sensor-facing model points explained by the scene
  /// A model point is explained by a point of the finer (ICP leaf) scene within this distance,
  /// scaled like the inlier distance under noise.
  double fitness_distance_m = 0.005;
  int min_inliers = 30;
  double max_inlier_rmse_m = 0.0055;  // RMS distance of the explained scene points to the model
  /// A model point counts as sensor-facing when cos(normal, direction to the viewpoint) exceeds this.
  double min_view_cos = 0.15;
};

struct EstimatorParams {
  int num_threads = 2;             // normals, descriptors and RANSAC; results depend on seed and this
  PreprocessParams preprocess;
  float model_leaf_m = 0.01f;      // model voxel leaf (the same voxel as the scene)
  FeatureParams features;
  RansacParams ransac;
  IcpParams icp;
  UprightParams upright;
  ClusterParams cluster;
  NoiseAdaptationParams noise;
  AcceptanceParams acceptance;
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
