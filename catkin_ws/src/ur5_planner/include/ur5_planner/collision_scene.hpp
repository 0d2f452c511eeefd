// Planning scene: the robot's collision primitives, static objects, attached objects and the
// allowed-collision matrix, with thread-safe validity queries on Bullet's GJK.
#pragma once

#include "ur5_planner/kinematic_model.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <shared_mutex>
#include <string>
#include <utility>
#include <vector>

class btConvexShape;

namespace ur5_planner
{
enum class ShapeType
{
  Box,        ///< size = full side lengths (x, y, z)
  Cylinder,   ///< size = (radius, length, -); axis z, centred
  Sphere,     ///< size = (radius, -, -)
  Capsule,    ///< size = (radius, length of the straight part, -); axis z, centred
  ConvexHull  ///< vertices (in the shape frame)
};

/// One collision primitive, placed by origin in its owner's frame (a link or an object).
struct ShapeSpec
{
  ShapeType type = ShapeType::Box;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> vertices;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
};

/// A colliding pair at one configuration: owner names (link or object) and the signed distance [m]
/// between the two primitives (negative: penetration depth not computed, reported as -0.0).
struct Contact
{
  std::string first;
  std::string second;
  double distance_m = 0.0;
};

/// Why a pair of robot links is not checked.
/// Work counters of one clearance-certified motion or path check.
struct MotionCheckStats
{
  std::size_t states = 0;            ///< configurations placed and checked for validity
  std::size_t distance_queries = 0;  ///< GJK distance queries (pairs whose bounding-box gap was not enough)
};

struct AllowedPair
{
  std::string first;
  std::string second;
  std::string reason;  ///< "adjacent", "same_rigid_body", "colliding_at_home", "never_colliding", "user", "touch_link"
};

class CollisionScene
{
public:
  /// link_shapes[i] are the collision primitives of model.link(i). Self-collision rules start as
  /// same-rigid-body + adjacent links; call computeSelfCollisionRules() to add the home/never rules.
  CollisionScene(KinematicModel model, const std::vector<std::vector<ShapeSpec>>& link_shapes);
  ~CollisionScene();
  CollisionScene(const CollisionScene&) = delete;
  CollisionScene& operator=(const CollisionScene&) = delete;

  // ---- configuration (not to be called while another thread queries) ----
  void setWorldTBase(const Eigen::Isometry3d& world_T_base);
  Eigen::Isometry3d worldTBase() const;
  /// Value of a passive (non-arm, non-fixed) joint such as joint_r, in rad or m.
  void setPassiveJoint(const std::string& joint_name, double value);
  double passiveJoint(const std::string& joint_name) const;
  /// Robot-vs-world (and attached-vs-world) padding [m]; self-collision is checked without padding.
  void setPadding(double padding_m);
  double padding() const;

  void addObject(const std::string& name, const Eigen::Isometry3d& world_T_obj, const std::vector<ShapeSpec>& shapes);
  void moveObject(const std::string& name, const Eigen::Isometry3d& world_T_obj);
  void removeObject(const std::string& name);
  void clearObjects();
  std::vector<std::string> objectNames() const;
  bool hasObject(const std::string& name) const;
  /// World pose of an object (attached objects: at the configuration q_rad).
  Eigen::Isometry3d objectPose(const std::string& name, const Vector6d& q_rad) const;

  /// Rigidly attach a world object to link_name at configuration q_rad; touch_links may touch it.
  void attachObject(const std::string& name, const std::string& link_name, const Vector6d& q_rad,
                    const std::vector<std::string>& touch_links);
  /// Release an attached object back into the world at its pose for q_rad.
  void detachObject(const std::string& name, const Vector6d& q_rad);
  std::vector<std::string> attachedObjectNames() const;

  /// Allow (or forbid again) collisions between two owners (links or objects).
  void setAllowedCollision(const std::string& first, const std::string& second, bool allowed);
  /// Adds "colliding_at_home" for link pairs in contact at home_q_rad and, when samples > 0,
  /// "never_colliding" for pairs without contact in that many uniform random configurations (seeded).
  void computeSelfCollisionRules(const Vector6d& home_q_rad, int samples, unsigned seed,
                                 const Vector6d& q_min_rad, const Vector6d& q_max_rad);
  std::vector<AllowedPair> allowedPairs() const;

  /// Incremented by every change that can change validity; planners compare it to drop roadmaps.
  std::uint64_t version() const;

  // ---- queries (thread-safe; may run concurrently with each other) ----
  bool isValid(const Vector6d& q_rad) const;
  /// Validity of each row of q_rad (N x 6), split over num_threads threads (>= 1); NaN rows are invalid.
  std::vector<std::uint8_t> isValidBatch(const Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>& q_rad,
                                         int num_threads) const;
  /// All colliding pairs (or only the first one) at q_rad.
  std::vector<Contact> contacts(const Vector6d& q_rad, bool first_only) const;
  /// world_T_link of every link at q_rad.
  std::vector<Eigen::Isometry3d> linkPoses(const Vector6d& q_rad) const;
  const KinematicModel& model() const { return model_; }
  /// Number of body pairs checked per state (after the allowed-collision rules and attach).
  std::size_t numCheckedPairs() const;

  /// Smallest clearance [m] over the checked pairs at q_rad, beyond the padding for world pairs (distance - padding):
  /// > 0 iff isValid(q_rad) (up to the GJK resolution of 1e-4 m). Computes every pair's distance (slow: tests, tools).
  double clearance(const Vector6d& q_rad) const;

  /// True only when every configuration on the piecewise-linear joint path through `waypoints_rad` (consecutive
  /// waypoints joined by straight joint-space segments, not only sampled states) is valid. Certified per pair with
  /// the clearance at certified states and a per-joint bound on how far any point of a body can move relative to
  /// the other body per radian (precomputed from the kinematic tree): a stretch is free when the two end clearances
  /// sum to more than that bound. Otherwise it is bisected; a stretch still uncertified at min_step_rad (L2) counts
  /// as in collision, so a colliding path is never accepted. `last_valid_fraction` (optional): for a rejected path,
  /// the arc-length fraction (waypoint-index based: segment i covers [i, i+1] / (n-1)) up to which it is certified.
  bool pathIsFree(const std::vector<Vector6d>& waypoints_rad, double min_step_rad, MotionCheckStats* stats = nullptr,
                  double* last_valid_fraction = nullptr) const;

  /// Bound coefficients of the motion certificate, one row per body (its owner name in `owners`): no point of the
  /// body moves farther than sum_j row[j] * |dq_j| on a joint-space path with joint increments dq.
  std::vector<Vector6d> bodyMotionBounds(std::vector<std::string>* owners) const;

private:
  struct Body;
  struct Placement;
  struct Eval;
  struct Pair
  {
    int a;
    int b;
    bool padded;
    Vector6d motion_bound = Vector6d::Zero();  ///< relative displacement bound per |dq_j| [m/rad]
  };
  enum class OwnerKind
  {
    Link,
    Object
  };

  void rebuildPairs();        // caller holds the unique lock
  void rebuildMotionBounds();  // caller holds the unique lock (after any change of bodies or passive joints)
  std::vector<Contact> check(const Vector6d& q_rad, bool first_only) const;  // caller holds the shared lock
  // ---- helpers of the queries (caller holds the shared lock) ----
  void place(const Vector6d& q_rad, Placement* out) const;
  std::vector<Contact> checkPlaced(const Placement& placed, bool first_only) const;
  double pairDistance(const Placement& placed, const Pair& pair) const;  // GJK, -0.0 when overlapping
  void axisRadii(Eval* e) const;  // per body, distance of its bounding sphere from each upstream axis at e
  bool certifyStretch(Eval& a, Eval& b, const Vector6d& travel_rad, std::vector<int>* open, double length_rad,
                      double min_step_rad, MotionCheckStats* stats) const;
  bool certifySegment(Eval& a, Eval& b, std::vector<int> open, double min_step_rad, MotionCheckStats* stats,
                      double* last_valid_t) const;
  static std::pair<std::string, std::string> key(const std::string& a, const std::string& b);
  void throwIfUnknownOwner(const std::string& name, const char* what) const;
  std::shared_ptr<btConvexShape> makeShape(const ShapeSpec& spec) const;

  KinematicModel model_;
  std::vector<double> passive_;
  Eigen::Isometry3d world_T_base_ = Eigen::Isometry3d::Identity();
  double padding_m_ = 0.0;
  std::vector<Body> bodies_;
  std::map<std::string, Eigen::Isometry3d> object_pose_;  // world objects: world_T_obj; attached: link_T_obj
  std::map<std::string, int> attached_link_;              // attached object -> link index
  std::map<std::pair<std::string, std::string>, std::string> allowed_;
  std::vector<Pair> pairs_;
  std::vector<Vector6d> body_motion_bound_;  // per body: max distance of its points from each upstream arm axis
  std::vector<unsigned> body_upstream_;      // per body: bit j set when arm joint j moves it
  int arm_joint_link_[6] = {-1, -1, -1, -1, -1, -1};  // child link of each arm joint (its frame origin on the axis)
  std::uint64_t version_ = 1;
  mutable std::shared_mutex mutex_;
};

}  // namespace ur5_planner
