// The one registry of OMPL planners (as MoveIt's planning-context manager): name -> allocator. Every planner name
// is checked here and every planner is made here. Private to the core (OMPL types).
#pragma once

#include <ompl/base/Planner.h>
#include <ompl/base/SpaceInformation.h>

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace ur5_planner
{
namespace detail
{
using PlannerAllocator = std::function<ompl::base::PlannerPtr(const ompl::base::SpaceInformationPtr&)>;

class PlannerRegistry
{
public:
  /// The registry of every planner MotionPlanner accepts (built once, immutable).
  static const PlannerRegistry& instance();

  /// Names in registration order.
  const std::vector<std::string>& names() const { return names_; }
  bool contains(const std::string& name) const { return entries_.count(name) > 0; }
  /// Throws std::invalid_argument naming the valid planners when `name` is not registered.
  void require(const std::string& name) const;
  /// PRM-family planners keep a roadmap that a later query may reuse.
  bool isRoadmap(const std::string& name) const;
  ompl::base::PlannerPtr allocate(const std::string& name, const ompl::base::SpaceInformationPtr& si) const;

private:
  struct Entry
  {
    PlannerAllocator allocate;
    bool roadmap = false;
  };
  PlannerRegistry();
  void add(const std::string& name, PlannerAllocator allocate, bool roadmap);

  std::map<std::string, Entry> entries_;
  std::vector<std::string> names_;
};

/// Comma-separated names (for error messages).
std::string joinNames(const std::vector<std::string>& names);

}  // namespace detail
}  // namespace ur5_planner
