// CollisionScene queries at one configuration: validity, contacts, link poses, clearance.
#include "collision_scene_detail.hpp"

#include <BulletCollision/NarrowPhaseCollision/btGjkEpa2.h>

#include <algorithm>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace ur5_planner
{
using detail::checkQ;
using detail::obbOverlap;
using detail::toBullet;

bool CollisionScene::isValid(const Vector6d& q_rad) const
{
  if (!q_rad.allFinite())
    return false;
  std::shared_lock<std::shared_mutex> lock(mutex_);
  return check(q_rad, true).empty();
}

std::vector<std::uint8_t> CollisionScene::isValidBatch(
    const Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>& q_rad, int num_threads) const
{
  if (num_threads < 1)
    throw std::invalid_argument("isValidBatch: num_threads must be >= 1");
  const Eigen::Index n = q_rad.rows();
  std::vector<std::uint8_t> out(static_cast<std::size_t>(n), 0);
  std::shared_lock<std::shared_mutex> lock(mutex_);
  const auto work = [&](Eigen::Index begin, Eigen::Index end) {
    for (Eigen::Index i = begin; i < end; ++i)
    {
      const Vector6d q = q_rad.row(i).transpose();
      out[i] = q.allFinite() && check(q, true).empty();
    }
  };
  const int threads = static_cast<int>(std::min<Eigen::Index>(num_threads, std::max<Eigen::Index>(n, 1)));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t)
    pool.emplace_back(work, n * t / threads, n * (t + 1) / threads);
  work(0, n / threads);
  for (std::thread& thread : pool)
    thread.join();
  return out;
}

std::vector<Contact> CollisionScene::contacts(const Vector6d& q_rad, bool first_only) const
{
  checkQ(q_rad, "contacts");
  std::shared_lock<std::shared_mutex> lock(mutex_);
  return check(q_rad, first_only);
}

std::vector<Eigen::Isometry3d> CollisionScene::linkPoses(const Vector6d& q_rad) const
{
  checkQ(q_rad, "linkPoses");
  std::shared_lock<std::shared_mutex> lock(mutex_);
  std::vector<Eigen::Isometry3d> links(model_.numLinks());
  model_.forward(q_rad, passive_, links.data());
  for (Eigen::Isometry3d& T : links)
    T = world_T_base_ * T;
  return links;
}

void CollisionScene::place(const Vector6d& q_rad, Placement* out) const
{
  const std::size_t n = bodies_.size();
  out->links.resize(model_.numLinks());
  out->moving_pose.resize(n);
  out->center.resize(n);
  out->lo.resize(n);
  out->hi.resize(n);
  model_.forward(q_rad, passive_, out->links.data());
  for (Eigen::Isometry3d& T : out->links)
    T = world_T_base_ * T;
  for (std::size_t i = 0; i < n; ++i)
  {
    const Body& body = bodies_[i];
    if (body.link >= 0)
      out->moving_pose[i] = out->links[body.link] * body.link_T_shape;
    const Eigen::Isometry3d& T = body.link >= 0 ? out->moving_pose[i] : body.world_T_shape;
    out->center[i] = T * body.obb_center;
    const Eigen::Vector3d half = T.linear().cwiseAbs() * body.obb_half;
    out->lo[i] = out->center[i] - half;
    out->hi[i] = out->center[i] + half;
  }
}

std::vector<Contact> CollisionScene::check(const Vector6d& q_rad, bool first_only) const
{
  // Per-thread scratch buffers: queries allocate nothing after the first call on a thread.
  thread_local Placement placed;
  place(q_rad, &placed);
  return checkPlaced(placed, first_only);
}

double CollisionScene::pairDistance(const Placement& placed, const Pair& pair) const
{
  const Body& a = bodies_[pair.a];
  const Body& b = bodies_[pair.b];
  const btTransform ta = toBullet(a.link >= 0 ? placed.moving_pose[pair.a] : a.world_T_shape);
  const btTransform tb = toBullet(b.link >= 0 ? placed.moving_pose[pair.b] : b.world_T_shape);
  btGjkEpaSolver2::sResults result;
  const btVector3 guess = tb.getOrigin() - ta.getOrigin();
  const bool separated = btGjkEpaSolver2::Distance(a.shape.get(), ta, b.shape.get(), tb, guess, result);
  // Distance() measures the core shapes; spheres and capsules keep their radius in the margin.
  return separated ? double(result.distance) - a.margin - b.margin : -0.0;
}

std::vector<Contact> CollisionScene::checkPlaced(const Placement& placed, bool first_only) const
{
  const auto& lo = placed.lo;
  const auto& hi = placed.hi;
  std::vector<Contact> out;
  for (const Pair& p : pairs_)
  {
    const double pad = p.padded ? padding_m_ : 0.0;
    // 1. axis-aligned boxes, 2. oriented boxes (exact for box pairs without padding), 3. GJK.
    if (((lo[p.a] - hi[p.b]).array() > pad).any() || ((lo[p.b] - hi[p.a]).array() > pad).any())
      continue;
    const Body& a = bodies_[p.a];
    const Body& b = bodies_[p.b];
    const Eigen::Isometry3d& Ta = a.link >= 0 ? placed.moving_pose[p.a] : a.world_T_shape;
    const Eigen::Isometry3d& Tb = b.link >= 0 ? placed.moving_pose[p.b] : b.world_T_shape;
    const Eigen::Vector3d inflate = Eigen::Vector3d::Constant(pad / 2);
    if (!obbOverlap(Ta.linear(), placed.center[p.a], a.obb_half + inflate, Tb.linear(), placed.center[p.b],
                    b.obb_half + inflate))
      continue;
    if (pad == 0.0 && a.is_box && b.is_box)
    {
      out.push_back({a.owner, b.owner, -0.0});
      if (first_only)
        return out;
      continue;
    }
    const double distance = pairDistance(placed, p);
    if (distance <= 0.0 || distance < pad)
    {
      out.push_back({a.owner, b.owner, distance});
      if (first_only)
        return out;
    }
  }
  if (!first_only)
  {
    // One entry per owner pair: keep the smallest distance.
    std::map<std::pair<std::string, std::string>, double> unique;
    for (const Contact& c : out)
    {
      const auto k = std::make_pair(c.first, c.second);
      const auto it = unique.find(k);
      if (it == unique.end() || c.distance_m < it->second)
        unique[k] = c.distance_m;
    }
    out.clear();
    for (const auto& item : unique)
      out.push_back({item.first.first, item.first.second, item.second});
  }
  return out;
}

double CollisionScene::clearance(const Vector6d& q_rad) const
{
  checkQ(q_rad, "clearance");
  std::shared_lock<std::shared_mutex> lock(mutex_);
  Placement placed;
  place(q_rad, &placed);
  if (!checkPlaced(placed, true).empty())
  {
    // In collision: report the deepest violation GJK can see (0 or below).
    double worst = 0.0;
    for (const Pair& p : pairs_)
      worst = std::min(worst, pairDistance(placed, p) - (p.padded ? padding_m_ : 0.0));
    return worst;
  }
  double smallest = std::numeric_limits<double>::infinity();
  for (const Pair& p : pairs_)
    smallest = std::min(smallest, pairDistance(placed, p) - (p.padded ? padding_m_ : 0.0));
  return smallest;
}

}  // namespace ur5_planner
