// PlanStatus: its names, and OMPL's planner statuses as PlanStatus.
#include "motion_planner_detail.hpp"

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

namespace detail
{
PlanStatus fromOmpl(const ompl::base::PlannerStatus& status)
{
  namespace ob = ompl::base;
  switch (static_cast<ob::PlannerStatus::StatusType>(status))
  {
    case ob::PlannerStatus::EXACT_SOLUTION: return PlanStatus::Exact;
    case ob::PlannerStatus::APPROXIMATE_SOLUTION: return PlanStatus::Approximate;
    case ob::PlannerStatus::TIMEOUT: return PlanStatus::Timeout;
    case ob::PlannerStatus::INVALID_START: return PlanStatus::InvalidStart;
    case ob::PlannerStatus::INVALID_GOAL: return PlanStatus::InvalidGoal;
    case ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE: return PlanStatus::UnrecognizedGoal;
    case ob::PlannerStatus::CRASH: return PlanStatus::Crash;
    default: return PlanStatus::Abort;
  }
}
}  // namespace detail
}  // namespace ur5_planner
