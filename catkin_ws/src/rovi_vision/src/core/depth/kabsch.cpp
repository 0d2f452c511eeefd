#include "rovi_vision/depth/kabsch.hpp"

#include <Eigen/SVD>

#include <stdexcept>
#include <string>

namespace rovi_vision {
namespace depth {

namespace {

// R = V diag(1, 1, d) U^T with d = sign(det(V U^T)), the rotation (never a reflection) that best
// maps the centred src onto the centred dst, given H = sum src_c dst_c^T.
template <typename Scalar>
Eigen::Matrix<Scalar, 3, 3> rotation_from_cross_covariance(const Eigen::Matrix<Scalar, 3, 3>& H) {
  Eigen::JacobiSVD<Eigen::Matrix<Scalar, 3, 3>> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix<Scalar, 3, 3>& U = svd.matrixU();
  const Eigen::Matrix<Scalar, 3, 3>& V = svd.matrixV();
  Eigen::Matrix<Scalar, 3, 1> d(1, 1, (V * U.transpose()).determinant() < 0 ? -1 : 1);
  return V * d.asDiagonal() * U.transpose();
}

}  // namespace

Eigen::Matrix4d kabsch(const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>& src,
                       const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>& dst) {
  if (src.rows() != dst.rows()) {
    throw std::invalid_argument("kabsch: src has " + std::to_string(src.rows()) + " points but dst has " +
                                std::to_string(dst.rows()));
  }
  if (src.rows() < 3) {
    throw std::invalid_argument("kabsch: need at least 3 correspondences, got " + std::to_string(src.rows()));
  }
  if (!src.allFinite() || !dst.allFinite()) {
    throw std::invalid_argument("kabsch: src and dst must be finite (found NaN or inf)");
  }
  const Eigen::RowVector3d src_mean = src.colwise().mean();
  const Eigen::RowVector3d dst_mean = dst.colwise().mean();
  const Eigen::Matrix<double, Eigen::Dynamic, 3> src_c = src.rowwise() - src_mean;
  const Eigen::Matrix<double, Eigen::Dynamic, 3> dst_c = dst.rowwise() - dst_mean;
  const Eigen::Matrix3d H = src_c.transpose() * dst_c;
  // Rank < 2 leaves a rotation about a line (or everything) undetermined.
  const Eigen::Vector3d sv_src = Eigen::JacobiSVD<Eigen::Matrix3d>(src_c.transpose() * src_c).singularValues();
  const Eigen::Vector3d sv_dst = Eigen::JacobiSVD<Eigen::Matrix3d>(dst_c.transpose() * dst_c).singularValues();
  if (sv_src(1) <= 1e-12 * std::max(sv_src(0), 1e-300) || sv_dst(1) <= 1e-12 * std::max(sv_dst(0), 1e-300) ||
      sv_src(0) <= 0.0 || sv_dst(0) <= 0.0) {
    throw std::invalid_argument("kabsch: degenerate correspondences (all points coincident or collinear)");
  }
  const Eigen::Matrix3d R = rotation_from_cross_covariance<double>(H);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = dst_mean.transpose() - R * src_mean.transpose();
  return T;
}

bool kabsch3(const Eigen::Matrix3f& src_cols, const Eigen::Matrix3f& dst_cols, Eigen::Matrix3f& R,
             Eigen::Vector3f& t) {
  const Eigen::Vector3f src_mean = src_cols.rowwise().mean();
  const Eigen::Vector3f dst_mean = dst_cols.rowwise().mean();
  const Eigen::Matrix3f src_c = src_cols.colwise() - src_mean;
  const Eigen::Matrix3f dst_c = dst_cols.colwise() - dst_mean;
  // Triangle area check (twice the area): collinear samples have no unique rotation.
  const float area_src = (src_c.col(1) - src_c.col(0)).cross(src_c.col(2) - src_c.col(0)).norm();
  const float area_dst = (dst_c.col(1) - dst_c.col(0)).cross(dst_c.col(2) - dst_c.col(0)).norm();
  if (!(area_src > 1e-8f) || !(area_dst > 1e-8f)) return false;
  R = rotation_from_cross_covariance<float>(src_c * dst_c.transpose());
  t = dst_mean - R * src_mean;
  return true;
}

}  // namespace depth
}  // namespace rovi_vision
