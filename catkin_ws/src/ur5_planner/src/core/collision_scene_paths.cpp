// CollisionScene path certification: per-body motion bounds and the bisection that certifies straight motions.
#include "collision_scene_detail.hpp"

#include <BulletCollision/NarrowPhaseCollision/btGjkEpa2.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <mutex>
#include <stdexcept>

namespace ur5_planner
{
using detail::obbGap;

void CollisionScene::rebuildMotionBounds()
{
  // For a body on link L, let J_m .. J_0 be its upstream arm joints, deepest first (J the child link of the joint,
  // whose frame origin lies on the joint axis). Only fixed and passive joints (constant while planning) lie between
  // J_m and L, and between consecutive J's, so these relative transforms can be read at any configuration (q = 0).
  // The distance of a body point p from axis j bounds its speed per unit joint-j rate:
  //   axis J_m:   dist_axis(c) + |h|           (c: centre of the body's box in J_m's frame, h: its half extents)
  //   axis J_k:   dist_axis(o_{k+1}) + D_{k+1}  (o_{k+1}: origin of J_{k+1} in J_k's frame, constant)
  // with D_{k+1} >= |p - o_{k+1}| accumulated down the chain. Integrating |v| <= sum_j |qd_j| r_j over a path bounds
  // each point's displacement by sum_j r_j * sum|dq_j|.
  std::vector<Eigen::Isometry3d> links(model_.numLinks());
  model_.forward(Vector6d::Zero(), passive_, links.data());
  body_motion_bound_.assign(bodies_.size(), Vector6d::Zero());
  std::vector<unsigned>& upstream = body_upstream_;
  upstream.assign(bodies_.size(), 0u);  // bit j: arm joint j moves the body
  for (int l = 0; l < model_.numLinks(); ++l)
    if (model_.link(l).arm_index >= 0)
      arm_joint_link_[model_.link(l).arm_index] = l;
  const auto dist_axis = [](const Eigen::Vector3d& p, const Eigen::Vector3d& u) { return (p - p.dot(u) * u).norm(); };
  for (std::size_t i = 0; i < bodies_.size(); ++i)
  {
    const Body& body = bodies_[i];
    if (body.link < 0)
      continue;
    std::vector<int> arm_links;  // deepest first
    for (int l = body.link; l >= 0; l = model_.link(l).parent)
      if (model_.link(l).arm_index >= 0)
        arm_links.push_back(l);
    if (arm_links.empty())
      continue;
    Vector6d& bound = body_motion_bound_[i];
    const int deepest = arm_links.front();
    const Eigen::Isometry3d J_T_shape = links[deepest].inverse() * links[body.link] * body.link_T_shape;
    const Eigen::Vector3d c = J_T_shape * body.obb_center;
    const double h = body.obb_half.norm();
    bound[model_.link(deepest).arm_index] = dist_axis(c, model_.link(deepest).axis) + h;
    double reach = c.norm() + h;
    for (std::size_t k = 1; k < arm_links.size(); ++k)
    {
      const LinkSpec& joint = model_.link(arm_links[k]);
      const Eigen::Vector3d o = (links[arm_links[k]].inverse() * links[arm_links[k - 1]]).translation();
      bound[joint.arm_index] = dist_axis(o, joint.axis) + reach;
      reach += o.norm();
    }
    for (int l : arm_links)
      upstream[i] |= 1u << model_.link(l).arm_index;
  }
  // A pair's distance changes only through the joints that move one body and not the other (the joints upstream of
  // both move the two rigidly together).
  for (Pair& pair : pairs_)
  {
    const unsigned common = upstream[pair.a] & upstream[pair.b];
    for (int j = 0; j < 6; ++j)
      pair.motion_bound[j] = (common & (1u << j)) ? 0.0 : body_motion_bound_[pair.a][j] + body_motion_bound_[pair.b][j];
  }
}


std::vector<Vector6d> CollisionScene::bodyMotionBounds(std::vector<std::string>* owners) const
{
  std::shared_lock<std::shared_mutex> lock(mutex_);
  if (owners)
  {
    owners->clear();
    for (const Body& body : bodies_)
      owners->push_back(body.owner);
  }
  return body_motion_bound_;
}

namespace
{
// GJK (single precision, accuracy 1e-4 relative) may overestimate a distance slightly: shrink it before using it
// as a lower bound.
constexpr double kGjkRelativeSlack = 1e-3;
constexpr double kGjkAbsoluteSlack = 1e-5;  // [m]
// Below this many minimum steps, the distance query is always made (the centre-distance shortcut is skipped).
constexpr double kAlwaysQueryLengths = 4.0;
// A single motion is pre-checked at states this far apart (L2) before it is certified.
constexpr double kCoarseStepRad = 0.15;
}  // namespace

void CollisionScene::axisRadii(Eval* e) const
{
  e->radius.assign(bodies_.size(), Vector6d::Zero());
  for (std::size_t i = 0; i < bodies_.size(); ++i)
  {
    if (bodies_[i].link < 0 || body_upstream_[i] == 0u)
      continue;
    const double h = bodies_[i].obb_half.norm();
    for (int j = 0; j < 6; ++j)
      if (body_upstream_[i] & (1u << j))
      {
        const Eigen::Isometry3d& T = e->placed.links[arm_joint_link_[j]];
        const Eigen::Vector3d u = T.linear() * model_.link(arm_joint_link_[j]).axis;
        const Eigen::Vector3d p = e->placed.center[i] - T.translation();
        e->radius[i][j] = (p - p.dot(u) * u).norm() + h;
      }
  }
}

bool CollisionScene::certifyStretch(Eval& a, Eval& b, const Vector6d& travel_rad, std::vector<int>* open,
                                    double length_rad, double min_step_rad, MotionCheckStats* stats) const
{
  // Per-body bounds of this stretch. On it, a body point's distance from axis j is at most its distance at either
  // end plus how far the joints below j can move it (the joints above j move the axis and the point together),
  // and never more than the configuration-independent bound.
  thread_local std::vector<Vector6d> rate;
  rate.resize(bodies_.size());
  for (std::size_t i = 0; i < bodies_.size(); ++i)
  {
    const Vector6d& c = body_motion_bound_[i];
    double below = 0.0;  // sum over joints k > j of c_k * travel_k
    for (int j = 5; j >= 0; --j)
    {
      rate[i][j] = std::min(c[j], std::min(a.radius[i][j], b.radius[i][j]) + below);
      below += c[j] * travel_rad[j];
    }
  }
  // Lower bounds of increasing cost: AABB gap, OBB face-axis gap, GJK distance. Each is computed once per state
  // and pair, and only when the cheaper ones do not certify the stretch.
  const auto lower = [this, stats](Eval& e, int index, std::uint8_t tier) {
    const Pair& p = pairs_[index];
    const double pad = p.padded ? padding_m_ : 0.0;
    if (e.tier[index] < 1)
    {
      const Eigen::Vector3d gap =
          (e.placed.lo[p.a] - e.placed.hi[p.b]).cwiseMax(e.placed.lo[p.b] - e.placed.hi[p.a]).cwiseMax(0.0);
      e.lower[index] = gap.norm() - pad;
      e.tier[index] = 1;
    }
    if (tier >= 2 && e.tier[index] < 2)
    {
      const Body& ba = bodies_[p.a];
      const Body& bb = bodies_[p.b];
      const Eigen::Isometry3d& Ta = ba.link >= 0 ? e.placed.moving_pose[p.a] : ba.world_T_shape;
      const Eigen::Isometry3d& Tb = bb.link >= 0 ? e.placed.moving_pose[p.b] : bb.world_T_shape;
      const double gap =
          obbGap(Ta.linear(), e.placed.center[p.a], ba.obb_half, Tb.linear(), e.placed.center[p.b], bb.obb_half);
      e.lower[index] = std::max(e.lower[index], gap - pad);
      e.tier[index] = 2;
    }
    if (tier >= 3 && e.tier[index] < 3)
    {
      const double d = pairDistance(e.placed, p);
      const double safe = d > 0.0 ? d * (1.0 - kGjkRelativeSlack) - kGjkAbsoluteSlack : d;
      e.lower[index] = std::max(e.lower[index], safe - pad);
      e.tier[index] = 3;
      if (stats)
        ++stats->distance_queries;
    }
    return e.lower[index];
  };
  const bool short_stretch = length_rad <= kAlwaysQueryLengths * min_step_rad;
  std::size_t keep = 0;
  for (const int index : *open)
  {
    const Pair& p = pairs_[index];
    const unsigned common = body_upstream_[p.a] & body_upstream_[p.b];
    double need = 0.0;
    for (int j = 0; j < 6; ++j)
      if (!(common & (1u << j)))
        need += travel_rad[j] * (rate[p.a][j] + rate[p.b][j]);
    if (lower(a, index, 1) + lower(b, index, 1) > need || lower(a, index, 2) + lower(b, index, 2) > need)
      continue;
    // The bodies' centres lie inside them (primitives), so their distance bounds the clearance from above: when
    // even that is not enough, only bisection can help; skip the GJK queries.
    const double pad = p.padded ? padding_m_ : 0.0;
    const double upper = (a.placed.center[p.a] - a.placed.center[p.b]).norm() +
                         (b.placed.center[p.a] - b.placed.center[p.b]).norm() - 2.0 * pad;
    if ((upper > need || short_stretch) && lower(a, index, 3) + lower(b, index, 3) > need)
      continue;
    (*open)[keep++] = index;
  }
  open->resize(keep);
  return keep == 0;
}

bool CollisionScene::certifySegment(Eval& a, Eval& b, std::vector<int> open, double min_step_rad,
                                    MotionCheckStats* stats, double* last_valid_t) const
{
  const Vector6d delta = b.q - a.q;
  const double length = delta.norm();
  if (certifyStretch(a, b, delta.cwiseAbs(), &open, length, min_step_rad, stats))
    return true;
  if (length <= min_step_rad)
  {
    *last_valid_t = a.t;
    return false;
  }
  Eval mid;
  mid.q = a.q + 0.5 * delta;
  mid.t = 0.5 * (a.t + b.t);
  place(mid.q, &mid.placed);
  mid.valid = checkPlaced(mid.placed, true).empty();
  if (stats)
    ++stats->states;
  if (!mid.valid)
  {
    *last_valid_t = a.t;
    return false;
  }
  mid.lower.assign(pairs_.size(), 0.0);
  mid.tier.assign(pairs_.size(), 0);
  axisRadii(&mid);
  return certifySegment(a, mid, open, min_step_rad, stats, last_valid_t) &&
         certifySegment(mid, b, std::move(open), min_step_rad, stats, last_valid_t);
}

bool CollisionScene::pathIsFree(const std::vector<Vector6d>& waypoints_rad, double min_step_rad,
                                MotionCheckStats* stats, double* last_valid_fraction) const
{
  if (!std::isfinite(min_step_rad) || min_step_rad <= 0.0)
    throw std::invalid_argument("pathIsFree: min_step_rad must be finite and > 0, got " + std::to_string(min_step_rad));
  if (waypoints_rad.empty())
    throw std::invalid_argument("pathIsFree: no waypoints");
  for (std::size_t i = 0; i < waypoints_rad.size(); ++i)
    if (!waypoints_rad[i].allFinite())
      throw std::invalid_argument("pathIsFree: waypoint " + std::to_string(i) + " contains NaN or inf");
  if (last_valid_fraction)
    *last_valid_fraction = 0.0;
  // A single long motion is first cut into pieces of at most kCoarseStepRad whose states are all checked, in
  // bisection (van der Corput) order: a colliding motion is then usually rejected after a few states, and a free
  // one needs those states for its certificate anyway.
  std::vector<Vector6d> expanded;
  const std::vector<Vector6d>* points = &waypoints_rad;
  std::size_t pieces = 1;
  if (waypoints_rad.size() == 2)
  {
    const Vector6d delta = waypoints_rad[1] - waypoints_rad[0];
    pieces = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(delta.norm() / kCoarseStepRad)));
    if (pieces > 1)
    {
      expanded.resize(pieces + 1);
      for (std::size_t i = 0; i <= pieces; ++i)
        expanded[i] = waypoints_rad[0] + delta * (double(i) / double(pieces));
      points = &expanded;
    }
  }
  const std::vector<Vector6d>& w = *points;
  const std::size_t n = w.size();
  // Map a position on `w` (index + fraction) back to the caller's waypoint fraction.
  const auto fraction = [&](double position) {
    if (n <= 1)
      return 0.0;
    return pieces > 1 ? position / double(pieces) : position / double(n - 1);
  };
  std::shared_lock<std::shared_mutex> lock(mutex_);
  std::vector<Vector6d> travel(n, Vector6d::Zero());
  std::vector<double> length(n, 0.0);
  for (std::size_t i = 1; i < n; ++i)
  {
    travel[i] = travel[i - 1] + (w[i] - w[i - 1]).cwiseAbs();
    length[i] = length[i - 1] + (w[i] - w[i - 1]).norm();
  }
  std::vector<std::unique_ptr<Eval>> evals(n);
  const auto evaluate = [&](std::size_t index) -> Eval& {
    if (!evals[index])
    {
      evals[index] = std::make_unique<Eval>();
      Eval& e = *evals[index];
      e.q = w[index];
      place(e.q, &e.placed);
      e.valid = checkPlaced(e.placed, true).empty();
      e.lower.assign(pairs_.size(), 0.0);
      e.tier.assign(pairs_.size(), 0);
      axisRadii(&e);
      if (stats)
        ++stats->states;
    }
    return *evals[index];
  };
  if (!evaluate(0).valid)
    return false;
  if (n == 1)
    return true;
  if (!evaluate(n - 1).valid)
    return false;
  if (pieces > 1)
  {
    // Interior states in van der Corput order; on a collision the certified part is unknown: report 0.
    for (std::size_t step = std::size_t(1) << static_cast<int>(std::ceil(std::log2(double(pieces)))); step >= 1;
         step /= 2)
      for (std::size_t i = step; i < pieces; i += 2 * step)
        if ((i / step) % 2 == 1 && !evaluate(i).valid)
          return false;
  }
  std::vector<int> all(pairs_.size());
  for (std::size_t i = 0; i < all.size(); ++i)
    all[i] = static_cast<int>(i);
  // Left to right over waypoint ranges, so that a failure leaves everything before it certified.
  std::function<bool(std::size_t, std::size_t, std::vector<int>)> range = [&](std::size_t i, std::size_t k,
                                                                              std::vector<int> open) {
    Eval& ei = evaluate(i);
    Eval& ek = evaluate(k);
    if (certifyStretch(ei, ek, travel[k] - travel[i], &open, length[k] - length[i], min_step_rad, stats))
      return true;
    if (k == i + 1)
    {
      ei.t = 0.0;
      ek.t = 1.0;
      double t = 0.0;
      const bool ok = certifySegment(ei, ek, std::move(open), min_step_rad, stats, &t);
      if (!ok && last_valid_fraction)
        *last_valid_fraction = fraction(double(i) + t);
      return ok;
    }
    const std::size_t m = (i + k) / 2;
    if (!evaluate(m).valid)
    {
      if (last_valid_fraction)
        *last_valid_fraction = fraction(double(i));
      return false;
    }
    return range(i, m, open) && range(m, k, std::move(open));
  };
  return range(0, n - 1, std::move(all));
}

}  // namespace ur5_planner
