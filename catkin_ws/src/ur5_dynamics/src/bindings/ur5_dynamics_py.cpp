// pybind11 bindings of the ur5_dynamics C++ core as the private module ur5_dynamics._core.
// Conversions, argument names and docstrings only; checks of sizes, NaN and rigidity are core functions that throw
// std::invalid_argument, which pybind11 raises as ValueError.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "fast_dynamics.hpp"
#include "ur5_dynamics/ur5_dynamics.hpp"
#include "ur5_dynamics/ur5_kinematics.hpp"

namespace py = pybind11;
using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RefVec = Eigen::Ref<const Eigen::VectorXd>;
using RefMat = Eigen::Ref<const RowMatrixXd>;
using Matrix4r = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

namespace {

Matrix4r to_matrix(const Eigen::Isometry3d& T) { return T.matrix(); }

py::array_t<double> solutions_array(const ur5::IkSolutions& s) {
  py::array_t<double> out({static_cast<py::ssize_t>(s.count), static_cast<py::ssize_t>(ur5::kDof)});
  auto view = out.mutable_unchecked<2>();
  for (int k = 0; k < s.count; ++k)
    for (int i = 0; i < ur5::kDof; ++i) view(k, i) = s.q[k][i];
  return out;
}

py::array_t<double> nearest_array(const Eigen::Isometry3d& T, const ur5::Vector6d& q0) {
  ur5::Vector6d q;
  if (!ur5::inv_kin_nearest(T, q0, q)) return py::array_t<double>(0);
  py::array_t<double> out(ur5::kDof);
  std::copy(q.data(), q.data() + ur5::kDof, out.mutable_data());
  return out;
}

void check_shape(const DoubleArray& a, std::initializer_list<py::ssize_t> tail, const char* what) {
  const py::ssize_t nd = static_cast<py::ssize_t>(tail.size()) + 1;
  bool ok = a.ndim() == nd;
  py::ssize_t axis = 1;
  for (py::ssize_t t : tail) ok = ok && a.shape(axis++) == t;
  if (!ok) {
    std::ostringstream msg;
    msg << what << ": expected shape (N";
    for (py::ssize_t t : tail) msg << ", " << t;
    msg << "), got (";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) msg << (i ? ", " : "") << a.shape(i);
    msg << ")";
    throw std::invalid_argument(msg.str());
  }
}

std::string item(const char* what, py::ssize_t n) { return std::string(what) + "[" + std::to_string(n) + "]"; }

// apply f(q_n) -> (rows x cols) for every row of Q (N, 6): the batch form of a per-configuration function
template <int Rows, int Cols, typename F>
py::array_t<double> map_q(const DoubleArray& Q, const char* what, F&& f) {
  check_shape(Q, {ur5::kDof}, what);
  const py::ssize_t n = Q.shape(0);
  py::array_t<double> out = Cols == 1 ? py::array_t<double>({n, static_cast<py::ssize_t>(Rows)})
                                      : py::array_t<double>({n, static_cast<py::ssize_t>(Rows),
                                                             static_cast<py::ssize_t>(Cols)});
  double* dst = out.mutable_data();
  for (py::ssize_t k = 0; k < n; ++k) {
    const std::string name = item(what, k);
    const ur5::Vector6d q = ur5::to_q(Eigen::Map<const Eigen::VectorXd>(Q.data(k, 0), ur5::kDof), name.c_str());
    const Eigen::Matrix<double, Rows, Cols, Cols == 1 ? Eigen::ColMajor : Eigen::RowMajor> r = f(q);
    std::copy(r.data(), r.data() + Rows * Cols, dst + k * Rows * Cols);
  }
  return out;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "UR5 analytic kinematics and KDL dynamics (C++ core of ur5_dynamics); use the ur5_dynamics package.";

  m.attr("DOF") = ur5::kDof;
  m.attr("MAX_SOLUTIONS") = ur5::kMaxSolutions;
  // the IK's internal position limits, exported only so that a test can compare them with the URDF's
  m.attr("IK_Q_MIN") = ur5::kQMin;
  m.attr("IK_Q_MAX") = ur5::kQMax;
  m.attr("DH") = py::dict(py::arg("d1") = ur5::Dh::d1, py::arg("a2") = ur5::Dh::a2, py::arg("a3") = ur5::Dh::a3,
                          py::arg("d4") = ur5::Dh::d4, py::arg("d5") = ur5::Dh::d5, py::arg("d6") = ur5::Dh::d6);

  m.def("fwd_kin", [](const RefVec& q) { return to_matrix(ur5::fwd_kin(ur5::to_q(q, "q"))); }, py::arg("q"),
        "Forward kinematics: the (4, 4) base_T_ee (link0 -> flange) for joint angles q (6,) in rad.");
  m.def("fwd_kin_tcp", [](const RefVec& q, const RefMat& ee_T_tcp) {
          const Eigen::Isometry3d tcp = ur5::to_pose(ee_T_tcp, "ee_T_tcp");
          return to_matrix(ur5::fwd_kin(ur5::to_q(q, "q")) * tcp);
        }, py::arg("q"), py::arg("ee_T_tcp"), "base_T_tcp = fwd_kin(q) @ ee_T_tcp.");
  m.def("fwd_kin_batch", [](const DoubleArray& Q) {
          return map_q<4, 4>(Q, "Q", [](const ur5::Vector6d& q) { return Matrix4r(ur5::fwd_kin(q).matrix()); });
        }, py::arg("Q"), "Forward kinematics of every row of Q (N, 6): base_T_ee (N, 4, 4).");
  m.def("jacobian_analytic", [](const RefVec& q) { return ur5::jacobian(ur5::to_q(q, "q")); }, py::arg("q"),
        "Geometric Jacobian (6, 6) of the flange origin from the DH frames, base coordinates, rows (v, w).");

  m.def("inv_kin", [](const RefMat& base_T_ee, const std::optional<RefVec>& q0) -> py::array_t<double> {
          const Eigen::Isometry3d T = ur5::to_pose(base_T_ee, "base_T_ee");
          if (q0) return nearest_array(T, ur5::to_q(*q0, "q0"));
          ur5::IkSolutions s;
          ur5::inv_kin(T, s);
          return solutions_array(s);
        }, py::arg("base_T_ee"), py::arg("q0") = py::none(),
        "Analytic inverse kinematics of the flange pose base_T_ee (4, 4).\n"
        "Without q0: all solutions within the joint limits, (k, 6) with k = 0..8 (k = 0: unreachable).\n"
        "With q0 (6,): the solution nearest q0 in the L2 norm, (6,), or an empty (0,) array if unreachable.\n"
        "Angles are wrapped to [-pi, pi]; at a wrist singularity q6 is 0 (or q0[5]).");
  m.def("inv_kin_tcp", [](const RefMat& base_T_tcp, const std::optional<RefVec>& q0,
                          const RefMat& ee_T_tcp) -> py::array_t<double> {
          const Eigen::Isometry3d T =
              ur5::to_pose(base_T_tcp, "base_T_tcp") * ur5::to_pose(ee_T_tcp, "ee_T_tcp").inverse();
          if (q0) return nearest_array(T, ur5::to_q(*q0, "q0"));
          ur5::IkSolutions s;
          ur5::inv_kin(T, s);
          return solutions_array(s);
        }, py::arg("base_T_tcp"), py::arg("q0"), py::arg("ee_T_tcp"),
        "inv_kin(base_T_tcp @ inv(ee_T_tcp), q0).");
  m.def("inv_kin_batch", [](const DoubleArray& Ts) {
          check_shape(Ts, {4, 4}, "Ts");
          const py::ssize_t n = Ts.shape(0);
          py::array_t<double> solutions({n, static_cast<py::ssize_t>(ur5::kMaxSolutions),
                                         static_cast<py::ssize_t>(ur5::kDof)});
          py::array_t<int> counts(n);
          double* dst = solutions.mutable_data();
          int* count = counts.mutable_data();
          std::fill(dst, dst + n * ur5::kMaxSolutions * ur5::kDof, std::numeric_limits<double>::quiet_NaN());
          ur5::IkSolutions s;
          for (py::ssize_t k = 0; k < n; ++k) {
            const std::string name = item("Ts", k);
            ur5::inv_kin(ur5::to_pose(Eigen::Map<const RowMatrixXd>(Ts.data(k, 0, 0), 4, 4), name.c_str()), s);
            count[k] = s.count;
            for (int j = 0; j < s.count; ++j)
              std::copy(s.q[j].data(), s.q[j].data() + ur5::kDof, dst + (k * ur5::kMaxSolutions + j) * ur5::kDof);
          }
          return py::make_tuple(solutions, counts);
        }, py::arg("Ts"),
        "All IK solutions for every pose of Ts (N, 4, 4): (solutions (N, 8, 6) NaN-padded, counts (N,)).");
  m.def("inv_kin_core_time", [](const DoubleArray& Ts, int repeats) {
          check_shape(Ts, {4, 4}, "Ts");
          std::vector<Eigen::Isometry3d> poses;
          for (py::ssize_t k = 0; k < Ts.shape(0); ++k)
            poses.push_back(ur5::to_pose(Eigen::Map<const RowMatrixXd>(Ts.data(k, 0, 0), 4, 4), "Ts"));
          const ur5::InvKinTiming timing = ur5::time_inv_kin(poses, repeats);
          return py::make_tuple(timing.seconds_per_pose, timing.solutions);
        }, py::arg("Ts"), py::arg("repeats") = 1,
        "Benchmark helper: C++ wall time per pose (s) of inv_kin (all solutions), and the total solution count.");

  m.def("batch_threads", &ur5::RigidBodyChain::batch_threads, py::arg("n"), py::arg("requested") = 0,
        "The number of threads a dynamics batch of n states runs on for threads=requested (0: automatic).");

  py::class_<ur5::Payload>(m, "Payload", "What hangs beyond the last arm joint, lumped in link6's frame.")
      .def_readonly("mass_kg", &ur5::Payload::mass_kg)
      .def_readonly("com_m", &ur5::Payload::com_m)
      .def_readonly("inertia_com", &ur5::Payload::inertia_com)
      .def_readonly("links", &ur5::Payload::links);

  py::class_<ur5::Dynamics> dynamics(m, "Dynamics", "UR5 dynamics from a URDF (our RNEA/CRBA on the chain KDL parses, "
                                    "KDL for the Jacobian and FK), the parts beyond the arm lumped as a payload.");
  dynamics.def(py::init([](const std::string& urdf_xml, const std::map<std::string, double>& payload_joint_positions,
                       const Eigen::Vector3d& gravity, const std::string& root_link, const std::string& flange_link) {
             ur5::DynamicsOptions options;
             options.payload_joint_positions = payload_joint_positions;
             options.gravity = gravity;
             options.root_link = root_link;
             options.flange_link = flange_link;
             return std::make_unique<ur5::Dynamics>(urdf_xml, options);
           }),
           py::arg("urdf_xml"), py::arg("payload_joint_positions") = std::map<std::string, double>(),
           py::arg("gravity") = ur5::DynamicsOptions().gravity,
           py::arg("root_link") = ur5::DynamicsOptions().root_link,
           py::arg("flange_link") = ur5::DynamicsOptions().flange_link)
      .def("coriolis", [](ur5::Dynamics& d, const RefVec& q, const RefVec& qd) {
             return d.coriolis(ur5::to_q(q, "q"), ur5::to_q(qd, "qd"));
           }, py::arg("q"), py::arg("qd"), "Coriolis matrix C(q, qd) (6, 6); C @ qd is the Coriolis torque.")
      .def("mass_kdl", [](ur5::Dynamics& d, const RefVec& q) { return d.mass_kdl(ur5::to_q(q, "q")); },
           py::arg("q"), "M(q) by KDL's ChainDynParam: the reference mass() is checked against.")
      .def("gravity_kdl", [](ur5::Dynamics& d, const RefVec& q) { return d.gravity_kdl(ur5::to_q(q, "q")); },
           py::arg("q"), "g(q) by KDL's ChainDynParam: the reference gravity() is checked against.")
      .def("coriolis_torque_kdl", [](ur5::Dynamics& d, const RefVec& q, const RefVec& qd) {
             return d.coriolis_torque_kdl(ur5::to_q(q, "q"), ur5::to_q(qd, "qd"));
           }, py::arg("q"), py::arg("qd"), "C qd by KDL's ChainDynParam: the reference coriolis_torque() is checked "
           "against.")
      .def("inverse_dynamics_kdl", [](ur5::Dynamics& d, const RefVec& q, const RefVec& qd, const RefVec& qdd) {
             return d.inverse_dynamics_kdl(ur5::to_q(q, "q"), ur5::to_q(qd, "qd"), ur5::to_q(qdd, "qdd"));
           }, py::arg("q"), py::arg("qd"), py::arg("qdd"), "RNE by KDL's ChainIdSolver_RNE: the reference "
           "inverse_dynamics() is checked against.")
      .def("mass_coriolis_gravity", [](ur5::Dynamics& d, const RefVec& q, const RefVec& qd) {
             ur5::Matrix6d M, C;
             ur5::Vector6d g;
             d.mass_coriolis_gravity(ur5::to_q(q, "q"), ur5::to_q(qd, "qd"), M, C, g);
             return py::make_tuple(M, C, g);
           }, py::arg("q"), py::arg("qd"), "(M, C, g) in one pass.")
      .def("jacobian", [](ur5::Dynamics& d, const RefVec& q) { return d.jacobian(ur5::to_q(q, "q")); },
           py::arg("q"), "Geometric Jacobian (6, 6) of the flange origin, base coordinates, rows (v, w).")
      .def("fwd_kin", [](ur5::Dynamics& d, const RefVec& q) { return to_matrix(d.fwd_kin(ur5::to_q(q, "q"))); },
           py::arg("q"), "root_T_flange (4, 4) through the KDL chain of the URDF.")
      .def("jacobian_batch", [](ur5::Dynamics& d, const DoubleArray& Q) {
             return map_q<6, 6>(Q, "Q", [&](const ur5::Vector6d& q) { return d.jacobian(q); });
           }, py::arg("Q"), "Jacobian for every row of Q (N, 6): (N, 6, 6).")
      .def_property_readonly("payload", &ur5::Dynamics::payload, "The lumped payload.")
      .def_property_readonly("joint_names", &ur5::Dynamics::joint_names)
      .def_property_readonly("gravity_vector", &ur5::Dynamics::gravity_vector);
  add_fast_dynamics(dynamics);
}
