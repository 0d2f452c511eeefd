// Least-squares rigid transform between corresponding point sets (Kabsch / Umeyama without scale).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rovi_vision {
namespace depth {

/// dst_T_src, the proper rigid transform (det R = +1) minimising sum |R src_i + t - dst_i|^2.
/// src and dst are (N,3), N >= 3. Throws std::invalid_argument on a size mismatch, fewer than
/// three points, non-finite values or degenerate (collinear or coincident) points.
Eigen::Matrix4d kabsch(const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>& src,
                       const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>& dst);

/// The same for exactly three correspondences, without allocation and without throwing: returns
/// false for a degenerate triangle. For the RANSAC inner loop.
bool kabsch3(const Eigen::Matrix3f& src_cols, const Eigen::Matrix3f& dst_cols, Eigen::Matrix3f& R,
             Eigen::Vector3f& t);

}  // namespace depth
}  // namespace rovi_vision
