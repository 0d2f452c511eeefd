// Interpolation-based Cartesian trajectories on KDL (no ROS, no Python).
//
// Two constructions, as in the report's §3.2 (spec §4.3):
//   * linear():  one KDL::Path_Line per waypoint pair, single-axis rotational interpolation, and one trapezoidal
//                velocity profile per segment, so the frame stops at every waypoint;
//   * rounded(): one KDL::Path_RoundedComposite (lines blended by circular arcs of a corner radius) with a single
//                trapezoidal profile over the whole path, so the frame does not stop at the intermediate waypoints.
//
// Poses are a_T_b transforms of the moving frame (the flange `ee` or the `tcp`) in a fixed frame (normally the robot
// base `link0`); all quantities are SI. Path lengths follow KDL: a line's length is max(distance, eq_radius * angle),
// so eq_radius [m/rad] converts rotation into an equivalent path length.
#pragma once

#include <Eigen/Geometry>

#include <cstddef>
#include <memory>
#include <vector>

namespace KDL
{
class Trajectory;
}

namespace rovi_planner
{
using Vector6d = Eigen::Matrix<double, 6, 1>;
using RowMatrixX16d = Eigen::Matrix<double, Eigen::Dynamic, 16, Eigen::RowMajor>;
using RowMatrixX6d = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>;
using Isometry3dVector = std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>>;

enum class Interpolation
{
  Linear,   // stops at each waypoint
  Rounded,  // rounded corners, one profile
};

// Tolerance on |R^T R - I| (element-wise) and |det R - 1| for a waypoint to count as a rigid transform.
// Waypoints logged with six significant digits (as the original's CSV files) pass; anything worse is rejected.
constexpr double kRigidTolerance = 1e-5;

// Time samples on a grid of step dt_s, always including t = 0 and t = duration (the last step may be shorter).
struct TrajectorySamples
{
  Eigen::VectorXd t_s;       // (M)
  RowMatrixX16d base_T;      // (M, 16): row-major 4x4 poses
  RowMatrixX6d twist;        // (M, 6): (vx, vy, vz, wx, wy, wz) in the base frame, reference point at the moving frame
  RowMatrixX6d acc;          // (M, 6): time derivative of twist, same convention
};

class CartesianTrajectory
{
public:
  // Build a trajectory; throws std::invalid_argument (with the offending index and value) for fewer than two
  // waypoints, non-finite or non-rigid waypoints, non-positive or non-finite limits/radii, zero-length segments, a
  // path that reverses on itself at a corner (rounded only), or a corner radius too large for its segments.
  static CartesianTrajectory linear(const Isometry3dVector& base_T_waypoints, double v_max, double a_max,
                                    double eq_radius);
  static CartesianTrajectory rounded(const Isometry3dVector& base_T_waypoints, double v_max, double a_max,
                                     double corner_radius, double eq_radius);

  Interpolation interpolation() const { return interpolation_; }
  double duration_s() const { return duration_s_; }
  // Sum of the KDL path lengths (equivalent metric, see above) [m].
  double path_length_m() const { return path_length_m_; }
  // End time of each trajectory segment: one per waypoint pair for linear(), a single entry for rounded() [s].
  const std::vector<double>& segment_end_times_s() const { return segment_end_times_s_; }
  const Isometry3dVector& waypoints() const { return waypoints_; }
  double v_max() const { return v_max_; }
  double a_max() const { return a_max_; }
  double corner_radius() const { return corner_radius_; }  // 0 for linear()
  double eq_radius() const { return eq_radius_; }
  // Wall-clock time the construction took (validation plus KDL objects) [s], measured with a steady clock.
  double build_time_s() const { return build_time_s_; }

  // State at time t_s. Times outside [0, duration] hold the end states (KDL's convention); NaN throws.
  Eigen::Isometry3d pose(double t_s) const;
  Vector6d twist(double t_s) const;
  Vector6d acc(double t_s) const;

  // Number of samples sample(dt_s) returns; throws std::invalid_argument unless dt_s > 0 and finite.
  std::size_t num_samples(double dt_s) const;
  // Sample times, poses, twists and accelerations on the grid described at TrajectorySamples.
  TrajectorySamples sample(double dt_s) const;

private:
  CartesianTrajectory() = default;
  // What linear() and rounded() both store: the KDL trajectory (and its duration) and the settings it was built with.
  void record(std::shared_ptr<const KDL::Trajectory> traj, Interpolation interpolation,
              const Isometry3dVector& base_T_waypoints, double v_max, double a_max, double corner_radius,
              double eq_radius);

  std::shared_ptr<const KDL::Trajectory> traj_;
  Interpolation interpolation_{Interpolation::Linear};
  double duration_s_{0.0};
  double path_length_m_{0.0};
  std::vector<double> segment_end_times_s_;
  Isometry3dVector waypoints_;
  double v_max_{0.0};
  double a_max_{0.0};
  double corner_radius_{0.0};
  double eq_radius_{0.0};
  double build_time_s_{0.0};
};

}  // namespace rovi_planner
