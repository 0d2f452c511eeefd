// pybind11 bindings of rovi_planner/cartesian_trajectory.hpp: type conversions and docstrings only.
#include "rovi_planner/cartesian_trajectory.hpp"
#include "rovi_planner/joint_selection.hpp"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <stdexcept>
#include <string>

namespace py = pybind11;
using rovi_planner::CartesianTrajectory;
using rovi_planner::Interpolation;
using rovi_planner::Isometry3dVector;

namespace
{
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

Isometry3dVector to_isometries(const char* fn, const Array& a)
{
  if (a.ndim() != 3 || a.shape(1) != 4 || a.shape(2) != 4)
  {
    std::string shape = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i)
      shape += (i ? ", " : "") + std::to_string(a.shape(i));
    throw std::invalid_argument(std::string(fn) + ": waypoints must have shape (N, 4, 4), got " + shape + ")");
  }
  Isometry3dVector out(static_cast<std::size_t>(a.shape(0)));
  auto v = a.unchecked<3>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    for (py::ssize_t r = 0; r < 4; ++r)
      for (py::ssize_t c = 0; c < 4; ++c)
        out[static_cast<std::size_t>(i)].matrix()(r, c) = v(i, r, c);
  return out;
}

py::array_t<double> to_array(const Eigen::Isometry3d& T)
{
  py::array_t<double> out({4, 4});
  auto v = out.mutable_unchecked<2>();
  for (py::ssize_t r = 0; r < 4; ++r)
    for (py::ssize_t c = 0; c < 4; ++c)
      v(r, c) = T.matrix()(r, c);
  return out;
}

// (M, 16) row-major -> new (M, 4, 4) array.
py::array_t<double> to_poses(const rovi_planner::RowMatrixX16d& m)
{
  py::array_t<double> out({static_cast<py::ssize_t>(m.rows()), py::ssize_t{4}, py::ssize_t{4}});
  std::copy(m.data(), m.data() + m.size(), out.mutable_data());
  return out;
}

// CartesianTrajectory::sample() with the GIL released: a fine grid takes a while and touches no Python object.
rovi_planner::TrajectorySamples sample_without_gil(const CartesianTrajectory& self, double dt_s)
{
  py::gil_scoped_release release;
  return self.sample(dt_s);
}
}  // namespace

PYBIND11_MODULE(_core, m)
{
  m.doc() = "C++ core of rovi_planner (KDL Cartesian trajectories). Use the rovi_planner package, not this module.";
  m.attr("RIGID_TOLERANCE") = rovi_planner::kRigidTolerance;

  py::enum_<Interpolation>(m, "Interpolation", "How the waypoints are joined.")
      .value("LINEAR", Interpolation::Linear, "straight lines, one trapezoidal profile each, stop at every waypoint")
      .value("ROUNDED", Interpolation::Rounded, "lines blended by arcs, one trapezoidal profile over the whole path");

  py::class_<CartesianTrajectory>(m, "CartesianTrajectory",
                                  "An immutable KDL Cartesian trajectory of a frame (ee or tcp) in a fixed frame (the "
                                  "base). Build it with traj_lin() or traj_par().")
      .def_property_readonly("interpolation", &CartesianTrajectory::interpolation)
      .def_property_readonly("duration_s", &CartesianTrajectory::duration_s, "duration [s]")
      .def_property_readonly("path_length_m", &CartesianTrajectory::path_length_m,
                             "KDL path length [m]: per line max(distance, eq_radius * rotation angle)")
      .def_property_readonly("segment_end_times_s", &CartesianTrajectory::segment_end_times_s,
                             "end time of each trajectory segment [s] (one per waypoint pair for traj_lin)")
      .def_property_readonly(
          "waypoints",
          [](const CartesianTrajectory& self) {
            const auto& w = self.waypoints();
            py::array_t<double> out({static_cast<py::ssize_t>(w.size()), py::ssize_t{4}, py::ssize_t{4}});
            auto v = out.mutable_unchecked<3>();
            for (py::ssize_t i = 0; i < v.shape(0); ++i)
              for (py::ssize_t r = 0; r < 4; ++r)
                for (py::ssize_t c = 0; c < 4; ++c)
                  v(i, r, c) = w[static_cast<std::size_t>(i)].matrix()(r, c);
            return out;
          },
          "the waypoints as given, (N, 4, 4)")
      .def_property_readonly("v_max", &CartesianTrajectory::v_max, "velocity limit [m/s]")
      .def_property_readonly("a_max", &CartesianTrajectory::a_max, "acceleration limit [m/s^2]")
      .def_property_readonly("corner_radius", &CartesianTrajectory::corner_radius, "corner radius [m] (0 for linear)")
      .def_property_readonly("eq_radius", &CartesianTrajectory::eq_radius, "equivalent radius [m/rad]")
      .def_property_readonly("build_time_s", &CartesianTrajectory::build_time_s,
                             "time the C++ construction took [s] (steady clock)")
      .def(
          "pose", [](const CartesianTrajectory& self, double t_s) { return to_array(self.pose(t_s)); }, py::arg("t_s"),
          "pose (4, 4) at t_s; outside [0, duration_s] the end poses are held")
      .def("twist", &CartesianTrajectory::twist, py::arg("t_s"),
           "twist (6,) = (vx, vy, vz, wx, wy, wz) at t_s, in the base frame, reference point at the moving frame")
      .def("acc", &CartesianTrajectory::acc, py::arg("t_s"), "time derivative of twist(t_s), (6,)")
      .def("num_samples", &CartesianTrajectory::num_samples, py::arg("dt_s"),
           "number of samples sample(dt_s) returns")
      .def(
          "sample",
          [](const CartesianTrajectory& self, double dt_s) {
            const rovi_planner::TrajectorySamples s = sample_without_gil(self, dt_s);
            return py::make_tuple(s.t_s, to_poses(s.base_T));
          },
          py::arg("dt_s"),
          "(times (M,), poses (M, 4, 4)) on the grid 0, dt_s, 2 dt_s, ... plus the end time (the last step may be "
          "shorter)")
      .def(
          "sample_states",
          [](const CartesianTrajectory& self, double dt_s) {
            const rovi_planner::TrajectorySamples s = sample_without_gil(self, dt_s);
            return py::make_tuple(s.t_s, to_poses(s.base_T), s.twist, s.acc);
          },
          py::arg("dt_s"), "(times (M,), poses (M, 4, 4), twists (M, 6), accelerations (M, 6)) on sample()'s grid")
      .def("__repr__", [](const CartesianTrajectory& self) {
        return std::string("CartesianTrajectory(") +
               (self.interpolation() == Interpolation::Linear ? "linear" : "rounded") +
               ", waypoints=" + std::to_string(self.waypoints().size()) +
               ", duration_s=" + std::to_string(self.duration_s()) +
               ", path_length_m=" + std::to_string(self.path_length_m()) + ")";
      });

  m.def(
      "traj_lin",
      [](const Array& waypoints, double v_max, double a_max, double eq_radius) {
        return CartesianTrajectory::linear(to_isometries("traj_lin", waypoints), v_max, a_max, eq_radius);
      },
      py::arg("waypoints"), py::arg("v_max"), py::arg("a_max"), py::arg("eq_radius"),
      "Linear segments (KDL::Path_Line, single-axis rotation) with one trapezoidal profile each.");
  m.def(
      "traj_par",
      [](const Array& waypoints, double v_max, double a_max, double corner_radius, double eq_radius) {
        return CartesianTrajectory::rounded(to_isometries("traj_par", waypoints), v_max, a_max, corner_radius,
                                            eq_radius);
      },
      py::arg("waypoints"), py::arg("v_max"), py::arg("a_max"), py::arg("corner_radius"), py::arg("eq_radius"),
      "A KDL::Path_RoundedComposite with one trapezoidal profile.");

  m.def(
      "select_nearest",
      [](const Array& solutions, const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>& counts,
         const Eigen::VectorXd& q0) {
        if (solutions.ndim() != 3 || counts.ndim() != 1)
          throw std::invalid_argument("select_nearest: solutions must be (N, K, dof) and counts (N,)");
        const Eigen::Map<const rovi_planner::RowMatrixXd> sols(solutions.data(), solutions.shape(0),
                                                               solutions.shape(1) * solutions.shape(2));
        const Eigen::Map<const Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1>> n(counts.data(), counts.shape(0));
        if (solutions.shape(2) != q0.size())
          throw std::invalid_argument("select_nearest: solutions have " + std::to_string(solutions.shape(2)) +
                                      " joints, q0 has " + std::to_string(q0.size()));
        rovi_planner::NearestSelection s;
        {
          py::gil_scoped_release release;
          s = rovi_planner::select_nearest(sols, n, q0);
        }
        return py::make_tuple(s.q, s.unreachable);
      },
      py::arg("solutions"), py::arg("counts"), py::arg("q0"),
      "Nearest-solution rule: (q (N, dof) with NaN rows where unreachable, unreachable indices) from IK solution "
      "sets (N, K, dof) (NaN-padded), their counts (N,) and the start joints q0.");
}
