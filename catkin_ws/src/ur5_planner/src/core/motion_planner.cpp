#include "ur5_planner/motion_planner.hpp"

#include "motion_planner_detail.hpp"
#include "planner_registry.hpp"
#include "seeded_prm.hpp"

#include <ompl/base/DiscreteMotionValidator.h>
#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateProjections.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/prm/LazyPRM.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/util/Console.h>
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
using detail::Clock;
using detail::fromVector;
using detail::toVector;

namespace
{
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

/// Straight motions certified by CollisionScene::pathIsFree: a certified motion is collision-free everywhere on it.
class ClearanceMotionValidator : public ob::MotionValidator
{
public:
  ClearanceMotionValidator(const ob::SpaceInformationPtr& si, std::shared_ptr<const CollisionScene> scene,
                           double floor_rad)
    : ob::MotionValidator(si), scene_(std::move(scene)), floor_rad_(floor_rad)
  {
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override
  {
    const bool ok = scene_->pathIsFree({toVector(s1), toVector(s2)}, floor_rad_);
    ok ? ++valid_ : ++invalid_;
    return ok;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid) const override
  {
    double fraction = 0.0;
    const bool ok = scene_->pathIsFree({toVector(s1), toVector(s2)}, floor_rad_, nullptr, &fraction);
    if (!ok)
    {
      if (last_valid.first != nullptr)
        si_->getStateSpace()->interpolate(s1, s2, fraction, last_valid.first);
      last_valid.second = fraction;
    }
    ok ? ++valid_ : ++invalid_;
    return ok;
  }

private:
  std::shared_ptr<const CollisionScene> scene_;
  double floor_rad_;
};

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
  si->setStateValidityChecker(std::make_shared<SceneValidityChecker>(si, scene));
  si->setStateValidityCheckingResolution(resolution_rad / space->getMaximumExtent());
  si->setMotionValidator(std::make_shared<ClearanceMotionValidator>(si, std::move(scene), resolution_rad / 64.0));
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
                                  "'; valid parameters: " + detail::joinNames(names));
    }
    if (!planner->params().setParam(item.first, item.second))
      throw std::invalid_argument(planner->getName() + ": invalid value '" + item.second + "' for parameter '" +
                                  item.first + "' (range " +
                                  planner->params()[item.first].getRangeSuggestion() + ")");
  }
}

}  // namespace

namespace detail
{
void checkSettings(const PlannerSettings& s)
{
  if (!std::isfinite(s.max_planning_time_s) || s.max_planning_time_s <= 0.0)
    throw std::invalid_argument("max_planning_time_s must be finite and > 0, got " +
                                std::to_string(s.max_planning_time_s));
  if (s.planning_attempts < 1)
    throw std::invalid_argument("planning_attempts must be >= 1, got " + std::to_string(s.planning_attempts));
  if (s.max_planning_iterations < 0 || s.max_planning_iterations > std::numeric_limits<unsigned int>::max())
    throw std::invalid_argument("max_planning_iterations must be in [0, 2^32) (0: no work budget), got " +
                                std::to_string(s.max_planning_iterations));
  if (!std::isfinite(s.simplify_time_s) || s.simplify_time_s < 0.0)
    throw std::invalid_argument("simplify_time_s must be finite and >= 0");
  if (!s.goal_joint_speed_rad_s.allFinite() || s.goal_joint_speed_rad_s.minCoeff() <= 0.0)
    throw std::invalid_argument("goal_joint_speed_rad_s must be finite and > 0");
  if (!std::isfinite(s.goal_approach_m) || s.goal_approach_m < 0.0)
    throw std::invalid_argument("goal_approach_m must be finite and >= 0");
  if (s.goal_approach_states < 1)
    throw std::invalid_argument("goal_approach_states must be >= 1");
  if (s.goal_yaw_samples < 1)
    throw std::invalid_argument("goal_yaw_samples must be >= 1, got " + std::to_string(s.goal_yaw_samples));
}

std::string describeContacts(const std::vector<Contact>& contacts)
{
  std::ostringstream out;
  for (std::size_t i = 0; i < contacts.size(); ++i)
    out << (i ? ", " : "") << contacts[i].first << " <-> " << contacts[i].second << " (distance "
        << contacts[i].distance_m << " m)";
  return out.str();
}
}  // namespace detail

using detail::checkSettings;
using detail::describeContacts;

namespace
{
/// False, with `result` failed as `status`, if the `which` ("start"/"goal") state q_rad is outside [q_min, q_max]
/// or in collision; `contacts` gets the state's contacts once the limits hold.
bool admissibleState(const std::string& which, const Vector6d& q_rad, const Vector6d& q_min, const Vector6d& q_max,
                     const CollisionScene& scene, PlanStatus status, std::vector<Contact>& contacts,
                     PlanResult& result)
{
  for (int j = 0; j < 6; ++j)
    if (q_rad[j] < q_min[j] || q_rad[j] > q_max[j])
    {
      result.status = status;
      result.message = which + " joint " + std::to_string(j + 1) + " = " + std::to_string(q_rad[j]) +
                       " rad is outside its limits [" + std::to_string(q_min[j]) + ", " + std::to_string(q_max[j]) +
                       "]";
      return false;
    }
  contacts = scene.contacts(q_rad, false);
  if (!contacts.empty())
  {
    result.status = status;
    result.message = which + " state in collision: " + describeContacts(contacts);
    return false;
  }
  return true;
}
}  // namespace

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
  impl_->clearance_validator = impl_->si->getMotionValidator();
  impl_->discrete_validator = std::make_shared<ob::DiscreteMotionValidator>(impl_->si);
}

void MotionPlanner::setMotionCheck(MotionCheck check)
{
  std::lock_guard<std::mutex> lock(impl_->plan_mutex);
  if (check == impl_->motion_check)
    return;
  impl_->motion_check = check;
  impl_->si->setMotionValidator(check == MotionCheck::Clearance ? impl_->clearance_validator
                                                                : impl_->discrete_validator);
  impl_->si->setup();
  impl_->cache.clear();
}

MotionCheck MotionPlanner::motionCheck() const
{
  return impl_->motion_check;
}

bool MotionPlanner::checkMotionDiscrete(const Vector6d& a_rad, const Vector6d& b_rad) const
{
  if (!a_rad.allFinite() || !b_rad.allFinite())
    throw std::invalid_argument("checkMotionDiscrete: joint vector contains NaN or inf");
  const ob::SpaceInformationPtr& si = impl_->si;
  ob::ScopedState<> a(si), b(si);
  fromVector(a_rad, a.get());
  fromVector(b_rad, b.get());
  return si->satisfiesBounds(a.get()) && si->satisfiesBounds(b.get()) && si->isValid(a.get()) &&
         impl_->discrete_validator->checkMotion(a.get(), b.get());
}

bool MotionPlanner::checkPath(const std::vector<Vector6d>& waypoints_rad, MotionCheckStats* stats) const
{
  return scene_->pathIsFree(waypoints_rad, certifyFloor(), stats);
}

MotionPlanner::~MotionPlanner() = default;

bool MotionPlanner::hasPlanner(const std::string& planner)
{
  return detail::PlannerRegistry::instance().contains(planner);
}

bool MotionPlanner::isRoadmapPlanner(const std::string& planner)
{
  return detail::PlannerRegistry::instance().isRoadmap(planner);
}

const std::vector<std::string>& MotionPlanner::plannerNames()
{
  return detail::PlannerRegistry::instance().names();
}

std::map<std::string, std::string> MotionPlanner::plannerParams(const std::string& planner)
{
  auto space = std::make_shared<ob::RealVectorStateSpace>(6);
  space->setBounds(-1.0, 1.0);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  ob::PlannerPtr p = detail::PlannerRegistry::instance().allocate(planner, si);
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

void MotionPlanner::setPlanSeed(std::uint32_t seed)
{
  std::lock_guard<std::mutex> lock(impl_->plan_mutex);
  const ompl::msg::LogLevel level = ompl::msg::getLogLevel();
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(seed == 0 ? 1 : seed);  // OMPL refuses 0 (and says so)
  ompl::msg::setLogLevel(level);
  plan_seed_set_ = true;
  plan_seed_ = seed;
  goal_count_ = 0;
}

PlanResult MotionPlanner::planToJoints(const Vector6d& start_rad, const Vector6d& goal_rad,
                                       const std::string& planner, const PlannerSettings& settings)
{
  if (!goal_rad.allFinite())
    throw std::invalid_argument("planToJoints: goal joint vector contains NaN or inf");
  if (!start_rad.allFinite())
    throw std::invalid_argument("planToJoints: start joint vector contains NaN or inf");
  checkSettings(settings);
  detail::PlannerRegistry::instance().require(planner);  // unknown names fail before any work
  PlanResult result;
  std::vector<Contact> goal_contacts;
  if (!admissibleState("goal", goal_rad, impl_->q_min, impl_->q_max, *scene_, PlanStatus::InvalidGoal, goal_contacts,
                       result))
    return result;
  auto goal = std::make_shared<ob::GoalState>(impl_->si);
  ob::ScopedState<> state(impl_->si);
  fromVector(goal_rad, state.get());
  goal->setState(state);
  goal->setThreshold(1e-9);
  return solve(start_rad, goal, planner, settings);
}

PlanResult MotionPlanner::solve(const Vector6d& start_rad, const std::shared_ptr<ob::Goal>& goal,
                                const std::string& name, const PlannerSettings& settings,
                                const std::function<Vector6d(const Vector6d&)>& tail,
                                const std::shared_ptr<ob::Goal>& simplify_goal)
{
  std::lock_guard<std::mutex> lock(impl_->plan_mutex);
  const ob::SpaceInformationPtr& si = impl_->si;
  PlanResult result;
  if (!admissibleState("start", start_rad, impl_->q_min, impl_->q_max, *scene_, PlanStatus::InvalidStart,
                       result.start_contacts, result))
    return result;

  // Reuse the planner (and its roadmap) only while nothing that changes validity has changed.
  const detail::PlannerRegistry& registry = detail::PlannerRegistry::instance();
  const bool roadmap = registry.isRoadmap(name);
  Impl::Cached& cached = impl_->cache[name];
  const std::uint64_t version = scene_->version();
  const bool reuse = settings.reuse_roadmap && roadmap && cached.planner &&
                     cached.scene_version == version && cached.params == settings.params;
  if (!reuse)
  {
    cached.planner = registry.allocate(name, si);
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
  // The iteration counter comes first in the OR, so it counts every evaluation, also without a work budget.
  const long iteration_budget = settings.max_planning_iterations > 0 ? settings.max_planning_iterations :
                                                                       std::numeric_limits<unsigned int>::max();
  for (int attempt = 0; attempt < settings.planning_attempts; ++attempt)
  {
    const double remaining = std::chrono::duration<double>(deadline - Clock::now()).count();
    if (remaining <= 0.0 || result.iterations >= iteration_budget)
      break;
    if (attempt > 0 && !roadmap)
    {
      planner->clear();
      pdef->clearSolutionPaths();
    }
    ob::IterationTerminationCondition iterations(static_cast<unsigned int>(iteration_budget - result.iterations));
    const auto until = ob::plannerOrTerminationCondition(iterations, ob::timedPlannerTerminationCondition(remaining));
    auto seeded_prm = plan_seed_set_ ? std::dynamic_pointer_cast<detail::SeededPRM>(planner) : nullptr;
    status = seeded_prm ? seeded_prm->solveInBatches(until) : planner->solve(until);
    result.iterations += std::min<long>(iterations.getTimesCalled(), iteration_budget - result.iterations);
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

  result.status = detail::fromOmpl(status);
  result.message = name + ": " + toString(result.status) + " after " + std::to_string(result.attempts) +
                   " attempt(s), " + std::to_string(result.iterations) + " iterations, " +
                   std::to_string(result.planning_time_s) + " s";
  if (result.status == PlanStatus::InvalidGoal)
    result.message += ": no collision-free goal state could be sampled";
  if (result.status != PlanStatus::Exact && result.status != PlanStatus::Approximate)
    return result;

  og::PathGeometric path(*pdef->getSolutionPath()->as<og::PathGeometric>());
  if (tail && result.status == PlanStatus::Exact)
  {
    // Append the certified approach motion of the goal state the path reached.
    ob::ScopedState<> last(si);
    fromVector(tail(toVector(path.getState(path.getStateCount() - 1))), last.get());
    path.append(last.get());
  }
  if (settings.simplify && result.status == PlanStatus::Exact)
  {
    const auto s0 = Clock::now();
    og::PathSimplifier simplifier(si, simplify_goal ? simplify_goal : goal);
    if (plan_seed_set_)
    {
      // A seeded plan's simplification ends where OMPL's bounded loops converge (10-30 ms measured against the
      // 0.1 s budget), not at a wall time that the load moves, so its path is the same on every run; ten times
      // the budget stays as a backstop.
      const double backstop_s = 10.0 * settings.simplify_time_s;
      simplifier.simplify(path, ob::PlannerTerminationCondition([s0, backstop_s] {
                            return std::chrono::duration<double>(Clock::now() - s0).count() > backstop_s;
                          }));
    }
    else
    {
      simplifier.simplify(path, settings.simplify_time_s);
    }
    result.simplify_time_s = std::chrono::duration<double>(Clock::now() - s0).count();
  }
  for (std::size_t i = 0; i < path.getStateCount(); ++i)
  {
    result.path.push_back(toVector(path.getState(i)));
    if (i > 0)
      result.path_length_rad += (result.path[i] - result.path[i - 1]).norm();
  }
  // Independent re-check of the returned path, certified segment by segment (as the validator certifies motions:
  // two exact certificates may disagree only on motions within the bisection floor of contact) whichever motion
  // check the planner used.
  for (std::size_t i = 1; i < result.path.size(); ++i)
    if (!scene_->pathIsFree({result.path[i - 1], result.path[i]}, certifyFloor()))
    {
      result.status = PlanStatus::InvalidPath;
      result.message = name + ": the returned path failed the certified collision re-check on segment " +
                       std::to_string(i);
      break;
    }
  return result;
}

}  // namespace ur5_planner
