#include "planner_registry.hpp"
#include "seeded_prm.hpp"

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

#include <sstream>
#include <stdexcept>

namespace og = ompl::geometric;

namespace ur5_planner
{
namespace detail
{
namespace
{
template <class Planner>
PlannerAllocator allocator()
{
  return [](const ompl::base::SpaceInformationPtr& si) { return std::make_shared<Planner>(si); };
}
}  // namespace

PlannerRegistry::PlannerRegistry()
{
  add("PRM", allocator<SeededPRM>(), true);  // og::PRM, plus a load-independent solve for seeded plans
  add("LazyPRM", allocator<og::LazyPRM>(), true);
  add("PRMstar", allocator<og::PRMstar>(), true);
  add("LazyPRMstar", allocator<og::LazyPRMstar>(), true);
  add("SBL", allocator<og::SBL>(), false);
  add("RRT", allocator<og::RRT>(), false);
  add("RRTConnect", allocator<og::RRTConnect>(), false);
  add("RRTstar", allocator<og::RRTstar>(), false);
  add("BiTRRT", allocator<og::BiTRRT>(), false);
  add("EST", allocator<og::EST>(), false);
  add("BiEST", allocator<og::BiEST>(), false);
  add("KPIECE1", allocator<og::KPIECE1>(), false);
  add("BKPIECE1", allocator<og::BKPIECE1>(), false);
  add("LBKPIECE1", allocator<og::LBKPIECE1>(), false);
  add("BITstar", allocator<og::BITstar>(), false);
}

const PlannerRegistry& PlannerRegistry::instance()
{
  static const PlannerRegistry registry;
  return registry;
}

void PlannerRegistry::add(const std::string& name, PlannerAllocator allocate, bool roadmap)
{
  entries_[name] = Entry{std::move(allocate), roadmap};
  names_.push_back(name);
}

void PlannerRegistry::require(const std::string& name) const
{
  if (!contains(name))
    throw std::invalid_argument("unknown planner '" + name + "'; valid planners: " + joinNames(names_));
}

bool PlannerRegistry::isRoadmap(const std::string& name) const
{
  require(name);
  return entries_.at(name).roadmap;
}

ompl::base::PlannerPtr PlannerRegistry::allocate(const std::string& name,
                                                 const ompl::base::SpaceInformationPtr& si) const
{
  require(name);
  return entries_.at(name).allocate(si);
}

std::string joinNames(const std::vector<std::string>& names)
{
  std::ostringstream out;
  for (std::size_t i = 0; i < names.size(); ++i)
    out << (i ? ", " : "") << names[i];
  return out.str();
}

}  // namespace detail
}  // namespace ur5_planner
