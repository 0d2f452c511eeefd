// MotionPlanner pose goals: IK seeds on a yaw grid, the goal region the planners sample, approach states.
#include "motion_planner_detail.hpp"
#include "planner_registry.hpp"

#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <mutex>
#include <stdexcept>

namespace ur5_planner
{
using detail::Clock;
using detail::fromVector;
using detail::toVector;
namespace ob = ompl::base;

namespace
{
/// R = Rx(a) * Ry(b) * Rz(c) -> (a, b, c), the branch with |b| <= pi/2.
Eigen::Vector3d eulerXYZ(const Eigen::Matrix3d& R)
{
  return {std::atan2(-R(1, 2), R(2, 2)), std::asin(std::clamp(R(0, 2), -1.0, 1.0)), std::atan2(-R(0, 1), R(0, 0))};
}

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

}  // namespace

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
  detail::checkSettings(settings);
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
  detail::checkSettings(settings);
  detail::PlannerRegistry::instance().require(planner);
  const auto g0 = Clock::now();
  std::vector<Vector6d> goals;  // collision-free goal states, best first
  auto region = makeGoalRegion(goal, start_rad, settings, static_cast<unsigned>((plan_seed_set_ ? plan_seed_ : ompl::RNG::getSeed()) + (++goal_count_)),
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
      const double spent_s = result.planning_time_s;
      const long spent_iterations = result.iterations;
      const bool work_left = settings.max_planning_iterations == 0 || spent_iterations < settings.max_planning_iterations;
      if (settings.max_planning_iterations > 0)
        rest.max_planning_iterations -= spent_iterations;
      if (rest.max_planning_time_s > 0.0 && work_left)
      {
        result = solve(start_rad, region, planner, rest);
        result.planning_time_s += spent_s;
        result.iterations += spent_iterations;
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

}  // namespace ur5_planner
