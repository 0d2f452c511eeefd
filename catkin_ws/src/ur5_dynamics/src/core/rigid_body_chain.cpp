#include "ur5_dynamics/rigid_body_chain.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>
#include <vector>

#include <Eigen/Geometry>  // cross()

namespace ur5 {

namespace {
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
constexpr int kN = RigidBodyChain::kBodies;

// f(begin, end) over [0, n) on `threads` threads (the calling one included), in chunks handed out as the threads
// come for them: a thread that the OS holds back (another process on the core) leaves its share to the others.
// Which thread computes a state does not change its numbers.
template <typename F>
void for_chunks(std::size_t n, int threads, F&& f) {
  if (threads <= 1) {
    f(std::size_t{0}, n);
    return;
  }
  constexpr std::size_t kChunk = 64;
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t begin = next.fetch_add(kChunk); begin < n; begin = next.fetch_add(kChunk))
      f(begin, std::min(n, begin + kChunk));
  };
  std::vector<std::thread> workers;
  workers.reserve(static_cast<std::size_t>(threads) - 1);
  for (int k = 1; k < threads; ++k) workers.emplace_back(work);
  work();
  for (std::thread& w : workers) w.join();
}
}  // namespace

// parent_T_child of every body: rotation R and the child origin p, in parent coordinates
struct RigidBodyChain::Kinematics {
  Mat3 R[kN];
  Vec3 p[kN];
};

RigidBodyChain::RigidBodyChain(const std::array<ChainBody, kBodies>& bodies, const Eigen::Vector3d& gravity_m_s2)
    : gravity_(gravity_m_s2) {
  for (int i = 0; i < kN; ++i) {
    const ChainBody& b = bodies[i];
    Joint& j = joints_[i];
    const Vec3 axis_parent = b.axis_parent.normalized();
    j.origin_parent = b.origin_parent;
    j.offset = !b.d_parent.isZero(0.0);
    j.R0 = b.R0;
    // the joint's screw in child coordinates: R^T axis = R0^T axis (Rot(axis) leaves the axis alone), through the
    // point R^T (o - p) = -R0^T d, constant
    j.s_w = b.R0.transpose() * axis_parent;
    j.d_child = b.R0.transpose() * b.d_parent;
    j.s_v = (-j.d_child).cross(j.s_w);
    for (int axis = 0; axis < 3; ++axis) {
      // within rounding of a unit axis: snap, so the rotation is two columns of R0 mixed
      Vec3 unit = Vec3::Zero();
      unit[axis] = j.s_w[axis] > 0.0 ? 1.0 : -1.0;
      if ((j.s_w - unit).cwiseAbs().maxCoeff() <= 1e-15) {
        j.unit_axis = axis;
        j.axis_sign = unit[axis];
        j.s_w = unit;
        j.s_v = (-j.d_child).cross(j.s_w);
      }
    }
    j.m = b.mass_kg;
    j.h = b.first_moment;
    j.I = b.inertia_origin;
  }
}

void RigidBodyChain::kinematics(const double* q, Kinematics& k) const {
  // parent_R_child = Rot(axis_parent, q) R0 = R0 Rot(s_w, q): R0 with two columns mixed for a unit axis
  for (int i = 0; i < kN; ++i) {
    const Joint& j = joints_[i];
    const double c = std::cos(q[i]), s = std::sin(q[i]);
    Mat3& R = k.R[i];
    if (j.unit_axis >= 0) {
      const int a = (j.unit_axis + 1) % 3, b = (j.unit_axis + 2) % 3;
      const double sn = j.axis_sign * s;
      R.col(j.unit_axis) = j.R0.col(j.unit_axis);
      R.col(a) = c * j.R0.col(a) + sn * j.R0.col(b);
      R.col(b) = c * j.R0.col(b) - sn * j.R0.col(a);
    } else {
      const Vec3& w = j.s_w;
      const double v = 1.0 - c;
      Mat3 rot;  // Rodrigues: c E + s [w] + (1 - c) w w^T
      rot << c + v * w.x() * w.x(), v * w.x() * w.y() - s * w.z(), v * w.x() * w.z() + s * w.y(),
          v * w.x() * w.y() + s * w.z(), c + v * w.y() * w.y(), v * w.y() * w.z() - s * w.x(),
          v * w.x() * w.z() - s * w.y(), v * w.y() * w.z() + s * w.x(), c + v * w.z() * w.z();
      R.noalias() = j.R0 * rot;
    }
    if (j.offset) {
      k.p[i].noalias() = R * j.d_child;
      k.p[i] += j.origin_parent;
    } else {
      k.p[i] = j.origin_parent;
    }
  }
}

// RNEA in body coordinates. The base moves with acceleration -gravity (kGravity), so f includes the weight.
//   v_i = X_i v_{i-1} + S_i qd_i,  a_i = X_i a_{i-1} + S_i qdd_i + v_i x (S_i qd_i),
//   f_i = I_i a_i + v_i x* (I_i v_i) + sum over the child X^T f,  tau_i = S_i^T f_i.
// X_i (parent -> child) on a motion (w, v): (R^T w, R^T (v + w x p)); X^T (child -> parent) on a force (n, f):
// (R n + p x R f, R f).
template <bool kVelocity, bool kAcceleration, bool kGravity>
void RigidBodyChain::rnea(const Kinematics& k, const double* qd, const double* qdd, double* tau) const {
  Vec3 n[kN], f[kN];
  Vec3 w_p = Vec3::Zero(), v_p = Vec3::Zero(), dw_p = Vec3::Zero();
  Vec3 dv_p = kGravity ? Vec3(-gravity_) : Vec3::Zero();
  for (int i = 0; i < kN; ++i) {
    const Joint& j = joints_[i];
    const Mat3& R = k.R[i];
    const Vec3& p = k.p[i];
    const Vec3 dw = R.transpose() * dw_p;
    Vec3 dv = R.transpose() * (dv_p + dw_p.cross(p));
    Vec3 ddw = dw;
    if (kAcceleration) {
      ddw += j.s_w * qdd[i];
      dv += j.s_v * qdd[i];
    }
    if (kVelocity) {
      const Vec3 vj_w = j.s_w * qd[i], vj_v = j.s_v * qd[i];
      const Vec3 w = R.transpose() * w_p + vj_w;
      const Vec3 v = R.transpose() * (v_p + w_p.cross(p)) + vj_v;
      ddw += w.cross(vj_w);
      dv += w.cross(vj_v) + v.cross(vj_w);
      // I v and the bias force v x* (I v)
      const Vec3 hv_n = j.I * w + j.h.cross(v);
      const Vec3 hv_f = j.m * v - j.h.cross(w);
      n[i] = j.I * ddw + j.h.cross(dv) + w.cross(hv_n) + v.cross(hv_f);
      f[i] = j.m * dv - j.h.cross(ddw) + w.cross(hv_f);
      w_p = w;
      v_p = v;
    } else {
      n[i] = j.I * ddw + j.h.cross(dv);
      f[i] = j.m * dv - j.h.cross(ddw);
    }
    dw_p = ddw;
    dv_p = dv;
  }
  for (int i = kN - 1; i >= 0; --i) {
    const Joint& j = joints_[i];
    tau[i] = j.s_w.dot(n[i]) + j.s_v.dot(f[i]);
    if (i > 0) {
      const Vec3 Rf = k.R[i] * f[i];
      n[i - 1] += k.R[i] * n[i] + k.p[i].cross(Rf);
      f[i - 1] += Rf;
    }
  }
}

// CRBA: composite inertias from the tip (m, h, I about the body origin), M_ii = S_i^T Ic_i S_i, and the force
// Ic_i S_i carried to each ancestor j gives M_ji = M_ij.
void RigidBodyChain::crba(const Kinematics& k, double* M) const {
  double m[kN];
  Vec3 h[kN];
  Mat3 I[kN];
  for (int i = 0; i < kN; ++i) {
    m[i] = joints_[i].m;
    h[i] = joints_[i].h;
    I[i] = joints_[i].I;
  }
  for (int i = kN - 1; i >= 0; --i) {
    const Joint& ji = joints_[i];
    Vec3 Fn = I[i] * ji.s_w + h[i].cross(ji.s_v);
    Vec3 Ff = m[i] * ji.s_v - h[i].cross(ji.s_w);
    M[i * kN + i] = ji.s_w.dot(Fn) + ji.s_v.dot(Ff);
    for (int j = i; j > 0; --j) {
      const Vec3 Rf = k.R[j] * Ff;
      Fn = k.R[j] * Fn + k.p[j].cross(Rf);
      Ff = Rf;
      const double Mji = joints_[j - 1].s_w.dot(Fn) + joints_[j - 1].s_v.dot(Ff);
      M[(j - 1) * kN + i] = Mji;
      M[i * kN + (j - 1)] = Mji;
    }
    if (i > 0) {
      // Ic_i in the parent's coordinates about the parent's origin (p = child origin there):
      //   h' = R h + m p,  I' = R I R^T + 2 (h_R . p) E - p h_R^T - h_R p^T + m (|p|^2 E - p p^T),  h_R = R h
      const Mat3& R = k.R[i];
      const Vec3& p = k.p[i];
      const Vec3 hR = R * h[i];
      Mat3 shifted = R * I[i] * R.transpose();
      shifted.noalias() -= p * hR.transpose() + hR * p.transpose() + m[i] * (p * p.transpose());
      shifted.diagonal().array() += 2.0 * hR.dot(p) + m[i] * p.squaredNorm();
      m[i - 1] += m[i];
      h[i - 1] += hR + m[i] * p;
      I[i - 1] += shifted;
    }
  }
}

void RigidBodyChain::inverse_dynamics(const double* q, const double* qd, const double* qdd, double* tau) const {
  Kinematics k;
  kinematics(q, k);
  rnea<true, true, true>(k, qd, qdd, tau);
}

void RigidBodyChain::gravity(const double* q, double* g) const {
  Kinematics k;
  kinematics(q, k);
  rnea<false, false, true>(k, nullptr, nullptr, g);
}

void RigidBodyChain::coriolis_torque(const double* q, const double* qd, double* c) const {
  Kinematics k;
  kinematics(q, k);
  rnea<true, false, false>(k, qd, nullptr, c);
}

void RigidBodyChain::mass(const double* q, double* M) const {
  Kinematics k;
  kinematics(q, k);
  crba(k, M);
}

void RigidBodyChain::mass_coriolis_torque_gravity(const double* q, const double* qd, double* M, double* c,
                                                  double* g) const {
  Kinematics k;
  kinematics(q, k);
  crba(k, M);
  rnea<true, false, false>(k, qd, nullptr, c);
  rnea<false, false, true>(k, nullptr, nullptr, g);
}

int RigidBodyChain::batch_threads(std::size_t n, int requested) {
  if (requested > 0) {
    return static_cast<int>(std::min(static_cast<std::size_t>(requested), std::max<std::size_t>(n, 1)));
  }
  if (n < kParallelMinRows) return 1;
  const std::size_t hardware = std::max(1u, std::thread::hardware_concurrency());
  return static_cast<int>(std::max<std::size_t>(1, std::min(hardware, n / kMinRowsPerThread)));
}

void RigidBodyChain::inverse_dynamics_batch(std::size_t n, const double* q, const double* qd, const double* qdd,
                                            double* tau, int threads) const {
  for_chunks(n, batch_threads(n, threads), [&](std::size_t begin, std::size_t end) {
    for (std::size_t r = begin; r < end; ++r) inverse_dynamics(q + kN * r, qd + kN * r, qdd + kN * r, tau + kN * r);
  });
}

void RigidBodyChain::gravity_batch(std::size_t n, const double* q, double* g, int threads) const {
  for_chunks(n, batch_threads(n, threads), [&](std::size_t begin, std::size_t end) {
    for (std::size_t r = begin; r < end; ++r) gravity(q + kN * r, g + kN * r);
  });
}

void RigidBodyChain::mass_batch(std::size_t n, const double* q, double* M, int threads) const {
  for_chunks(n, batch_threads(n, threads), [&](std::size_t begin, std::size_t end) {
    for (std::size_t r = begin; r < end; ++r) mass(q + kN * r, M + kN * kN * r);
  });
}

void RigidBodyChain::mass_coriolis_torque_gravity_batch(std::size_t n, const double* q, const double* qd, double* M,
                                                        double* c, double* g, int threads) const {
  for_chunks(n, batch_threads(n, threads), [&](std::size_t begin, std::size_t end) {
    for (std::size_t r = begin; r < end; ++r)
      mass_coriolis_torque_gravity(q + kN * r, qd + kN * r, M + kN * kN * r, c + kN * r, g + kN * r);
  });
}

}  // namespace ur5
