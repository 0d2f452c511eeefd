// Sampling-based motion planning for the UR5 arm on OMPL, over a CollisionScene.
#pragma once

#include "ur5_planner/collision_scene.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace ompl
{
namespace base
{
class Goal;
}
}  // namespace ompl

namespace ur5_planner
{
/// Outcome of a planning request, in the KDL convention: 0 success, > 0 degraded, < 0 failure.
enum class PlanStatus : int
{
  Exact = 0,              ///< a collision-free path that reaches the goal
  Approximate = 1,        ///< a collision-free path that ends near, not in, the goal
  Timeout = -1,           ///< no path within max_planning_time
  InvalidStart = -2,      ///< the start state is out of bounds or in collision (see the message)
  InvalidGoal = -3,       ///< the goal is out of bounds, in collision or kinematically unreachable
  UnrecognizedGoal = -4,  ///< the planner cannot handle this goal type
  Crash = -5,
  Abort = -6,
  InvalidPath = -7        ///< the returned path failed the final collision re-check (never expected)
};

std::string toString(PlanStatus status);

/// base_T_tcp with a position box (full side lengths, in the goal frame) and per-axis orientation
/// tolerances on the XYZ Euler angles of goal_R^T * tcp_R (as MoveIt's absolute axis tolerances).
struct PoseGoalSpec
{
  Eigen::Isometry3d base_T_tcp = Eigen::Isometry3d::Identity();
  Eigen::Vector3d position_tolerance_m = Eigen::Vector3d::Constant(0.001);
  Eigen::Vector3d orientation_tolerance_rad = Eigen::Vector3d(0.001, 0.001, 3.14);
};

struct PlannerSettings
{
  double max_planning_time_s = 1.0;
  int planning_attempts = 1;            ///< sequential solves within max_planning_time_s, until one is exact
  bool reuse_roadmap = true;            ///< keep PRM-family roadmaps while the scene is unchanged
  bool simplify = true;                 ///< OMPL PathSimplifier
  double simplify_time_s = 0.1;
  bool stop_at_first_solution = true;   ///< optimising planners stop at their first solution
  std::map<std::string, std::string> params;  ///< OMPL ParamSet values by name (e.g. max_nearest_neighbors)
};

struct PlanResult
{
  PlanStatus status = PlanStatus::Abort;
  std::string message;
  std::vector<Vector6d> path;           ///< waypoints in rad, start first; straight joint-space segments
  double planning_time_s = 0.0;         ///< OMPL solve, all attempts
  double simplify_time_s = 0.0;
  double path_length_rad = 0.0;         ///< sum of L2 joint-space segment lengths
  int attempts = 0;
  bool roadmap_reused = false;
  std::size_t roadmap_vertices = 0;     ///< after the query (roadmap planners)
  std::vector<Contact> start_contacts;  ///< when the start is in collision
};

/// All solutions of the arm IK for a flange pose base_T_ee (may include out-of-limit ones).
using IkFunction = std::function<std::vector<Vector6d>(const Eigen::Isometry3d& base_T_ee)>;

class MotionPlanner
{
public:
  /// ee_link / tcp_link name the flange and TCP links of the scene's model; q limits bound the state space;
  /// motion_resolution_rad is the longest joint-space (L2) step between checked states on a motion.
  MotionPlanner(std::shared_ptr<const CollisionScene> scene, const Vector6d& q_min_rad, const Vector6d& q_max_rad,
                const std::string& ee_link, const std::string& tcp_link, double motion_resolution_rad,
                IkFunction ik = nullptr);
  ~MotionPlanner();

  static const std::vector<std::string>& plannerNames();
  /// Parameter names of a planner with their current (default) values and range suggestions.
  static std::map<std::string, std::string> plannerParams(const std::string& planner);

  PlanResult planToJoints(const Vector6d& start_rad, const Vector6d& goal_rad, const std::string& planner,
                          const PlannerSettings& settings);
  PlanResult planToPose(const Vector6d& start_rad, const PoseGoalSpec& goal, const std::string& planner,
                        const PlannerSettings& settings);

  /// IK solutions (within the limits, FK-verified) of the goal region on a yaw grid of `yaw_samples` over
  /// the z tolerance (the other tolerances at 0); `valid` marks the collision-free ones.
  std::vector<Vector6d> goalSolutions(const PoseGoalSpec& goal, int yaw_samples, std::vector<bool>* valid) const;
  bool hasIk() const { return static_cast<bool>(ik_); }
  /// Every state from a to b at the motion resolution is valid (both ends included).
  bool checkMotion(const Vector6d& a_rad, const Vector6d& b_rad) const;
  /// base_T_tcp and base_T_ee by forward kinematics.
  Eigen::Isometry3d baseTTcp(const Vector6d& q_rad) const;
  Eigen::Isometry3d eeTTcp() const { return ee_T_tcp_; }
  /// Drop every cached planner (and roadmap).
  void clearRoadmaps();
  double motionResolution() const { return motion_resolution_rad_; }

private:
  PlanResult solve(const Vector6d& start_rad, const std::shared_ptr<ompl::base::Goal>& goal, const std::string& name,
                   const PlannerSettings& settings);

  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::shared_ptr<const CollisionScene> scene_;
  IkFunction ik_;
  Eigen::Isometry3d ee_T_tcp_;
  double motion_resolution_rad_;
};

}  // namespace ur5_planner
