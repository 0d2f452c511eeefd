#include "ur5_planner/kinematic_model.hpp"

#include <stdexcept>
#include <unordered_map>

namespace ur5_planner
{
KinematicModel::KinematicModel(std::vector<LinkSpec> links) : links_(std::move(links))
{
  if (links_.empty())
    throw std::invalid_argument("KinematicModel: no links");
  std::unordered_map<std::string, int> names;
  std::vector<int> arm_seen(6, 0);
  for (int i = 0; i < numLinks(); ++i)
  {
    LinkSpec& link = links_[i];
    if (!names.emplace(link.name, i).second)
      throw std::invalid_argument("KinematicModel: duplicate link name '" + link.name + "'");
    if (i == 0 && link.parent != -1)
      throw std::invalid_argument("KinematicModel: the first link '" + link.name + "' must be the root (parent -1)");
    if (i > 0 && (link.parent < 0 || link.parent >= i))
      throw std::invalid_argument("KinematicModel: link '" + link.name + "' has parent index " +
                                  std::to_string(link.parent) + "; parents must come before their children");
    if (link.joint_type != JointType::Fixed)
    {
      const double norm = link.axis.norm();
      if (!(norm > 1e-9))
        throw std::invalid_argument("KinematicModel: joint '" + link.joint_name + "' has a zero axis");
      link.axis /= norm;
    }
    if (link.arm_index >= 0)
    {
      if (link.arm_index > 5 || link.joint_type == JointType::Fixed)
        throw std::invalid_argument("KinematicModel: joint '" + link.joint_name + "' has invalid arm index " +
                                    std::to_string(link.arm_index));
      ++arm_seen[link.arm_index];
    }
  }
  for (int j = 0; j < 6; ++j)
    if (arm_seen[j] != 1)
      throw std::invalid_argument("KinematicModel: arm joint index " + std::to_string(j) + " is used " +
                                  std::to_string(arm_seen[j]) + " times (expected once)");
  group_.resize(links_.size());
  for (int i = 0; i < numLinks(); ++i)
    group_[i] = (i > 0 && links_[i].joint_type == JointType::Fixed) ? group_[links_[i].parent] : i;
}

void KinematicModel::forward(const Vector6d& q_rad, const std::vector<double>& passive_values,
                             Eigen::Isometry3d* root_T_links) const
{
  root_T_links[0] = links_[0].parent_T_joint;
  for (int i = 1; i < numLinks(); ++i)
  {
    const LinkSpec& link = links_[i];
    Eigen::Isometry3d T = root_T_links[link.parent] * link.parent_T_joint;
    if (link.joint_type != JointType::Fixed)
    {
      const double value = link.arm_index >= 0 ? q_rad[link.arm_index] : passive_values[i];
      if (link.joint_type == JointType::Revolute)
        T.linear() = T.linear() * Eigen::AngleAxisd(value, link.axis).toRotationMatrix();
      else
        T.translation() += T.linear() * (link.axis * value);
    }
    root_T_links[i] = T;
  }
}

int KinematicModel::linkIndex(const std::string& name) const
{
  for (int i = 0; i < numLinks(); ++i)
    if (links_[i].name == name)
      return i;
  return -1;
}

int KinematicModel::linkOfJoint(const std::string& joint_name) const
{
  for (int i = 1; i < numLinks(); ++i)
    if (links_[i].joint_name == joint_name)
      return i;
  return -1;
}

bool KinematicModel::adjacent(int link_a, int link_b) const
{
  const int ga = group_.at(link_a);
  const int gb = group_.at(link_b);
  if (ga == gb)
    return true;
  // The root link of a group is the child of the moving joint that starts it.
  const auto parent_group = [this](int group_root) {
    return links_[group_root].parent >= 0 ? group_[links_[group_root].parent] : -1;
  };
  return parent_group(ga) == gb || parent_group(gb) == ga;
}

}  // namespace ur5_planner
