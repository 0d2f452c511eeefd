// Visibility culling of the model per hypothesis: the model points that face the sensor at a pose. The
// sensor sees only those faces; matching a noisy scene against the whole model lets the points that noise
// pushes inside a visible face fall onto a hidden face or across an edge, so that only the points pushed
// outside pull on the visible face and the estimate drifts along the view (icp.visible_only).
#include <algorithm>
#include <cmath>
#include <utility>

#include "estimator_impl.hpp"

namespace rovi_vision {
namespace depth {

namespace {

// A culled cloud of fewer points is not used (the whole model is): a pose that shows almost nothing of the
// model to the sensor has no visible side to prefer.
constexpr std::size_t kMinVisiblePoints = 10;

}  // namespace

bool DepthPoseEstimator::Impl::model_point_visible(const Eigen::Vector3f& p_world, const Eigen::Vector3f& n_world,
                                                   const internal::PreprocessTrace& trace, double min_cos) const {
  const Eigen::Vector3f to_view = params.features.viewpoint_m - p_world;
  if (n_world.dot(to_view) <= static_cast<float>(min_cos) * to_view.norm()) return false;
  // Model points inside the removed support-plane band cannot be explained by the scene.
  return !(trace.plane.allFinite() &&
           trace.plane.head<3>().dot(p_world) + trace.plane(3) <= static_cast<float>(trace.plane_band_m));
}

DepthPoseEstimator::Impl::VisibleFineModel DepthPoseEstimator::Impl::visible_fine_model(
    const Eigen::Matrix4d& world_T_obj, const internal::PreprocessTrace& trace, float spacing_m) const {
  VisibleFineModel out{model_fine, model_fine_tree};
  if (!culls(trace)) return out;
  const Eigen::Matrix3f R = world_T_obj.topLeftCorner<3, 3>().cast<float>();
  const Eigen::Vector3f t = world_T_obj.topRightCorner<3, 1>().cast<float>();
  // Every stride-th point of the voxel-ordered fine model: an even thinning to about spacing_m.
  const float fine_leaf_m = params.icp.leaf_m > 0.0f ? params.icp.leaf_m : params.model_leaf_m;
  const float ratio = spacing_m / fine_leaf_m;
  const std::size_t stride = ratio > 1.0f ? static_cast<std::size_t>(std::lround(ratio * ratio)) : 1;
  pcl::PointCloud<pcl::PointNormal>::Ptr kept(new pcl::PointCloud<pcl::PointNormal>);
  std::vector<float> weights;
  for (std::size_t i = 0; i < model_fine->size(); i += stride) {
    const auto& p = (*model_fine)[i];
    const Eigen::Vector3f p_world = R * p.getVector3fMap() + t;
    const Eigen::Vector3f n_world = R * p.getNormalVector3fMap();
    if (model_point_visible(p_world, n_world, trace, params.icp.visible_min_cos)) {
      kept->push_back(p);
      weights.push_back(std::max(0.0f, n_world.dot((params.features.viewpoint_m - p_world).normalized())));
    }
  }
  if (kept->size() < kMinVisiblePoints) return out;
  out.cloud = kept;
  out.weights = std::move(weights);
  out.tree.reset(new pcl::search::KdTree<pcl::PointNormal>(false));  // unsorted: the mixture sums them
  out.tree->setInputCloud(kept);
  return out;
}

DepthPoseEstimator::Impl::VisibleModel DepthPoseEstimator::Impl::visible_model(
    const Eigen::Matrix4d& world_T_obj, const internal::PreprocessTrace& trace) const {
  VisibleModel out;
  if (!culls(trace)) return out;
  const Eigen::Matrix3f R = world_T_obj.topLeftCorner<3, 3>().cast<float>();
  const Eigen::Vector3f t = world_T_obj.topRightCorner<3, 1>().cast<float>();
  PointCloud::Ptr kept(new PointCloud);
  for (std::size_t i = 0; i < model->size(); ++i) {
    if (model_point_visible(R * (*model)[i].getVector3fMap() + t, R * (*model_normals)[i].getNormalVector3fMap(),
                            trace, params.icp.visible_min_cos)) {
      kept->push_back((*model)[i]);
    }
  }
  if (kept->size() < kMinVisiblePoints) return out;
  out.tree.reset(new pcl::KdTreeFLANN<pcl::PointXYZ>);
  out.tree->setInputCloud(kept);
  return out;
}

}  // namespace depth
}  // namespace rovi_vision
