// Normals and local descriptors (FPFH, spin images) on PCL.
#include <pcl/features/fpfh_omp.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/features/spin_image.h>
#include <pcl/search/kdtree.h>

#include <cmath>
#include <cstdint>
#include <unordered_set>
#include <limits>
#include <stdexcept>

#include "pcl_internal.hpp"

namespace rovi_vision {
namespace depth {
namespace internal {

namespace {
using SpinImage = pcl::Histogram<153>;  // image width 8: (8 + 1) * (2 * 8 + 1) bins
constexpr int kSpinImageWidth = 8;
}  // namespace

NormalCloud::Ptr estimate_normals(const PointCloud::ConstPtr& cloud, float radius_m,
                                  const Eigen::Vector3f& viewpoint_m, bool orient_outward, int num_threads) {
  NormalCloud::Ptr normals(new NormalCloud);
  if (cloud->empty()) return normals;
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> estimation(static_cast<unsigned>(num_threads));
  estimation.setInputCloud(cloud);
  estimation.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  estimation.setRadiusSearch(radius_m);
  estimation.setViewPoint(viewpoint_m.x(), viewpoint_m.y(), viewpoint_m.z());
  estimation.compute(*normals);
  if (orient_outward) {
    Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
    for (const auto& p : *cloud) centroid += p.getVector3fMap();
    centroid /= static_cast<float>(cloud->size());
    for (std::size_t i = 0; i < cloud->size(); ++i) {
      auto n = (*normals)[i].getNormalVector3fMap();
      if (n.dot((*cloud)[i].getVector3fMap() - centroid) < 0.0f) n = -n;
    }
  }
  return normals;
}

void drop_invalid_normals(PointCloud& cloud, NormalCloud& normals) {
  std::size_t kept = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto n = normals[i].getNormalVector3fMap();
    if (!n.allFinite()) continue;
    cloud[kept] = cloud[i];
    normals[kept] = normals[i];
    ++kept;
  }
  cloud.resize(kept);
  normals.resize(kept);
}

pcl::IndicesPtr grid_keypoints(const PointCloud& cloud, float leaf_m) {
  pcl::IndicesPtr out(new pcl::Indices);
  std::unordered_set<std::int64_t> seen;
  seen.reserve(cloud.size());
  const float inv = 1.0f / leaf_m;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f p = cloud[i].getVector3fMap() * inv;
    const std::int64_t x = static_cast<std::int64_t>(std::floor(p.x())) & 0x1fffff;
    const std::int64_t y = static_cast<std::int64_t>(std::floor(p.y())) & 0x1fffff;
    const std::int64_t z = static_cast<std::int64_t>(std::floor(p.z())) & 0x1fffff;
    if (seen.insert((x << 42) | (y << 21) | z).second) out->push_back(static_cast<pcl::index_t>(i));
  }
  return out;
}

namespace {

// kBins-float descriptors at the keypoints (every point without keypoints) over the whole cloud as the
// search surface, by the PCL estimator make_estimator() builds (only for a non-empty cloud).
template <class Signature, int kBins, class MakeEstimator>
Descriptors describe(const PointCloud::ConstPtr& cloud, const NormalCloud::ConstPtr& normals, float radius_m,
                     const pcl::IndicesPtr& keypoints, MakeEstimator make_estimator) {
  pcl::PointCloud<Signature> features;
  if (!cloud->empty()) {
    auto estimator = make_estimator();
    estimator.setInputCloud(cloud);
    if (keypoints) estimator.setIndices(keypoints);
    estimator.setInputNormals(normals);
    estimator.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
    estimator.setRadiusSearch(radius_m);
    estimator.compute(features);
  }
  Descriptors out(static_cast<Eigen::Index>(features.size()), kBins);
  for (std::size_t i = 0; i < features.size(); ++i) {
    for (int j = 0; j < kBins; ++j) out(i, j) = features[i].histogram[j];
  }
  return out;
}

}  // namespace

Descriptors compute_descriptors(const PointCloud::ConstPtr& cloud, const NormalCloud::ConstPtr& normals,
                                const FeatureParams& params, int num_threads, const pcl::IndicesPtr& keypoints) {
  if (cloud->size() != normals->size()) throw std::invalid_argument("compute_descriptors: cloud/normals size mismatch");
  if (params.descriptor_kind == DescriptorKind::fpfh) {
    return describe<pcl::FPFHSignature33, 33>(cloud, normals, params.feature_radius_m, keypoints, [num_threads] {
      return pcl::FPFHEstimationOMP<pcl::PointXYZ, pcl::Normal, pcl::FPFHSignature33>(
          static_cast<unsigned>(num_threads));
    });
  }
  if (params.spin_image_width != kSpinImageWidth) {
    throw std::invalid_argument("compute_descriptors: spin_image_width must be 8");
  }
  return describe<SpinImage, 153>(cloud, normals, params.feature_radius_m, keypoints, [] {
    return pcl::SpinImageEstimation<pcl::PointXYZ, pcl::Normal, SpinImage>(kSpinImageWidth);
  });
}

}  // namespace internal

Cloud estimate_normals(const Cloud& cloud, float radius_m, const Eigen::Vector3f& viewpoint_m, bool orient_outward,
                       int num_threads) {
  if (!(radius_m > 0.0f)) throw std::invalid_argument("estimate_normals: radius_m must be > 0");
  if (num_threads < 1) throw std::invalid_argument("estimate_normals: num_threads must be >= 1");
  if (!cloud.allFinite()) throw std::invalid_argument("estimate_normals: cloud must be finite");
  return internal::normals_from_pcl(
      *internal::estimate_normals(internal::to_pcl(cloud), radius_m, viewpoint_m, orient_outward, num_threads));
}

Descriptors compute_descriptors(const Cloud& cloud, const Cloud& normals, const FeatureParams& params, int num_threads) {
  if (cloud.rows() != normals.rows()) {
    throw std::invalid_argument("compute_descriptors: cloud has " + std::to_string(cloud.rows()) +
                                " points but normals has " + std::to_string(normals.rows()));
  }
  if (!cloud.allFinite() || !normals.allFinite()) {
    throw std::invalid_argument("compute_descriptors: cloud and normals must be finite");
  }
  if (!(params.feature_radius_m > 0.0f)) throw std::invalid_argument("compute_descriptors: feature_radius_m must be > 0");
  if (num_threads < 1) throw std::invalid_argument("compute_descriptors: num_threads must be >= 1");
  return internal::compute_descriptors(internal::to_pcl(cloud), internal::normals_to_pcl(normals), params, num_threads);
}

}  // namespace depth
}  // namespace rovi_vision
