#include "ur5_dynamics/ur5_kinematics.hpp"

#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace ur5 {
namespace {

constexpr double kD[6] = {Dh::d1, 0.0, 0.0, Dh::d4, Dh::d5, Dh::d6};
constexpr double kA[6] = {0.0, Dh::a2, Dh::a3, 0.0, 0.0, 0.0};
// sin/cos of the DH twists alpha = (pi/2, 0, 0, pi/2, -pi/2, 0), exact
constexpr double kSinAlpha[6] = {1.0, 0.0, 0.0, 1.0, -1.0, 0.0};
constexpr double kCosAlpha[6] = {0.0, 1.0, 1.0, 0.0, 0.0, 1.0};

// A cosine that is this far outside [-1, 1] is rounding at a singular pose, not an unreachable one.
constexpr double kCosSlack = 1e-10;
// |sin q5| below this is a wrist singularity: q6 is free.
constexpr double kWristSingular = 1e-12;
// A cosine within this of +-1 is a double root (phi of q1, or q3 = 0 / pi): rounding at a singular pose turns an
// exact double root into two roots about sqrt(2 * 1e-16) = 1.5e-8 apart. Snapping to the double root costs a pose
// error of second order in the angle (< 1e-12 m, rad).
constexpr double kDoubleRoot = 1e-12;

using Matrix4 = Eigen::Matrix4d;

// DH link transform i-1_T_i = Rz(theta) Tz(d) Tx(a) Rx(alpha), from c = cos(theta), s = sin(theta)
inline Matrix4 dh_link(int i, double c, double s) {
  const double ca = kCosAlpha[i], sa = kSinAlpha[i];
  Matrix4 T;
  T << c, -s * ca, s * sa, kA[i] * c,
       s, c * ca, -c * sa, kA[i] * s,
       0.0, sa, ca, kD[i],
       0.0, 0.0, 0.0, 1.0;
  return T;
}

inline Matrix4 dh_link(int i, double theta) { return dh_link(i, std::cos(theta), std::sin(theta)); }

// inverse of a DH link transform (rigid inverse)
inline Matrix4 dh_link_inv(int i, double c, double s) {
  const Matrix4 T = dh_link(i, c, s);
  Matrix4 Ti = Matrix4::Identity();
  Ti.topLeftCorner<3, 3>() = T.topLeftCorner<3, 3>().transpose();
  Ti.topRightCorner<3, 1>() = -Ti.topLeftCorner<3, 3>() * T.topRightCorner<3, 1>();
  return Ti;
}

// base_T_ee -> DH 0_T_6: Rz(pi)^-1 * T * Rx(pi/2)^-1, done by exact sign flips and column swaps
inline Matrix4 urdf_to_dh(const Eigen::Isometry3d& base_T_ee) {
  const Matrix4& M = base_T_ee.matrix();
  Matrix4 T;
  T.col(0) = M.col(0);
  T.col(1) = -M.col(2);
  T.col(2) = M.col(1);
  T.col(3) = M.col(3);
  T.row(0) = -T.row(0);
  T.row(1) = -T.row(1);
  T.row(3) << 0.0, 0.0, 0.0, 1.0;
  return T;
}

// DH 0_T_6 -> base_T_ee: Rz(pi) * T * Rx(pi/2)
inline Eigen::Isometry3d dh_to_urdf(const Matrix4& T) {
  Eigen::Isometry3d out;
  Matrix4& M = out.matrix();
  M.col(0) = T.col(0);
  M.col(1) = T.col(2);
  M.col(2) = -T.col(1);
  M.col(3) = T.col(3);
  M.row(0) = -M.row(0);
  M.row(1) = -M.row(1);
  M.row(3) << 0.0, 0.0, 0.0, 1.0;
  return out;
}

// clamp a cosine that is within slack of [-1, 1]; false if it is farther out
inline bool clamp_cos(double& c) {
  if (c > 1.0 + kCosSlack || c < -1.0 - kCosSlack || !std::isfinite(c)) return false;
  c = std::min(1.0, std::max(-1.0, c));
  return true;
}

inline bool within_limits(const Vector6d& q) {
  for (int i = 0; i < kDof; ++i) {
    if (q[i] < kQMin[i] - 1e-12 || q[i] > kQMax[i] + 1e-12) return false;
  }
  return true;
}


}  // namespace

void check_finite(const Eigen::Ref<const Eigen::VectorXd>& v, const char* what) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      std::ostringstream msg;
      msg << what << ": entry " << i << " is not finite (" << v[i] << ")";
      throw std::invalid_argument(msg.str());
    }
  }
}

Vector6d to_q(const Eigen::Ref<const Eigen::VectorXd>& v, const char* what) {
  if (v.size() != kDof) {
    std::ostringstream msg;
    msg << what << ": expected " << kDof << " values, got " << v.size();
    throw std::invalid_argument(msg.str());
  }
  check_finite(v, what);
  return v;
}

Eigen::Isometry3d to_pose(
    const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>& T,
    const char* what) {
  std::ostringstream msg;
  msg << what << ": ";
  if (T.rows() != 4 || T.cols() != 4) {
    msg << "expected a 4x4 homogeneous transform, got " << T.rows() << "x" << T.cols();
    throw std::invalid_argument(msg.str());
  }
  if (!T.allFinite()) {
    msg << "contains NaN or infinity";
    throw std::invalid_argument(msg.str());
  }
  const double row_error = (T.row(3) - Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0)).cwiseAbs().maxCoeff();
  if (row_error > kRigidTolerance) {
    msg << "not a rigid transform: last row is not (0 0 0 1)";
    throw std::invalid_argument(msg.str());
  }
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const double ortho_error = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (ortho_error > kRigidTolerance || R.determinant() < 0.0) {
    msg << "not a rigid transform: rotation part is not orthonormal with det +1 (max |R^T R - I| = " << ortho_error
        << ", det = " << R.determinant() << ")";
    throw std::invalid_argument(msg.str());
  }
  Eigen::Isometry3d pose;
  pose.matrix() = T;
  pose.matrix().row(3) << 0.0, 0.0, 0.0, 1.0;
  return pose;
}

double wrap_angle(double angle_rad) {
  double wrapped = angle_rad - 2.0 * M_PI * std::nearbyint(angle_rad * (0.5 / M_PI));
  // nearbyint rounds half to even; keep the result in [-pi, pi] also for |angle| = odd multiples of pi
  if (wrapped > M_PI) wrapped -= 2.0 * M_PI;
  if (wrapped < -M_PI) wrapped += 2.0 * M_PI;
  return wrapped;
}

Eigen::Isometry3d fwd_kin(const Vector6d& q) {
  Matrix4 T = dh_link(0, q[0]);
  for (int i = 1; i < kDof; ++i) T = T * dh_link(i, q[i]);
  return dh_to_urdf(T);
}

Matrix6d jacobian(const Vector6d& q) {
  // geometric Jacobian from the DH frames (in DH base coordinates), then rotated into link0 (Rz(pi))
  Eigen::Vector3d z[kDof], o[kDof];
  Matrix4 T = Matrix4::Identity();
  for (int i = 0; i < kDof; ++i) {
    z[i] = T.block<3, 1>(0, 2);
    o[i] = T.block<3, 1>(0, 3);
    T = T * dh_link(i, q[i]);
  }
  const Eigen::Vector3d p = T.block<3, 1>(0, 3);
  Matrix6d J;
  for (int i = 0; i < kDof; ++i) {
    J.block<3, 1>(0, i) = z[i].cross(p - o[i]);
    J.block<3, 1>(3, i) = z[i];
  }
  // Rz(pi): negate x and y rows of both the linear and angular parts
  J.row(0) = -J.row(0);
  J.row(1) = -J.row(1);
  J.row(3) = -J.row(3);
  J.row(4) = -J.row(4);
  return J;
}

void inv_kin(const Eigen::Isometry3d& base_T_ee, IkSolutions& solutions, double q6_singular_rad) {
  solutions.count = 0;
  const Matrix4 T = urdf_to_dh(base_T_ee);
  const double nx = T(0, 0), ny = T(1, 0), ox = T(0, 1), oy = T(1, 1), ax = T(0, 2), ay = T(1, 2);
  const double px = T(0, 3), py = T(1, 3);

  // q1: the wrist-2 centre p05 = p - d6 a lies on the plane at distance d4 from axis 1
  const double p05x = px - Dh::d6 * ax, p05y = py - Dh::d6 * ay;
  const double r = std::hypot(p05x, p05y);
  if (!(r > 0.0)) return;
  double c_phi = Dh::d4 / r;
  if (!clamp_cos(c_phi)) return;  // the wrist is inside the d4 cylinder about axis 1: unreachable
  const bool shoulder_double = 1.0 - c_phi < kDoubleRoot;
  const double phi = shoulder_double ? 0.0 : std::acos(c_phi);
  const double psi = std::atan2(p05y, p05x);
  // a double root at a singular pose is one solution, not two (likewise for q5 and q3 below)
  const int n_q1 = shoulder_double ? 1 : 2;
  const double q1_roots[2] = {psi + phi + M_PI_2, psi - phi + M_PI_2};

  for (int i1 = 0; i1 < n_q1; ++i1) {
    const double q1 = q1_roots[i1];
    const double s1 = std::sin(q1), c1 = std::cos(q1);
    // rows x and y of 1_T_6 (only they enter the planar problem below)
    const Eigen::Matrix<double, 2, 4> A1_inv_T = dh_link_inv(0, c1, s1).topRows<2>() * T;
    // q5: cos q5 from the approach axis, |sin q5| from the other two axes (better conditioned than acos alone)
    const double c5_raw = s1 * ax - c1 * ay;
    const double h_n = s1 * nx - c1 * ny;  // sin q5 cos q6
    const double h_o = c1 * oy - s1 * ox;  // sin q5 sin q6
    const double s5_raw = std::hypot(h_n, h_o);
    // (c5, s5) is a unit vector for an exactly orthonormal rotation; normalise away the tolerated deviation
    const double n5 = std::hypot(c5_raw, s5_raw);
    const double c5 = c5_raw / n5, s5_abs = s5_raw / n5;
    const bool wrist_singular = s5_abs < kWristSingular;
    for (int sign5 : {1, -1}) {
      if (wrist_singular && sign5 < 0) break;  // q5 = 0 or pi either way
      const double s5 = sign5 * s5_abs;
      const double q5 = std::atan2(s5, c5);
      // axes 4 and 6 aligned: q6 is free, q4 takes up the rest
      double q6, c6, s6;
      if (wrist_singular) {
        q6 = q6_singular_rad;
        c6 = std::cos(q6);
        s6 = std::sin(q6);
      } else {
        c6 = h_n / (s5 * n5);
        s6 = h_o / (s5 * n5);
        q6 = std::atan2(s6, c6);
      }
      // planar 3R problem for q2, q3, q4 in frame 1 (sin/cos of q5, q6 reused, not recomputed)
      // of 1_T_4 = 1_T_6 * 6_T_5 * 5_T_4 only the x axis and the origin, rows x and y, are needed
      const Matrix4 A6_inv = dh_link_inv(5, c6, s6);
      const Matrix4 A5_inv = dh_link_inv(4, c5, s5);
      Eigen::Matrix<double, 4, 2> W;
      W.col(0) = A6_inv * A5_inv.col(0);
      W.col(1) = A6_inv * A5_inv.col(3);
      const Eigen::Matrix2d T14 = A1_inv_T * W;  // columns: x axis, origin
      const double x = T14(0, 1), y = T14(1, 1);
      double c3 = (x * x + y * y - Dh::a2 * Dh::a2 - Dh::a3 * Dh::a3) / (2.0 * Dh::a2 * Dh::a3);
      if (!clamp_cos(c3)) continue;  // out of the arm's reach
      const bool elbow_double = 1.0 - std::abs(c3) < kDoubleRoot;
      if (elbow_double) c3 = c3 > 0.0 ? 1.0 : -1.0;
      const double s3_abs = elbow_double ? 0.0 : std::sqrt((1.0 - c3) * (1.0 + c3));
      const double q3_abs = std::atan2(s3_abs, c3);
      const double q234 = std::atan2(T14(1, 0), T14(0, 0));
      const double atan_yx = std::atan2(y, x);
      for (int sign3 : {1, -1}) {
        if (sign3 < 0 && elbow_double) break;  // elbow stretched or folded: one solution
        const double s3 = sign3 * s3_abs;
        const double q3 = sign3 * q3_abs;
        const double q2 = atan_yx - std::atan2(Dh::a3 * s3, Dh::a2 + Dh::a3 * c3);
        const double q4 = q234 - q2 - q3;
        Vector6d q;
        q << wrap_angle(q1), wrap_angle(q2), q3, wrap_angle(q4), q5, wrap_angle(q6);
        if (within_limits(q)) solutions.q[solutions.count++] = q;
      }
    }
  }
}

std::vector<Vector6d> inv_kin(const Eigen::Isometry3d& base_T_ee) {
  IkSolutions s;
  inv_kin(base_T_ee, s);
  return std::vector<Vector6d>(s.q.begin(), s.q.begin() + s.count);
}

bool inv_kin_nearest(const Eigen::Isometry3d& base_T_ee, const Vector6d& q0, Vector6d& q) {
  IkSolutions s;
  inv_kin(base_T_ee, s, wrap_angle(q0[5]));
  if (s.count == 0) return false;
  int best = 0;
  double best_d = (s.q[0] - q0).squaredNorm();
  for (int k = 1; k < s.count; ++k) {
    const double d = (s.q[k] - q0).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  q = s.q[best];
  return true;
}

InvKinTiming time_inv_kin(const std::vector<Eigen::Isometry3d>& poses, int repeats) {
  InvKinTiming timing;
  if (poses.empty() || repeats < 1) return timing;
  IkSolutions s;
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < repeats; ++r) {
    for (const auto& T : poses) {
      inv_kin(T, s);
      timing.solutions += s.count;
    }
  }
  const auto t1 = std::chrono::steady_clock::now();
  timing.seconds_per_pose = std::chrono::duration<double>(t1 - t0).count() /
                            (static_cast<double>(repeats) * static_cast<double>(poses.size()));
  return timing;
}

}  // namespace ur5
