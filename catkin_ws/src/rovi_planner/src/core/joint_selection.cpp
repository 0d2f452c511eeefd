#include "rovi_planner/joint_selection.hpp"

#include <limits>
#include <stdexcept>
#include <string>

namespace rovi_planner
{
NearestSelection select_nearest(const Eigen::Ref<const RowMatrixXd>& solutions,
                                const Eigen::Ref<const Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1>>& counts,
                                const Eigen::Ref<const Eigen::VectorXd>& q0)
{
  const Eigen::Index n = solutions.rows();
  const Eigen::Index dof = q0.size();
  if (dof == 0 || solutions.cols() % dof != 0)
    throw std::invalid_argument("select_nearest: solutions has " + std::to_string(solutions.cols()) +
                                " columns, not a multiple of the " + std::to_string(dof) + " joints of q0");
  if (counts.size() != n)
    throw std::invalid_argument("select_nearest: " + std::to_string(counts.size()) + " counts for " +
                                std::to_string(n) + " samples");
  const Eigen::Index max_solutions = solutions.cols() / dof;
  NearestSelection out;
  out.q.setConstant(n, dof, std::numeric_limits<double>::quiet_NaN());
  Eigen::VectorXd q_prev = q0;
  for (Eigen::Index i = 0; i < n; ++i)
  {
    const Eigen::Index count = counts(i);
    if (count < 0 || count > max_solutions)
      throw std::invalid_argument("select_nearest: count " + std::to_string(count) + " of sample " +
                                  std::to_string(i) + " is outside [0, " + std::to_string(max_solutions) + "]");
    Eigen::Index best = -1;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (Eigen::Index k = 0; k < count; ++k)
    {
      const auto candidate = solutions.row(i).segment(k * dof, dof).transpose();
      if (!candidate.allFinite())
        continue;
      const double d2 = (candidate - q_prev).squaredNorm();
      if (d2 < best_d2)
      {
        best_d2 = d2;
        best = k;
      }
    }
    if (best < 0)
    {
      out.unreachable.push_back(i);
      continue;
    }
    q_prev = solutions.row(i).segment(best * dof, dof).transpose();
    out.q.row(i) = q_prev.transpose();
  }
  return out;
}

}  // namespace rovi_planner
