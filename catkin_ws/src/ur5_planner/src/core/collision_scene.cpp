// CollisionScene: construction, shapes, checked pairs, workcell objects, attachments and allowed collisions. Queries
// at one configuration are in collision_scene_queries.cpp, path certification in collision_scene_paths.cpp.
#include "collision_scene_detail.hpp"

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCapsuleShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>

#include <algorithm>
#include <functional>
#include <limits>
#include <cmath>
#include <mutex>
#include <random>
#include <stdexcept>

namespace ur5_planner
{
using detail::checkQ;
using detail::checkRigid;

namespace
{
void setBounds(const ShapeSpec& spec, Eigen::Vector3d* center, Eigen::Vector3d* half)
{
  const Eigen::Vector3d& s = spec.size;
  *center = Eigen::Vector3d::Zero();
  switch (spec.type)
  {
    case ShapeType::Box: *half = s / 2; break;
    case ShapeType::Cylinder: *half = Eigen::Vector3d(s.x(), s.x(), s.y() / 2); break;
    case ShapeType::Sphere: *half = Eigen::Vector3d::Constant(s.x()); break;
    case ShapeType::Capsule: *half = Eigen::Vector3d(s.x(), s.x(), s.y() / 2 + s.x()); break;
    case ShapeType::ConvexHull:
    {
      Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
      Eigen::Vector3d hi = -lo;
      for (const Eigen::Vector3d& v : spec.vertices)
      {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
      *center = (lo + hi) / 2;
      *half = (hi - lo) / 2;
      break;
    }
  }
}

/// The names (keys) of a name-keyed map, in map order.
template <typename NameMap>
std::vector<std::string> keysOf(const NameMap& map)
{
  std::vector<std::string> names;
  for (const auto& item : map)
    names.push_back(item.first);
  return names;
}
}  // namespace

CollisionScene::CollisionScene(KinematicModel model, const std::vector<std::vector<ShapeSpec>>& link_shapes)
  : model_(std::move(model)), passive_(model_.numLinks(), 0.0)
{
  if (static_cast<int>(link_shapes.size()) != model_.numLinks())
    throw std::invalid_argument("CollisionScene: got shapes for " + std::to_string(link_shapes.size()) +
                                " links, the model has " + std::to_string(model_.numLinks()));
  for (int i = 0; i < model_.numLinks(); ++i)
    for (const ShapeSpec& spec : link_shapes[i])
    {
      Body body;
      body.owner = model_.link(i).name;
      body.kind = OwnerKind::Link;
      body.link = i;
      body.owner_T_shape = spec.origin;
      body.link_T_shape = spec.origin;
      body.shape = makeShape(spec);
      body.margin = body.shape->getMargin();
      body.is_box = spec.type == ShapeType::Box;
      setBounds(spec, &body.obb_center, &body.obb_half);
      bodies_.push_back(std::move(body));
    }
  rebuildPairs();
}

CollisionScene::~CollisionScene() = default;

std::shared_ptr<btConvexShape> CollisionScene::makeShape(const ShapeSpec& spec) const
{
  checkRigid(spec.origin, "shape origin");
  const Eigen::Vector3d& s = spec.size;
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  std::shared_ptr<btConvexShape> shape;
  switch (spec.type)
  {
    case ShapeType::Box:
      if (!positive(s.x()) || !positive(s.y()) || !positive(s.z()))
        throw std::invalid_argument("box shape: sizes must be positive");
      shape = std::make_shared<btBoxShape>(btVector3(s.x() / 2, s.y() / 2, s.z() / 2));
      shape->setMargin(0.0);  // exact box: GJK runs on the core shape
      break;
    case ShapeType::Cylinder:
      if (!positive(s.x()) || !positive(s.y()))
        throw std::invalid_argument("cylinder shape: radius and length must be positive");
      shape = std::make_shared<btCylinderShapeZ>(btVector3(s.x(), s.x(), s.y() / 2));
      shape->setMargin(0.0);
      break;
    case ShapeType::Sphere:
      if (!positive(s.x()))
        throw std::invalid_argument("sphere shape: radius must be positive");
      shape = std::make_shared<btSphereShape>(s.x());  // core = point, margin = radius
      break;
    case ShapeType::Capsule:
      if (!positive(s.x()) || !(std::isfinite(s.y()) && s.y() >= 0.0))
        throw std::invalid_argument("capsule shape: radius must be positive and length non-negative");
      shape = std::make_shared<btCapsuleShapeZ>(s.x(), s.y());
      break;
    case ShapeType::ConvexHull:
    {
      if (spec.vertices.size() < 4)
        throw std::invalid_argument("convex hull shape: needs at least 4 vertices");
      auto hull = std::make_shared<btConvexHullShape>();
      for (const Eigen::Vector3d& v : spec.vertices)
      {
        if (!v.allFinite())
          throw std::invalid_argument("convex hull shape: non-finite vertex");
        hull->addPoint(btVector3(v.x(), v.y(), v.z()), false);
      }
      hull->recalcLocalAabb();
      hull->setMargin(0.0);
      shape = hull;
      break;
    }
  }
  return shape;
}

std::pair<std::string, std::string> CollisionScene::key(const std::string& a, const std::string& b)
{
  return a < b ? std::make_pair(a, b) : std::make_pair(b, a);
}

void CollisionScene::throwIfUnknownOwner(const std::string& name, const char* what) const
{
  if (model_.linkIndex(name) < 0 && object_pose_.count(name) == 0)
    throw std::invalid_argument(std::string(what) + ": '" + name + "' is neither a robot link nor an object");
}

void CollisionScene::rebuildPairs()
{
  pairs_.clear();
  const int n = static_cast<int>(bodies_.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
    {
      const Body& a = bodies_[i];
      const Body& b = bodies_[j];
      const bool a_moving = a.link >= 0;
      const bool b_moving = b.link >= 0;
      if ((!a_moving && !b_moving) || a.owner == b.owner)
        continue;
      if (allowed_.count(key(a.owner, b.owner)) != 0)
        continue;
      if (a_moving && b_moving)
      {
        if (a.kind == OwnerKind::Link && b.kind == OwnerKind::Link && model_.adjacent(a.link, b.link))
          continue;
        pairs_.push_back({i, j, false});
      }
      else
        pairs_.push_back({i, j, true});
    }
  // Cheap rejections first is automatic (AABB); put robot-vs-world pairs first: they fail most often.
  std::stable_sort(pairs_.begin(), pairs_.end(), [](const Pair& x, const Pair& y) { return x.padded > y.padded; });
  rebuildMotionBounds();
  ++version_;
}

void CollisionScene::setWorldTBase(const Eigen::Isometry3d& world_T_base)
{
  checkRigid(world_T_base, "setWorldTBase");
  std::unique_lock<std::shared_mutex> lock(mutex_);
  world_T_base_ = world_T_base;
  ++version_;
}

Eigen::Isometry3d CollisionScene::worldTBase() const
{
  std::shared_lock<std::shared_mutex> lock(mutex_);
  return world_T_base_;
}

void CollisionScene::setPassiveJoint(const std::string& joint_name, double value)
{
  const int link = model_.linkOfJoint(joint_name);
  if (link < 0 || model_.link(link).joint_type == JointType::Fixed || model_.link(link).arm_index >= 0)
    throw std::invalid_argument("setPassiveJoint: '" + joint_name + "' is not a passive (non-arm, moving) joint");
  if (!std::isfinite(value))
    throw std::invalid_argument("setPassiveJoint: value for '" + joint_name + "' is not finite");
  std::unique_lock<std::shared_mutex> lock(mutex_);
  passive_[link] = value;
  rebuildMotionBounds();
  ++version_;
}

double CollisionScene::passiveJoint(const std::string& joint_name) const
{
  const int link = model_.linkOfJoint(joint_name);
  if (link < 0)
    throw std::invalid_argument("passiveJoint: unknown joint '" + joint_name + "'");
  std::shared_lock<std::shared_mutex> lock(mutex_);
  return passive_[link];
}

void CollisionScene::setPadding(double padding_m)
{
  if (!std::isfinite(padding_m) || padding_m < 0.0)
    throw std::invalid_argument("setPadding: padding must be finite and >= 0, got " + std::to_string(padding_m));
  std::unique_lock<std::shared_mutex> lock(mutex_);
  padding_m_ = padding_m;
  ++version_;
}

double CollisionScene::padding() const
{
  std::shared_lock<std::shared_mutex> lock(mutex_);
  return padding_m_;
}

void CollisionScene::addObject(const std::string& name, const Eigen::Isometry3d& world_T_obj,
                               const std::vector<ShapeSpec>& shapes)
{
  if (name.empty())
    throw std::invalid_argument("addObject: empty name");
  checkRigid(world_T_obj, "addObject '" + name + "'");
  if (shapes.empty())
    throw std::invalid_argument("addObject '" + name + "': no shapes");
  std::vector<Body> added;
  for (const ShapeSpec& spec : shapes)
  {
    Body body;
    body.owner = name;
    body.kind = OwnerKind::Object;
    body.owner_T_shape = spec.origin;
    body.shape = makeShape(spec);
    body.margin = body.shape->getMargin();
    body.is_box = spec.type == ShapeType::Box;
    setBounds(spec, &body.obb_center, &body.obb_half);
    body.world_T_shape = world_T_obj * spec.origin;
    added.push_back(std::move(body));
  }
  std::unique_lock<std::shared_mutex> lock(mutex_);
  if (model_.linkIndex(name) >= 0 || object_pose_.count(name) != 0)
    throw std::invalid_argument("addObject: the name '" + name + "' is already used");
  object_pose_[name] = world_T_obj;
  for (Body& body : added)
    bodies_.push_back(std::move(body));
  rebuildPairs();
}

void CollisionScene::moveObject(const std::string& name, const Eigen::Isometry3d& world_T_obj)
{
  checkRigid(world_T_obj, "moveObject '" + name + "'");
  std::unique_lock<std::shared_mutex> lock(mutex_);
  if (object_pose_.count(name) == 0)
    throw std::invalid_argument("moveObject: unknown object '" + name + "'");
  if (attached_link_.count(name) != 0)
    throw std::invalid_argument("moveObject: '" + name + "' is attached; detach it first");
  object_pose_[name] = world_T_obj;
  for (Body& body : bodies_)
    if (body.kind == OwnerKind::Object && body.owner == name)
      body.world_T_shape = world_T_obj * body.owner_T_shape;
  ++version_;
}

void CollisionScene::removeObject(const std::string& name)
{
  std::unique_lock<std::shared_mutex> lock(mutex_);
  if (object_pose_.erase(name) == 0)
    throw std::invalid_argument("removeObject: unknown object '" + name + "'");
  attached_link_.erase(name);
  bodies_.erase(std::remove_if(bodies_.begin(), bodies_.end(),
                               [&](const Body& b) { return b.kind == OwnerKind::Object && b.owner == name; }),
                bodies_.end());
  for (auto it = allowed_.begin(); it != allowed_.end();)
    it = (it->first.first == name || it->first.second == name) ? allowed_.erase(it) : std::next(it);
  rebuildPairs();
}

void CollisionScene::clearObjects()
{
  std::vector<std::string> names = objectNames();
  for (const std::string& name : names)
    removeObject(name);
}

std::vector<std::string> CollisionScene::objectNames() const
{
  std::shared_lock<std::shared_mutex> lock(mutex_);
  return keysOf(object_pose_);
}

bool CollisionScene::hasObject(const std::string& name) const
{
  std::shared_lock<std::shared_mutex> lock(mutex_);
  return object_pose_.count(name) != 0;
}

Eigen::Isometry3d CollisionScene::objectPose(const std::string& name, const Vector6d& q_rad) const
{
  checkQ(q_rad, "objectPose");
  std::shared_lock<std::shared_mutex> lock(mutex_);
  const auto it = object_pose_.find(name);
  if (it == object_pose_.end())
    throw std::invalid_argument("objectPose: unknown object '" + name + "'");
  const auto attached = attached_link_.find(name);
  if (attached == attached_link_.end())
    return it->second;
  std::vector<Eigen::Isometry3d> links(model_.numLinks());
  model_.forward(q_rad, passive_, links.data());
  return world_T_base_ * links[attached->second] * it->second;
}

void CollisionScene::attachObject(const std::string& name, const std::string& link_name, const Vector6d& q_rad,
                                  const std::vector<std::string>& touch_links)
{
  checkQ(q_rad, "attachObject");
  const int link = model_.linkIndex(link_name);
  if (link < 0)
    throw std::invalid_argument("attachObject: unknown link '" + link_name + "'");
  for (const std::string& touch : touch_links)
    if (model_.linkIndex(touch) < 0)
      throw std::invalid_argument("attachObject: unknown touch link '" + touch + "'");
  std::unique_lock<std::shared_mutex> lock(mutex_);
  const auto it = object_pose_.find(name);
  if (it == object_pose_.end())
    throw std::invalid_argument("attachObject: unknown object '" + name + "'");
  if (attached_link_.count(name) != 0)
    throw std::invalid_argument("attachObject: '" + name + "' is already attached");
  std::vector<Eigen::Isometry3d> links(model_.numLinks());
  model_.forward(q_rad, passive_, links.data());
  const Eigen::Isometry3d link_T_obj = (world_T_base_ * links[link]).inverse() * it->second;
  it->second = link_T_obj;
  attached_link_[name] = link;
  for (Body& body : bodies_)
    if (body.kind == OwnerKind::Object && body.owner == name)
    {
      body.link = link;
      body.link_T_shape = link_T_obj * body.owner_T_shape;
    }
  allowed_[key(name, link_name)] = "touch_link";
  for (const std::string& touch : touch_links)
    allowed_[key(name, touch)] = "touch_link";
  rebuildPairs();
}

void CollisionScene::detachObject(const std::string& name, const Vector6d& q_rad)
{
  checkQ(q_rad, "detachObject");
  std::unique_lock<std::shared_mutex> lock(mutex_);
  const auto attached = attached_link_.find(name);
  if (attached == attached_link_.end())
    throw std::invalid_argument("detachObject: '" + name + "' is not attached");
  std::vector<Eigen::Isometry3d> links(model_.numLinks());
  model_.forward(q_rad, passive_, links.data());
  const Eigen::Isometry3d world_T_obj = world_T_base_ * links[attached->second] * object_pose_[name];
  object_pose_[name] = world_T_obj;
  attached_link_.erase(attached);
  for (Body& body : bodies_)
    if (body.kind == OwnerKind::Object && body.owner == name)
    {
      body.link = -1;
      body.world_T_shape = world_T_obj * body.owner_T_shape;
    }
  for (auto it = allowed_.begin(); it != allowed_.end();)
    it = ((it->first.first == name || it->first.second == name) && it->second == "touch_link") ? allowed_.erase(it)
                                                                                              : std::next(it);
  rebuildPairs();
}

std::vector<std::string> CollisionScene::attachedObjectNames() const
{
  std::shared_lock<std::shared_mutex> lock(mutex_);
  return keysOf(attached_link_);
}

void CollisionScene::setAllowedCollision(const std::string& first, const std::string& second, bool allowed)
{
  std::unique_lock<std::shared_mutex> lock(mutex_);
  throwIfUnknownOwner(first, "setAllowedCollision");
  throwIfUnknownOwner(second, "setAllowedCollision");
  if (first == second)
    throw std::invalid_argument("setAllowedCollision: '" + first + "' with itself");
  if (allowed)
    allowed_[key(first, second)] = "user";
  else
    allowed_.erase(key(first, second));
  rebuildPairs();
}

void CollisionScene::computeSelfCollisionRules(const Vector6d& home_q_rad, int samples, unsigned seed,
                                               const Vector6d& q_min_rad, const Vector6d& q_max_rad)
{
  checkQ(home_q_rad, "computeSelfCollisionRules");
  if (samples < 0)
    throw std::invalid_argument("computeSelfCollisionRules: samples must be >= 0");
  const auto is_link_pair = [](const Contact& c, const KinematicModel& m) {
    return m.linkIndex(c.first) >= 0 && m.linkIndex(c.second) >= 0;
  };
  std::unique_lock<std::shared_mutex> lock(mutex_);
  for (const Contact& c : check(home_q_rad, false))
    if (is_link_pair(c, model_))
      allowed_[key(c.first, c.second)] = "colliding_at_home";
  rebuildPairs();
  if (samples == 0)
    return;
  std::set<std::pair<std::string, std::string>> candidates, seen;
  for (const Pair& p : pairs_)
    if (!p.padded && bodies_[p.a].kind == OwnerKind::Link && bodies_[p.b].kind == OwnerKind::Link)
      candidates.insert(key(bodies_[p.a].owner, bodies_[p.b].owner));
  std::mt19937 rng(seed);
  Vector6d q;
  for (int s = 0; s < samples; ++s)
  {
    for (int j = 0; j < 6; ++j)
      q[j] = std::uniform_real_distribution<double>(q_min_rad[j], q_max_rad[j])(rng);
    for (const Contact& c : check(q, false))
      seen.insert(key(c.first, c.second));
  }
  for (const auto& pair : candidates)
    if (seen.count(pair) == 0)
      allowed_[pair] = "never_colliding";
  rebuildPairs();
}

std::vector<AllowedPair> CollisionScene::allowedPairs() const
{
  std::shared_lock<std::shared_mutex> lock(mutex_);
  std::vector<AllowedPair> out;
  for (int i = 0; i < model_.numLinks(); ++i)
    for (int j = i + 1; j < model_.numLinks(); ++j)
      if (model_.adjacent(i, j))
        out.push_back({model_.link(i).name, model_.link(j).name,
                       model_.rigidGroups()[i] == model_.rigidGroups()[j] ? "same_rigid_body" : "adjacent"});
  for (const auto& item : allowed_)
    out.push_back({item.first.first, item.first.second, item.second});
  return out;
}

std::uint64_t CollisionScene::version() const
{
  std::shared_lock<std::shared_mutex> lock(mutex_);
  return version_;
}

std::size_t CollisionScene::numCheckedPairs() const
{
  std::shared_lock<std::shared_mutex> lock(mutex_);
  return pairs_.size();
}

}  // namespace ur5_planner
