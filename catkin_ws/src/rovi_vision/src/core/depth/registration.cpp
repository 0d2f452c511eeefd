// The DepthPoseEstimator: model preparation, and estimate(), which chains preprocessing, clustering and the
// registration of each candidate cluster (ransac.cpp, hypotheses.cpp, icp.cpp).
#include <pcl/common/common.h>
#include <pcl/common/io.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "estimator_impl.hpp"

namespace rovi_vision {
namespace depth {

using internal::add_time;
using internal::format_vector;
using internal::with_normals;

DepthPoseEstimator::DepthPoseEstimator(const Cloud& model_xyz_obj, const EstimatorParams& params)
    : impl_(new Impl) {
  validate(params);
  if (model_xyz_obj.rows() == 0) throw std::invalid_argument("DepthPoseEstimator: the model cloud is empty");
  if (!model_xyz_obj.allFinite()) {
    throw std::invalid_argument("DepthPoseEstimator: the model cloud contains NaN or infinite values");
  }
  Impl& m = *impl_;
  m.params = params;
  const PointCloud::Ptr raw = internal::to_pcl(model_xyz_obj);
  raw->is_dense = true;
  m.model = internal::voxel_grid(raw, params.model_leaf_m);
  const Eigen::Vector3f unused_viewpoint = Eigen::Vector3f::Zero();
  m.model_normals =
      internal::estimate_normals(m.model, params.features.normal_radius_m, unused_viewpoint, true, params.num_threads);
  internal::drop_invalid_normals(*m.model, *m.model_normals);
  if (m.model->size() < 3) {
    throw std::invalid_argument("DepthPoseEstimator: fewer than 3 model points with normals after the voxel grid (" +
                                std::to_string(m.model->size()) + "); is model_leaf_m too large?");
  }
  m.model_descriptors = internal::compute_descriptors(m.model, m.model_normals, params.features, params.num_threads);
  m.model_tree.setInputCloud(m.model);
  for (const auto& p : *raw) {
    m.model_footprint_m = std::max(m.model_footprint_m, 2.0 * std::hypot(p.x, p.y));
    m.model_height_m = std::max(m.model_height_m, static_cast<double>(p.z));
  }

  PointCloud::Ptr fine = params.icp.leaf_m > 0.0f ? internal::voxel_grid(raw, params.icp.leaf_m) : m.model;
  NormalCloud::Ptr fine_normals =
      internal::estimate_normals(fine, params.icp.normal_radius_m, unused_viewpoint, true, params.num_threads);
  PointCloud::Ptr fine_kept(new PointCloud(*fine));
  internal::drop_invalid_normals(*fine_kept, *fine_normals);
  m.model_fine = with_normals(*fine_kept, fine_normals.get());
  m.model_fine_tree.reset(new pcl::search::KdTree<pcl::PointNormal>);
  m.model_fine_tree->setInputCloud(m.model_fine);
}

DepthPoseEstimator::~DepthPoseEstimator() = default;

const EstimatorParams& DepthPoseEstimator::params() const { return impl_->params; }

Cloud DepthPoseEstimator::model_cloud() const { return internal::from_pcl(*impl_->model); }

PoseResult DepthPoseEstimator::estimate(const Cloud& scene_xyz_world) const { return impl_->estimate(scene_xyz_world); }

namespace internal {

void add_time(Timings& timings, const std::string& name, double s) {
  for (auto& entry : timings) {
    if (entry.first == name) {
      entry.second += s;
      return;
    }
  }
  timings.emplace_back(name, s);
}

// Yaw of R2 relative to R1 about z, wrapped to [-period / 2, period / 2).
double relative_yaw(const Eigen::Matrix4d& T1, const Eigen::Matrix4d& T2, double period) {
  const Eigen::Matrix3d rel = T1.topLeftCorner<3, 3>().transpose() * T2.topLeftCorner<3, 3>();
  const double yaw = std::atan2(rel(1, 0), rel(0, 0));
  return yaw - period * std::floor((yaw + period / 2.0) / period);
}

}  // namespace internal

PoseResult DepthPoseEstimator::Impl::estimate(const Cloud& scene_xyz_world) const {
  PoseResult result;
  Stopwatch total;
  Stopwatch watch;
  auto fail = [&](Status status, const std::string& reason) {
    result.status = status;
    result.reason = reason;
    result.timings_s.emplace_back("total", total.lap_s());
    return result;
  };
  if (scene_xyz_world.rows() == 0) return fail(Status::empty_input, "the scene cloud is empty");
  PointCloud::Ptr finite = internal::remove_non_finite(*internal::to_pcl(scene_xyz_world));
  result.timings_s.emplace_back("convert", watch.lap_s());
  if (finite->empty()) {
    return fail(Status::no_finite_points,
                "all " + std::to_string(scene_xyz_world.rows()) + " scene points are NaN or infinite");
  }
  Context ctx;
  internal::PreprocessTrace& trace = ctx.trace;
  PointCloud::Ptr scene = internal::preprocess(finite, params.preprocess, result.timings_s, trace);
  watch.lap_s();
  if (trace.crop_empty) {
    return fail(Status::empty_crop, "none of the " + std::to_string(finite->size()) +
                                        " finite scene points is inside the crop box " +
                                        format_vector(params.preprocess.crop_box.min_m) + " to " +
                                        format_vector(params.preprocess.crop_box.max_m) + " m");
  }
  result.scene_points = static_cast<int>(scene->size());
  if (scene->size() < static_cast<std::size_t>(params.acceptance.min_scene_points)) {
    return fail(Status::too_few_points, "only " + std::to_string(scene->size()) +
                                            " scene points left after preprocessing (need " +
                                            std::to_string(params.acceptance.min_scene_points) + ")");
  }

  // The upright prior and the noise-adapted thresholds (from the support plane, when one was found).
  const bool have_plane = trace.plane.allFinite();
  if (have_plane) result.support_plane = trace.plane.cast<double>();
  result.noise_sigma_m = trace.noise_sigma_m;
  ctx.sigma_m = params.noise.enabled && std::isfinite(trace.noise_sigma_m) ? trace.noise_sigma_m : 0.0;
  ctx.ransac = params.ransac;
  ctx.ransac.inlier_distance_m =
      static_cast<float>(std::max<double>(params.ransac.inlier_distance_m, params.noise.inlier_k * ctx.sigma_m));
  result.inlier_distance_m = ctx.ransac.inlier_distance_m;
  ctx.icp_distance_m = static_cast<float>(
      std::max<double>(params.icp.max_correspondence_distance_m, params.noise.icp_k * ctx.sigma_m));
  const double max_rmse_m = std::max(params.acceptance.max_inlier_rmse_m, params.noise.rmse_k * ctx.sigma_m);
  ctx.prior.enabled = params.upright.enabled;
  ctx.prior.has_plane = params.upright.on_support_plane && have_plane;
  ctx.prior.up = ctx.prior.has_plane ? Eigen::Vector3f(trace.plane.head<3>()) : to_vector3f(params.ransac.up_axis).normalized();
  ctx.prior.plane = trace.plane;

  std::string why;
  const std::vector<PointCloud::Ptr> clusters = select_clusters(scene, ctx, why);
  result.clusters = static_cast<int>(clusters.size());
  result.timings_s.emplace_back("clustering", watch.lap_s());
  if (clusters.empty()) return fail(Status::no_hypothesis, why);

  // Register each candidate cluster; the best two-way overlap wins.
  Timings stage_times;
  PoseResult best;
  double best_overlap = -1.0;
  bool any = false;
  std::string no_hypothesis_reason;
  for (const PointCloud::Ptr& cluster : clusters) {
    PoseResult candidate = result;
    register_cluster(cluster, ctx, stage_times, candidate);
    if (candidate.status == Status::no_hypothesis) {
      if (no_hypothesis_reason.empty()) no_hypothesis_reason = candidate.reason;
      continue;
    }
    const double visible = candidate.fitness > 0.0 ? candidate.inliers / candidate.fitness : 0.0;
    const double denominator = visible + static_cast<double>(candidate.cluster_points);
    const double overlap = denominator > 0.0
                               ? (candidate.inliers + candidate.scene_inlier_ratio * candidate.cluster_points) /
                                     denominator
                               : 0.0;
    if (!any || overlap > best_overlap) {
      best_overlap = overlap;
      best = candidate;
      any = true;
    }
  }
  for (const auto& entry : stage_times) result.timings_s.push_back(entry);
  if (!any) {
    result.ransac_iterations = 0;
    return fail(Status::no_hypothesis, no_hypothesis_reason.empty() ? "no hypothesis" : no_hypothesis_reason);
  }
  best.timings_s = result.timings_s;
  result = best;

  const AcceptanceParams& acc = params.acceptance;
  if (result.fitness < acc.min_fitness || result.inliers < acc.min_inliers || result.inlier_rmse_m > max_rmse_m) {
    std::ostringstream s;
    s.precision(3);
    s << "score too low: fitness " << result.fitness << " (need >= " << acc.min_fitness << "), " << result.inliers
      << " inliers (need >= " << acc.min_inliers << "), inlier RMSE " << result.inlier_rmse_m * 1000.0
      << " mm (need <= " << max_rmse_m * 1000.0 << "); the object is absent, occluded or another object";
    return fail(Status::low_score, s.str());
  }
  result.status = Status::found;
  result.reason.clear();
  result.timings_s.emplace_back("total", total.lap_s());
  return result;
}

std::vector<PointCloud::Ptr> DepthPoseEstimator::Impl::select_clusters(const PointCloud::Ptr& scene,
                                                                       const Context& ctx, std::string& why) const {
  const ClusterParams& cp = params.cluster;
  const Eigen::Vector4f& plane = ctx.trace.plane;
  if (!cp.enabled || !plane.allFinite()) return {scene};
  const double sigma = ctx.sigma_m;
  const float tolerance = static_cast<float>(std::max<double>(cp.tolerance_m, cp.tolerance_k * sigma));
  const std::vector<pcl::Indices> found = internal::euclidean_clusters(scene, tolerance, cp.min_points);
  const double max_spread = cp.max_spread_k * std::sqrt(model_footprint_m * model_footprint_m / 12.0 + sigma * sigma);
  const double max_height = model_height_m + std::max(cp.height_margin_m, 3.0 * sigma);
  // A basis of the plane for the horizontal spread.
  const Eigen::Vector3f n = plane.head<3>();
  const Eigen::Vector3f e1 = n.unitOrthogonal();
  const Eigen::Vector3f e2 = n.cross(e1);
  std::vector<PointCloud::Ptr> out;
  std::ostringstream rejected;
  rejected.precision(3);
  for (const pcl::Indices& indices : found) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    std::vector<float> height;
    height.reserve(indices.size());
    for (const auto i : indices) {
      const Eigen::Vector3f p = (*scene)[static_cast<std::size_t>(i)].getVector3fMap();
      mean += Eigen::Vector2d(e1.dot(p), e2.dot(p));
      height.push_back(n.dot(p) + plane(3));
    }
    mean /= static_cast<double>(indices.size());
    // The top: the 97th percentile of the heights (a few noise strays lie higher).
    const auto top_it = height.begin() + static_cast<long>(0.97 * static_cast<double>(height.size() - 1));
    std::nth_element(height.begin(), top_it, height.end());
    const double top = *top_it;
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto i : indices) {
      const Eigen::Vector3f p = (*scene)[static_cast<std::size_t>(i)].getVector3fMap();
      const Eigen::Vector2d d = Eigen::Vector2d(e1.dot(p), e2.dot(p)) - mean;
      cov += d * d.transpose();
    }
    cov /= static_cast<double>(indices.size());
    const double spread = std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvalues()(1)));
    if (spread > max_spread || top > max_height) {
      rejected << " " << indices.size() << " points with spread " << spread * 1000.0 << " mm and top "
               << top * 1000.0 << " mm;";
      continue;
    }
    if (static_cast<int>(out.size()) < cp.max_clusters) {
      PointCloud::Ptr cluster(new PointCloud);
      pcl::copyPointCloud(*scene, indices, *cluster);
      out.push_back(cluster);
    }
  }
  if (out.empty()) {
    std::ostringstream s;
    s.precision(3);
    s << "no cluster of plausible size for the model: " << found.size() << " cluster(s) of >= " << cp.min_points
      << " points (tolerance " << tolerance * 1000.0 << " mm) in " << scene->size()
      << " scene points; the model allows a horizontal spread <= " << max_spread * 1000.0 << " mm and a top <= "
      << max_height * 1000.0 << " mm above the plane;" << rejected.str();
    why = s.str();
  }
  return out;
}

}  // namespace depth
}  // namespace rovi_vision
