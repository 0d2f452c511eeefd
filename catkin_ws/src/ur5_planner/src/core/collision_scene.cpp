#include "ur5_planner/collision_scene.hpp"

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCapsuleShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpa2.h>

#include <algorithm>
#include <functional>
#include <limits>
#include <cmath>
#include <mutex>
#include <random>
#include <stdexcept>
#include <thread>

namespace ur5_planner
{
namespace
{
btTransform toBullet(const Eigen::Isometry3d& T)
{
  const Eigen::Matrix3d& R = T.linear();
  const Eigen::Vector3d& p = T.translation();
  return btTransform(btMatrix3x3(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
                     btVector3(p.x(), p.y(), p.z()));
}

bool finiteTransform(const Eigen::Isometry3d& T)
{
  return T.matrix().allFinite();
}

void checkRigid(const Eigen::Isometry3d& T, const std::string& what)
{
  if (!finiteTransform(T))
    throw std::invalid_argument(what + ": transform has non-finite entries");
  const Eigen::Matrix3d R = T.linear();
  if (!(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || R.determinant() < 0.0)
    throw std::invalid_argument(what + ": rotation is not orthonormal");
}

/// Separating-axis test of two oriented boxes (Ericson, Real-Time Collision Detection, 4.4.1):
/// true when they overlap. R: box axes in world, c: centres, e: half extents.
bool obbOverlap(const Eigen::Matrix3d& Ra, const Eigen::Vector3d& ca, const Eigen::Vector3d& ea,
                const Eigen::Matrix3d& Rb, const Eigen::Vector3d& cb, const Eigen::Vector3d& eb)
{
  const Eigen::Matrix3d R = Ra.transpose() * Rb;
  const Eigen::Vector3d t = Ra.transpose() * (cb - ca);
  const Eigen::Matrix3d A = R.cwiseAbs().array() + 1e-9;
  for (int i = 0; i < 3; ++i)
    if (std::abs(t[i]) > ea[i] + A.row(i).dot(eb))
      return false;
  for (int j = 0; j < 3; ++j)
    if (std::abs(t.dot(R.col(j))) > ea.dot(A.col(j)) + eb[j])
      return false;
  for (int i = 0; i < 3; ++i)
  {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j)
    {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double ra = ea[i1] * A(i2, j) + ea[i2] * A(i1, j);
      const double rb = eb[j1] * A(i, j2) + eb[j2] * A(i, j1);
      if (std::abs(t[i2] * R(i1, j) - t[i1] * R(i2, j)) > ra + rb)
        return false;
    }
  }
  return true;
}

/// Lower bound on the distance between two oriented boxes: the largest gap of their projections on the six face
/// normals (projection on a unit axis never lengthens a distance). 0 when the projections overlap on every axis.
double obbGap(const Eigen::Matrix3d& Ra, const Eigen::Vector3d& ca, const Eigen::Vector3d& ea,
              const Eigen::Matrix3d& Rb, const Eigen::Vector3d& cb, const Eigen::Vector3d& eb)
{
  const Eigen::Matrix3d R = Ra.transpose() * Rb;
  const Eigen::Vector3d t = Ra.transpose() * (cb - ca);
  const Eigen::Matrix3d A = R.cwiseAbs();
  double gap = 0.0;
  for (int i = 0; i < 3; ++i)
    gap = std::max(gap, std::abs(t[i]) - ea[i] - A.row(i).dot(eb));
  for (int j = 0; j < 3; ++j)
    gap = std::max(gap, std::abs(t.dot(R.col(j))) - ea.dot(A.col(j)) - eb[j]);
  return gap;
}

void checkQ(const Vector6d& q, const char* what)
{
  if (!q.allFinite())
    throw std::invalid_argument(std::string(what) + ": joint vector contains NaN or inf");
}
}  // namespace

struct CollisionScene::Body
{
  std::string owner;
  OwnerKind kind = OwnerKind::Link;
  int link = -1;                    // moving with this link; -1: static in the world
  Eigen::Isometry3d owner_T_shape;  // in the owner's frame (link frame or object frame)
  Eigen::Isometry3d link_T_shape;   // moving bodies: in the frame of `link`
  std::shared_ptr<btConvexShape> shape;
  double margin = 0.0;
  bool is_box = false;
  Eigen::Vector3d obb_center = Eigen::Vector3d::Zero();  // bounding box in the shape frame
  Eigen::Vector3d obb_half = Eigen::Vector3d::Zero();
  Eigen::Isometry3d world_T_shape = Eigen::Isometry3d::Identity();  // static bodies: cached world pose
};

/// Every body placed at one configuration: world poses of the moving bodies and world AABBs of all.
struct CollisionScene::Placement
{
  std::vector<Eigen::Isometry3d> links;
  std::vector<Eigen::Isometry3d> moving_pose;  // moving bodies only (static ones: Body::world_T_shape)
  std::vector<Eigen::Vector3d> center, lo, hi;
};

/// A configuration on a checked path: its placement, validity and lazily computed per-pair clearance bounds.
struct CollisionScene::Eval
{
  Vector6d q = Vector6d::Zero();
  double t = 0.0;              // position on the segment being bisected (0 .. 1)
  Placement placed;
  bool valid = false;
  std::vector<double> lower;   // per pair: lower bound on distance - padding (valid once tier > 0)
  std::vector<std::uint8_t> tier;   // 0 none, 1 AABB gap, 2 OBB face-axis gap, 3 GJK distance
  std::vector<Vector6d> radius;     // per body: max distance of its points from each upstream arm axis, here
};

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
  std::vector<std::string> names;
  for (const auto& item : object_pose_)
    names.push_back(item.first);
  return names;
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
  std::vector<std::string> names;
  for (const auto& item : attached_link_)
    names.push_back(item.first);
  return names;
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
