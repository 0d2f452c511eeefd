#include "ur5_planner/motion_planner.hpp"

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateProjections.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/est/BiEST.h>
#include <ompl/geometric/planners/est/EST.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/kpiece/BKPIECE1.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/kpiece/LBKPIECE1.h>
#include <ompl/geometric/planners/prm/LazyPRM.h>
#include <ompl/geometric/planners/prm/LazyPRMstar.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/geometric/planners/sbl/SBL.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace ur5_planner
{
std::string toString(PlanStatus status)
{
  switch (status)
  {
    case PlanStatus::Exact: return "exact";
    case PlanStatus::Approximate: return "approximate";
    case PlanStatus::Timeout: return "timeout";
    case PlanStatus::InvalidStart: return "invalid_start";
    case PlanStatus::InvalidGoal: return "invalid_goal";
    case PlanStatus::UnrecognizedGoal: return "unrecognized_goal";
    case PlanStatus::Crash: return "crash";
    case PlanStatus::Abort: return "abort";
    case PlanStatus::InvalidPath: return "invalid_path";
  }
  return "unknown";
}

namespace
{
using Clock = std::chrono::steady_clock;

Vector6d toVector(const ob::State* state)
{
  const double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
  Vector6d q;
  for (int i = 0; i < 6; ++i)
    q[i] = v[i];
  return q;
}

void fromVector(const Vector6d& q, ob::State* state)
{
  double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
  for (int i = 0; i < 6; ++i)
    v[i] = q[i];
}

/// R = Rx(a) * Ry(b) * Rz(c) -> (a, b, c), the branch with |b| <= pi/2.
Eigen::Vector3d eulerXYZ(const Eigen::Matrix3d& R)
{
  return {std::atan2(-R(1, 2), R(2, 2)), std::asin(std::clamp(R(0, 2), -1.0, 1.0)), std::atan2(-R(0, 1), R(0, 0))};
}

class SceneValidityChecker : public ob::StateValidityChecker
{
public:
  SceneValidityChecker(const ob::SpaceInformationPtr& si, std::shared_ptr<const CollisionScene> scene)
    : ob::StateValidityChecker(si), scene_(std::move(scene))
  {
  }
  bool isValid(const ob::State* state) const override { return scene_->isValid(toVector(state)); }

private:
  std::shared_ptr<const CollisionScene> scene_;
};

using SolveIk = std::function<std::vector<Vector6d>(const Eigen::Isometry3d& base_T_tcp)>;
using Fk = std::function<Eigen::Isometry3d(const Vector6d&)>;

/// A TCP pose region sampled through the analytic IK.
class PoseGoalRegion : public ob::GoalSampleableRegion
{
public:
  /// seeds: IK solutions on a yaw grid (valid_seeds: the collision-free ones, sorted nearest the start first).
  PoseGoalRegion(const ob::SpaceInformationPtr& si, const PoseGoalSpec& spec, SolveIk ik, Fk fk,
                 std::vector<Vector6d> seeds, std::vector<Vector6d> valid_seeds)
    : ob::GoalSampleableRegion(si), spec_(spec), ik_(std::move(ik)), fk_(std::move(fk)), seeds_(std::move(seeds)),
      valid_seeds_(std::move(valid_seeds))
  {
    setThreshold(1e-12);
  }

  double distanceGoal(const ob::State* state) const override
  {
    const Eigen::Isometry3d T = fk_(toVector(state));
    const Eigen::Matrix3d Rg = spec_.base_T_tcp.linear();
    const Eigen::Vector3d e_pos = Rg.transpose() * (T.translation() - spec_.base_T_tcp.translation());
    const Eigen::Vector3d e_ori = eulerXYZ(Rg.transpose() * T.linear());
    const Eigen::Vector3d pos_excess = (e_pos.cwiseAbs() - spec_.position_tolerance_m / 2).cwiseMax(0.0);
    const Eigen::Vector3d ori_excess = (e_ori.cwiseAbs() - spec_.orientation_tolerance_rad).cwiseMax(0.0);
    return pos_excess.norm() + ori_excess.norm();
  }

  void sampleGoal(ob::State* state) const override
  {
    std::lock_guard<std::mutex> lock(mutex_);
    // Half of the samples: a collision-free grid solution, biased towards the start (short paths);
    // the other half: a fresh random pose in the region (covers the whole region).
    if (!valid_seeds_.empty() && rng_.uniform01() < 0.5)
    {
      const double u = rng_.uniform01();
      const std::size_t index = std::min(valid_seeds_.size() - 1, static_cast<std::size_t>(u * u * valid_seeds_.size()));
      fromVector(valid_seeds_[index], state);
      return;
    }
    bool have_invalid = false;
    Vector6d invalid;
    for (int attempt = 0; attempt < kAttempts; ++attempt)
    {
      const std::vector<Vector6d> solutions = ik_(randomPose());
      if (solutions.empty())
        continue;
      const Vector6d& q = solutions[rng_.uniformInt(0, static_cast<int>(solutions.size()) - 1)];
      fromVector(q, state);
      if (si_->isValid(state))
        return;
      have_invalid = true;
      invalid = q;
    }
    fromVector(have_invalid ? invalid : seeds_[rng_.uniformInt(0, static_cast<int>(seeds_.size()) - 1)], state);
  }

  unsigned int maxSampleCount() const override
  {
    return seeds_.empty() ? 0u : std::numeric_limits<unsigned int>::max();
  }

private:
  static constexpr int kAttempts = 16;

  Eigen::Isometry3d randomPose() const
  {
    Eigen::Vector3d offset, angles;
    for (int i = 0; i < 3; ++i)
    {
      offset[i] = rng_.uniformReal(-spec_.position_tolerance_m[i] / 2, spec_.position_tolerance_m[i] / 2);
      angles[i] = rng_.uniformReal(-spec_.orientation_tolerance_rad[i], spec_.orientation_tolerance_rad[i]);
    }
    Eigen::Isometry3d T = spec_.base_T_tcp;
    T.translate(offset);
    T.rotate(Eigen::AngleAxisd(angles[0], Eigen::Vector3d::UnitX()) *
             Eigen::AngleAxisd(angles[1], Eigen::Vector3d::UnitY()) *
             Eigen::AngleAxisd(angles[2], Eigen::Vector3d::UnitZ()));
    return T;
  }

  PoseGoalSpec spec_;
  SolveIk ik_;
  Fk fk_;
  std::vector<Vector6d> seeds_;
  std::vector<Vector6d> valid_seeds_;
  mutable ompl::RNG rng_;
  mutable std::mutex mutex_;
};

const std::vector<std::string> kPlannerNames = {"PRM",     "LazyPRM", "PRMstar", "LazyPRMstar", "SBL",
                                                "RRT",     "RRTConnect", "RRTstar", "BiTRRT", "EST",
                                                "BiEST",   "KPIECE1", "BKPIECE1", "LBKPIECE1", "BITstar"};

bool isRoadmapPlanner(const std::string& name)
{
  return name == "PRM" || name == "LazyPRM" || name == "PRMstar" || name == "LazyPRMstar";
}

std::string joinNames(const std::vector<std::string>& names)
{
  std::ostringstream out;
  for (std::size_t i = 0; i < names.size(); ++i)
    out << (i ? ", " : "") << names[i];
  return out.str();
}

ob::PlannerPtr createPlanner(const std::string& name, const ob::SpaceInformationPtr& si)
{
  if (name == "PRM") return std::make_shared<og::PRM>(si);
  if (name == "LazyPRM") return std::make_shared<og::LazyPRM>(si);
  if (name == "PRMstar") return std::make_shared<og::PRMstar>(si);
  if (name == "LazyPRMstar") return std::make_shared<og::LazyPRMstar>(si);
  if (name == "SBL") return std::make_shared<og::SBL>(si);
  if (name == "RRT") return std::make_shared<og::RRT>(si);
  if (name == "RRTConnect") return std::make_shared<og::RRTConnect>(si);
  if (name == "RRTstar") return std::make_shared<og::RRTstar>(si);
  if (name == "BiTRRT") return std::make_shared<og::BiTRRT>(si);
  if (name == "EST") return std::make_shared<og::EST>(si);
  if (name == "BiEST") return std::make_shared<og::BiEST>(si);
  if (name == "KPIECE1") return std::make_shared<og::KPIECE1>(si);
  if (name == "BKPIECE1") return std::make_shared<og::BKPIECE1>(si);
  if (name == "LBKPIECE1") return std::make_shared<og::LBKPIECE1>(si);
  if (name == "BITstar") return std::make_shared<og::BITstar>(si);
  throw std::invalid_argument("unknown planner '" + name + "'; valid planners: " + joinNames(kPlannerNames));
}

ob::SpaceInformationPtr makeSpace(const Vector6d& q_min, const Vector6d& q_max,
                                  std::shared_ptr<const CollisionScene> scene, double resolution_rad)
{
  auto space = std::make_shared<ob::RealVectorStateSpace>(6);
  ob::RealVectorBounds bounds(6);
  for (int i = 0; i < 6; ++i)
  {
    bounds.setLow(i, q_min[i]);
    bounds.setHigh(i, q_max[i]);
  }
  space->setBounds(bounds);
  // As the original's MoveIt config: project on joint1, joint2 for SBL/KPIECE/EST.
  space->registerDefaultProjection(std::make_shared<ob::RealVectorOrthogonalProjectionEvaluator>(
      space.get(), std::vector<unsigned int>{0, 1}));
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<SceneValidityChecker>(si, std::move(scene)));
  si->setStateValidityCheckingResolution(resolution_rad / space->getMaximumExtent());
  si->setup();
  return si;
}

void applyParams(const ob::PlannerPtr& planner, const std::map<std::string, std::string>& params)
{
  for (const auto& item : params)
  {
    if (!planner->params().hasParam(item.first))
    {
      std::vector<std::string> names;
      planner->params().getParamNames(names);
      throw std::invalid_argument(planner->getName() + ": unknown parameter '" + item.first +
                                  "'; valid parameters: " + joinNames(names));
    }
    if (!planner->params().setParam(item.first, item.second))
      throw std::invalid_argument(planner->getName() + ": invalid value '" + item.second + "' for parameter '" +
                                  item.first + "' (range " +
                                  planner->params()[item.first].getRangeSuggestion() + ")");
  }
}

void checkSettings(const PlannerSettings& s)
{
  if (!std::isfinite(s.max_planning_time_s) || s.max_planning_time_s <= 0.0)
    throw std::invalid_argument("max_planning_time_s must be finite and > 0, got " +
                                std::to_string(s.max_planning_time_s));
  if (s.planning_attempts < 1)
    throw std::invalid_argument("planning_attempts must be >= 1, got " + std::to_string(s.planning_attempts));
  if (!std::isfinite(s.simplify_time_s) || s.simplify_time_s < 0.0)
    throw std::invalid_argument("simplify_time_s must be finite and >= 0");
}

std::string describeContacts(const std::vector<Contact>& contacts)
{
  std::ostringstream out;
  for (std::size_t i = 0; i < contacts.size(); ++i)
    out << (i ? ", " : "") << contacts[i].first << " <-> " << contacts[i].second << " (distance "
        << contacts[i].distance_m << " m)";
  return out.str();
}
}  // namespace

struct MotionPlanner::Impl
{
  struct Cached
  {
    ob::PlannerPtr planner;
    std::uint64_t scene_version = 0;
    std::map<std::string, std::string> params;
  };
  ob::SpaceInformationPtr si;
  Vector6d q_min, q_max;
  int ee_link = -1;
  int tcp_link = -1;
  std::map<std::string, Cached> cache;
  std::mutex plan_mutex;
};

MotionPlanner::MotionPlanner(std::shared_ptr<const CollisionScene> scene, const Vector6d& q_min_rad,
                             const Vector6d& q_max_rad, const std::string& ee_link, const std::string& tcp_link,
                             double motion_resolution_rad, IkFunction ik)
  : impl_(std::make_unique<Impl>()), scene_(std::move(scene)), ik_(std::move(ik)),
    motion_resolution_rad_(motion_resolution_rad)
{
  if (!scene_)
    throw std::invalid_argument("MotionPlanner: null scene");
  if (!q_min_rad.allFinite() || !q_max_rad.allFinite() || (q_max_rad - q_min_rad).minCoeff() <= 0.0)
    throw std::invalid_argument("MotionPlanner: joint limits must be finite with q_min < q_max");
  if (!std::isfinite(motion_resolution_rad) || motion_resolution_rad <= 0.0)
    throw std::invalid_argument("MotionPlanner: motion_resolution_rad must be > 0");
  impl_->q_min = q_min_rad;
  impl_->q_max = q_max_rad;
  impl_->ee_link = scene_->model().linkIndex(ee_link);
  impl_->tcp_link = scene_->model().linkIndex(tcp_link);
  if (impl_->ee_link < 0 || impl_->tcp_link < 0)
    throw std::invalid_argument("MotionPlanner: unknown ee link '" + ee_link + "' or tcp link '" + tcp_link + "'");
  std::vector<Eigen::Isometry3d> links(scene_->model().numLinks());
  scene_->model().forward(Vector6d::Zero(), std::vector<double>(links.size(), 0.0), links.data());
  ee_T_tcp_ = links[impl_->ee_link].inverse() * links[impl_->tcp_link];
  impl_->si = makeSpace(q_min_rad, q_max_rad, scene_, motion_resolution_rad);
}

MotionPlanner::~MotionPlanner() = default;

const std::vector<std::string>& MotionPlanner::plannerNames()
{
  return kPlannerNames;
}

std::map<std::string, std::string> MotionPlanner::plannerParams(const std::string& planner)
{
  auto space = std::make_shared<ob::RealVectorStateSpace>(6);
  space->setBounds(-1.0, 1.0);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  ob::PlannerPtr p = createPlanner(planner, si);
  std::map<std::string, std::string> values;
  p->params().getParams(values);
  std::map<std::string, std::string> out;
  for (const auto& item : values)
    out[item.first] = item.second + " (range " + p->params()[item.first].getRangeSuggestion() + ")";
  return out;
}

Eigen::Isometry3d MotionPlanner::baseTTcp(const Vector6d& q_rad) const
{
  thread_local std::vector<Eigen::Isometry3d> links;
  thread_local std::vector<double> passive;
  links.resize(scene_->model().numLinks());
  passive.assign(links.size(), 0.0);
  scene_->model().forward(q_rad, passive, links.data());
  return links[impl_->tcp_link];
}

bool MotionPlanner::checkMotion(const Vector6d& a_rad, const Vector6d& b_rad) const
{
  if (!a_rad.allFinite() || !b_rad.allFinite())
    throw std::invalid_argument("checkMotion: joint vector contains NaN or inf");
  const ob::SpaceInformationPtr& si = impl_->si;
  ob::State* a = si->allocState();
  ob::State* b = si->allocState();
  fromVector(a_rad, a);
  fromVector(b_rad, b);
  const bool ok = si->satisfiesBounds(a) && si->satisfiesBounds(b) && si->isValid(a) && si->checkMotion(a, b);
  si->freeState(a);
  si->freeState(b);
  return ok;
}

void MotionPlanner::clearRoadmaps()
{
  std::lock_guard<std::mutex> lock(impl_->plan_mutex);
  impl_->cache.clear();
}

std::vector<Vector6d> MotionPlanner::goalSolutions(const PoseGoalSpec& goal, int yaw_samples,
                                                   std::vector<bool>* valid) const
{
  if (!ik_)
    throw std::invalid_argument("pose goals need an IK solver; this planner was built without one");
  if (yaw_samples < 1)
    throw std::invalid_argument("goalSolutions: yaw_samples must be >= 1");
  if (!goal.base_T_tcp.matrix().allFinite() || !goal.position_tolerance_m.allFinite() ||
      !goal.orientation_tolerance_rad.allFinite() || goal.position_tolerance_m.minCoeff() < 0.0 ||
      goal.orientation_tolerance_rad.minCoeff() < 0.0)
    throw std::invalid_argument("pose goal: pose and tolerances must be finite and tolerances >= 0");
  const double yaw_range = std::min(goal.orientation_tolerance_rad.z(), M_PI);
  std::vector<Vector6d> out;
  for (int i = 0; i < yaw_samples; ++i)
  {
    const double yaw = yaw_samples == 1 ? 0.0 : -yaw_range + 2.0 * yaw_range * i / (yaw_samples - 1);
    Eigen::Isometry3d T = goal.base_T_tcp;
    T.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
    const Eigen::Isometry3d base_T_ee = T * ee_T_tcp_.inverse();
    for (Vector6d q : ik_(base_T_ee))
    {
      if (!q.allFinite())
        continue;
      bool inside = true;
      for (int j = 0; j < 6 && inside; ++j)
      {
        while (q[j] > impl_->q_max[j] && q[j] - 2 * M_PI >= impl_->q_min[j])
          q[j] -= 2 * M_PI;
        while (q[j] < impl_->q_min[j] && q[j] + 2 * M_PI <= impl_->q_max[j])
          q[j] += 2 * M_PI;
        inside = q[j] >= impl_->q_min[j] && q[j] <= impl_->q_max[j];
      }
      if (!inside)
        continue;
      const Eigen::Isometry3d check = baseTTcp(q);
      if ((check.translation() - T.translation()).norm() > 1e-6 ||
          (check.linear() - T.linear()).cwiseAbs().maxCoeff() > 1e-6)
        continue;  // the IK and the URDF disagree: never use such a state
      out.push_back(q);
    }
  }
  if (valid)
  {
    valid->clear();
    for (const Vector6d& q : out)
      valid->push_back(scene_->isValid(q));
  }
  return out;
}

PlanResult MotionPlanner::planToJoints(const Vector6d& start_rad, const Vector6d& goal_rad,
                                       const std::string& planner, const PlannerSettings& settings)
{
  if (!goal_rad.allFinite())
    throw std::invalid_argument("planToJoints: goal joint vector contains NaN or inf");
  if (!start_rad.allFinite())
    throw std::invalid_argument("planToJoints: start joint vector contains NaN or inf");
  checkSettings(settings);
  createPlanner(planner, impl_->si);  // unknown names fail before any work
  PlanResult result;
  for (int j = 0; j < 6; ++j)
    if (goal_rad[j] < impl_->q_min[j] || goal_rad[j] > impl_->q_max[j])
    {
      result.status = PlanStatus::InvalidGoal;
      result.message = "goal joint " + std::to_string(j + 1) + " = " + std::to_string(goal_rad[j]) +
                       " rad is outside its limits [" + std::to_string(impl_->q_min[j]) + ", " +
                       std::to_string(impl_->q_max[j]) + "]";
      return result;
    }
  const std::vector<Contact> goal_contacts = scene_->contacts(goal_rad, false);
  if (!goal_contacts.empty())
  {
    result.status = PlanStatus::InvalidGoal;
    result.message = "goal state in collision: " + describeContacts(goal_contacts);
    return result;
  }
  auto goal = std::make_shared<ob::GoalState>(impl_->si);
  ob::ScopedState<> state(impl_->si);
  fromVector(goal_rad, state.get());
  goal->setState(state);
  goal->setThreshold(1e-9);
  return solve(start_rad, goal, planner, settings);
}

PlanResult MotionPlanner::planToPose(const Vector6d& start_rad, const PoseGoalSpec& goal,
                                     const std::string& planner, const PlannerSettings& settings)
{
  if (!start_rad.allFinite())
    throw std::invalid_argument("planToPose: start joint vector contains NaN or inf");
  checkSettings(settings);
  createPlanner(planner, impl_->si);
  const Eigen::Matrix3d R = goal.base_T_tcp.linear();
  if (!(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || R.determinant() < 0.0)
    throw std::invalid_argument("planToPose: goal rotation is not orthonormal");
  std::vector<bool> valid;
  std::vector<Vector6d> seeds = goalSolutions(goal, 73, &valid);
  PlanResult result;
  if (seeds.empty())
  {
    result.status = PlanStatus::InvalidGoal;
    result.message = "goal pose unreachable: no IK solution within the joint limits for any of 73 yaw samples "
                     "in the tolerance";
    return result;
  }
  const auto fk = [this](const Vector6d& q) { return baseTTcp(q); };
  const auto ik = [this, goal](const Eigen::Isometry3d& base_T_tcp) {
    PoseGoalSpec single = goal;
    single.base_T_tcp = base_T_tcp;
    single.orientation_tolerance_rad.z() = 0.0;
    return goalSolutions(single, 1, nullptr);
  };
  std::vector<Vector6d> valid_seeds;
  for (std::size_t i = 0; i < seeds.size(); ++i)
    if (valid[i])
      valid_seeds.push_back(seeds[i]);
  std::stable_sort(valid_seeds.begin(), valid_seeds.end(), [&](const Vector6d& a, const Vector6d& b) {
    return (a - start_rad).squaredNorm() < (b - start_rad).squaredNorm();
  });
  auto region = std::make_shared<PoseGoalRegion>(impl_->si, goal, ik, fk, std::move(seeds), std::move(valid_seeds));
  result = solve(start_rad, region, planner, settings);
  if (result.status == PlanStatus::InvalidGoal || result.status == PlanStatus::Timeout)
  {
    const long n_valid = std::count(valid.begin(), valid.end(), true);
    result.message += " (goal: " + std::to_string(valid.size()) + " IK solutions on the yaw grid, " +
                      std::to_string(n_valid) + " collision-free)";
  }
  return result;
}

PlanResult MotionPlanner::solve(const Vector6d& start_rad, const std::shared_ptr<ob::Goal>& goal,
                                const std::string& name, const PlannerSettings& settings)
{
  std::lock_guard<std::mutex> lock(impl_->plan_mutex);
  const ob::SpaceInformationPtr& si = impl_->si;
  PlanResult result;
  for (int j = 0; j < 6; ++j)
    if (start_rad[j] < impl_->q_min[j] || start_rad[j] > impl_->q_max[j])
    {
      result.status = PlanStatus::InvalidStart;
      result.message = "start joint " + std::to_string(j + 1) + " = " + std::to_string(start_rad[j]) +
                       " rad is outside its limits [" + std::to_string(impl_->q_min[j]) + ", " +
                       std::to_string(impl_->q_max[j]) + "]";
      return result;
    }
  result.start_contacts = scene_->contacts(start_rad, false);
  if (!result.start_contacts.empty())
  {
    result.status = PlanStatus::InvalidStart;
    result.message = "start state in collision: " + describeContacts(result.start_contacts);
    return result;
  }

  // Reuse the planner (and its roadmap) only while nothing that changes validity has changed.
  Impl::Cached& cached = impl_->cache[name];
  const std::uint64_t version = scene_->version();
  const bool reuse = settings.reuse_roadmap && isRoadmapPlanner(name) && cached.planner &&
                     cached.scene_version == version && cached.params == settings.params;
  if (!reuse)
  {
    cached.planner = createPlanner(name, si);
    applyParams(cached.planner, settings.params);
    cached.scene_version = version;
    cached.params = settings.params;
  }
  result.roadmap_reused = reuse;
  const ob::PlannerPtr& planner = cached.planner;

  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(si);
  fromVector(start_rad, start.get());
  pdef->addStartState(start);
  pdef->setGoal(goal);
  auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
  objective->setCostThreshold(settings.stop_at_first_solution ? objective->infiniteCost() : ob::Cost(0.0));
  pdef->setOptimizationObjective(objective);
  planner->setProblemDefinition(pdef);  // roadmap planners: clears the query, keeps the roadmap
  if (!planner->isSetup())
    planner->setup();

  const auto t0 = Clock::now();
  const auto deadline = t0 + std::chrono::duration<double>(settings.max_planning_time_s);
  ob::PlannerStatus status = ob::PlannerStatus::UNKNOWN;
  for (int attempt = 0; attempt < settings.planning_attempts; ++attempt)
  {
    const double remaining = std::chrono::duration<double>(deadline - Clock::now()).count();
    if (remaining <= 0.0)
      break;
    if (attempt > 0 && !isRoadmapPlanner(name))
    {
      planner->clear();
      pdef->clearSolutionPaths();
    }
    status = planner->solve(ob::timedPlannerTerminationCondition(remaining));
    ++result.attempts;
    if (status == ob::PlannerStatus::EXACT_SOLUTION || status == ob::PlannerStatus::INVALID_START ||
        status == ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE)
      break;
  }
  result.planning_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  if (auto prm = std::dynamic_pointer_cast<og::PRM>(planner))
    result.roadmap_vertices = prm->milestoneCount();
  else if (auto lazy = std::dynamic_pointer_cast<og::LazyPRM>(planner))
    result.roadmap_vertices = lazy->milestoneCount();

  switch (static_cast<ob::PlannerStatus::StatusType>(status))
  {
    case ob::PlannerStatus::EXACT_SOLUTION: result.status = PlanStatus::Exact; break;
    case ob::PlannerStatus::APPROXIMATE_SOLUTION: result.status = PlanStatus::Approximate; break;
    case ob::PlannerStatus::TIMEOUT: result.status = PlanStatus::Timeout; break;
    case ob::PlannerStatus::INVALID_START: result.status = PlanStatus::InvalidStart; break;
    case ob::PlannerStatus::INVALID_GOAL: result.status = PlanStatus::InvalidGoal; break;
    case ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE: result.status = PlanStatus::UnrecognizedGoal; break;
    case ob::PlannerStatus::CRASH: result.status = PlanStatus::Crash; break;
    default: result.status = PlanStatus::Abort; break;
  }
  result.message = name + ": " + toString(result.status) + " after " + std::to_string(result.attempts) +
                   " attempt(s), " + std::to_string(result.planning_time_s) + " s";
  if (result.status == PlanStatus::InvalidGoal)
    result.message += ": no collision-free goal state could be sampled";
  if (result.status != PlanStatus::Exact && result.status != PlanStatus::Approximate)
    return result;

  og::PathGeometric path(*pdef->getSolutionPath()->as<og::PathGeometric>());
  if (settings.simplify && result.status == PlanStatus::Exact)
  {
    const auto s0 = Clock::now();
    og::PathSimplifier simplifier(si, goal);
    simplifier.simplify(path, settings.simplify_time_s);
    result.simplify_time_s = std::chrono::duration<double>(Clock::now() - s0).count();
  }
  // Independent re-check of the returned path at the motion resolution.
  for (std::size_t i = 0; i < path.getStateCount(); ++i)
  {
    result.path.push_back(toVector(path.getState(i)));
    const bool ok = si->isValid(path.getState(i)) &&
                    (i == 0 || si->checkMotion(path.getState(i - 1), path.getState(i)));
    if (!ok)
    {
      result.status = PlanStatus::InvalidPath;
      result.message = name + ": the returned path failed the collision re-check at waypoint " + std::to_string(i);
    }
    if (i > 0)
      result.path_length_rad += (result.path[i] - result.path[i - 1]).norm();
  }
  return result;
}

}  // namespace ur5_planner
