// The hypotheses of one cluster (RANSAC and the yaw search), their coarse ranking and full refinement, and
// the acceptance score of the winner.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "estimator_impl.hpp"

namespace rovi_vision {
namespace depth {

using internal::add_time;
using internal::orthonormalised;
using internal::relative_yaw;
using internal::upright_icp;

Eigen::Matrix4d DepthPoseEstimator::Impl::yaw_search_pose(double yaw_rad, const Eigen::Vector3f& centroid,
                                                          const Context& ctx) const {
  const Eigen::Matrix3f R = Eigen::Quaternionf::FromTwoVectors(Eigen::Vector3f::UnitZ(), ctx.prior.up).toRotationMatrix() *
                            Eigen::AngleAxisf(static_cast<float>(yaw_rad), Eigen::Vector3f::UnitZ()).toRotationMatrix();
  Eigen::Vector3f t = centroid;
  if (ctx.prior.has_plane) t -= (ctx.prior.plane.head<3>().dot(t) + ctx.prior.plane(3)) * ctx.prior.plane.head<3>();
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  int count = 0;
  for (std::size_t i = 0; i < model->size(); ++i) {
    const Eigen::Vector3f p = R * (*model)[i].getVector3fMap() + t;
    if (!model_point_visible(p, R * (*model_normals)[i].getNormalVector3fMap(), ctx.trace)) continue;
    sum += p;
    ++count;
  }
  if (count > 0) {
    Eigen::Vector3f shift = centroid - sum / static_cast<float>(count);
    shift -= shift.dot(ctx.prior.up) * ctx.prior.up;  // along the plane only
    t += shift;
  }
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R.cast<double>();
  T.topRightCorner<3, 1>() = t.cast<double>();
  return T;
}

double DepthPoseEstimator::Impl::quick_overlap(const PointCloud& cluster,
                                               const pcl::KdTreeFLANN<pcl::PointXYZ>& cluster_tree,
                                               const Eigen::Matrix4d& world_T_obj, const Context& ctx) const {
  const float inlier_sq = ctx.ransac.inlier_distance_m * ctx.ransac.inlier_distance_m;
  const Eigen::Matrix3f R = world_T_obj.topLeftCorner<3, 3>().cast<float>();
  const Eigen::Vector3f t = world_T_obj.topRightCorner<3, 1>().cast<float>();
  const Eigen::Matrix3f Rt = R.transpose();
  const Eigen::Vector3f t_obj = -(Rt * t);
  pcl::Indices index(1);
  std::vector<float> sq_dist(1);
  pcl::PointXYZ q;
  // A truncated quadratic: each point costs min(d^2, inlier^2) / inlier^2 (0 on the surface, 1 beyond
  // the inlier distance), so unlike an inlier count it still ranks poses when noise puts every point
  // within the (noise-adapted) inlier distance.
  auto cost = [inlier_sq](int found, float d_sq) { return found > 0 ? std::min(d_sq, inlier_sq) / inlier_sq : 1.0f; };
  const VisibleModel culled = visible_model(world_T_obj, ctx.trace);
  const pcl::KdTreeFLANN<pcl::PointXYZ>& target = culled.or_whole(model_tree);
  double total = 0.0;
  for (const auto& p : cluster) {
    q.getVector3fMap() = Rt * p.getVector3fMap() + t_obj;
    total += cost(target.nearestKSearch(q, 1, index, sq_dist), sq_dist[0]);
  }
  int visible = 0;
  for (std::size_t i = 0; i < model->size(); ++i) {
    const Eigen::Vector3f p = R * (*model)[i].getVector3fMap() + t;
    if (!model_point_visible(p, R * (*model_normals)[i].getNormalVector3fMap(), ctx.trace)) continue;
    ++visible;
    q.getVector3fMap() = p;
    total += cost(cluster_tree.nearestKSearch(q, 1, index, sq_dist), sq_dist[0]);
  }
  const double denominator = static_cast<double>(visible) + static_cast<double>(cluster.size());
  return denominator > 0.0 ? 1.0 - total / denominator : 0.0;
}

void DepthPoseEstimator::Impl::register_cluster(const PointCloud::Ptr& cluster_in, const Context& ctx,
                                                Timings& timings, PoseResult& result) const {
  const UprightParams& up = params.upright;
  // Under noise the voxels of a surface fill a shell a few sigma thick: register on a cloud thinned to
  // the noise (the scoring and the ICP use the finer scene anyway).
  const float leaf_m = static_cast<float>(std::max<double>(params.model_leaf_m, params.noise.leaf_k * ctx.sigma_m));
  PointCloud::Ptr cluster = leaf_m > 1.01f * params.model_leaf_m ? internal::voxel_grid(cluster_in, leaf_m) : cluster_in;
  result.cluster_points = static_cast<int>(cluster->size());
  std::vector<Candidate> candidates;
  Eigen::Matrix4d ransac_T;
  const bool search = ctx.prior.enabled && up.yaw_search_starts > 0;
  if ((up.ransac_enabled || !search) && ransac_hypothesis(*cluster, ctx, timings, result, ransac_T)) {
    // The RANSAC pose and, under the prior, its turns about the object's z axis (for a box with a
    // near-square footprint the 90-degree turn fits almost as well as the truth).
    const int turns = ctx.prior.enabled ? up.yaw_starts : 1;
    for (int k = 0; k < turns; ++k) {
      Candidate c;
      c.world_T_obj = ransac_T;
      if (k > 0) {
        Eigen::Matrix4d turn = Eigen::Matrix4d::Identity();
        turn.topLeftCorner<3, 3>() =
            Eigen::AngleAxisd(k * up.yaw_start_step_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        c.world_T_obj = ransac_T * turn;
      }
      c.source = "ransac";
      candidates.push_back(c);
    }
  }
  Stopwatch watch;
  if (search) {
    Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
    for (const auto& p : *cluster) centroid += p.getVector3fMap();
    centroid /= static_cast<float>(cluster->size());
    for (int k = 0; k < up.yaw_search_starts; ++k) {
      Candidate c;
      c.world_T_obj = yaw_search_pose(k * up.yaw_search_period_rad / up.yaw_search_starts, centroid, ctx);
      c.source = "yaw_search";
      candidates.push_back(c);
    }
  }
  if (candidates.empty()) {
    result.status = Status::no_hypothesis;
    if (result.reason.empty()) result.reason = "no hypothesis";
    return;
  }
  result.reason.clear();

  // At most coarse_max_points cluster points (an even stride) for the coarse ICP and the ranking.
  PointCloud::Ptr sparse = cluster;
  if (up.coarse_max_points > 0 && cluster->size() > static_cast<std::size_t>(up.coarse_max_points)) {
    sparse.reset(new PointCloud);
    const double stride = static_cast<double>(cluster->size()) / up.coarse_max_points;
    for (int i = 0; i < up.coarse_max_points; ++i) sparse->push_back((*cluster)[static_cast<std::size_t>(i * stride)]);
  }
  pcl::KdTreeFLANN<pcl::PointXYZ> cluster_tree;
  cluster_tree.setInputCloud(sparse);
  // Coarse ICP on the registration clouds and a cheap ranking (only when there is a choice to make).
  const bool rank = static_cast<int>(candidates.size()) > up.refine_candidates;
  if (rank) {
    IcpParams coarse = params.icp;
    coarse.max_iterations = up.coarse_iterations;
    // The ranking needs no sub-sigma accuracy: the coarse steps match nearest points (the mixture costs
    // several times more per step); the full refinement removes their bias.
    if (coarse.method_kind == IcpMethod::gaussian_mixture) coarse.method_kind = IcpMethod::point_to_plane;
    for (Candidate& c : candidates) {
      if (ctx.prior.enabled && up.coarse_iterations > 0) {
        const Eigen::Matrix4f obj_T_world = c.world_T_obj.inverse().cast<float>();
        PointCloud source;
        source.resize(sparse->size());
        for (std::size_t i = 0; i < sparse->size(); ++i) {
          source[i].getVector3fMap() = obj_T_world.topLeftCorner<3, 3>() * (*sparse)[i].getVector3fMap() +
                                       obj_T_world.topRightCorner<3, 1>();
        }
        Eigen::Matrix4d correction;
        const VisibleFineModel target = visible_fine_model(c.world_T_obj, ctx.trace, 0.5f * params.model_leaf_m);
        if (upright_icp(source, target.target(), coarse, ctx.icp_distance_m, kernel_sigma_m(ctx),
                        !ctx.prior.has_plane, correction)) {
          c.world_T_obj = orthonormalised(c.world_T_obj * orthonormalised(correction).inverse());
          ctx.prior.snap(c.world_T_obj);
          c.world_T_obj = orthonormalised(c.world_T_obj);
        }
      }
      c.overlap = quick_overlap(*sparse, cluster_tree, c.world_T_obj, ctx);
    }
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const Candidate& a, const Candidate& b) { return a.overlap > b.overlap; });
    // Keep the best refine_candidates that differ in yaw (modulo the search period) or position.
    std::vector<Candidate> kept;
    const double period = up.yaw_search_period_rad;
    const double min_yaw = up.yaw_search_starts > 0 ? 0.5 * period / up.yaw_search_starts : 0.0;
    const double min_shift = params.model_leaf_m;
    for (const Candidate& c : candidates) {
      bool duplicate = false;
      for (const Candidate& k : kept) {
        const double dyaw = std::abs(relative_yaw(k.world_T_obj, c.world_T_obj, period));
        const double shift = (k.world_T_obj.topRightCorner<3, 1>() - c.world_T_obj.topRightCorner<3, 1>()).norm();
        duplicate = duplicate || (dyaw < min_yaw && shift < min_shift);
      }
      if (!duplicate) kept.push_back(c);
      if (static_cast<int>(kept.size()) >= up.refine_candidates) break;
    }
    candidates = kept;
  }
  add_time(timings, "hypotheses", watch.lap_s());

  // Full refinement and scoring of the kept candidates; the largest two-way overlap (explained
  // sensor-facing model points on the fine scene plus explained cluster points) wins.
  const float fine_margin_m = static_cast<float>(
      std::max<double>(ctx.icp_distance_m, fitness_distance_m(ctx.ransac.inlier_distance_m)) + model_footprint_m / 2);
  const PointCloud::Ptr fine_world = fine_scene_around(ctx.trace, *cluster_in, fine_margin_m);
  double best_overlap = -1.0;
  PoseResult best = result;
  for (const Candidate& c : candidates) {
    PoseResult candidate = result;
    Eigen::Matrix4d T = c.world_T_obj;
    if (params.icp.enabled) refine(*fine_world, ctx, ctx.icp_distance_m, T, candidate);
    if (ctx.prior.enabled) {
      ctx.prior.snap(T);
      T = orthonormalised(T);
    }
    add_time(timings, "icp", watch.lap_s());
    candidate.world_T_obj = T;
    candidate.hypothesis = c.source;
    score(cluster, *fine_world, T, ctx.ransac.inlier_distance_m, ctx.trace, candidate);
    add_time(timings, "scoring", watch.lap_s());
    const double visible = candidate.fitness > 0.0 ? candidate.inliers / candidate.fitness : 0.0;
    const double denominator = visible + static_cast<double>(cluster->size());
    const double overlap =
        denominator > 0.0 ? (candidate.inliers + candidate.scene_inlier_ratio * cluster->size()) / denominator : 0.0;
    if (overlap > best_overlap) {
      best_overlap = overlap;
      best = candidate;
    }
  }
  // The winner's translation without the noise bias (the mixture's EM steps), then its score again.
  if (!candidates.empty() && params.icp.enabled) {
    Eigen::Matrix4d T = best.world_T_obj;
    if (refine_translation(*fine_world, ctx, ctx.icp_distance_m, T, best)) {
      if (ctx.prior.enabled) {
        ctx.prior.snap(T);
        T = orthonormalised(T);
      }
      add_time(timings, "icp", watch.lap_s());
      best.world_T_obj = T;
      score(cluster, *fine_world, T, ctx.ransac.inlier_distance_m, ctx.trace, best);
      add_time(timings, "scoring", watch.lap_s());
    }
  }
  best.status = Status::low_score;  // provisional: acceptance decides
  result = best;
}

void DepthPoseEstimator::Impl::score(const PointCloud::ConstPtr& scene, const PointCloud& fine_world,
                                     const Eigen::Matrix4d& world_T_obj, float inlier,
                                     const internal::PreprocessTrace& trace, PoseResult& result) const {
  const float inlier_sq = inlier * inlier;
  const Eigen::Matrix3f R = world_T_obj.topLeftCorner<3, 3>().cast<float>();
  const Eigen::Vector3f t = world_T_obj.topRightCorner<3, 1>().cast<float>();
  const Eigen::Vector3f& viewpoint = params.features.viewpoint_m;
  const bool have_plane = trace.plane.allFinite();
  const float band = static_cast<float>(trace.plane_band_m);
  // Fitness on the finer scene (the voxel centroids of the registration cloud lie up to ~0.7 voxel
  // apart, which would hide shape differences such as a cylinder's against a box's).
  const double fitness_m = fitness_distance_m(inlier);
  const float fitness_sq = static_cast<float>(fitness_m * fitness_m);
  const PointCloud::Ptr fine = fine_scene_near(fine_world, world_T_obj, static_cast<float>(fitness_m));
  pcl::KdTreeFLANN<pcl::PointXYZ> scene_tree;
  if (!fine->empty()) scene_tree.setInputCloud(fine);
  pcl::Indices index(1);
  std::vector<float> sq_dist(1);
  int visible = 0;
  int explained = 0;
  for (std::size_t i = 0; i < model->size(); ++i) {
    const Eigen::Vector3f p = R * (*model)[i].getVector3fMap() + t;
    const Eigen::Vector3f n = R * (*model_normals)[i].getNormalVector3fMap();
    const Eigen::Vector3f to_view = viewpoint - p;
    if (n.dot(to_view) <= static_cast<float>(params.acceptance.min_view_cos) * to_view.norm()) continue;
    // Model points inside the removed support-plane band cannot be explained by the scene.
    if (have_plane && trace.plane.head<3>().dot(p) + trace.plane(3) <= band) continue;
    ++visible;
    if (fine->empty()) continue;
    pcl::PointXYZ q;
    q.getVector3fMap() = (*model)[i].getVector3fMap();  // the fine scene is in the object frame
    if (scene_tree.nearestKSearch(q, 1, index, sq_dist) > 0 && sq_dist[0] < fitness_sq) ++explained;
  }
  result.inliers = explained;
  result.fitness = visible > 0 ? static_cast<double>(explained) / visible : 0.0;

  const Eigen::Matrix3f Rt = R.transpose();
  const Eigen::Vector3f t_obj = -(Rt * t);
  const VisibleModel culled = visible_model(world_T_obj, trace);
  const pcl::KdTreeFLANN<pcl::PointXYZ>& target = culled.or_whole(model_tree);
  int scene_inliers = 0;
  double sum_sq = 0.0;
  for (const auto& s : *scene) {
    pcl::PointXYZ q;
    q.getVector3fMap() = Rt * s.getVector3fMap() + t_obj;
    if (target.nearestKSearch(q, 1, index, sq_dist) > 0 && sq_dist[0] < inlier_sq) {
      ++scene_inliers;
      sum_sq += sq_dist[0];
    }
  }
  result.scene_inlier_ratio = scene->empty() ? 0.0 : static_cast<double>(scene_inliers) / scene->size();
  result.inlier_rmse_m = scene_inliers > 0 ? std::sqrt(sum_sq / scene_inliers) : 0.0;
}

}  // namespace depth
}  // namespace rovi_vision
