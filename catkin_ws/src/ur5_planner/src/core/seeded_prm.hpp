// PRM whose roadmap grows the same way on every run: OMPL's PRM::solve grows it in one thread while another checks
// for a solution every millisecond, and alternates growing and expanding by wall time, so where it stops (and which
// path it returns) depends on the machine's load. solveInBatches grows and expands by milestone counts and checks
// between batches, in one thread: a seeded plan (MotionPlanner::setPlanSeed) then depends on its seed and requests
// only, unless the time limit ends it. solve() is OMPL's. Private to the core (OMPL types).
#pragma once

#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/geometric/planners/prm/PRM.h>

#include <vector>

namespace ur5_planner
{
namespace detail
{
class SeededPRM : public ompl::geometric::PRM
{
public:
  using ompl::geometric::PRM::PRM;

  /// Grow by `batch` milestones, expand by `batch / 2`, alternately, checking for a solution after each, until one
  /// satisfies the objective or `ptc` ends it; the statuses of PRM::solve.
  ompl::base::PlannerStatus solveInBatches(const ompl::base::PlannerTerminationCondition& ptc, unsigned batch = 32)
  {
    namespace ob = ompl::base;
    checkValidity();
    auto* goal = dynamic_cast<ob::GoalSampleableRegion*>(pdef_->getGoal().get());
    if (goal == nullptr)
      return ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE;
    while (const ob::State* st = pis_.nextStart())
      startM_.push_back(addMilestone(si_->cloneState(st)));
    if (startM_.empty())
      return ob::PlannerStatus::INVALID_START;
    if (!goal->couldSample())
      return ob::PlannerStatus::INVALID_GOAL;
    if (goal->maxSampleCount() > goalM_.size() || goalM_.empty())
    {
      const ob::State* st = goalM_.empty() ? pis_.nextGoal(ptc) : pis_.nextGoal();
      if (st != nullptr)
        goalM_.push_back(addMilestone(si_->cloneState(st)));
      if (goalM_.empty())
        return ob::PlannerStatus::INVALID_GOAL;
    }
    if (!sampler_)
      sampler_ = si_->allocValidStateSampler();
    if (!simpleSampler_)
      simpleSampler_ = si_->allocStateSampler();
    std::vector<ob::State*> work(5);  // OMPL's MAX_RANDOM_BOUNCE_STEPS
    si_->allocStates(work);
    addedNewSolution_ = false;
    bestCost_ = opt_->infiniteCost();
    ob::PathPtr solution;
    bool grow = true;
    while (!ptc() && !addedNewSolution_)
    {
      const unsigned long target = milestoneCount() + (grow ? batch : batch / 2);
      const ob::PlannerTerminationCondition batch_done([&] { return ptc() || milestoneCount() >= target; });
      if (grow)
        growRoadmap(batch_done, work[0]);
      else
        expandRoadmap(batch_done, work);
      grow = !grow;
      if (goal->maxSampleCount() > goalM_.size())  // a new goal state per batch, as checkForSolution takes them
        if (const ob::State* st = pis_.nextGoal())
          goalM_.push_back(addMilestone(si_->cloneState(st)));
      addedNewSolution_ = maybeConstructSolution(startM_, goalM_, solution);
    }
    si_->freeStates(work);
    if (solution)
    {
      ob::PlannerSolution found(solution);
      found.setPlannerName(getName());
      found.setOptimized(opt_, bestCost_, addedNewSolution_);
      pdef_->addSolutionPath(found);
      return ob::PlannerStatus::EXACT_SOLUTION;
    }
    const ob::Cost gap = constructApproximateSolution(startM_, goalM_, solution);
    if (!opt_->isFinite(gap))
      return ob::PlannerStatus::TIMEOUT;
    pdef_->addSolutionPath(solution, true, gap.value(), getName());
    return ob::PlannerStatus::APPROXIMATE_SOLUTION;
  }
};

}  // namespace detail
}  // namespace ur5_planner
