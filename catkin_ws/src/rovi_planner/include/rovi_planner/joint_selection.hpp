// The nearest-solution rule for turning per-sample IK solution sets into one joint path (no ROS, no Python).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace rovi_planner
{
using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct NearestSelection
{
  RowMatrixXd q;                         // (N, dof): NaN rows where a sample has no solution
  std::vector<std::int64_t> unreachable;  // indices of the samples without a solution, ascending
};

// solutions: (N, max_solutions * dof) row-major, sample i's candidates one after the other, rows with a NaN or
// infinite value ignored (padding); counts: (N) number of candidates to consider per sample; q0: (dof) start.
// Each sample takes the candidate nearest (L2) to the previous sample's choice (q0 for the first; an unreachable
// sample keeps the previous choice as the reference). Throws std::invalid_argument on inconsistent sizes.
NearestSelection select_nearest(const Eigen::Ref<const RowMatrixXd>& solutions,
                                const Eigen::Ref<const Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1>>& counts,
                                const Eigen::Ref<const Eigen::VectorXd>& q0);

}  // namespace rovi_planner
