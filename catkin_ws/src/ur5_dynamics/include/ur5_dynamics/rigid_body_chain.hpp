// The UR5's rigid-body dynamics as a serial chain of six revolute joints, by the recursive algorithms in body
// coordinates (Featherstone, "Rigid Body Dynamics Algorithms", 2008): RNEA for inverse dynamics, gravity and C qd,
// CRBA for the mass matrix. Fixed-size Eigen, no allocation and no work buffers kept between calls: every method is
// const and may run on several threads at once (the batch calls do).
//
// Conventions: body i's frame is the child frame of joint i; parent_T_child(q) = (Rot(axis, q) R0, o + Rot(axis, q) d)
// for a joint whose axis (unit, parent coordinates) passes through the point o; d = child origin - o at q = 0.
// Spatial vectors are split into angular and linear parts (no 6-vector ordering to get wrong).
// Raw pointers in and out: q, qd, qdd, tau, c, g are 6 doubles, M is 36 (symmetric, so row- and column-major alike).
#pragma once

#include <array>
#include <cstddef>

#include <Eigen/Core>

namespace ur5 {

struct ChainBody {
  Eigen::Vector3d axis_parent = Eigen::Vector3d::UnitZ();      ///< joint axis, unit, parent coordinates
  Eigen::Vector3d origin_parent = Eigen::Vector3d::Zero();     ///< a point of the axis, parent coordinates
  Eigen::Vector3d d_parent = Eigen::Vector3d::Zero();          ///< child origin - origin_parent at q = 0
  Eigen::Matrix3d R0 = Eigen::Matrix3d::Identity();            ///< parent_R_child at q = 0
  double mass_kg = 0.0;
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();      ///< m * centre of mass, child coordinates (kg m)
  Eigen::Matrix3d inertia_origin = Eigen::Matrix3d::Zero();    ///< about the child origin, child axes (kg m^2)
};

class RigidBodyChain {
 public:
  static constexpr int kBodies = 6;

  RigidBodyChain() = default;
  /// gravity_m_s2: in the chain root's coordinates (the root is fixed)
  RigidBodyChain(const std::array<ChainBody, kBodies>& bodies, const Eigen::Vector3d& gravity_m_s2);

  /// tau = M(q) qdd + C(q, qd) qd + g(q)
  void inverse_dynamics(const double* q, const double* qd, const double* qdd, double* tau) const;
  /// g(q)
  void gravity(const double* q, double* g) const;
  /// C(q, qd) qd
  void coriolis_torque(const double* q, const double* qd, double* c) const;
  /// M(q), 36 values, exactly symmetric
  void mass(const double* q, double* M) const;
  /// M, C qd and g with the link transforms computed once
  void mass_coriolis_torque_gravity(const double* q, const double* qd, double* M, double* c, double* g) const;

  /// Batch forms over n states stored row after row (q: n x 6, M: n x 36, ...). threads: 0 = automatic (one thread
  /// below kParallelMinRows states, else one per hardware thread with at least kMinRowsPerThread states each).
  /// Every state is computed alone, so the result does not depend on the thread count.
  void inverse_dynamics_batch(std::size_t n, const double* q, const double* qd, const double* qdd, double* tau,
                              int threads = 0) const;
  void gravity_batch(std::size_t n, const double* q, double* g, int threads = 0) const;
  void mass_batch(std::size_t n, const double* q, double* M, int threads = 0) const;
  void mass_coriolis_torque_gravity_batch(std::size_t n, const double* q, const double* qd, double* M, double* c,
                                          double* g, int threads = 0) const;
  /// The thread count a batch of n states runs on for a requested count (0 = automatic).
  static int batch_threads(std::size_t n, int requested);
  static constexpr std::size_t kParallelMinRows = 1000;
  static constexpr std::size_t kMinRowsPerThread = 250;

 private:
  struct Kinematics;
  void kinematics(const double* q, Kinematics& k) const;
  template <bool kVelocity, bool kAcceleration, bool kGravity>
  void rnea(const Kinematics& k, const double* qd, const double* qdd, double* tau) const;
  void crba(const Kinematics& k, double* M) const;

  struct Joint {
    Eigen::Vector3d origin_parent;
    Eigen::Vector3d d_child;  // R0^T d_parent: p = origin + R d_child
    bool offset = false;      // d_parent != 0: the child origin is off the axis
    int unit_axis = -1;       // s_w = sign * e_k exactly (k = 0, 1, 2; URDF axes usually are), else -1
    double axis_sign = 1.0;
    Eigen::Matrix3d R0;
    Eigen::Vector3d s_w, s_v;  // motion subspace in child coordinates (constant): angular, linear
    double m = 0.0;
    Eigen::Vector3d h;
    Eigen::Matrix3d I;
  };
  std::array<Joint, kBodies> joints_{};
  Eigen::Vector3d gravity_ = Eigen::Vector3d::Zero();
};

}  // namespace ur5
