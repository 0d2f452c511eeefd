#include "rovi_planner/cartesian_trajectory.hpp"

#include <kdl/frames.hpp>
#include <kdl/path_line.hpp>
#include <kdl/path_roundedcomposite.hpp>
#include <kdl/rotational_interpolation_sa.hpp>
#include <kdl/trajectory_composite.hpp>
#include <kdl/trajectory_segment.hpp>
#include <kdl/utilities/error.h>
#include <kdl/velocityprofile_trap.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace rovi_planner
{
namespace
{
// KDL's own tolerance for coincident points and parallel segments in Path_RoundedComposite::Add().
constexpr double kKdlEps = 1e-7;
// Refuse sample grids that would not fit comfortably in memory.
constexpr std::size_t kMaxSamples = 50'000'000;

template <typename... Args>
std::string cat(const Args&... args)
{
  std::ostringstream os;
  os.precision(6);
  (os << ... << args);
  return os.str();
}

void check_positive(const char* fn, const char* name, double value)
{
  if (!std::isfinite(value) || value <= 0.0)
    throw std::invalid_argument(cat(fn, ": ", name, " must be positive and finite, got ", value));
}

void check_time(const char* fn, double t_s)
{
  if (std::isnan(t_s))
    throw std::invalid_argument(cat(fn, ": t_s is NaN"));
}

// Checks that every waypoint is a finite rigid transform and returns them as KDL frames, with the rotation
// re-orthonormalised (through a unit quaternion) so that KDL's rotational interpolation sees an exact rotation.
std::vector<KDL::Frame> to_frames(const char* fn, const Isometry3dVector& waypoints)
{
  if (waypoints.size() < 2)
    throw std::invalid_argument(cat(fn, ": need at least 2 waypoints, got ", waypoints.size()));
  std::vector<KDL::Frame> frames;
  frames.reserve(waypoints.size());
  for (std::size_t i = 0; i < waypoints.size(); ++i)
  {
    const Eigen::Matrix4d& m = waypoints[i].matrix();
    if (!m.allFinite())
      throw std::invalid_argument(cat(fn, ": waypoint ", i, " contains NaN or infinite values"));
    const double bottom_err = (m.row(3) - Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0)).cwiseAbs().maxCoeff();
    const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
    const double ortho_err = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    const double det_err = std::abs(r.determinant() - 1.0);
    if (bottom_err > kRigidTolerance || ortho_err > kRigidTolerance || det_err > kRigidTolerance)
      throw std::invalid_argument(cat(fn, ": waypoint ", i, " is not a rigid transform (max |R^T R - I| = ", ortho_err,
                                      ", |det R - 1| = ", det_err, ", bottom-row error = ", bottom_err,
                                      "; tolerance ", kRigidTolerance, ")"));
    const Eigen::Quaterniond q = Eigen::Quaterniond(r).normalized();
    frames.emplace_back(KDL::Rotation::Quaternion(q.x(), q.y(), q.z(), q.w()),
                        KDL::Vector(m(0, 3), m(1, 3), m(2, 3)));
  }
  return frames;
}

// Repeats the feasibility rules of KDL::Path_RoundedComposite::Add() (same geometry, same tolerances) so that a bad
// input is reported with the waypoint index and the lengths involved, instead of KDL's bare error number.
void check_rounded_feasible(const std::vector<KDL::Frame>& frames, double radius)
{
  const char* fn = "traj_par";
  KDL::Vector start = frames[0].p;
  for (std::size_t i = 0; i + 1 < frames.size(); ++i)
    if ((frames[i + 1].p - frames[i].p).Norm() < kKdlEps)
      throw std::invalid_argument(cat(fn, ": waypoints ", i, " and ", i + 1,
                                      " have the same position; a rounded path needs distinct positions"));
  for (std::size_t i = 1; i + 1 < frames.size(); ++i)
  {
    const KDL::Vector ab = frames[i].p - start;
    const KDL::Vector bc = frames[i + 1].p - frames[i].p;
    const double abdist = ab.Norm();
    const double bcdist = bc.Norm();
    if (abdist < kKdlEps)
      throw std::invalid_argument(cat(fn, ": nothing is left of segment ", i - 1, "->", i,
                                      " after the blend at waypoint ", i - 1, "; reduce corner_radius (", radius,
                                      " m)"));
    const double alpha = std::acos(std::clamp(KDL::dot(ab, bc) / abdist / bcdist, -1.0, 1.0));
    if (M_PI - alpha < kKdlEps)
      throw std::invalid_argument(cat(fn, ": the path reverses direction at waypoint ", i,
                                      "; a rounded corner cannot blend a 180 deg turn"));
    if (alpha < kKdlEps)
    {
      start = frames[i].p;  // collinear: KDL adds a plain line and no blend
      continue;
    }
    const double d = radius / std::tan((M_PI - alpha) / 2.0);
    if (d >= abdist)
      throw std::invalid_argument(cat(fn, ": corner_radius ", radius, " m is too large at waypoint ", i,
                                      ": the blend starts ", d, " m before it, but only ", abdist, " m of segment ",
                                      i - 1, "->", i, " is left"));
    if (d >= bcdist)
      throw std::invalid_argument(cat(fn, ": corner_radius ", radius, " m is too large at waypoint ", i,
                                      ": the blend ends ", d, " m after it, but segment ", i, "->", i + 1, " is only ",
                                      bcdist, " m long"));
    start = frames[i].p + bc * (d / bcdist);
  }
}

double elapsed_s(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Vector6d to_vector(const KDL::Twist& t)
{
  Vector6d v;
  v << t.vel.x(), t.vel.y(), t.vel.z(), t.rot.x(), t.rot.y(), t.rot.z();
  return v;
}

Eigen::Isometry3d to_isometry(const KDL::Frame& f)
{
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
      T.matrix()(r, c) = f.M(r, c);
    T.matrix()(r, 3) = f.p(r);
  }
  return T;
}

// One trapezoidal velocity profile over the whole of path; the segment owns the path from then on.
std::unique_ptr<KDL::Trajectory_Segment> trapezoidal_segment(std::unique_ptr<KDL::Path> path, double v_max,
                                                             double a_max)
{
  auto profile = std::make_unique<KDL::VelocityProfile_Trap>(v_max, a_max);
  profile->SetProfile(0.0, path->PathLength());
  return std::make_unique<KDL::Trajectory_Segment>(path.release(), profile.release());
}

}  // namespace

void CartesianTrajectory::record(std::shared_ptr<const KDL::Trajectory> traj, Interpolation interpolation,
                                 const Isometry3dVector& base_T_waypoints, double v_max, double a_max,
                                 double corner_radius, double eq_radius)
{
  duration_s_ = traj->Duration();
  traj_ = std::move(traj);
  interpolation_ = interpolation;
  waypoints_ = base_T_waypoints;
  v_max_ = v_max;
  a_max_ = a_max;
  corner_radius_ = corner_radius;
  eq_radius_ = eq_radius;
}

CartesianTrajectory CartesianTrajectory::linear(const Isometry3dVector& base_T_waypoints, double v_max, double a_max,
                                                double eq_radius)
{
  const auto t0 = std::chrono::steady_clock::now();
  const char* fn = "traj_lin";
  check_positive(fn, "v_max", v_max);
  check_positive(fn, "a_max", a_max);
  check_positive(fn, "eq_radius", eq_radius);
  const std::vector<KDL::Frame> frames = to_frames(fn, base_T_waypoints);

  CartesianTrajectory out;
  auto traj = std::make_shared<KDL::Trajectory_Composite>();
  double t_end = 0.0;
  try
  {
    for (std::size_t i = 0; i + 1 < frames.size(); ++i)
    {
      // Path_Line and Trajectory_Segment take ownership (aggregate = true); unique_ptr guards until they do.
      auto rot = std::make_unique<KDL::RotationalInterpolation_SingleAxis>();
      auto path = std::make_unique<KDL::Path_Line>(frames[i], frames[i + 1], rot.release(), eq_radius);
      const double length = path->PathLength();
      if (length <= 0.0)
        throw std::invalid_argument(cat(fn, ": segment ", i, "->", i + 1,
                                        " has zero length (waypoints ", i, " and ", i + 1, " coincide)"));
      auto segment = trapezoidal_segment(std::move(path), v_max, a_max);
      t_end += segment->Duration();
      out.segment_end_times_s_.push_back(t_end);
      out.path_length_m_ += length;
      traj->Add(segment.release());
    }
  }
  catch (const KDL::Error& e)
  {
    throw std::invalid_argument(cat(fn, ": KDL rejected the path: ", e.Description()));
  }
  out.record(traj, Interpolation::Linear, base_T_waypoints, v_max, a_max, 0.0, eq_radius);
  out.build_time_s_ = elapsed_s(t0);
  return out;
}

CartesianTrajectory CartesianTrajectory::rounded(const Isometry3dVector& base_T_waypoints, double v_max, double a_max,
                                                 double corner_radius, double eq_radius)
{
  const auto t0 = std::chrono::steady_clock::now();
  const char* fn = "traj_par";
  check_positive(fn, "v_max", v_max);
  check_positive(fn, "a_max", a_max);
  check_positive(fn, "corner_radius", corner_radius);
  check_positive(fn, "eq_radius", eq_radius);
  const std::vector<KDL::Frame> frames = to_frames(fn, base_T_waypoints);
  check_rounded_feasible(frames, corner_radius);

  CartesianTrajectory out;
  auto traj = std::make_shared<KDL::Trajectory_Composite>();
  try
  {
    // The composite clones the rotational interpolator for each of its lines and circles and owns the original.
    auto path = std::make_unique<KDL::Path_RoundedComposite>(
        corner_radius, eq_radius, new KDL::RotationalInterpolation_SingleAxis());
    for (const KDL::Frame& f : frames)
      path->Add(f);
    path->Finish();
    out.path_length_m_ = path->PathLength();
    auto segment = trapezoidal_segment(std::move(path), v_max, a_max);
    out.segment_end_times_s_.push_back(segment->Duration());
    traj->Add(segment.release());
  }
  catch (const KDL::Error& e)
  {
    throw std::invalid_argument(cat(fn, ": KDL rejected the path: ", e.Description()));
  }
  out.record(traj, Interpolation::Rounded, base_T_waypoints, v_max, a_max, corner_radius, eq_radius);
  out.build_time_s_ = elapsed_s(t0);
  return out;
}

Eigen::Isometry3d CartesianTrajectory::pose(double t_s) const
{
  check_time("pose", t_s);
  return to_isometry(traj_->Pos(t_s));
}

Vector6d CartesianTrajectory::twist(double t_s) const
{
  check_time("twist", t_s);
  return to_vector(traj_->Vel(t_s));
}

Vector6d CartesianTrajectory::acc(double t_s) const
{
  check_time("acc", t_s);
  return to_vector(traj_->Acc(t_s));
}

std::size_t CartesianTrajectory::num_samples(double dt_s) const
{
  check_positive("sample", "dt_s", dt_s);
  const double steps = std::floor(duration_s_ / dt_s);
  if (steps + 2.0 > static_cast<double>(kMaxSamples))
    throw std::invalid_argument(cat("sample: dt_s = ", dt_s, " s gives more than ", kMaxSamples,
                                    " samples for a duration of ", duration_s_, " s"));
  const auto k = static_cast<std::size_t>(steps);
  // Grid points 0..k, plus the end time unless the grid already lands on it (within a millionth of a step).
  const bool end_on_grid = std::abs(duration_s_ - static_cast<double>(k) * dt_s) <= 1e-6 * dt_s;
  return end_on_grid ? k + 1 : k + 2;
}

TrajectorySamples CartesianTrajectory::sample(double dt_s) const
{
  const std::size_t n = num_samples(dt_s);
  TrajectorySamples s;
  s.t_s.resize(static_cast<Eigen::Index>(n));
  s.base_T.resize(static_cast<Eigen::Index>(n), 16);
  s.twist.resize(static_cast<Eigen::Index>(n), 6);
  s.acc.resize(static_cast<Eigen::Index>(n), 6);
  for (std::size_t i = 0; i < n; ++i)
  {
    const auto row = static_cast<Eigen::Index>(i);
    const double t = (i + 1 == n) ? duration_s_ : static_cast<double>(i) * dt_s;
    s.t_s(row) = t;
    const KDL::Frame f = traj_->Pos(t);
    for (int r = 0; r < 3; ++r)
    {
      for (int c = 0; c < 3; ++c)
        s.base_T(row, 4 * r + c) = f.M(r, c);
      s.base_T(row, 4 * r + 3) = f.p(r);
    }
    s.base_T.row(row).tail<4>() << 0.0, 0.0, 0.0, 1.0;
    s.twist.row(row) = to_vector(traj_->Vel(t)).transpose();
    s.acc.row(row) = to_vector(traj_->Acc(t)).transpose();
  }
  return s;
}

}  // namespace rovi_planner
