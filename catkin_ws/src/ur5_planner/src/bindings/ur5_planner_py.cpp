// pybind11 bindings of the ur5_planner C++ core (private module ur5_planner._core): conversions and docs only.
#include "ur5_planner/collision_scene.hpp"
#include "ur5_planner/motion_planner.hpp"

#ifdef UR5_PLANNER_WITH_UR5_DYNAMICS
#include <ur5_dynamics/ur5_kinematics.hpp>
#endif

#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

namespace py = pybind11;
using namespace ur5_planner;

namespace
{
Eigen::Isometry3d toIsometry(const Eigen::Matrix4d& T)
{
  Eigen::Isometry3d out;
  out.matrix() = T;
  return out;
}

// An Eigen::Isometry3d member (a spec's frame-named transform) as a 4x4 numpy property: getter and setter.
template <typename Class>
auto transformGetter(Eigen::Isometry3d Class::*member)
{
  return [member](const Class& c) { return Eigen::Matrix4d((c.*member).matrix()); };
}

template <typename Class>
auto transformSetter(Eigen::Isometry3d Class::*member)
{
  return [member](Class& c, const Eigen::Matrix4d& T) { c.*member = toIsometry(T); };
}

IkFunction defaultIk()
{
#ifdef UR5_PLANNER_WITH_UR5_DYNAMICS
  return [](const Eigen::Isometry3d& base_T_ee) {
    ur5::IkSolutions solutions;
    ur5::inv_kin(base_T_ee, solutions);
    return std::vector<Vector6d>(solutions.q.begin(), solutions.q.begin() + solutions.count);
  };
#else
  return nullptr;
#endif
}

// A list of N-vectors (joint states, bounds, hull vertices) crosses to Python as an (rows, N) numpy array.
template <int N>
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, N, Eigen::RowMajor>;
using RowMatrixX6 = RowMatrix<6>;

template <int N>
std::vector<Eigen::Matrix<double, N, 1>> rows(const RowMatrix<N>& m)
{
  std::vector<Eigen::Matrix<double, N, 1>> out(m.rows());
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    out[i] = m.row(i).transpose();
  return out;
}

template <int N>
RowMatrix<N> toRows(const std::vector<Eigen::Matrix<double, N, 1>>& v)
{
  RowMatrix<N> out(v.size(), N);
  for (std::size_t i = 0; i < v.size(); ++i)
    out.row(i) = v[i].transpose();
  return out;
}

/// A Python enum over E with these (name, value) members, in declaration order.
template <typename E>
void bindEnum(py::module_& m, const char* name, std::initializer_list<std::pair<const char*, E>> members)
{
  py::enum_<E> bound(m, name);
  for (const auto& [member_name, value] : members)
    bound.value(member_name, value);
}
}  // namespace

PYBIND11_MODULE(_core, m)
{
  m.doc() = "ur5_planner C++ core: collision scene (Bullet GJK) and OMPL motion planning";
#ifdef UR5_PLANNER_WITH_UR5_DYNAMICS
  m.attr("HAVE_IK") = true;
#else
  m.attr("HAVE_IK") = false;
#endif

  m.def(
      "set_log_level", [](const std::string& level) {
        const std::map<std::string, ompl::msg::LogLevel> levels = {{"debug", ompl::msg::LOG_DEBUG},
                                                                   {"info", ompl::msg::LOG_INFO},
                                                                   {"warn", ompl::msg::LOG_WARN},
                                                                   {"error", ompl::msg::LOG_ERROR},
                                                                   {"none", ompl::msg::LOG_NONE}};
        const auto it = levels.find(level);
        if (it == levels.end())
          throw std::invalid_argument("set_log_level: unknown level '" + level + "' (debug, info, warn, error, none)");
        ompl::msg::setLogLevel(it->second);
      },
      py::arg("level"), "OMPL console log level: debug, info, warn, error or none.");
  m.def(
      "set_random_seed", [](unsigned long seed) { ompl::RNG::setSeed(seed); }, py::arg("seed"),
      "Seed OMPL's random number generators (effective when called before the first planner is built).");

  bindEnum<JointType>(
      m, "JointType",
      {{"Fixed", JointType::Fixed}, {"Revolute", JointType::Revolute}, {"Prismatic", JointType::Prismatic}});

  py::class_<LinkSpec>(m, "LinkSpec")
      .def(py::init<>())
      .def_readwrite("name", &LinkSpec::name)
      .def_readwrite("parent", &LinkSpec::parent)
      .def_readwrite("joint_name", &LinkSpec::joint_name)
      .def_readwrite("joint_type", &LinkSpec::joint_type)
      .def_property("parent_T_joint", transformGetter(&LinkSpec::parent_T_joint),
                    transformSetter(&LinkSpec::parent_T_joint))
      .def_readwrite("axis", &LinkSpec::axis)
      .def_readwrite("arm_index", &LinkSpec::arm_index);

  py::class_<KinematicModel>(m, "KinematicModel")
      .def(py::init<std::vector<LinkSpec>>(), py::arg("links"))
      .def("num_links", &KinematicModel::numLinks)
      .def("link_index", &KinematicModel::linkIndex, py::arg("name"))
      .def("link_name", [](const KinematicModel& k, int i) { return k.link(i).name; }, py::arg("index"));

  bindEnum<ShapeType>(m, "ShapeType",
                      {{"Box", ShapeType::Box}, {"Cylinder", ShapeType::Cylinder}, {"Sphere", ShapeType::Sphere},
                       {"Capsule", ShapeType::Capsule}, {"ConvexHull", ShapeType::ConvexHull}});

  py::class_<ShapeSpec>(m, "ShapeSpec")
      .def(py::init<>())
      .def_readwrite("type", &ShapeSpec::type)
      .def_readwrite("size", &ShapeSpec::size)
      .def_property(
          "vertices", [](const ShapeSpec& s) { return toRows(s.vertices); },
          [](ShapeSpec& s, const RowMatrix<3>& v) { s.vertices = rows(v); })
      .def_property("origin", transformGetter(&ShapeSpec::origin), transformSetter(&ShapeSpec::origin));

  py::class_<Contact>(m, "Contact")
      .def_readonly("first", &Contact::first)
      .def_readonly("second", &Contact::second)
      .def_readonly("distance_m", &Contact::distance_m)
      .def("__repr__", [](const Contact& c) {
        return "Contact(" + c.first + " <-> " + c.second + ", " + std::to_string(c.distance_m) + " m)";
      });

  py::class_<AllowedPair>(m, "AllowedPair")
      .def_readonly("first", &AllowedPair::first)
      .def_readonly("second", &AllowedPair::second)
      .def_readonly("reason", &AllowedPair::reason);

  // Held by shared_ptr: a MotionPlanner keeps its scene alive.
  py::class_<CollisionScene, std::shared_ptr<CollisionScene>>(m, "CollisionScene")
      .def(py::init<KinematicModel, const std::vector<std::vector<ShapeSpec>>&>(), py::arg("model"),
           py::arg("link_shapes"))
      .def(
          "set_world_T_base", [](CollisionScene& s, const Eigen::Matrix4d& T) { s.setWorldTBase(toIsometry(T)); },
          py::arg("world_T_base"))
      .def("world_T_base", [](const CollisionScene& s) { return Eigen::Matrix4d(s.worldTBase().matrix()); })
      .def("set_passive_joint", &CollisionScene::setPassiveJoint, py::arg("joint_name"), py::arg("value"))
      .def("passive_joint", &CollisionScene::passiveJoint, py::arg("joint_name"))
      .def("set_padding", &CollisionScene::setPadding, py::arg("padding_m"))
      .def("padding", &CollisionScene::padding)
      .def(
          "add_object",
          [](CollisionScene& s, const std::string& name, const Eigen::Matrix4d& T, const std::vector<ShapeSpec>& shapes) {
            s.addObject(name, toIsometry(T), shapes);
          },
          py::arg("name"), py::arg("world_T_obj"), py::arg("shapes"))
      .def(
          "move_object",
          [](CollisionScene& s, const std::string& name, const Eigen::Matrix4d& T) { s.moveObject(name, toIsometry(T)); },
          py::arg("name"), py::arg("world_T_obj"))
      .def("remove_object", &CollisionScene::removeObject, py::arg("name"))
      .def("clear_objects", &CollisionScene::clearObjects)
      .def("object_names", &CollisionScene::objectNames)
      .def("has_object", &CollisionScene::hasObject, py::arg("name"))
      .def(
          "object_pose",
          [](const CollisionScene& s, const std::string& name, const Vector6d& q) {
            return Eigen::Matrix4d(s.objectPose(name, q).matrix());
          },
          py::arg("name"), py::arg("q_rad"))
      .def("attach_object", &CollisionScene::attachObject, py::arg("name"), py::arg("link_name"), py::arg("q_rad"),
           py::arg("touch_links"))
      .def("detach_object", &CollisionScene::detachObject, py::arg("name"), py::arg("q_rad"))
      .def("attached_object_names", &CollisionScene::attachedObjectNames)
      .def("set_allowed_collision", &CollisionScene::setAllowedCollision, py::arg("first"), py::arg("second"),
           py::arg("allowed"))
      .def("compute_self_collision_rules", &CollisionScene::computeSelfCollisionRules, py::arg("home_q_rad"),
           py::arg("samples"), py::arg("seed"), py::arg("q_min_rad"), py::arg("q_max_rad"),
           py::call_guard<py::gil_scoped_release>())
      .def("allowed_pairs", &CollisionScene::allowedPairs)
      .def("version", &CollisionScene::version)
      .def("is_valid", &CollisionScene::isValid, py::arg("q_rad"))
      .def("is_valid_batch", &CollisionScene::isValidBatch, py::arg("q_rad"), py::arg("num_threads"),
           py::call_guard<py::gil_scoped_release>())
      .def("contacts", &CollisionScene::contacts, py::arg("q_rad"), py::arg("first_only"))
      .def("link_poses",
           [](const CollisionScene& s, const Vector6d& q) {
             std::vector<Eigen::Matrix4d> out;
             for (const Eigen::Isometry3d& T : s.linkPoses(q))
               out.push_back(T.matrix());
             return out;
           },
           py::arg("q_rad"))
      .def("num_checked_pairs", &CollisionScene::numCheckedPairs)
      .def("clearance", &CollisionScene::clearance, py::arg("q_rad"),
           "Smallest pair distance beyond the padding [m] at q_rad (> 0 iff valid).")
      .def(
          "path_is_free",
          [](const CollisionScene& s, const RowMatrixX6& waypoints, double min_step_rad) {
            const std::vector<Vector6d> w = rows(waypoints);
            MotionCheckStats stats;
            double fraction = 0.0;
            bool ok;
            {
              py::gil_scoped_release release;
              ok = s.pathIsFree(w, min_step_rad, &stats, &fraction);
            }
            return py::make_tuple(ok, ok ? 1.0 : fraction, stats);
          },
          py::arg("waypoints_rad"), py::arg("min_step_rad"),
          "Certified check of the piecewise-linear joint path: (free, certified_fraction, MotionCheckStats).")
      .def(
          "body_motion_bounds",
          [](const CollisionScene& s) {
            std::vector<std::string> owners;
            const std::vector<Vector6d> bounds = s.bodyMotionBounds(&owners);
            return py::make_tuple(owners, toRows(bounds));
          },
          "(owner per body, (N, 6) bounds [m/rad]): no body point moves more than row . |dq| on a joint path.");

  py::class_<MotionCheckStats>(m, "MotionCheckStats")
      .def(py::init<>())
      .def_readonly("states", &MotionCheckStats::states)
      .def_readonly("distance_queries", &MotionCheckStats::distance_queries);

  bindEnum<MotionCheck>(m, "MotionCheck", {{"Clearance", MotionCheck::Clearance}, {"Discrete", MotionCheck::Discrete}});

  bindEnum<PlanStatus>(m, "PlanStatus",
                       {{"Exact", PlanStatus::Exact}, {"Approximate", PlanStatus::Approximate},
                        {"Timeout", PlanStatus::Timeout}, {"InvalidStart", PlanStatus::InvalidStart},
                        {"InvalidGoal", PlanStatus::InvalidGoal}, {"UnrecognizedGoal", PlanStatus::UnrecognizedGoal},
                        {"Crash", PlanStatus::Crash}, {"Abort", PlanStatus::Abort},
                        {"InvalidPath", PlanStatus::InvalidPath}});

  py::class_<PoseGoalSpec>(m, "PoseGoalSpec")
      .def(py::init<>())
      .def_property("base_T_tcp", transformGetter(&PoseGoalSpec::base_T_tcp),
                    transformSetter(&PoseGoalSpec::base_T_tcp))
      .def_readwrite("position_tolerance_m", &PoseGoalSpec::position_tolerance_m)
      .def_readwrite("orientation_tolerance_rad", &PoseGoalSpec::orientation_tolerance_rad);

  py::class_<PlannerSettings>(m, "PlannerSettings")
      .def(py::init<>())
      .def_readwrite("max_planning_time_s", &PlannerSettings::max_planning_time_s)
      .def_readwrite("planning_attempts", &PlannerSettings::planning_attempts)
      .def_readwrite("max_planning_iterations", &PlannerSettings::max_planning_iterations)
      .def_readwrite("reuse_roadmap", &PlannerSettings::reuse_roadmap)
      .def_readwrite("simplify", &PlannerSettings::simplify)
      .def_readwrite("simplify_time_s", &PlannerSettings::simplify_time_s)
      .def_readwrite("stop_at_first_solution", &PlannerSettings::stop_at_first_solution)
      .def_readwrite("params", &PlannerSettings::params)
      .def_readwrite("goal_joint_speed_rad_s", &PlannerSettings::goal_joint_speed_rad_s)
      .def_readwrite("goal_yaw_samples", &PlannerSettings::goal_yaw_samples)
      .def_readwrite("goal_approach_m", &PlannerSettings::goal_approach_m)
      .def_readwrite("goal_approach_states", &PlannerSettings::goal_approach_states);

  py::class_<PlanResult>(m, "PlanResult")
      .def_readonly("status", &PlanResult::status)
      .def_readonly("message", &PlanResult::message)
      .def_property_readonly("path", [](const PlanResult& r) { return toRows(r.path); })
      .def_readonly("planning_time_s", &PlanResult::planning_time_s)
      .def_readonly("goal_time_s", &PlanResult::goal_time_s)
      .def_readonly("simplify_time_s", &PlanResult::simplify_time_s)
      .def_readonly("path_length_rad", &PlanResult::path_length_rad)
      .def_readonly("attempts", &PlanResult::attempts)
      .def_readonly("iterations", &PlanResult::iterations)
      .def_readonly("roadmap_reused", &PlanResult::roadmap_reused)
      .def_readonly("roadmap_vertices", &PlanResult::roadmap_vertices)
      .def_readonly("start_contacts", &PlanResult::start_contacts);

  py::class_<MotionPlanner>(m, "MotionPlanner")
      .def(py::init([](std::shared_ptr<CollisionScene> scene, const Vector6d& q_min, const Vector6d& q_max,
                       const std::string& ee_link, const std::string& tcp_link, double resolution) {
             return std::make_unique<MotionPlanner>(scene, q_min, q_max, ee_link, tcp_link, resolution, defaultIk());
           }),
           py::arg("scene"), py::arg("q_min_rad"), py::arg("q_max_rad"), py::arg("ee_link"), py::arg("tcp_link"),
           py::arg("motion_resolution_rad"))
      .def_static("planner_names", &MotionPlanner::plannerNames, "Registered planner names, in registration order.")
      .def_static("has_planner", &MotionPlanner::hasPlanner, py::arg("planner"))
      .def_static("is_roadmap_planner", &MotionPlanner::isRoadmapPlanner, py::arg("planner"),
                  "PRM-family planners keep their roadmap between queries (ValueError for an unknown name).")
      .def_static("planner_params", &MotionPlanner::plannerParams, py::arg("planner"))
      .def("plan_to_joints", &MotionPlanner::planToJoints, py::arg("start_rad"), py::arg("goal_rad"),
           py::arg("planner"), py::arg("settings"), py::call_guard<py::gil_scoped_release>())
      .def("plan_to_pose", &MotionPlanner::planToPose, py::arg("start_rad"), py::arg("goal"), py::arg("planner"),
           py::arg("settings"), py::call_guard<py::gil_scoped_release>())
      .def(
          "goal_solutions",
          [](const MotionPlanner& p, const PoseGoalSpec& goal, int yaw_samples) {
            std::vector<bool> valid;
            const std::vector<Vector6d> q = p.goalSolutions(goal, yaw_samples, &valid);
            return py::make_tuple(toRows(q), valid);
          },
          py::arg("goal"), py::arg("yaw_samples"))
      .def("has_ik", &MotionPlanner::hasIk)
      .def("check_motion", &MotionPlanner::checkMotion, py::arg("a_rad"), py::arg("b_rad"))
      .def("check_motion_discrete", &MotionPlanner::checkMotionDiscrete, py::arg("a_rad"), py::arg("b_rad"))
      .def(
          "check_path",
          [](const MotionPlanner& p, const RowMatrixX6& waypoints) {
            const std::vector<Vector6d> w = rows(waypoints);
            MotionCheckStats stats;
            bool ok;
            {
              py::gil_scoped_release release;
              ok = p.checkPath(w, &stats);
            }
            return py::make_tuple(ok, stats);
          },
          py::arg("waypoints_rad"), "Certified check of a piecewise-linear joint path: (free, MotionCheckStats).")
      .def("set_motion_check", &MotionPlanner::setMotionCheck, py::arg("check"))
      .def("motion_check", &MotionPlanner::motionCheck)
      .def("certify_floor", &MotionPlanner::certifyFloor)
      .def(
          "goal_states",
          [](const MotionPlanner& p, const PoseGoalSpec& goal, const Vector6d& start, const Vector6d& speed,
             int yaw_samples) { return toRows(p.goalStates(goal, start, speed, yaw_samples)); },
          py::arg("goal"), py::arg("start_rad"), py::arg("speed_rad_s"), py::arg("yaw_samples"))
      .def(
          "sample_goal_states",
          [](const MotionPlanner& p, const PoseGoalSpec& goal, const Vector6d& start, const PlannerSettings& settings,
             int count, unsigned seed) { return toRows(p.sampleGoalStates(goal, start, settings, count, seed)); },
          py::arg("goal"), py::arg("start_rad"), py::arg("settings"), py::arg("count"), py::arg("seed"))
      .def("base_T_tcp", [](const MotionPlanner& p, const Vector6d& q) { return Eigen::Matrix4d(p.baseTTcp(q).matrix()); },
           py::arg("q_rad"))
      .def("ee_T_tcp", [](const MotionPlanner& p) { return Eigen::Matrix4d(p.eeTTcp().matrix()); })
      .def("clear_roadmaps", &MotionPlanner::clearRoadmaps)
      .def("set_plan_seed", &MotionPlanner::setPlanSeed, py::arg("seed"))
      .def("motion_resolution", &MotionPlanner::motionResolution);
}
