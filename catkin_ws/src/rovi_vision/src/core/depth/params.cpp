// Parameter validation and status names (no PCL here: this file compiles fast).
#include <cmath>
#include <stdexcept>
#include <string>

#include "rovi_vision/depth/pose_estimation.hpp"

namespace rovi_vision {
namespace depth {

const char* status_name(Status status) {
  switch (status) {
    case Status::found: return "found";
    case Status::empty_input: return "empty_input";
    case Status::no_finite_points: return "no_finite_points";
    case Status::empty_crop: return "empty_crop";
    case Status::too_few_points: return "too_few_points";
    case Status::no_hypothesis: return "no_hypothesis";
    case Status::low_score: return "low_score";
  }
  return "unknown";
}

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("rovi_vision.depth parameters: " + what);
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

void validate(const EstimatorParams& p) {
  const PreprocessParams& pre = p.preprocess;
  require(pre.crop_box.min_m.allFinite() && pre.crop_box.max_m.allFinite() &&
              (pre.crop_box.min_m.array() < pre.crop_box.max_m.array()).all(),
          "crop_box.min_m must be finite and below crop_box.max_m in every axis");
  require(positive(pre.voxel_grid.leaf_m), "voxel_grid.leaf_m must be > 0");
  require(pre.outlier_removal.mean_k >= 1, "outlier_removal.mean_k must be >= 1");
  require(positive(pre.outlier_removal.stddev_mul), "outlier_removal.stddev_mul must be > 0");
  require(positive(pre.plane_removal.distance_m), "plane_removal.distance_m must be > 0");
  require(pre.plane_removal.max_iterations >= 1, "plane_removal.max_iterations must be >= 1");
  const Eigen::Vector3f plane_axis = to_vector3f(pre.plane_removal.axis);
  require(plane_axis.allFinite() && plane_axis.norm() > 0.0f,
          "plane_removal.axis must be a non-zero vector");
  require(std::isfinite(pre.plane_removal.eps_angle_rad) && pre.plane_removal.eps_angle_rad >= 0.0 &&
              pre.plane_removal.eps_angle_rad < M_PI / 2,
          "plane_removal.eps_angle_rad must be in [0, pi/2)");
  require(pre.plane_removal.min_inliers >= 3, "plane_removal.min_inliers must be >= 3");
  require(std::isfinite(pre.plane_removal.noise_band_m) && pre.plane_removal.noise_band_m >= 0.0,
          "plane_removal.noise_band_m must be >= 0 (0 disables the noise estimate)");
  require(std::isfinite(pre.plane_removal.noise_distance_k) && pre.plane_removal.noise_distance_k >= 0.0,
          "plane_removal.noise_distance_k must be >= 0");
  require(p.upright.yaw_starts >= 1, "upright.yaw_starts must be >= 1");
  require(std::isfinite(p.upright.yaw_start_step_rad), "upright.yaw_start_step_rad must be finite");
  require(p.upright.yaw_search_starts >= 0, "upright.yaw_search_starts must be >= 0 (0: no yaw search)");
  require(positive(p.upright.yaw_search_period_rad), "upright.yaw_search_period_rad must be > 0");
  require(p.upright.coarse_iterations >= 0, "upright.coarse_iterations must be >= 0");
  require(p.upright.coarse_max_points >= 0, "upright.coarse_max_points must be >= 0 (0: all)");
  require(p.upright.refine_candidates >= 1, "upright.refine_candidates must be >= 1");
  const ClusterParams& c = p.cluster;
  require(positive(c.tolerance_m), "cluster.tolerance_m must be > 0");
  require(std::isfinite(c.tolerance_k) && c.tolerance_k >= 0.0, "cluster.tolerance_k must be >= 0");
  require(c.min_points >= 1, "cluster.min_points must be >= 1");
  require(c.max_clusters >= 1, "cluster.max_clusters must be >= 1");
  require(positive(c.max_spread_k), "cluster.max_spread_k must be > 0");
  require(std::isfinite(c.height_margin_m) && c.height_margin_m >= 0.0, "cluster.height_margin_m must be >= 0");
  require(std::isfinite(p.features.keypoint_leaf_m), "features.keypoint_leaf_m must be finite (<= 0: every point)");
  require(p.features.max_correspondences >= 0, "features.max_correspondences must be >= 0 (0: all)");
  for (const double k : {p.noise.leaf_k, p.noise.inlier_k, p.noise.rmse_k, p.noise.icp_k}) {
    require(std::isfinite(k) && k >= 0.0, "noise.leaf_k, noise.inlier_k, noise.rmse_k and noise.icp_k must be >= 0");
  }
  require(positive(p.model_leaf_m), "model_leaf_m must be > 0");
  require(positive(p.features.normal_radius_m), "features.normal_radius_m must be > 0");
  require(positive(p.features.feature_radius_m), "features.feature_radius_m must be > 0");
  require(p.features.spin_image_width == 8,
          "features.spin_image_width must be 8 (the 153-bin histogram compiled into the core)");
  require(p.features.viewpoint_m.allFinite(), "features.viewpoint_m must be finite");
  const RansacParams& r = p.ransac;
  require(r.max_iterations >= 1, "ransac.max_iterations must be >= 1");
  require(std::isfinite(r.confidence) && r.confidence > 0.0 && r.confidence < 1.0,
          "ransac.confidence must be in (0, 1)");
  require(positive(r.inlier_distance_m), "ransac.inlier_distance_m must be > 0");
  require(std::isfinite(r.edge_ratio_min) && std::isfinite(r.edge_ratio_max) && r.edge_ratio_min > 0.0f &&
              r.edge_ratio_min <= 1.0f && r.edge_ratio_max >= 1.0f,
          "ransac.edge_ratio_min must be in (0, 1] and ransac.edge_ratio_max >= 1");
  require(std::isfinite(r.min_edge_m) && r.min_edge_m >= 0.0f, "ransac.min_edge_m must be >= 0");
  require(p.num_threads >= 1 && p.num_threads <= 256, "num_threads must be in [1, 256]");
  const float max_tilt_rad = static_cast<float>(r.max_tilt_rad);
  require(std::isfinite(max_tilt_rad) && max_tilt_rad >= 0.0f, "ransac.max_tilt_rad must be >= 0");
  const Eigen::Vector3f up_axis = to_vector3f(r.up_axis);
  require(up_axis.allFinite() && up_axis.norm() > 0.0f, "ransac.up_axis must be a non-zero vector");
  require(r.batch_iterations >= 1, "ransac.batch_iterations must be >= 1");
  require(positive(p.icp.max_correspondence_distance_m), "icp.max_correspondence_distance_m must be > 0");
  require(p.icp.max_iterations >= 1, "icp.max_iterations must be >= 1");
  require(std::isfinite(p.icp.transformation_epsilon) && p.icp.transformation_epsilon >= 0.0,
          "icp.transformation_epsilon must be >= 0");
  require(std::isfinite(p.icp.leaf_m), "icp.leaf_m must be finite");
  require(p.acceptance.min_scene_points >= 3, "acceptance.min_scene_points must be >= 3");
  require(std::isfinite(p.acceptance.min_fitness) && p.acceptance.min_fitness >= 0.0 &&
              p.acceptance.min_fitness <= 1.0,
          "acceptance.min_fitness must be in [0, 1]");
  require(positive(p.icp.normal_radius_m), "icp.normal_radius_m must be > 0");
  require(std::isfinite(p.icp.visible_min_cos) && p.icp.visible_min_cos >= -1.0 && p.icp.visible_min_cos < 1.0,
          "icp.visible_min_cos must be in [-1, 1)");
  require(std::isfinite(p.icp.mixture_min_sigma_m) && p.icp.mixture_min_sigma_m >= 0.0,
          "icp.mixture_min_sigma_m must be >= 0");
  require(p.icp.mixture_max_iterations >= 1, "icp.mixture_max_iterations must be >= 1");
  require(p.icp.whole_model_yaw_iterations >= 0, "icp.whole_model_yaw_iterations must be >= 0");
  require(std::isfinite(p.acceptance.min_view_cos) && p.acceptance.min_view_cos >= -1.0 &&
              p.acceptance.min_view_cos < 1.0,
          "acceptance.min_view_cos must be in [-1, 1)");
  require(positive(p.acceptance.fitness_distance_m), "acceptance.fitness_distance_m must be > 0");
  require(positive(p.acceptance.max_inlier_rmse_m), "acceptance.max_inlier_rmse_m must be > 0");
  require(p.acceptance.min_inliers >= 0, "acceptance.min_inliers must be >= 0");
}

}  // namespace depth
}  // namespace rovi_vision
