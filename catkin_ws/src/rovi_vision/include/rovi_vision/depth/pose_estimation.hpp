// Depth-based pose estimation: preprocessing stages, features, RANSAC registration and ICP.
// The public interface uses Eigen clouds only; PCL stays inside the implementation files.
#pragma once

#include <memory>

#include "rovi_vision/depth/types.hpp"

namespace rovi_vision {
namespace depth {

// ---- Preprocessing stages: each takes a cloud and returns the kept points. ----
/// Drops non-finite points.
Cloud remove_non_finite(const Cloud& cloud);
Cloud crop_box(const Cloud& cloud, const CropBoxParams& params);
Cloud voxel_grid(const Cloud& cloud, const VoxelGridParams& params);
Cloud remove_statistical_outliers(const Cloud& cloud, const OutlierParams& params);
/// plane_coefficients (a, b, c, d with n = (a, b, c) unit, n.axis > 0) is set to NaN if no plane was found;
/// noise_sigma_m to the plane's noise estimate (NaN without a plane or with noise_band_m = 0).
Cloud remove_plane(const Cloud& cloud, const PlaneParams& params, Eigen::Vector4f* plane_coefficients = nullptr,
                   double* noise_sigma_m = nullptr);

/// Runs the enabled stages in params.order after removing non-finite points. timings_s (optional)
/// receives one entry per stage run.
Cloud preprocess(const Cloud& cloud, const PreprocessParams& params,
                 std::vector<std::pair<std::string, double>>* timings_s = nullptr);

// ---- Features ----
/// Unit normals, flipped toward viewpoint_m (orient_outward: away from the cloud's centroid instead,
/// for complete models). Points without enough neighbours get NaN normals.
Cloud estimate_normals(const Cloud& cloud, float radius_m, const Eigen::Vector3f& viewpoint_m, bool orient_outward,
                       int num_threads = 1);
/// FPFH (33 columns) or spin-image descriptors, one row per point (NaN rows where undefined).
Descriptors compute_descriptors(const Cloud& cloud, const Cloud& normals, const FeatureParams& params,
                                int num_threads = 1);

// ---- The whole estimator ----
/// Built once per model (the model is voxelised and its normals and descriptors are computed here),
/// then estimate() runs preprocessing, features, RANSAC and ICP on a scene. estimate() is const and
/// may be called from several threads.
class DepthPoseEstimator {
 public:
  /// model_xyz_obj: the model cloud in the object frame. Throws std::invalid_argument for an empty or
  /// non-finite model or invalid parameters.
  DepthPoseEstimator(const Cloud& model_xyz_obj, const EstimatorParams& params);
  ~DepthPoseEstimator();
  DepthPoseEstimator(const DepthPoseEstimator&) = delete;
  DepthPoseEstimator& operator=(const DepthPoseEstimator&) = delete;

  /// scene_xyz_world: the sensor cloud in the world frame (NaN points allowed).
  PoseResult estimate(const Cloud& scene_xyz_world) const;

  const EstimatorParams& params() const;
  /// The voxelised model used for registration (object frame).
  Cloud model_cloud() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Checks ranges; throws std::invalid_argument naming the offending field.
void validate(const EstimatorParams& params);

}  // namespace depth
}  // namespace rovi_vision
