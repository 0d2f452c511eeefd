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
class GoalSampleableRegion;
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

/// How motions (straight joint-space segments) are checked.
enum class MotionCheck
{
  Clearance,  ///< certified with distance bounds (CollisionScene::pathIsFree): exact, never misses a collision
  Discrete    ///< OMPL's DiscreteMotionValidator: states every motion_resolution_rad (may miss thin contacts)
};

struct PlannerSettings
{
  double max_planning_time_s = 1.0;
  int planning_attempts = 1;            ///< sequential solves within max_planning_time_s, until one is exact
  /// > 0: a budget of work as well as of time: the solves stop after this many planner iterations (evaluations of
  /// OMPL's termination condition, summed over the attempts), whichever limit comes first. A seeded plan that
  /// ends on this budget ends at the same place on any machine and at any load; max_planning_time_s then serves
  /// as a backstop. 0: time alone.
  long max_planning_iterations = 0;
  bool reuse_roadmap = true;            ///< keep PRM-family roadmaps while the scene is unchanged
  bool simplify = true;                 ///< OMPL PathSimplifier
  double simplify_time_s = 0.1;         ///< its budget; a seeded plan runs it to convergence, at most 10 x this
  bool stop_at_first_solution = true;   ///< optimising planners stop at their first solution
  std::map<std::string, std::string> params;  ///< OMPL ParamSet values by name (e.g. max_nearest_neighbors)
  /// Pose goals: joint speed limits weighting the goal preference (joint states nearest the start in time,
  /// max_j |q_j - start_j| / speed_j, are offered to the planner first).
  Vector6d goal_joint_speed_rad_s = Vector6d::Constant(3.141592653589793);
  int goal_yaw_samples = 73;             ///< pose goals: yaw grid over the z tolerance for the goal seeds
  /// Pose goals: > 0 plans to approach states this far back along the TCP approach axis (-y) from collision-free
  /// goal states (each joined to its goal state by a certified straight motion), then appends that motion: the
  /// planner works in the open, outside the narrow region around a grasped object. 0: plan into the region.
  double goal_approach_m = 0.0;
  int goal_approach_states = 8;          ///< approach states prepared (best goals first)
};

struct PlanResult
{
  PlanStatus status = PlanStatus::Abort;
  std::string message;
  std::vector<Vector6d> path;           ///< waypoints in rad, start first; straight joint-space segments
  double planning_time_s = 0.0;         ///< OMPL solve, all attempts
  double goal_time_s = 0.0;             ///< pose goals: IK seeds, their validity and the approach states
  double simplify_time_s = 0.0;
  double path_length_rad = 0.0;         ///< sum of L2 joint-space segment lengths
  int attempts = 0;
  long iterations = 0;                  ///< planner iterations (termination-condition evaluations), all attempts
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

  /// The planner names this class accepts, from the one registry (name -> allocator) in registration order.
  static const std::vector<std::string>& plannerNames();
  static bool hasPlanner(const std::string& planner);
  /// PRM-family planners keep their roadmap between queries; throws std::invalid_argument for an unknown name.
  static bool isRoadmapPlanner(const std::string& planner);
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
  /// The straight motion a -> b is valid, by the current motion check (default: certified, exact).
  bool checkMotion(const Vector6d& a_rad, const Vector6d& b_rad) const;
  /// Every state from a to b at the motion resolution is valid (both ends included): OMPL's discrete check.
  bool checkMotionDiscrete(const Vector6d& a_rad, const Vector6d& b_rad) const;
  /// The whole piecewise-linear path is valid, certified (CollisionScene::pathIsFree at the exact floor).
  bool checkPath(const std::vector<Vector6d>& waypoints_rad, MotionCheckStats* stats = nullptr) const;
  void setMotionCheck(MotionCheck check);  ///< drops the cached planners
  MotionCheck motionCheck() const;
  /// Bisection floor of the certified checks: motion_resolution_rad / 64.
  double certifyFloor() const { return motion_resolution_rad_ / 64.0; }
  /// Collision-free goal states of a pose goal, sorted by max_j |q_j - start_j| / speed_j (then L2): the seeds
  /// the goal region offers first. yaw_samples on the z tolerance, all IK branches of each.
  std::vector<Vector6d> goalStates(const PoseGoalSpec& goal, const Vector6d& start_rad, const Vector6d& speed_rad_s,
                                   int yaw_samples) const;
  /// `count` states drawn from the goal region exactly as a planner draws them (seeded).
  std::vector<Vector6d> sampleGoalStates(const PoseGoalSpec& goal, const Vector6d& start_rad,
                                         const PlannerSettings& settings, int count, unsigned seed) const;
  /// base_T_tcp and base_T_ee by forward kinematics.
  Eigen::Isometry3d baseTTcp(const Vector6d& q_rad) const;
  Eigen::Isometry3d eeTTcp() const { return ee_T_tcp_; }
  /// Drop every cached planner (and roadmap).
  void clearRoadmaps();
  /// Seed what the next plans draw: OMPL's process-wide seed generator (the planners, samplers and simplifiers
  /// allocated from now on; cached planners keep their streams) and the pose goals' samplers (seed + 1, + 2, ...).
  /// Quiet: OMPL's "seed changed after use" error is not printed (a reseed between plans is what is meant).
  void setPlanSeed(std::uint32_t seed);
  double motionResolution() const { return motion_resolution_rad_; }

private:
  /// goal: what the planner solves for; tail (optional): the state appended after the solution's last state (joined
  /// by a certified motion); simplify_goal (optional): the goal the path simplifier may move the end to.
  PlanResult solve(const Vector6d& start_rad, const std::shared_ptr<ompl::base::Goal>& goal, const std::string& name,
                   const PlannerSettings& settings, const std::function<Vector6d(const Vector6d&)>& tail = nullptr,
                   const std::shared_ptr<ompl::base::Goal>& simplify_goal = nullptr);
  /// nullptr when no IK solution exists on the yaw grid.
  std::shared_ptr<ompl::base::GoalSampleableRegion> makeGoalRegion(const PoseGoalSpec& goal, const Vector6d& start_rad,
                                                                   const PlannerSettings& settings, unsigned seed,
                                                                   std::vector<Vector6d>* valid_seeds_out = nullptr) const;

  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::shared_ptr<const CollisionScene> scene_;
  IkFunction ik_;
  Eigen::Isometry3d ee_T_tcp_;
  double motion_resolution_rad_;
  std::uint64_t goal_count_ = 0;  ///< pose goals planned so far (varies the goal sampler's seed)
  bool plan_seed_set_ = false;    ///< setPlanSeed was called: the goal seeds start from plan_seed_, not OMPL's
  std::uint32_t plan_seed_ = 0;
};

}  // namespace ur5_planner
