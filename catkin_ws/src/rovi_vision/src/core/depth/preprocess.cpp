// Preprocessing stages on PCL: crop box, voxel grid, statistical outlier removal, plane removal.
#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/filters/crop_box.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "pcl_internal.hpp"

namespace rovi_vision {
namespace depth {
namespace internal {

namespace {

// One PCL point per (N,3) row; set(point, row) fills a point from its row (a 3-vector).
template <class PclPoint, class SetPoint>
typename pcl::PointCloud<PclPoint>::Ptr rows_to_pcl(const Cloud& rows, SetPoint set) {
  typename pcl::PointCloud<PclPoint>::Ptr out(new pcl::PointCloud<PclPoint>);
  out->resize(static_cast<std::size_t>(rows.rows()));
  for (Eigen::Index i = 0; i < rows.rows(); ++i) set((*out)[i], rows.row(i).transpose());
  return out;
}

// One (N,3) row per PCL point; get(point) is the point's 3-vector.
template <class PclPoint, class GetVector>
Cloud rows_from_pcl(const pcl::PointCloud<PclPoint>& cloud, GetVector get) {
  Cloud out(static_cast<Eigen::Index>(cloud.size()), 3);
  for (std::size_t i = 0; i < cloud.size(); ++i) out.row(i) = get(cloud[i]).transpose();
  return out;
}

}  // namespace

PointCloud::Ptr to_pcl(const Cloud& cloud) {
  PointCloud::Ptr out = rows_to_pcl<pcl::PointXYZ>(
      cloud, [](pcl::PointXYZ& p, const Eigen::Vector3f& xyz) { p.getVector3fMap() = xyz; });
  out->width = static_cast<std::uint32_t>(cloud.rows());
  out->height = 1;
  out->is_dense = false;
  return out;
}

Cloud from_pcl(const PointCloud& cloud) {
  return rows_from_pcl(cloud, [](const pcl::PointXYZ& p) { return p.getVector3fMap(); });
}

NormalCloud::Ptr normals_to_pcl(const Cloud& normals) {
  return rows_to_pcl<pcl::Normal>(normals, [](pcl::Normal& n, const Eigen::Vector3f& normal) {
    n.getNormalVector3fMap() = normal;
    n.curvature = 0.0f;
  });
}

Cloud normals_from_pcl(const NormalCloud& normals) {
  return rows_from_pcl(normals, [](const pcl::Normal& n) { return n.getNormalVector3fMap(); });
}

PointCloud::Ptr remove_non_finite(const PointCloud& cloud) {
  PointCloud::Ptr out(new PointCloud);
  out->reserve(cloud.size());
  for (const auto& p : cloud) {
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) out->push_back(p);
  }
  out->is_dense = true;
  return out;
}

PointCloud::Ptr crop_box(const PointCloud::ConstPtr& cloud, const CropBoxParams& params) {
  PointCloud::Ptr out(new PointCloud);
  pcl::CropBox<pcl::PointXYZ> crop;
  crop.setInputCloud(cloud);
  crop.setMin(Eigen::Vector4f(params.min_m.x(), params.min_m.y(), params.min_m.z(), 1.0f));
  crop.setMax(Eigen::Vector4f(params.max_m.x(), params.max_m.y(), params.max_m.z(), 1.0f));
  crop.filter(*out);
  return out;
}

PointCloud::Ptr voxel_grid(const PointCloud::ConstPtr& cloud, float leaf_m) {
  PointCloud::Ptr out(new PointCloud);
  if (cloud->empty()) return out;
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  grid.setLeafSize(leaf_m, leaf_m, leaf_m);
  grid.filter(*out);
  return out;
}

PointCloud::Ptr remove_statistical_outliers(const PointCloud::ConstPtr& cloud, const OutlierParams& params) {
  // With no more points than neighbours the statistic is meaningless: keep the cloud.
  if (cloud->size() <= static_cast<std::size_t>(params.mean_k)) return PointCloud::Ptr(new PointCloud(*cloud));
  PointCloud::Ptr out(new PointCloud);
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(cloud);
  sor.setMeanK(params.mean_k);
  sor.setStddevMulThresh(params.stddev_mul);
  sor.filter(*out);
  return out;
}

namespace {

// 1.4826 * median absolute deviation of the signed distances within band_m of the plane: a robust
// estimate of the noise normal to the surface (the table dominates the band; objects on it do not).
double plane_noise_sigma(const PointCloud& cloud, const Eigen::Vector4f& c, double band_m) {
  std::vector<float> d;
  d.reserve(cloud.size());
  for (const auto& p : cloud) {
    const float di = c.head<3>().dot(p.getVector3fMap()) + c(3);
    if (std::abs(di) <= band_m) d.push_back(di);
  }
  if (d.size() < 3) return std::numeric_limits<double>::quiet_NaN();
  auto median = [](std::vector<float>& v) {
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  const float m = median(d);
  for (float& di : d) di = std::abs(di - m);
  return 1.4826 * static_cast<double>(median(d));
}

}  // namespace

PointCloud::Ptr remove_plane(const PointCloud::ConstPtr& cloud, const PlaneParams& params, Eigen::Vector4f& plane,
                             double& noise_sigma_m, double& band_m) {
  plane.setConstant(std::numeric_limits<float>::quiet_NaN());
  noise_sigma_m = std::numeric_limits<double>::quiet_NaN();
  band_m = 0.0;
  if (cloud->size() < static_cast<std::size_t>(params.min_inliers)) return PointCloud::Ptr(new PointCloud(*cloud));
  pcl::SACSegmentation<pcl::PointXYZ> seg;  // deterministic: PCL seeds its sampler with a constant
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  const Eigen::Vector3f axis = to_vector3f(params.axis);
  seg.setAxis(axis.normalized());
  seg.setEpsAngle(params.eps_angle_rad);
  seg.setDistanceThreshold(params.distance_m);
  seg.setMaxIterations(params.max_iterations);
  seg.setInputCloud(cloud);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coefficients;
  seg.segment(inliers, coefficients);
  if (inliers.indices.size() < static_cast<std::size_t>(params.min_inliers) || coefficients.values.size() != 4) {
    return PointCloud::Ptr(new PointCloud(*cloud));
  }
  Eigen::Vector4f c(coefficients.values[0], coefficients.values[1], coefficients.values[2], coefficients.values[3]);
  c /= c.head<3>().norm();
  if (c.head<3>().dot(axis) < 0.0f) c = -c;  // normal along the axis: "above" is positive
  plane = c;
  double d_max = params.distance_m;
  if (params.noise_band_m > 0.0) {
    noise_sigma_m = plane_noise_sigma(*cloud, c, params.noise_band_m);
    if (std::isfinite(noise_sigma_m)) d_max = std::max(d_max, params.noise_distance_k * noise_sigma_m);
  }
  band_m = d_max;
  PointCloud::Ptr out(new PointCloud);
  out->reserve(cloud->size());
  for (const auto& p : *cloud) {
    const float d = c.head<3>().dot(p.getVector3fMap()) + c(3);
    const bool on_plane = std::abs(d) <= d_max;
    const bool below = params.remove_below && d < d_max;
    if (!on_plane && !below) out->push_back(p);
  }
  return out;
}

std::vector<pcl::Indices> euclidean_clusters(const PointCloud::ConstPtr& cloud, float tolerance_m, int min_points) {
  std::vector<pcl::Indices> out;
  if (cloud->empty()) return out;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(cloud);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> extraction;
  extraction.setClusterTolerance(tolerance_m);
  extraction.setMinClusterSize(std::max(1, min_points));
  extraction.setMaxClusterSize(std::numeric_limits<int>::max());
  extraction.setSearchMethod(tree);
  extraction.setInputCloud(cloud);
  std::vector<pcl::PointIndices> clusters;
  extraction.extract(clusters);  // sorted by size, largest first
  out.reserve(clusters.size());
  for (auto& c : clusters) out.push_back(std::move(c.indices));
  return out;
}

PointCloud::Ptr preprocess(const PointCloud::Ptr& input, const PreprocessParams& params,
                           std::vector<std::pair<std::string, double>>& timings_s, PreprocessTrace& trace) {
  PointCloud::Ptr cloud = input;
  trace.before_voxel_grid = input;
  bool voxelised = false;
  for (StageKind stage : params.order) {
    Stopwatch watch;
    switch (stage) {
      case StageKind::crop_box:
        if (!params.crop_box.enabled) continue;
        cloud = crop_box(cloud, params.crop_box);
        if (cloud->empty()) trace.crop_empty = true;
        timings_s.emplace_back("crop_box", watch.lap_s());
        break;
      case StageKind::voxel_grid:
        if (!params.voxel_grid.enabled) continue;
        trace.before_voxel_grid = cloud;
        voxelised = true;
        cloud = voxel_grid(cloud, params.voxel_grid.leaf_m);
        timings_s.emplace_back("voxel_grid", watch.lap_s());
        break;
      case StageKind::outlier_removal:
        if (!params.outlier_removal.enabled) continue;
        cloud = remove_statistical_outliers(cloud, params.outlier_removal);
        timings_s.emplace_back("outlier_removal", watch.lap_s());
        break;
      case StageKind::plane_removal:
        if (!params.plane_removal.enabled) continue;
        cloud = remove_plane(cloud, params.plane_removal, trace.plane, trace.noise_sigma_m, trace.plane_band_m);
        timings_s.emplace_back("plane_removal", watch.lap_s());
        break;
    }
    if (!voxelised) trace.before_voxel_grid = cloud;
    if (cloud->empty()) break;
  }
  return cloud;
}

}  // namespace internal

// ---- Public Eigen wrappers ----

Cloud remove_non_finite(const Cloud& cloud) { return internal::from_pcl(*internal::remove_non_finite(*internal::to_pcl(cloud))); }

Cloud crop_box(const Cloud& cloud, const CropBoxParams& params) {
  return internal::from_pcl(*internal::crop_box(internal::remove_non_finite(*internal::to_pcl(cloud)), params));
}

Cloud voxel_grid(const Cloud& cloud, const VoxelGridParams& params) {
  if (!(params.leaf_m > 0.0f)) throw std::invalid_argument("voxel_grid: leaf_m must be > 0");
  return internal::from_pcl(*internal::voxel_grid(internal::remove_non_finite(*internal::to_pcl(cloud)), params.leaf_m));
}

Cloud remove_statistical_outliers(const Cloud& cloud, const OutlierParams& params) {
  if (params.mean_k < 1 || !(params.stddev_mul > 0.0)) {
    throw std::invalid_argument("remove_statistical_outliers: mean_k must be >= 1 and stddev_mul > 0");
  }
  return internal::from_pcl(
      *internal::remove_statistical_outliers(internal::remove_non_finite(*internal::to_pcl(cloud)), params));
}

Cloud remove_plane(const Cloud& cloud, const PlaneParams& params, Eigen::Vector4f* plane_coefficients,
                   double* noise_sigma_m) {
  if (!(params.distance_m > 0.0) || to_vector3f(params.axis).norm() <= 0.0f) {
    throw std::invalid_argument("remove_plane: distance_m must be > 0 and axis non-zero");
  }
  Eigen::Vector4f plane;
  double sigma = 0.0, band = 0.0;
  Cloud out = internal::from_pcl(
      *internal::remove_plane(internal::remove_non_finite(*internal::to_pcl(cloud)), params, plane, sigma, band));
  if (plane_coefficients) *plane_coefficients = plane;
  if (noise_sigma_m) *noise_sigma_m = sigma;
  return out;
}

Cloud preprocess(const Cloud& cloud, const PreprocessParams& params,
                 std::vector<std::pair<std::string, double>>* timings_s) {
  EstimatorParams check;
  check.preprocess = params;
  validate(check);
  std::vector<std::pair<std::string, double>> timings;
  internal::PreprocessTrace trace;
  Cloud out = internal::from_pcl(*internal::preprocess(internal::remove_non_finite(*internal::to_pcl(cloud)),
                                                        params, timings, trace));
  if (timings_s) *timings_s = timings;
  return out;
}

}  // namespace depth
}  // namespace rovi_vision
