// Kinematic tree of the robot (from its URDF) and forward kinematics of every link.
#pragma once

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace ur5_planner
{
using Vector6d = Eigen::Matrix<double, 6, 1>;

enum class JointType
{
  Fixed,
  Revolute,
  Prismatic
};

/// One link and the joint that connects it to its parent (the URDF <joint> whose child it is).
struct LinkSpec
{
  std::string name;
  int parent = -1;                                               ///< index of the parent link; -1 for the root
  std::string joint_name;                                        ///< empty for the root
  JointType joint_type = JointType::Fixed;
  Eigen::Isometry3d parent_T_joint = Eigen::Isometry3d::Identity();  ///< the joint <origin>
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();               ///< unit joint axis in the joint frame
  int arm_index = -1;   ///< 0..5 for the planned arm joints; -1 for fixed or passive (e.g. finger) joints
};

/// The links in topological order (every parent before its children), root first.
class KinematicModel
{
public:
  /// Throws std::invalid_argument when the tree is malformed (bad parent order, duplicate names,
  /// arm indices not exactly 0..5 once each, zero axis).
  explicit KinematicModel(std::vector<LinkSpec> links);

  /// root_T_link for every link: arm joints from q_rad, passive joints from passive_values (one per link,
  /// indexed by link; ignored for fixed and arm joints). out must hold numLinks() transforms.
  void forward(const Vector6d& q_rad, const std::vector<double>& passive_values, Eigen::Isometry3d* root_T_links) const;

  int numLinks() const { return static_cast<int>(links_.size()); }
  const LinkSpec& link(int index) const { return links_.at(index); }
  /// Index of the link, or -1.
  int linkIndex(const std::string& name) const;
  /// Index of the link whose parent joint is called joint_name, or -1.
  int linkOfJoint(const std::string& joint_name) const;
  /// Rigid group of each link: links joined only by fixed joints share a group.
  const std::vector<int>& rigidGroups() const { return group_; }
  /// True when the two links' rigid groups are joined directly by one moving joint (or are the same group).
  bool adjacent(int link_a, int link_b) const;

private:
  std::vector<LinkSpec> links_;
  std::vector<int> group_;
};

}  // namespace ur5_planner
