#include "ur5_dynamics/ur5_dynamics.hpp"

#include <algorithm>
#include <array>
#include <functional>
#include <set>
#include <sstream>
#include <stdexcept>

#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/frames.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

namespace ur5 {
namespace {

inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

inline Eigen::Vector3d to_eigen(const KDL::Vector& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

inline Eigen::Matrix3d to_eigen(const KDL::Rotation& R) {
  Eigen::Matrix3d out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = R(i, j);
  return out;
}

// 6x6 spatial inertia (linear first) of a KDL rigid-body inertia about its reference point
Matrix6d spatial_inertia(const KDL::RigidBodyInertia& I) {
  const double m = I.getMass();
  const Eigen::Vector3d h = m * to_eigen(I.getCOG());
  const KDL::RotationalInertia Io = I.getRotationalInertia();
  Eigen::Matrix3d Ir;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Ir(i, j) = Io.data[3 * i + j];
  Matrix6d S;
  S << m * Eigen::Matrix3d::Identity(), -skew(h), skew(h), Ir;
  return S;
}

// motion cross product matrix crm(v), v = (linear, angular)
inline Matrix6d crm(const Vector6d& v) {
  Matrix6d X = Matrix6d::Zero();
  const Eigen::Matrix3d w = skew(v.tail<3>());
  X.topLeftCorner<3, 3>() = w;
  X.topRightCorner<3, 3>() = skew(v.head<3>());
  X.bottomRightCorner<3, 3>() = w;
  return X;
}

// force cross product matrix crf(v) = -crm(v)^T
inline Matrix6d crf(const Vector6d& v) { return -crm(v).transpose(); }

// the matrix of u -> crf(u) f for a fixed force f = (linear, angular); skew-symmetric
inline Matrix6d crf_bar(const Vector6d& f) {
  Matrix6d X = Matrix6d::Zero();
  const Eigen::Matrix3d fl = skew(f.head<3>());
  X.topRightCorner<3, 3>() = -fl;
  X.bottomLeftCorner<3, 3>() = -fl;
  X.bottomRightCorner<3, 3>() = -skew(f.tail<3>());
  return X;
}

// rotational inertia about the COM of a KDL rigid-body inertia (KDL stores it about the reference point)
Eigen::Matrix3d inertia_about_com(const KDL::RigidBodyInertia& I) {
  const KDL::RigidBodyInertia at_com = KDL::Frame(-I.getCOG()) * I;
  const KDL::RotationalInertia R = at_com.getRotationalInertia();
  Eigen::Matrix3d out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = R.data[3 * i + j];
  return out;
}

}  // namespace

struct Dynamics::Impl {
  KDL::Chain chain_;
  std::unique_ptr<KDL::ChainDynParam> dyn_param_;
  std::unique_ptr<KDL::ChainIdSolver_RNE> id_solver_;
  std::unique_ptr<KDL::ChainJntToJacSolver> jac_solver_;
  std::unique_ptr<KDL::ChainFkSolverPos_recursive> fk_solver_;
  KDL::JntArray q_, qd_, qdd_, tau_;
  KDL::JntSpaceInertiaMatrix M_;
  KDL::Jacobian J_;
  KDL::Wrenches f_ext_;
  // per moving segment, for the spatial pass: its inertia (plus fixed segments attached to it) in its tip frame
  struct Body {
    KDL::RigidBodyInertia rigid;
    int segment = 0;  // index into chain_ segments
  };
  std::vector<Body> bodies_;
};

Dynamics::~Dynamics() = default;
Dynamics::Dynamics(Dynamics&&) noexcept = default;
Dynamics& Dynamics::operator=(Dynamics&&) noexcept = default;

Dynamics::Dynamics(const std::string& urdf_xml, const DynamicsOptions& options)
    : impl_(std::make_unique<Impl>()), gravity_(options.gravity) {
  KDL::Chain& chain_ = impl_->chain_;
  auto& bodies_ = impl_->bodies_;
  KDL::Tree tree;
  if (!kdl_parser::treeFromString(urdf_xml, tree)) {
    throw std::invalid_argument("ur5::Dynamics: the URDF could not be parsed into a KDL tree");
  }
  KDL::Chain raw;
  if (!tree.getChain(options.root_link, options.flange_link, raw)) {
    throw std::invalid_argument("ur5::Dynamics: no chain from '" + options.root_link + "' to '" +
                                options.flange_link + "' in the URDF");
  }
  if (raw.getNrOfJoints() != static_cast<unsigned>(kDof)) {
    std::ostringstream msg;
    msg << "ur5::Dynamics: the chain " << options.root_link << " -> " << options.flange_link << " has "
        << raw.getNrOfJoints() << " joints, expected " << kDof;
    throw std::invalid_argument(msg.str());
  }
  // index of the last moving segment: everything hanging below it that is not on the chain is payload
  int last_moving = -1;
  std::set<std::string> on_chain{options.root_link};
  for (unsigned s = 0; s < raw.getNrOfSegments(); ++s) {
    on_chain.insert(raw.getSegment(s).getName());
    if (raw.getSegment(s).getJoint().getType() != KDL::Joint::Fixed) last_moving = static_cast<int>(s);
  }
  const auto& segments = tree.getSegments();
  // fixed chain segments after the last moving one are rigidly attached to it: lump them too
  KDL::Frame last_T_seg = KDL::Frame::Identity();
  KDL::RigidBodyInertia lumped = KDL::RigidBodyInertia::Zero();
  std::set<std::string> used_payload_joints;
  std::function<void(const std::string&, const KDL::Frame&)> lump_children;
  auto lump_segment = [&](const KDL::Segment& seg, const KDL::Frame& last_T_parent) {
    double qj = 0.0;
    if (seg.getJoint().getType() != KDL::Joint::Fixed) {
      const auto it = options.payload_joint_positions.find(seg.getJoint().getName());
      if (it == options.payload_joint_positions.end()) {
        throw std::invalid_argument("ur5::Dynamics: no position given for payload joint '" +
                                    seg.getJoint().getName() + "'");
      }
      qj = it->second;
      used_payload_joints.insert(it->first);
    }
    const KDL::Frame last_T_child = last_T_parent * seg.pose(qj);
    lumped = lumped + last_T_child * seg.getInertia();
    if (seg.getInertia().getMass() > 0.0) payload_.links.push_back(seg.getName());
    lump_children(seg.getName(), last_T_child);
  };
  lump_children = [&](const std::string& parent, const KDL::Frame& last_T_parent) {
    const auto parent_it = segments.find(parent);
    for (const auto& child : GetTreeElementChildren(parent_it->second)) {
      const KDL::Segment& seg = GetTreeElementSegment(child->second);
      if (on_chain.count(seg.getName()) != 0) continue;
      lump_segment(seg, last_T_parent);
    }
  };
  const std::string last_name = raw.getSegment(last_moving).getName();
  lump_children(last_name, KDL::Frame::Identity());
  for (unsigned s = last_moving + 1; s < raw.getNrOfSegments(); ++s) {
    const KDL::Segment& seg = raw.getSegment(s);
    last_T_seg = last_T_seg * seg.pose(0.0);
    lumped = lumped + last_T_seg * seg.getInertia();
    if (seg.getInertia().getMass() > 0.0) payload_.links.push_back(seg.getName());
    lump_children(seg.getName(), last_T_seg);
  }
  for (const auto& entry : options.payload_joint_positions) {
    if (used_payload_joints.count(entry.first) == 0) {
      throw std::invalid_argument("ur5::Dynamics: payload joint '" + entry.first + "' is not in the URDF payload");
    }
  }
  payload_.mass_kg = lumped.getMass();
  if (payload_.mass_kg > 0.0) {
    payload_.com_m = to_eigen(lumped.getCOG());
    payload_.inertia_com = inertia_about_com(lumped);
  }
  // the chain used by every solver: arm segments, the payload lumped into the last moving one, the fixed
  // segments to the flange kept for kinematics with zero inertia
  for (unsigned s = 0; s < raw.getNrOfSegments(); ++s) {
    const KDL::Segment& seg = raw.getSegment(s);
    if (static_cast<int>(s) < last_moving) {
      chain_.addSegment(seg);
    } else if (static_cast<int>(s) == last_moving) {
      chain_.addSegment(KDL::Segment(seg.getName(), seg.getJoint(), seg.getFrameToTip(), seg.getInertia() + lumped));
    } else {
      chain_.addSegment(KDL::Segment(seg.getName(), seg.getJoint(), seg.getFrameToTip()));
    }
    if (seg.getJoint().getType() != KDL::Joint::Fixed) {
      joint_names_.push_back(seg.getJoint().getName());
      bodies_.push_back(Impl::Body{chain_.getSegment(s).getInertia(), static_cast<int>(s)});
    } else if (!bodies_.empty()) {
      // a fixed segment inside the arm: its inertia moves with the previous moving body
      const KDL::Frame prev_T_this = [&] {
        KDL::Frame T = KDL::Frame::Identity();
        for (int k = bodies_.back().segment + 1; k <= static_cast<int>(s); ++k) T = T * chain_.getSegment(k).pose(0.0);
        return T;
      }();
      bodies_.back().rigid = bodies_.back().rigid + prev_T_this * chain_.getSegment(s).getInertia();
    }
  }
  const KDL::Vector g(gravity_.x(), gravity_.y(), gravity_.z());
  Impl& d = *impl_;
  d.dyn_param_ = std::make_unique<KDL::ChainDynParam>(chain_, g);
  d.id_solver_ = std::make_unique<KDL::ChainIdSolver_RNE>(chain_, g);
  d.jac_solver_ = std::make_unique<KDL::ChainJntToJacSolver>(chain_);
  d.fk_solver_ = std::make_unique<KDL::ChainFkSolverPos_recursive>(chain_);
  d.q_.resize(kDof);
  d.qd_.resize(kDof);
  d.qdd_.resize(kDof);
  d.tau_.resize(kDof);
  d.M_.resize(kDof);
  d.J_.resize(kDof);
  d.f_ext_.assign(chain_.getNrOfSegments(), KDL::Wrench::Zero());
  // the same chain as six bodies for RigidBodyChain: each moving segment's frame after the fixed ones before it
  std::array<ChainBody, kDof> chain_bodies;
  int previous = -1;
  for (int j = 0; j < kDof; ++j) {
    const int seg_index = bodies_[j].segment;
    KDL::Frame parent_T_joint = KDL::Frame::Identity();
    for (int k = previous + 1; k < seg_index; ++k) parent_T_joint = parent_T_joint * chain_.getSegment(k).pose(0.0);
    previous = seg_index;
    const KDL::Segment& seg = chain_.getSegment(seg_index);
    const KDL::Joint& joint = seg.getJoint();
    if (joint.getType() != KDL::Joint::RotAxis && joint.getType() != KDL::Joint::RotX &&
        joint.getType() != KDL::Joint::RotY && joint.getType() != KDL::Joint::RotZ) {
      throw std::invalid_argument("ur5::Dynamics: joint '" + joint.getName() +
                                  "' is not revolute; the UR5 dynamics takes six revolute joints");
    }
    const KDL::Frame T0 = parent_T_joint * seg.pose(0.0);
    ChainBody& b = chain_bodies[j];
    b.axis_parent = to_eigen(parent_T_joint.M * joint.JointAxis());
    b.origin_parent = to_eigen(parent_T_joint * joint.JointOrigin());
    b.d_parent = to_eigen(T0.p) - b.origin_parent;
    b.R0 = to_eigen(T0.M);
    const KDL::RigidBodyInertia& I = bodies_[j].rigid;
    b.mass_kg = I.getMass();
    b.first_moment = I.getMass() * to_eigen(I.getCOG());
    const KDL::RotationalInertia Io = I.getRotationalInertia();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) b.inertia_origin(r, c) = Io.data[3 * r + c];
  }
  rigid_body_chain_ = RigidBodyChain(chain_bodies, gravity_);
  // a joint that KDL models otherwise (an offset or a scale on q) would show here: refuse rather than differ
  const double states[3][3][kDof] = {{{0.3, -1.2, 0.7, -0.4, 1.1, -2.0}, {0.5, -0.3, 0.8, 1.2, -0.7, 0.4},
                                      {1.0, 2.0, -1.5, 0.5, -0.2, 3.0}},
                                     {{-2.5, 0.4, 2.9, -1.7, -0.6, 0.9}, {-1.0, 1.4, -0.9, 0.1, 2.2, -1.6},
                                      {0.2, -0.8, 0.6, -2.4, 1.3, 0.7}},
                                     {{0.0, 0.0, 0.0, 0.0, 0.0, 0.0}, {0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
                                      {0.0, 0.0, 0.0, 0.0, 0.0, 0.0}}};
  for (const auto& state : states) {
    const Vector6d q = Eigen::Map<const Vector6d>(state[0]), qd = Eigen::Map<const Vector6d>(state[1]),
                   qdd = Eigen::Map<const Vector6d>(state[2]);
    const Vector6d tau_kdl = inverse_dynamics_kdl(q, qd, qdd);
    const Matrix6d M_kdl = mass_kdl(q);
    const double tau_error = (inverse_dynamics(q, qd, qdd) - tau_kdl).norm() / std::max(1.0, tau_kdl.norm());
    const double M_error = (mass(q) - M_kdl).norm() / std::max(1.0, M_kdl.norm());
    if (!(tau_error <= 1e-9 && M_error <= 1e-9)) {
      std::ostringstream msg;
      msg << "ur5::Dynamics: the recursive algorithms disagree with KDL on this chain (relative error of tau "
          << tau_error << ", of M " << M_error << "); an unsupported joint model?";
      throw std::invalid_argument(msg.str());
    }
  }
}

Matrix6d Dynamics::mass(const Vector6d& q) {
  Matrix6d M;
  rigid_body_chain_.mass(q.data(), M.data());
  return M;
}

Vector6d Dynamics::coriolis_torque(const Vector6d& q, const Vector6d& qd) {
  Vector6d c;
  rigid_body_chain_.coriolis_torque(q.data(), qd.data(), c.data());
  return c;
}

Vector6d Dynamics::gravity(const Vector6d& q) {
  Vector6d g;
  rigid_body_chain_.gravity(q.data(), g.data());
  return g;
}

Vector6d Dynamics::inverse_dynamics(const Vector6d& q, const Vector6d& qd, const Vector6d& qdd) {
  Vector6d tau;
  rigid_body_chain_.inverse_dynamics(q.data(), qd.data(), qdd.data(), tau.data());
  return tau;
}

Matrix6d Dynamics::mass_kdl(const Vector6d& q) {
  impl_->q_.data = q;
  impl_->dyn_param_->JntToMass(impl_->q_, impl_->M_);
  return impl_->M_.data;
}

Vector6d Dynamics::coriolis_torque_kdl(const Vector6d& q, const Vector6d& qd) {
  impl_->q_.data = q;
  impl_->qd_.data = qd;
  impl_->dyn_param_->JntToCoriolis(impl_->q_, impl_->qd_, impl_->tau_);
  return impl_->tau_.data;
}

Vector6d Dynamics::gravity_kdl(const Vector6d& q) {
  impl_->q_.data = q;
  impl_->dyn_param_->JntToGravity(impl_->q_, impl_->tau_);
  return impl_->tau_.data;
}

Vector6d Dynamics::inverse_dynamics_kdl(const Vector6d& q, const Vector6d& qd, const Vector6d& qdd) {
  impl_->q_.data = q;
  impl_->qd_.data = qd;
  impl_->qdd_.data = qdd;
  const int status = impl_->id_solver_->CartToJnt(impl_->q_, impl_->qd_, impl_->qdd_, impl_->f_ext_, impl_->tau_);
  if (status < 0) throw std::runtime_error("ur5::Dynamics::inverse_dynamics_kdl: KDL RNE failed: " +
                                           std::string(impl_->id_solver_->strError(status)));
  return impl_->tau_.data;
}

int Dynamics::computed_torque(const Vector6d& q, const Vector6d& qd, const Vector6d& q_d, const Vector6d& qd_d,
                              const Vector6d& qdd_d, const Vector6d& kp, const Vector6d& kd,
                              const Vector6d& damping, const Vector6d& tau_max, Vector6d& tau) {
  const Vector6d a = qdd_d + kd.cwiseProduct(qd_d - qd) + kp.cwiseProduct(q_d - q);
  tau = inverse_dynamics(q, qd, a) + damping.cwiseProduct(qd);
  int clamped = 0;
  for (int i = 0; i < 6; ++i) {
    if (tau[i] > tau_max[i]) { tau[i] = tau_max[i]; ++clamped; }
    else if (tau[i] < -tau_max[i]) { tau[i] = -tau_max[i]; ++clamped; }
  }
  return clamped;
}

Matrix6d Dynamics::jacobian(const Vector6d& q) {
  impl_->q_.data = q;
  impl_->jac_solver_->JntToJac(impl_->q_, impl_->J_);
  return impl_->J_.data;
}

Eigen::Isometry3d Dynamics::fwd_kin(const Vector6d& q) {
  impl_->q_.data = q;
  KDL::Frame F;
  impl_->fk_solver_->JntToCart(impl_->q_, F);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = to_eigen(F.M);
  T.translation() = to_eigen(F.p);
  return T;
}

Matrix6d Dynamics::coriolis(const Vector6d& q, const Vector6d& qd) {
  Matrix6d M, C;
  Vector6d g;
  mass_coriolis_gravity(q, qd, M, C, g);
  return C;
}

void Dynamics::mass_coriolis_gravity(const Vector6d& q, const Vector6d& qd, Matrix6d& M, Matrix6d& C,
                                     Vector6d& g) {
  // Spatial quantities in base coordinates, reference point at the base origin, linear part first.
  //   S_j      joint screw, v_i = sum_{j<=i} S_j qd_j link velocity, Sdot_j = v_parent(j) x S_j
  //   I_i      link spatial inertia, B_i = 1/2 (crf(v_i) I_i - I_i crm(v_i) + crf_bar(I_i v_i))
  //   M_jk = S_j^T Ic_m S_k,  C_jk = S_j^T (Ic_m Sdot_k + Bc_m S_k),  m = max(j, k),
  //   with the composites Ic_m = sum_{i>=m} I_i and Bc_m = sum_{i>=m} B_i; g_j = -S_j^T Ic_j (gravity; 0).
  // Then Mdot - 2C = sum_i J_i^T (-crf_bar(I_i v_i)) J_i + (skew terms) is skew-symmetric.
  Vector6d S[kDof], Sdot[kDof];
  Matrix6d I[kDof], B[kDof];
  KDL::Frame base_T = KDL::Frame::Identity();
  Vector6d v = Vector6d::Zero();
  int next_segment = 0;
  for (int j = 0; j < kDof; ++j) {
    const int seg_index = impl_->bodies_[j].segment;
    for (; next_segment < seg_index; ++next_segment) {
      base_T = base_T * impl_->chain_.getSegment(next_segment).pose(0.0);
    }
    const KDL::Segment& seg = impl_->chain_.getSegment(seg_index);
    const KDL::Joint& joint = seg.getJoint();
    const Eigen::Vector3d axis = to_eigen(base_T.M * joint.JointAxis());
    const Eigen::Vector3d point = to_eigen(base_T * joint.JointOrigin());
    if (joint.getType() == KDL::Joint::TransAxis || joint.getType() == KDL::Joint::TransX ||
        joint.getType() == KDL::Joint::TransY || joint.getType() == KDL::Joint::TransZ) {
      S[j] << axis, Eigen::Vector3d::Zero();
    } else {
      S[j] << point.cross(axis), axis;
    }
    Sdot[j] = crm(v) * S[j];  // v is still the parent's velocity
    v += S[j] * qd[j];
    base_T = base_T * seg.pose(q[j]);
    ++next_segment;
    // spatial inertia of body j in base coordinates (KDL transforms the 10 inertial parameters, cheaper than
    // X^* I X^-1 on 6x6 matrices)
    I[j] = spatial_inertia(base_T * impl_->bodies_[j].rigid);
    // B_j = 1/2 (crf(v) I - I crm(v) + crf_bar(I v)), and -I crm(v) = (crf(v) I)^T as I is symmetric
    const Matrix6d P = crf(v) * I[j];
    B[j] = 0.5 * (P + P.transpose() + crf_bar(I[j] * v));
  }
  // composites, from the tip
  for (int j = kDof - 2; j >= 0; --j) {
    I[j] += I[j + 1];
    B[j] += B[j + 1];
  }
  Vector6d a_gravity;
  a_gravity << -gravity_, Eigen::Vector3d::Zero();
  for (int k = 0; k < kDof; ++k) {
    // j <= k: the composite at k, one vector for the whole column
    const Vector6d IS_k = I[k] * S[k];
    const Vector6d w_k = I[k] * Sdot[k] + B[k] * S[k];
    for (int j = 0; j <= k; ++j) {
      M(j, k) = S[j].dot(IS_k);
      C(j, k) = S[j].dot(w_k);
    }
    // j > k: the composite at j
    for (int j = k + 1; j < kDof; ++j) {
      C(j, k) = S[j].dot(I[j] * Sdot[k] + B[j] * S[k]);
    }
    g[k] = S[k].dot(I[k] * a_gravity);
  }
  M.triangularView<Eigen::StrictlyLower>() = M.transpose();
}

}  // namespace ur5
