// Private to the collision scene's translation units: body records and the geometric helpers they share.
#pragma once

#include "ur5_planner/collision_scene.hpp"

#include <BulletCollision/CollisionShapes/btConvexShape.h>
#include <LinearMath/btTransform.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace ur5_planner
{
namespace detail
{
inline btTransform toBullet(const Eigen::Isometry3d& T)
{
  const Eigen::Matrix3d& R = T.linear();
  const Eigen::Vector3d& p = T.translation();
  return btTransform(btMatrix3x3(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
                     btVector3(p.x(), p.y(), p.z()));
}

inline bool finiteTransform(const Eigen::Isometry3d& T)
{
  return T.matrix().allFinite();
}

inline void checkRigid(const Eigen::Isometry3d& T, const std::string& what)
{
  if (!finiteTransform(T))
    throw std::invalid_argument(what + ": transform has non-finite entries");
  const Eigen::Matrix3d R = T.linear();
  if (!(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || R.determinant() < 0.0)
    throw std::invalid_argument(what + ": rotation is not orthonormal");
}

/// Separating-axis test of two oriented boxes (Ericson, Real-Time Collision Detection, 4.4.1):
/// true when they overlap. R: box axes in world, c: centres, e: half extents.
inline bool obbOverlap(const Eigen::Matrix3d& Ra, const Eigen::Vector3d& ca, const Eigen::Vector3d& ea,
                       const Eigen::Matrix3d& Rb, const Eigen::Vector3d& cb, const Eigen::Vector3d& eb)
{
  const Eigen::Matrix3d R = Ra.transpose() * Rb;
  const Eigen::Vector3d t = Ra.transpose() * (cb - ca);
  const Eigen::Matrix3d A = R.cwiseAbs().array() + 1e-9;
  for (int i = 0; i < 3; ++i)
    if (std::abs(t[i]) > ea[i] + A.row(i).dot(eb))
      return false;
  for (int j = 0; j < 3; ++j)
    if (std::abs(t.dot(R.col(j))) > ea.dot(A.col(j)) + eb[j])
      return false;
  for (int i = 0; i < 3; ++i)
  {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j)
    {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double ra = ea[i1] * A(i2, j) + ea[i2] * A(i1, j);
      const double rb = eb[j1] * A(i, j2) + eb[j2] * A(i, j1);
      if (std::abs(t[i2] * R(i1, j) - t[i1] * R(i2, j)) > ra + rb)
        return false;
    }
  }
  return true;
}

/// Lower bound on the distance between two oriented boxes: the largest gap of their projections on the six face
/// normals (projection on a unit axis never lengthens a distance). 0 when the projections overlap on every axis.
inline double obbGap(const Eigen::Matrix3d& Ra, const Eigen::Vector3d& ca, const Eigen::Vector3d& ea,
                     const Eigen::Matrix3d& Rb, const Eigen::Vector3d& cb, const Eigen::Vector3d& eb)
{
  const Eigen::Matrix3d R = Ra.transpose() * Rb;
  const Eigen::Vector3d t = Ra.transpose() * (cb - ca);
  const Eigen::Matrix3d A = R.cwiseAbs();
  double gap = 0.0;
  for (int i = 0; i < 3; ++i)
    gap = std::max(gap, std::abs(t[i]) - ea[i] - A.row(i).dot(eb));
  for (int j = 0; j < 3; ++j)
    gap = std::max(gap, std::abs(t.dot(R.col(j))) - ea.dot(A.col(j)) - eb[j]);
  return gap;
}

inline void checkQ(const Vector6d& q, const char* what)
{
  if (!q.allFinite())
    throw std::invalid_argument(std::string(what) + ": joint vector contains NaN or inf");
}
}  // namespace detail

struct CollisionScene::Body
{
  std::string owner;
  OwnerKind kind = OwnerKind::Link;
  int link = -1;                    // moving with this link; -1: static in the world
  Eigen::Isometry3d owner_T_shape;  // in the owner's frame (link frame or object frame)
  Eigen::Isometry3d link_T_shape;   // moving bodies: in the frame of `link`
  std::shared_ptr<btConvexShape> shape;
  double margin = 0.0;
  bool is_box = false;
  Eigen::Vector3d obb_center = Eigen::Vector3d::Zero();  // bounding box in the shape frame
  Eigen::Vector3d obb_half = Eigen::Vector3d::Zero();
  Eigen::Isometry3d world_T_shape = Eigen::Isometry3d::Identity();  // static bodies: cached world pose
};

/// Every body placed at one configuration: world poses of the moving bodies and world AABBs of all.
struct CollisionScene::Placement
{
  std::vector<Eigen::Isometry3d> links;
  std::vector<Eigen::Isometry3d> moving_pose;  // moving bodies only (static ones: Body::world_T_shape)
  std::vector<Eigen::Vector3d> center, lo, hi;
};

/// A configuration on a checked path: its placement, validity and lazily computed per-pair clearance bounds.
struct CollisionScene::Eval
{
  Vector6d q = Vector6d::Zero();
  double t = 0.0;              // position on the segment being bisected (0 .. 1)
  Placement placed;
  bool valid = false;
  std::vector<double> lower;   // per pair: lower bound on distance - padding (valid once tier > 0)
  std::vector<std::uint8_t> tier;   // 0 none, 1 AABB gap, 2 OBB face-axis gap, 3 GJK distance
  std::vector<Vector6d> radius;     // per body: max distance of its points from each upstream arm axis, here
};

}  // namespace ur5_planner
