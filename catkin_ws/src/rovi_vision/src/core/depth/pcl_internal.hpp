// Internal: PCL-typed versions of the stages, shared by the three PCL translation units.
// Not installed; never include from bindings (PCL headers compile slowly).
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/types.h>

#include <chrono>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "rovi_vision/depth/pose_estimation.hpp"

namespace rovi_vision {
namespace depth {
namespace internal {

using PointCloud = pcl::PointCloud<pcl::PointXYZ>;
using NormalCloud = pcl::PointCloud<pcl::Normal>;

PointCloud::Ptr to_pcl(const Cloud& cloud);  // keeps non-finite points, is_dense = false
Cloud from_pcl(const PointCloud& cloud);
NormalCloud::Ptr normals_to_pcl(const Cloud& normals);
Cloud normals_from_pcl(const NormalCloud& normals);

PointCloud::Ptr remove_non_finite(const PointCloud& cloud);
PointCloud::Ptr crop_box(const PointCloud::ConstPtr& cloud, const CropBoxParams& params);
PointCloud::Ptr voxel_grid(const PointCloud::ConstPtr& cloud, float leaf_m);
PointCloud::Ptr remove_statistical_outliers(const PointCloud::ConstPtr& cloud, const OutlierParams& params);
/// plane is NaN when no plane with enough inliers was found (then the cloud is returned unchanged);
/// noise_sigma_m is the plane's noise estimate (NaN if none) and band_m the removal band used.
PointCloud::Ptr remove_plane(const PointCloud::ConstPtr& cloud, const PlaneParams& params, Eigen::Vector4f& plane,
                             double& noise_sigma_m, double& band_m);

/// What the preprocessing chain produced besides its output.
struct PreprocessTrace {
  PointCloud::Ptr before_voxel_grid;      // the last full-resolution cloud (for refinement)
  Eigen::Vector4f plane = Eigen::Vector4f::Constant(std::numeric_limits<float>::quiet_NaN());
  double noise_sigma_m = std::numeric_limits<double>::quiet_NaN();
  double plane_band_m = 0.0;  // points within this distance of the plane (and below it) were removed
  bool crop_empty = false;
};

/// input must already be free of non-finite points.
PointCloud::Ptr preprocess(const PointCloud::Ptr& input, const PreprocessParams& params,
                           std::vector<std::pair<std::string, double>>& timings_s, PreprocessTrace& trace);

/// Normals flipped toward viewpoint (or away from the centroid if orient_outward).
NormalCloud::Ptr estimate_normals(const PointCloud::ConstPtr& cloud, float radius_m,
                                  const Eigen::Vector3f& viewpoint_m, bool orient_outward, int num_threads);
/// Keeps the points (and normals) whose normal is finite.
void drop_invalid_normals(PointCloud& cloud, NormalCloud& normals);
/// Descriptors at keypoints (indices into cloud; null: every point), with the whole cloud as the search
/// surface; one row per keypoint.
Descriptors compute_descriptors(const PointCloud::ConstPtr& cloud, const NormalCloud::ConstPtr& normals,
                                const FeatureParams& params, int num_threads,
                                const pcl::IndicesPtr& keypoints = nullptr);
/// One keypoint per cubic cell of leaf_m: the first point of each occupied cell in cloud order.
pcl::IndicesPtr grid_keypoints(const PointCloud& cloud, float leaf_m);
/// Euclidean clusters (point indices, largest first) of at least min_points points.
std::vector<pcl::Indices> euclidean_clusters(const PointCloud::ConstPtr& cloud, float tolerance_m, int min_points);

/// Wall-clock stopwatch for per-stage timings.
class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double lap_s() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - start_).count();
    start_ = now;
    return s;
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace internal
}  // namespace depth
}  // namespace rovi_vision
