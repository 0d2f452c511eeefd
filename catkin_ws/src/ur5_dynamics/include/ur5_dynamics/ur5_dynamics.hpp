// UR5 rigid-body dynamics on KDL, built from a URDF: mass matrix, Coriolis matrix, gravity, inverse dynamics,
// Jacobian and chain forward kinematics, with everything attached beyond the arm (the WSG50 gripper, its fingers at
// given positions) lumped into the last arm link as a rigid payload.
//
// Conventions: base frame = the chain root (link0), joint order = chain order (joint1..joint6), SI units,
// KDL's twist/wrench ordering (linear first) for Jacobian rows.
// The Coriolis matrix C(q, qd) is the Christoffel-consistent factorisation (Mdot - 2C skew-symmetric) computed
// exactly from the spatial link velocities and inertias (Echeandia and Wensing 2021), not by finite differences.
// mass, gravity, coriolis_torque, inverse_dynamics and computed_torque run on RigidBodyChain (our own RNEA/CRBA, const,
// no buffers: rigid_body_chain() may be used from several threads); the KDL solvers stay as the reference (*_kdl) and
// for the Jacobian and FK. The KDL solvers keep work buffers, so one Dynamics object must not be used from two threads
// at once.
// KDL stays out of this header (pimpl): users need Eigen only.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include "ur5_dynamics/rigid_body_chain.hpp"
#include "ur5_dynamics/ur5_kinematics.hpp"

namespace ur5 {

struct DynamicsOptions {
  std::string root_link = "link0";    ///< base frame of the chain
  std::string flange_link = "ee";     ///< end of the chain (fixed to the last moving link)
  /// Positions of the movable joints beyond the arm (payload), e.g. {"joint_r", 0.025}; every one must be given.
  std::map<std::string, double> payload_joint_positions;
  Eigen::Vector3d gravity{0.0, 0.0, -9.80665};  ///< m/s^2 in the root frame
};

/// The lumped payload: what hangs beyond the last moving joint, in that link's frame.
struct Payload {
  double mass_kg = 0.0;
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();       ///< centre of mass in the last arm link's frame
  Eigen::Matrix3d inertia_com = Eigen::Matrix3d::Zero();  ///< rotational inertia about the COM, same axes
  std::vector<std::string> links;                         ///< the lumped links
};

class Dynamics {
 public:
  /// Parses the URDF (throws std::invalid_argument if it cannot be parsed, the chain is missing, it does not have
  /// 6 joints, or a payload joint position is missing).
  explicit Dynamics(const std::string& urdf_xml, const DynamicsOptions& options = DynamicsOptions());
  ~Dynamics();
  Dynamics(Dynamics&&) noexcept;
  Dynamics& operator=(Dynamics&&) noexcept;

  Matrix6d mass(const Vector6d& q);                           ///< M(q), CRBA (RigidBodyChain)
  Matrix6d coriolis(const Vector6d& q, const Vector6d& qd);  ///< C(q, qd): C qd = Coriolis/centrifugal torque
  Vector6d coriolis_torque(const Vector6d& q, const Vector6d& qd);  ///< C qd, RNEA (RigidBodyChain)
  Vector6d gravity(const Vector6d& q);                        ///< g(q), RNEA (RigidBodyChain)
  /// tau = M qdd + C qd + g, RNEA (RigidBodyChain)
  Vector6d inverse_dynamics(const Vector6d& q, const Vector6d& qd, const Vector6d& qdd);
  /// The same four by KDL (ChainDynParam, ChainIdSolver_RNE): the reference the chain is checked against (1e-12)
  Matrix6d mass_kdl(const Vector6d& q);
  Vector6d coriolis_torque_kdl(const Vector6d& q, const Vector6d& qd);
  Vector6d gravity_kdl(const Vector6d& q);
  Vector6d inverse_dynamics_kdl(const Vector6d& q, const Vector6d& qd, const Vector6d& qdd);
  /// The computed-torque control law in one RNE call (the controller's hot path, 1 kHz):
  ///   tau = M(q) (qdd_d + kd (qd_d - qd) + kp (q_d - q)) + C(q, qd) qd + g(q) + damping qd,
  /// clamped element-wise to [-tau_max, tau_max]. Returns the number of clamped joints.
  int computed_torque(const Vector6d& q, const Vector6d& qd, const Vector6d& q_d, const Vector6d& qd_d,
                      const Vector6d& qdd_d, const Vector6d& kp, const Vector6d& kd, const Vector6d& damping,
                      const Vector6d& tau_max, Vector6d& tau);
  /// M, C and g in one spatial-algebra pass (the same numbers as mass/coriolis/gravity, faster together)
  void mass_coriolis_gravity(const Vector6d& q, const Vector6d& qd, Matrix6d& M, Matrix6d& C, Vector6d& g);
  Matrix6d jacobian(const Vector6d& q);             ///< of the flange origin, base coordinates, rows (v, w)
  Eigen::Isometry3d fwd_kin(const Vector6d& q);     ///< root_T_flange through the KDL chain

  /// The arm as six bodies (payload included) for the allocation-free, thread-safe RNEA/CRBA and their batches
  const RigidBodyChain& rigid_body_chain() const { return rigid_body_chain_; }
  const Payload& payload() const { return payload_; }
  const std::vector<std::string>& joint_names() const { return joint_names_; }
  const Eigen::Vector3d& gravity_vector() const { return gravity_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Payload payload_;
  RigidBodyChain rigid_body_chain_;
  std::vector<std::string> joint_names_;
  Eigen::Vector3d gravity_;
};

}  // namespace ur5
