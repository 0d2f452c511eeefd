// ICP refinement under the upright prior (x, y, yaw and optionally z) or with PCL's ICP, and the finer scene
// clouds it runs on.
#include <pcl/common/common.h>
#include <pcl/common/io.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/transformation_estimation_point_to_plane_lls.h>

#include <Eigen/SVD>

#include <cmath>
#include <sstream>

#include "estimator_impl.hpp"

namespace rovi_vision {
namespace depth {

namespace internal {

// Nearest rotation (det +1) to a numerically rotation-like matrix.
Eigen::Matrix4d orthonormalised(const Eigen::Matrix4d& T) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(T.topLeftCorner<3, 3>(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0.0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) = -U.col(2);
    R = U * svd.matrixV().transpose();
  }
  Eigen::Matrix4d out = Eigen::Matrix4d::Identity();
  out.topLeftCorner<3, 3>() = R;
  out.topRightCorner<3, 1>() = T.topRightCorner<3, 1>();
  return out;
}

std::string format_vector(const Eigen::Vector3f& v) {
  std::ostringstream s;
  s.precision(3);
  s << std::fixed << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

pcl::PointCloud<pcl::PointNormal>::Ptr with_normals(const PointCloud& cloud, const NormalCloud* normals) {
  pcl::PointCloud<pcl::PointNormal>::Ptr out(new pcl::PointCloud<pcl::PointNormal>);
  out->resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    (*out)[i].getVector3fMap() = cloud[i].getVector3fMap();
    if (normals) {
      (*out)[i].getNormalVector3fMap() = (*normals)[i].getNormalVector3fMap();
    } else {
      (*out)[i].getNormalVector3fMap().setZero();
    }
    (*out)[i].curvature = 0.0f;
  }
  return out;
}


// Nearest-point or Gaussian-mixture matches: see estimator_impl.hpp.
bool upright_icp(const PointCloud& source_obj, const IcpTarget& target, const IcpParams& ip, float max_distance_m,
                 float kernel_sigma_m, bool z_free, Eigen::Matrix4d& delta) {
  delta.setIdentity();
  const float max_sq = max_distance_m * max_distance_m;
  const bool mixture = ip.method_kind == IcpMethod::gaussian_mixture;
  const double inv_two_var = 1.0 / (2.0 * static_cast<double>(kernel_sigma_m) * kernel_sigma_m);
  const float kernel_radius_m = 3.0f * kernel_sigma_m;
  const auto& model = target.cloud;
  pcl::Indices index(1);
  std::vector<float> sq_dist(1);
  std::vector<Eigen::Vector3d> q, m, n;
  bool any = false;
  for (int it = 0; it < ip.max_iterations; ++it) {
    q.clear();
    m.clear();
    n.clear();
    const Eigen::Matrix3d R = delta.topLeftCorner<3, 3>();
    const Eigen::Vector3d t = delta.topRightCorner<3, 1>();
    pcl::PointNormal query;
    for (const auto& p : source_obj) {
      const Eigen::Vector3d qi = R * p.getVector3fMap().cast<double>() + t;
      query.getVector3fMap() = qi.cast<float>();
      if (mixture) {
        // E step: the expected model point of qi under the mixture (the weighted mean within 3 sigma); a
        // point farther from the model (far from the start pose) takes its nearest point, as in ICP.
        if (target.tree.radiusSearch(query, kernel_radius_m, index, sq_dist) < 1) {
          if (target.tree.nearestKSearch(query, 1, index, sq_dist) < 1 || sq_dist[0] > max_sq) continue;
          q.push_back(qi);
          m.push_back(model[static_cast<std::size_t>(index[0])].getVector3fMap().cast<double>());
          n.push_back(Eigen::Vector3d::Zero());
          continue;
        }
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        double total = 0.0;
        for (std::size_t j = 0; j < index.size(); ++j) {
          const auto k = static_cast<std::size_t>(index[j]);
          const double w = (target.weights.empty() ? 1.0 : target.weights[k]) * std::exp(-sq_dist[j] * inv_two_var);
          sum += w * model[k].getVector3fMap().cast<double>();
          total += w;
        }
        if (!(total > 0.0)) continue;
        q.push_back(qi);
        m.push_back(sum / total);
        n.push_back(Eigen::Vector3d::Zero());
        continue;
      }
      if (target.tree.nearestKSearch(query, 1, index, sq_dist) < 1 || sq_dist[0] > max_sq) continue;
      const auto& mi = model[static_cast<std::size_t>(index[0])];
      q.push_back(qi);
      m.push_back(mi.getVector3fMap().cast<double>());
      n.push_back(mi.getNormalVector3fMap().cast<double>());
    }
    if (q.size() < 3) return any;
    double yaw = 0.0;
    Eigen::Vector3d dt = Eigen::Vector3d::Zero();
    const double count = static_cast<double>(q.size());
    if (ip.method_kind != IcpMethod::point_to_plane) {  // point-to-point, also the mixture's M step
      Eigen::Vector3d cq = Eigen::Vector3d::Zero(), cm = Eigen::Vector3d::Zero();
      for (std::size_t i = 0; i < q.size(); ++i) {
        cq += q[i];
        cm += m[i];
      }
      cq /= count;
      cm /= count;
      double sxx = 0.0, sxy = 0.0;  // sum of dot and cross products of the centred xy coordinates
      for (std::size_t i = 0; i < q.size(); ++i) {
        const Eigen::Vector2d a = (q[i] - cq).head<2>(), b = (m[i] - cm).head<2>();
        sxx += a.dot(b);
        sxy += a.x() * b.y() - a.y() * b.x();
      }
      // The mixture's M step moves only: its targets (weighted means) pull the yaw off the point-to-plane
      // steps' (measured: median |e_yaw| 3.2 deg against 0.7 at 8 mm), and its point is the translation.
      yaw = mixture ? 0.0 : std::atan2(sxy, sxx);
      const Eigen::Matrix2d R2 = Eigen::Rotation2Dd(yaw).toRotationMatrix();
      dt.head<2>() = cm.head<2>() - R2 * cq.head<2>();
      if (z_free) dt.z() = cm.z() - cq.z();
    } else {
      const int k = z_free ? 4 : 3;  // unknowns x, y, yaw (, z)
      Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
      Eigen::Vector4d b = Eigen::Vector4d::Zero();
      for (std::size_t i = 0; i < q.size(); ++i) {
        if (!n[i].allFinite()) continue;
        const Eigen::Vector4d J(n[i].x(), n[i].y(), n[i].y() * q[i].x() - n[i].x() * q[i].y(), n[i].z());
        const double r = n[i].dot(q[i] - m[i]);
        A += J * J.transpose();
        b += J * r;
      }
      const Eigen::MatrixXd Ak = A.topLeftCorner(k, k) + 1e-9 * Eigen::MatrixXd::Identity(k, k);
      const Eigen::VectorXd x = -Ak.ldlt().solve(b.head(k));
      if (!x.allFinite()) return any;
      dt.x() = x(0);
      dt.y() = x(1);
      yaw = x(2);
      if (z_free) dt.z() = x(3);
    }
    Eigen::Matrix4d step = Eigen::Matrix4d::Identity();
    step.topLeftCorner<3, 3>() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    step.topRightCorner<3, 1>() = dt;
    delta = step * delta;
    any = true;
    if (dt.squaredNorm() + yaw * yaw < ip.transformation_epsilon) break;
  }
  return any;
}

}  // namespace internal

using internal::orthonormalised;
using internal::upright_icp;
using internal::with_normals;

PointCloud::Ptr DepthPoseEstimator::Impl::fine_scene_around(const internal::PreprocessTrace& trace,
                                                            const PointCloud& cluster, float margin_m) const {
  Eigen::Vector4f lo, hi;
  pcl::getMinMax3D(cluster, lo, hi);
  const Eigen::Vector3f box_lo = lo.head<3>() - Eigen::Vector3f::Constant(margin_m);
  const Eigen::Vector3f box_hi = hi.head<3>() + Eigen::Vector3f::Constant(margin_m);
  const bool have_plane = trace.plane.allFinite();
  const float plane_d = static_cast<float>(trace.plane_band_m);
  PointCloud::Ptr near(new PointCloud);
  for (const auto& p : *trace.before_voxel_grid) {
    const Eigen::Vector3f v = p.getVector3fMap();
    if ((v.array() < box_lo.array()).any() || (v.array() > box_hi.array()).any()) continue;
    if (have_plane) {
      const float d = trace.plane.head<3>().dot(v) + trace.plane(3);
      if (std::abs(d) <= plane_d || (params.preprocess.plane_removal.remove_below && d < plane_d)) continue;
    }
    near->push_back(p);
  }
  const float leaf_m = fine_leaf_m(trace);
  return leaf_m > 0.0f ? internal::voxel_grid(near, leaf_m) : near;
}

PointCloud::Ptr DepthPoseEstimator::Impl::fine_scene_near(const PointCloud& fine_world,
                                                          const Eigen::Matrix4d& world_T_obj, float margin_m) const {
  const Eigen::Matrix4f obj_T_world = world_T_obj.inverse().cast<float>();
  Eigen::Vector4f lo, hi;
  pcl::getMinMax3D(*model, lo, hi);
  const Eigen::Vector3f margin = Eigen::Vector3f::Constant(margin_m);
  const Eigen::Vector3f box_lo = lo.head<3>() - margin;
  const Eigen::Vector3f box_hi = hi.head<3>() + margin;
  PointCloud::Ptr near(new PointCloud);
  for (const auto& p : fine_world) {
    pcl::PointXYZ q;
    q.getVector3fMap() = obj_T_world.topLeftCorner<3, 3>() * p.getVector3fMap() + obj_T_world.topRightCorner<3, 1>();
    if ((q.getVector3fMap().array() >= box_lo.array()).all() && (q.getVector3fMap().array() <= box_hi.array()).all()) {
      near->push_back(q);
    }
  }
  return near;
}

void DepthPoseEstimator::Impl::refine(const PointCloud& fine_world, const Context& ctx, float max_distance_m,
                                      Eigen::Matrix4d& world_T_obj, PoseResult& result) const {
  const IcpMethod method = refine_method(ctx);
  if (method != IcpMethod::gaussian_mixture) {
    refine_stage(fine_world, ctx, max_distance_m, method, params.icp.max_iterations, true, world_T_obj, result);
    return;
  }
  // Point-to-plane first, which settles the yaw in a few steps (the EM's point-to-point steps turn slowly), on the
  // culled model (the whole model's steps alone gave a better median yaw but more 90-degree turns), then optionally
  // on the whole model from there (whole_model_yaw_iterations: a steadier yaw under depth noise). The EM steps,
  // which remove the nearest-point matches' bias along the view, follow on the winning candidate only
  // (refine_translation): they only move it, and they are the costliest steps (about 15 ms each at 8 mm of noise).
  refine_stage(fine_world, ctx, max_distance_m, IcpMethod::point_to_plane, params.icp.max_iterations, true,
               world_T_obj, result);
  if (params.icp.whole_model_yaw_iterations > 0) {
    PoseResult whole = result;
    refine_stage(fine_world, ctx, max_distance_m, IcpMethod::point_to_plane, params.icp.whole_model_yaw_iterations,
                 false, world_T_obj, whole);
  }
}

bool DepthPoseEstimator::Impl::refine_translation(const PointCloud& fine_world, const Context& ctx,
                                                  float max_distance_m, Eigen::Matrix4d& world_T_obj,
                                                  PoseResult& result) const {
  if (refine_method(ctx) != IcpMethod::gaussian_mixture) return false;
  PoseResult em = result;
  refine_stage(fine_world, ctx, max_distance_m, IcpMethod::gaussian_mixture, params.icp.mixture_max_iterations, true,
               world_T_obj, em);
  result.icp_converged = result.icp_converged || em.icp_converged;
  return true;
}

void DepthPoseEstimator::Impl::refine_stage(const PointCloud& fine_world, const Context& ctx, float max_distance_m,
                                            IcpMethod method, int iterations, bool culled,
                                            Eigen::Matrix4d& world_T_obj, PoseResult& result) const {
  IcpParams ip = params.icp;
  ip.method_kind = method;
  ip.max_iterations = iterations;
  const UprightPrior& prior = ctx.prior;
  const PointCloud::Ptr source = fine_scene_near(fine_world, world_T_obj, max_distance_m);
  if (source->size() < 3) return;
  const bool mixture = ip.method_kind == IcpMethod::gaussian_mixture;
  const VisibleFineModel target = culled ? visible_fine_model(world_T_obj, ctx.trace, mixture ? 0.5f * kernel_sigma_m(ctx)
                                                                                             : 0.0f)
                                         : VisibleFineModel{model_fine, model_fine_tree};
  Eigen::Matrix4d correction;  // obj'_T_obj
  if (prior.enabled) {
    result.icp_converged = upright_icp(*source, target.target(), ip, max_distance_m, kernel_sigma_m(ctx),
                                       !prior.has_plane, correction);
  } else {
    pcl::IterativeClosestPoint<pcl::PointNormal, pcl::PointNormal> icp;
    if (ip.method_kind == IcpMethod::point_to_plane) {
      icp.setTransformationEstimation(
          pcl::make_shared<pcl::registration::TransformationEstimationPointToPlaneLLS<pcl::PointNormal,
                                                                                     pcl::PointNormal>>());
    }
    icp.setSearchMethodTarget(target.tree, true);
    icp.setInputTarget(target.cloud);
    icp.setInputSource(with_normals(*source, nullptr));
    icp.setMaxCorrespondenceDistance(max_distance_m);
    icp.setMaximumIterations(ip.max_iterations);
    icp.setTransformationEpsilon(ip.transformation_epsilon);
    icp.setEuclideanFitnessEpsilon(0.0);
    pcl::PointCloud<pcl::PointNormal> aligned;
    icp.align(aligned);
    result.icp_converged = icp.hasConverged();
    correction = icp.getFinalTransformation().cast<double>();
  }
  if (!result.icp_converged) return;
  world_T_obj = orthonormalised(world_T_obj * orthonormalised(correction).inverse());
}

}  // namespace depth
}  // namespace rovi_vision
