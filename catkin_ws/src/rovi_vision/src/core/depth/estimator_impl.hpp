// Internal: the DepthPoseEstimator's implementation object and the helpers shared by its translation units
// (registration.cpp: the pipeline, ransac.cpp, icp.cpp, hypotheses.cpp). Not installed; PCL inside.
#pragma once

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "pcl_internal.hpp"

namespace rovi_vision {
namespace depth {

namespace internal {

using Timings = std::vector<std::pair<std::string, double>>;

// ---- The upright prior ----
// The nearest upright pose to (R, t): R turned by the smallest rotation that takes its z axis onto
// up, and, with a support plane, the origin moved along the plane normal onto the plane.
struct UprightPrior {
  bool enabled = false;
  bool has_plane = false;
  Eigen::Vector3f up = Eigen::Vector3f::UnitZ();
  Eigen::Vector4f plane = Eigen::Vector4f::Zero();

  void snap(Eigen::Matrix3f& R, Eigen::Vector3f& t) const {
    R = Eigen::Quaternionf::FromTwoVectors(R.col(2), up).toRotationMatrix() * R;
    if (has_plane) t -= (plane.head<3>().dot(t) + plane(3)) * plane.head<3>();
  }
  void snap(Eigen::Matrix4d& T) const {
    Eigen::Matrix3f R = T.topLeftCorner<3, 3>().cast<float>();
    Eigen::Vector3f t = T.topRightCorner<3, 1>().cast<float>();
    snap(R, t);
    T.topLeftCorner<3, 3>() = R.cast<double>();
    T.topRightCorner<3, 1>() = t.cast<double>();
  }
};

// Adds s to the entry called name (appended on first use).
void add_time(Timings& timings, const std::string& name, double s);
// Yaw of R2 relative to R1 about z, wrapped to [-period / 2, period / 2).
double relative_yaw(const Eigen::Matrix4d& T1, const Eigen::Matrix4d& T2, double period);
// Nearest rotation (det +1) to a numerically rotation-like matrix.
Eigen::Matrix4d orthonormalised(const Eigen::Matrix4d& T);
std::string format_vector(const Eigen::Vector3f& v);
pcl::PointCloud<pcl::PointNormal>::Ptr with_normals(const PointCloud& cloud, const NormalCloud* normals);
// The ICP target: the fine model (object frame, outward normals) with its kd-tree and, for the Gaussian
// mixture, each point's weight (the sensor's sampling density there; empty: all 1).
struct IcpTarget {
  const pcl::PointCloud<pcl::PointNormal>& cloud;
  const pcl::search::KdTree<pcl::PointNormal>& tree;
  const std::vector<float>& weights;
};
// ICP over x, y and the yaw about the object's z axis (the upright prior), plus z when z_free, in the
// object frame: the scene points (object frame) are matched to the fine model (the nearest point, or the
// Gaussian-weighted mean within 3 kernel_sigma_m), and each iteration solves for the correction
// D = [Rz(yaw), (x, y, z)] that moves them onto it: exactly by 2-D Procrustes (point-to-point, Gaussian
// mixture) or linearised (point-to-plane). Returns false with fewer than three matches; delta receives
// obj'_T_obj (as PCL's final transformation).
bool upright_icp(const PointCloud& source_obj, const IcpTarget& target, const IcpParams& ip, float max_distance_m,
                 float kernel_sigma_m, bool z_free, Eigen::Matrix4d& delta);

}  // namespace internal

using internal::NormalCloud;
using internal::PointCloud;
using internal::Stopwatch;
using internal::Timings;
using internal::UprightPrior;

struct DepthPoseEstimator::Impl {
  EstimatorParams params;
  PointCloud::Ptr model;           // voxelised, object frame
  NormalCloud::Ptr model_normals;  // outward
  Descriptors model_descriptors;
  pcl::KdTreeFLANN<pcl::PointXYZ> model_tree;
  pcl::PointCloud<pcl::PointNormal>::Ptr model_fine;  // ICP target
  pcl::search::KdTree<pcl::PointNormal>::Ptr model_fine_tree;
  double model_footprint_m = 0.0;  // diameter of the model's footprint about its z axis
  double model_height_m = 0.0;     // top of the model above its origin

  // Everything estimate() derives from the preprocessing before registering a cluster.
  struct Context {
    internal::PreprocessTrace trace;
    UprightPrior prior;
    RansacParams ransac;
    float icp_distance_m = 0.0f;
    double sigma_m = 0.0;
  };
  struct Candidate {
    Eigen::Matrix4d world_T_obj = Eigen::Matrix4d::Identity();
    const char* source = "";
    double overlap = -1.0;
  };

  PoseResult estimate(const Cloud& scene) const;
  // The clusters of the preprocessed scene worth registering (the whole scene without clustering or
  // without a plane); why receives a summary when none is.
  std::vector<PointCloud::Ptr> select_clusters(const PointCloud::Ptr& scene, const Context& ctx,
                                               std::string& why) const;
  // Registers one cluster: the hypotheses (RANSAC, yaw search), coarse ICP and ranking, full ICP and
  // scoring of the best few. result gets the winner (status no_hypothesis if there was none).
  void register_cluster(const PointCloud::Ptr& cluster_in, const Context& ctx, Timings& timings,
                        PoseResult& result) const;
  bool ransac_hypothesis(const PointCloud& cluster, const Context& ctx, Timings& timings, PoseResult& result,
                         Eigen::Matrix4d& world_T_obj) const;
  // The pose with the given yaw (about the up axis) that puts the centroid of the sensor-facing model
  // points above the plane band on the cluster centroid, the origin on the plane.
  Eigen::Matrix4d yaw_search_pose(double yaw_rad, const Eigen::Vector3f& centroid, const Context& ctx) const;
  // Cheap soft two-way overlap on the registration clouds (cluster and model voxels), for the ranking.
  double quick_overlap(const PointCloud& cluster, const pcl::KdTreeFLANN<pcl::PointXYZ>& cluster_tree,
                       const Eigen::Matrix4d& world_T_obj, const Context& ctx) const;
  // ICP from world_T_obj: the refinement's method (refine_method); for the mixture its point-to-plane steps only
  // (the candidates are ranked after them), and refine_translation, the EM steps, on the winner.
  void refine(const PointCloud& fine_world, const Context& ctx, float max_distance_m, Eigen::Matrix4d& world_T_obj,
              PoseResult& result) const;
  // The mixture's EM steps (translation only) from world_T_obj; nothing for the other methods. Returns whether any ran.
  bool refine_translation(const PointCloud& fine_world, const Context& ctx, float max_distance_m,
                          Eigen::Matrix4d& world_T_obj, PoseResult& result) const;
  // culled: match the model culled to the points visible at the stage's start (visible_fine_model).
  void refine_stage(const PointCloud& fine_world, const Context& ctx, float max_distance_m, IcpMethod method,
                    int iterations, bool culled, Eigen::Matrix4d& world_T_obj, PoseResult& result) const;
  // The Gaussian mixture's sigma: the scene's noise, at least the fine model's spacing.
  float kernel_sigma_m(const Context& ctx) const {
    return std::max(params.icp.leaf_m > 0.0f ? params.icp.leaf_m : params.model_leaf_m, static_cast<float>(ctx.sigma_m));
  }
  // The refinement's method: the mixture only above its noise floor (below, nearest-point matches are as
  // good, as the edge bias scales with sigma, and cheaper), and only under the upright prior.
  IcpMethod refine_method(const Context& ctx) const {
    const IcpMethod m = params.icp.method_kind;
    if (m != IcpMethod::gaussian_mixture) return m;
    return ctx.prior.enabled && ctx.sigma_m > params.icp.mixture_min_sigma_m ? m : IcpMethod::point_to_plane;
  }
  // Whether the model is culled to its visible points per hypothesis: icp.visible_only, unless the scene's noise is
  // known to be at most the mixture's floor. The culling removes a bias that grows with the noise; below the floor
  // the whole model is as accurate, and cheaper (no culled kd-tree per hypothesis).
  bool culls(const internal::PreprocessTrace& trace) const {
    if (!params.icp.visible_only) return false;
    const bool sigma_known = params.noise.enabled && std::isfinite(trace.noise_sigma_m);
    return !sigma_known || trace.noise_sigma_m > params.icp.mixture_min_sigma_m;
  }
  // The leaf of the finer scene: icp.leaf_m, grown to the noise sigma (finer cells would only keep noise).
  float fine_leaf_m(const internal::PreprocessTrace& trace) const {
    if (!(params.icp.leaf_m > 0.0f) || !params.noise.enabled || !std::isfinite(trace.noise_sigma_m)) {
      return params.icp.leaf_m;
    }
    return std::max(params.icp.leaf_m, static_cast<float>(trace.noise_sigma_m));
  }
  // The finer scene around a cluster: the last full-resolution cloud within margin_m of the cluster's
  // bounding box, minus the support-plane band, on the fine leaf (world frame).
  PointCloud::Ptr fine_scene_around(const internal::PreprocessTrace& trace, const PointCloud& cluster,
                                    float margin_m) const;
  // The points of fine_world within margin_m of the model's box at world_T_obj, in the object frame.
  PointCloud::Ptr fine_scene_near(const PointCloud& fine_world, const Eigen::Matrix4d& world_T_obj,
                                  float margin_m) const;
  double fitness_distance_m(float inlier_m) const {
    return std::max(params.acceptance.fitness_distance_m, static_cast<double>(inlier_m) *
                                                              params.acceptance.fitness_distance_m /
                                                              params.ransac.inlier_distance_m);
  }
  void score(const PointCloud::ConstPtr& scene, const PointCloud& fine_world, const Eigen::Matrix4d& world_T_obj,
             float inlier_m, const internal::PreprocessTrace& trace, PoseResult& result) const;
  // Whether a model point (world frame, outward normal) faces the sensor, cos(normal, direction to the
  // viewpoint) > min_cos, and lies above the removed plane band (visibility.cpp).
  bool model_point_visible(const Eigen::Vector3f& p_world, const Eigen::Vector3f& n_world,
                           const internal::PreprocessTrace& trace, double min_cos) const;
  bool model_point_visible(const Eigen::Vector3f& p_world, const Eigen::Vector3f& n_world,
                           const internal::PreprocessTrace& trace) const {
    return model_point_visible(p_world, n_world, trace, params.acceptance.min_view_cos);
  }
  // The fine model (ICP target) culled to the points visible at world_T_obj (when culls(trace); else, or
  // when too few are visible, the whole fine model), evenly thinned to about spacing_m if coarser than
  // the fine model's leaf (the mixture's kernel needs no finer model than half its sigma).
  // weights: cos of each point's view angle (the sensor's sampling density of its surface), for the
  // Gaussian mixture; empty when not culled.
  struct VisibleFineModel {
    pcl::PointCloud<pcl::PointNormal>::Ptr cloud;
    pcl::search::KdTree<pcl::PointNormal>::Ptr tree;
    std::vector<float> weights;
    internal::IcpTarget target() const { return {*cloud, *tree, weights}; }
  };
  VisibleFineModel visible_fine_model(const Eigen::Matrix4d& world_T_obj, const internal::PreprocessTrace& trace,
                                      float spacing_m = 0.0f) const;
  // The registration model's kd-tree culled likewise (when culls(trace)); tree null: use model_tree (the whole model).
  struct VisibleModel {
    std::shared_ptr<pcl::KdTreeFLANN<pcl::PointXYZ>> tree;
    const pcl::KdTreeFLANN<pcl::PointXYZ>& or_whole(const pcl::KdTreeFLANN<pcl::PointXYZ>& whole) const {
      return tree ? *tree : whole;
    }
  };
  VisibleModel visible_model(const Eigen::Matrix4d& world_T_obj, const internal::PreprocessTrace& trace) const;
};

}  // namespace depth
}  // namespace rovi_vision
