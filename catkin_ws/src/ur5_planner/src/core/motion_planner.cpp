#include "ur5_planner/motion_planner.hpp"

#include <ompl/base/DiscreteMotionValidator.h>
#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/goals/GoalStates.h>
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

/// Time-like distance used to rank goal states: max_j |dq_j| / speed_j, ties broken by L2.
double goalRank(const Vector6d& q, const Vector6d& start, const Vector6d& speed)
{
  const Vector6d d = q - start;
  return d.cwiseAbs().cwiseQuotient(speed).maxCoeff() + 1e-3 * d.norm();
}

using SolveIk = std::function<std::vector<Vector6d>(const Eigen::Isometry3d& base_T_tcp)>;
using Fk = std::function<Eigen::Isometry3d(const Vector6d&)>;

/// A TCP pose region sampled through the analytic IK.
class PoseGoalRegion : public ob::GoalSampleableRegion
{
public:
  /// seeds: IK solutions on a yaw grid; valid_seeds: the collision-free ones, best first (goalRank).
  PoseGoalRegion(const ob::SpaceInformationPtr& si, const PoseGoalSpec& spec, SolveIk ik, Fk fk,
                 std::vector<Vector6d> seeds, std::vector<Vector6d> valid_seeds, const Vector6d& start,
                 const Vector6d& speed, std::uint_fast32_t seed)
    : ob::GoalSampleableRegion(si), spec_(spec), ik_(std::move(ik)), fk_(std::move(fk)), seeds_(std::move(seeds)),
      valid_seeds_(std::move(valid_seeds)), start_(start), speed_(speed), rng_(seed)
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
    // First the best collision-free grid seeds in order (the goals quickest to reach); then half of the samples
    // are grid seeds biased towards the best, half fresh random poses of the region (position box, roll, pitch
    // and yaw uniform in their tolerances) with every IK branch tried.
    if (ordered_ < std::min<std::size_t>(kOrderedFirst, valid_seeds_.size()))
    {
      fromVector(valid_seeds_[ordered_++], state);
      return;
    }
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
      std::vector<Vector6d> valid;
      for (const Vector6d& q : ik_(randomPose()))
      {
        fromVector(q, state);
        if (si_->isValid(state))
          valid.push_back(q);
        else
        {
          have_invalid = true;
          invalid = q;
        }
      }
      if (valid.empty())
        continue;
      // The branch quickest to reach half of the time, a random one otherwise (keeps the region covered).
      std::size_t pick = static_cast<std::size_t>(rng_.uniformInt(0, static_cast<int>(valid.size()) - 1));
      if (rng_.uniform01() < 0.5)
        for (std::size_t i = 0; i < valid.size(); ++i)
          if (goalRank(valid[i], start_, speed_) < goalRank(valid[pick], start_, speed_))
            pick = i;
      fromVector(valid[pick], state);
      return;
    }
    fromVector(have_invalid ? invalid : seeds_[rng_.uniformInt(0, static_cast<int>(seeds_.size()) - 1)], state);
  }

  unsigned int maxSampleCount() const override
  {
    return seeds_.empty() ? 0u : std::numeric_limits<unsigned int>::max();
  }

private:
  static constexpr int kAttempts = 16;
  static constexpr std::size_t kOrderedFirst = 8;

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
  Vector6d start_;
  Vector6d speed_;
  mutable std::size_t ordered_ = 0;
  mutable ompl::RNG rng_;
  mutable std::mutex mutex_;
};

/// Approach states of ranked goal states, prepared lazily as the planner asks for goal samples: each is the TCP pose
/// of a goal state moved back along the approach axis, solved with the IK branch nearest that goal state, and kept
/// when it is valid and joined to its goal state by a certified straight motion (its "tail").
class ApproachGoal : public ob::GoalStates
{
public:
  /// make(g, &r): the approach state r of goal state g, false when g has none.
  ApproachGoal(const ob::SpaceInformationPtr& si, std::vector<Vector6d> goals,
               std::function<bool(const Vector6d&, Vector6d*)> make, std::size_t max_states)
    : ob::GoalStates(si), goals_(std::move(goals)), make_(std::move(make)), max_states_(max_states)
  {
    setThreshold(1e-9);
  }

  void sampleGoal(ob::State* state) const override
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (more())
    {
      const std::size_t before = tails_.size();
      // const_cast: GoalStates keeps its states in non-mutable members; adding one is this goal's lazy setup.
      auto* self = const_cast<ApproachGoal*>(this);
      while (next_ < goals_.size() && tails_.size() == before)
      {
        Vector6d r;
        const Vector6d& g = goals_[next_++];
        if (!make_(g, &r))
          continue;
        ob::ScopedState<> s(si_);
        fromVector(r, s.get());
        self->addState(s);
        self->tails_.push_back(g);
        fromVector(r, state);
        return;
      }
    }
    if (tails_.empty())
    {
      // None at all: an out-of-bounds state, which the planner discards.
      fromVector(Vector6d::Constant(std::numeric_limits<double>::quiet_NaN()), state);
      return;
    }
    ob::GoalStates::sampleGoal(state);
  }

  unsigned int maxSampleCount() const override
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return static_cast<unsigned int>(tails_.size() + (more() ? 1 : 0));
  }

  double distanceGoal(const ob::State* st) const override
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return ob::GoalStates::distanceGoal(st);
  }

  /// The goal state whose approach state is nearest q (the end of a solution path).
  Vector6d tailFor(const Vector6d& q) const
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::size_t best = 0;
    for (std::size_t i = 1; i < tails_.size(); ++i)
      if ((toVector(getState(i)) - q).squaredNorm() < (toVector(getState(best)) - q).squaredNorm())
        best = i;
    return tails_.at(best);
  }

  std::size_t found() const
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return tails_.size();
  }

private:
  bool more() const { return next_ < goals_.size() && tails_.size() < max_states_; }

  std::vector<Vector6d> goals_;
  std::function<bool(const Vector6d&, Vector6d*)> make_;
  std::size_t max_states_;
  mutable std::size_t next_ = 0;
  std::vector<Vector6d> tails_;
  mutable std::mutex mutex_;
};

/// Collision-free goal seeds kept per pose goal (the best ranked ones).
constexpr std::size_t kValidSeeds = 24;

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
  MotionCheck motion_check = MotionCheck::Clearance;
  ob::MotionValidatorPtr clearance_validator;
  ob::MotionValidatorPtr discrete_validator;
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

std::vector<Vector6d> MotionPlanner::goalStates(const PoseGoalSpec& goal, const Vector6d& start_rad,
                                                const Vector6d& speed_rad_s, int yaw_samples) const
{
  if (!start_rad.allFinite())
    throw std::invalid_argument("goalStates: start joint vector contains NaN or inf");
  if (!speed_rad_s.allFinite() || speed_rad_s.minCoeff() <= 0.0)
    throw std::invalid_argument("goalStates: joint speeds must be finite and > 0");
  std::vector<bool> valid;
  const std::vector<Vector6d> all = goalSolutions(goal, yaw_samples, &valid);
  std::vector<Vector6d> out;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (valid[i])
      out.push_back(all[i]);
  std::stable_sort(out.begin(), out.end(), [&](const Vector6d& a, const Vector6d& b) {
    return goalRank(a, start_rad, speed_rad_s) < goalRank(b, start_rad, speed_rad_s);
  });
  return out;
}

std::vector<Vector6d> MotionPlanner::sampleGoalStates(const PoseGoalSpec& goal, const Vector6d& start_rad,
                                                      const PlannerSettings& settings, int count,
                                                      unsigned seed) const
{
  if (count < 0)
    throw std::invalid_argument("sampleGoalStates: count must be >= 0");
  checkSettings(settings);
  auto region = makeGoalRegion(goal, start_rad, settings, seed);
  std::vector<Vector6d> out;
  if (!region)
    return out;
  ob::ScopedState<> state(impl_->si);
  for (int i = 0; i < count; ++i)
  {
    region->sampleGoal(state.get());
    out.push_back(toVector(state.get()));
  }
  return out;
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

std::shared_ptr<ob::GoalSampleableRegion> MotionPlanner::makeGoalRegion(const PoseGoalSpec& goal,
                                                                      const Vector6d& start_rad,
                                                                      const PlannerSettings& settings, unsigned seed,
                                                                      std::vector<Vector6d>* valid_seeds_out) const
{
  const Eigen::Matrix3d R = goal.base_T_tcp.linear();
  if (!(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || R.determinant() < 0.0)
    throw std::invalid_argument("pose goal: rotation is not orthonormal");
  std::vector<Vector6d> seeds = goalSolutions(goal, settings.goal_yaw_samples, nullptr);
  if (seeds.empty())
    return nullptr;
  const auto fk = [this](const Vector6d& q) { return baseTTcp(q); };
  const auto ik = [this, goal](const Eigen::Isometry3d& base_T_tcp) {
    PoseGoalSpec single = goal;
    single.base_T_tcp = base_T_tcp;
    single.orientation_tolerance_rad.z() = 0.0;
    return goalSolutions(single, 1, nullptr);
  };
  // Rank all seeds, then check validity in rank order until kValidSeeds are found (the rest stay unchecked: the
  // region's random samples cover them).
  const Vector6d& speed = settings.goal_joint_speed_rad_s;
  std::vector<std::pair<double, std::size_t>> order(seeds.size());
  for (std::size_t i = 0; i < seeds.size(); ++i)
    order[i] = {goalRank(seeds[i], start_rad, speed), i};
  std::stable_sort(order.begin(), order.end());
  std::vector<Vector6d> valid_seeds;
  for (const auto& item : order)
  {
    if (valid_seeds.size() >= kValidSeeds)
      break;
    if (scene_->isValid(seeds[item.second]))
      valid_seeds.push_back(seeds[item.second]);
  }
  if (valid_seeds_out)
    *valid_seeds_out = valid_seeds;
  return std::make_shared<PoseGoalRegion>(impl_->si, goal, ik, fk, std::move(seeds), std::move(valid_seeds),
                                          start_rad, speed, seed);
}

PlanResult MotionPlanner::planToPose(const Vector6d& start_rad, const PoseGoalSpec& goal,
                                     const std::string& planner, const PlannerSettings& settings)
{
  if (!start_rad.allFinite())
    throw std::invalid_argument("planToPose: start joint vector contains NaN or inf");
  checkSettings(settings);
  createPlanner(planner, impl_->si);
  const auto g0 = Clock::now();
  std::vector<Vector6d> goals;  // collision-free goal states, best first
  auto region = makeGoalRegion(goal, start_rad, settings, static_cast<unsigned>(ompl::RNG::getSeed() + (++goal_count_)),
                               &goals);
  PlanResult result;
  if (!region)
  {
    result.status = PlanStatus::InvalidGoal;
    result.message = "goal pose unreachable: no IK solution within the joint limits for any of " +
                     std::to_string(settings.goal_yaw_samples) + " yaw samples in the tolerance";
    result.goal_time_s = std::chrono::duration<double>(Clock::now() - g0).count();
    return result;
  }
  result.goal_time_s = std::chrono::duration<double>(Clock::now() - g0).count();
  const double goal_time_s = result.goal_time_s;
  if (settings.goal_approach_m > 0.0)
  {
    const Eigen::Isometry3d tcp_T_back(Eigen::Translation3d(0.0, -settings.goal_approach_m, 0.0));
    const auto make = [this, tcp_T_back](const Vector6d& g, Vector6d* r) {
      PoseGoalSpec back;
      back.base_T_tcp = baseTTcp(g) * tcp_T_back;
      back.position_tolerance_m.setZero();
      back.orientation_tolerance_rad.setZero();
      const std::vector<Vector6d> solutions = goalSolutions(back, 1, nullptr);
      if (solutions.empty())
        return false;
      *r = *std::min_element(solutions.begin(), solutions.end(), [&](const Vector6d& a, const Vector6d& b) {
        return (a - g).squaredNorm() < (b - g).squaredNorm();
      });
      return scene_->isValid(*r) && scene_->pathIsFree({*r, g}, certifyFloor());
    };
    auto approach = std::make_shared<ApproachGoal>(impl_->si, goals, make,
                                                   static_cast<std::size_t>(settings.goal_approach_states));
    const auto tail = [approach](const Vector6d& end) { return approach->tailFor(end); };
    result = solve(start_rad, approach, planner, settings, tail, region);
    if (approach->found() == 0)
    {
      // No goal state has a usable approach: plan into the region in the time left.
      PlannerSettings rest = settings;
      rest.max_planning_time_s -= result.planning_time_s;
      const double spent = result.planning_time_s;
      if (rest.max_planning_time_s > 0.0)
      {
        result = solve(start_rad, region, planner, rest);
        result.planning_time_s += spent;
      }
      result.message += " (no goal state had a collision-free approach: planned into the goal region)";
    }
  }
  else
    result = solve(start_rad, region, planner, settings);
  result.goal_time_s = goal_time_s;
  if (result.status == PlanStatus::InvalidGoal || result.status == PlanStatus::Timeout)
  {
    std::vector<bool> valid;
    const std::size_t n = goalSolutions(goal, settings.goal_yaw_samples, &valid).size();
    const long n_valid = std::count(valid.begin(), valid.end(), true);
    result.message += " (goal: " + std::to_string(n) + " IK solutions on the yaw grid, " +
                      std::to_string(n_valid) + " collision-free)";
  }
  return result;
}

PlanResult MotionPlanner::solve(const Vector6d& start_rad, const std::shared_ptr<ob::Goal>& goal,
                                const std::string& name, const PlannerSettings& settings,
                                const std::function<Vector6d(const Vector6d&)>& tail,
                                const std::shared_ptr<ob::Goal>& simplify_goal)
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
    simplifier.simplify(path, settings.simplify_time_s);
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
