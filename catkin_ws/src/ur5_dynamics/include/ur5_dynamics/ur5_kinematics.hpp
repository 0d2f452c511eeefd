// UR5 analytic kinematics: closed-form forward and inverse kinematics from the DH table of the ROVI report
// (Table 2), in the URDF frames link0 (base) and ee (flange, approach axis +y).
//
//   link0_T_ee(q) = Rz(pi) * DH(q) * Rx(pi/2)
//
// The DH base is link0 turned by pi about z; the DH frame 6 has its z axis along the flange approach (ee +y).
// No ROS, no Python: Eigen only, SI units. Programmer errors (NaN, wrong size, non-rigid pose) throw
// std::invalid_argument; an unreachable pose is an expected outcome (zero solutions / false).
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ur5 {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// DH parameters (report Table 2), m and rad.
struct Dh {
  static constexpr double d1 = 0.089159;
  static constexpr double a2 = -0.42500;
  static constexpr double a3 = -0.39225;
  static constexpr double d4 = 0.10915;
  static constexpr double d5 = 0.09465;
  static constexpr double d6 = 0.0823;
};

constexpr int kDof = 6;
constexpr int kMaxSolutions = 8;
/// Position limits (rad) that inv_kin keeps its solutions within. The robot's limits live in the URDF
/// (ur5_description); these are the IK's own copy, and test_kinematics.py checks that they equal the URDF's.
constexpr std::array<double, kDof> kQMin{-M_PI, -M_PI, -M_PI, -M_PI, -M_PI, -M_PI};
constexpr std::array<double, kDof> kQMax{M_PI, M_PI, M_PI, M_PI, M_PI, M_PI};

/// Tolerance on |R^T R - I| and on the last row for a pose to count as a rigid transform.
constexpr double kRigidTolerance = 1e-6;

/// Up to eight IK solutions; only the first `count` are valid.
struct IkSolutions {
  std::array<Vector6d, kMaxSolutions> q;
  int count = 0;
};

/// Throws std::invalid_argument("<what>: ...") unless every entry of v is finite.
void check_finite(const Eigen::Ref<const Eigen::VectorXd>& v, const char* what);
/// Throws std::invalid_argument unless v has 6 finite entries; returns it as a Vector6d.
Vector6d to_q(const Eigen::Ref<const Eigen::VectorXd>& v, const char* what);
/// Throws std::invalid_argument unless T is a 4x4 finite rigid transform (orthonormal, det +1, last row 0 0 0 1).
Eigen::Isometry3d to_pose(const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>& T,
                          const char* what);

/// Angle wrapped to [-pi, pi].
double wrap_angle(double angle_rad);

/// Forward kinematics: base_T_ee (link0 -> flange) for joint angles q (rad). No input checks (hot path).
Eigen::Isometry3d fwd_kin(const Vector6d& q);

/// Geometric Jacobian of the flange origin in base coordinates, rows (v_x v_y v_z w_x w_y w_z).
Matrix6d jacobian(const Vector6d& q);

/// All IK solutions for base_T_ee within the joint limits, each joint wrapped to [-pi, pi], duplicates removed
/// (a singular pose has fewer than 8). At a wrist singularity (q5 = 0 or pi) q6 is not determined; it is set to
/// q6_singular_rad and q4 takes up the rest. Zero solutions if the pose is unreachable. No input checks.
void inv_kin(const Eigen::Isometry3d& base_T_ee, IkSolutions& solutions, double q6_singular_rad = 0.0);

/// As above, returning a vector (allocates).
std::vector<Vector6d> inv_kin(const Eigen::Isometry3d& base_T_ee);

/// The solution nearest q0 (L2 norm of q - q0, as in the report); false if the pose is unreachable.
/// At a wrist singularity q6 = q0[5].
bool inv_kin_nearest(const Eigen::Isometry3d& base_T_ee, const Vector6d& q0, Vector6d& q);

/// Benchmark helper: wall time per pose (s) of inv_kin (all solutions) over `repeats` passes, and the total number
/// of solutions found (which also keeps the optimiser from dropping the work).
struct InvKinTiming {
  double seconds_per_pose = 0.0;
  long solutions = 0;
};
InvKinTiming time_inv_kin(const std::vector<Eigen::Isometry3d>& poses, int repeats);

}  // namespace ur5
