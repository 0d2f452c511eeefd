// Private to the motion planner's translation units: state conversions, the implementation record and the
// checks shared by joint and pose goals.
#pragma once

#include "ur5_planner/motion_planner.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/Planner.h>
#include <ompl/base/PlannerStatus.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace ur5_planner
{
namespace detail
{
namespace ob = ompl::base;
using Clock = std::chrono::steady_clock;

inline Vector6d toVector(const ob::State* state)
{
  const double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
  Vector6d q;
  for (int i = 0; i < 6; ++i)
    q[i] = v[i];
  return q;
}

inline void fromVector(const Vector6d& q, ob::State* state)
{
  double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
  for (int i = 0; i < 6; ++i)
    v[i] = q[i];
}

/// Throws std::invalid_argument naming the first bad setting.
void checkSettings(const PlannerSettings& s);
/// OMPL's status of a solve as ours (plan_status.cpp).
PlanStatus fromOmpl(const ompl::base::PlannerStatus& status);
/// "a <-> b (distance d m), ..." for status messages.
std::string describeContacts(const std::vector<Contact>& contacts);
}  // namespace detail

struct MotionPlanner::Impl
{
  struct Cached
  {
    ompl::base::PlannerPtr planner;
    std::uint64_t scene_version = 0;
    std::map<std::string, std::string> params;
  };
  ompl::base::SpaceInformationPtr si;
  Vector6d q_min, q_max;
  int ee_link = -1;
  int tcp_link = -1;
  std::map<std::string, Cached> cache;
  std::mutex plan_mutex;
  MotionCheck motion_check = MotionCheck::Clearance;
  ompl::base::MotionValidatorPtr clearance_validator;
  ompl::base::MotionValidatorPtr discrete_validator;
};

}  // namespace ur5_planner
