// pybind11 bindings of the depth pose-estimation core: rovi_vision._core.
// Conversions, argument names and docstrings only; no algorithm here. No PCL headers.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "rovi_vision/depth/kabsch.hpp"
#include "rovi_vision/depth/pose_estimation.hpp"

namespace py = pybind11;
using namespace rovi_vision::depth;

void bind_config_params(py::module_& m);  // params_py.cpp

namespace {

// An enum with its values under the given names, in this order (the order of __members__).
template <class Enum>
void bind_enum(py::module_& m, const char* name, const EnumNames<Enum>& values) {
  py::enum_<Enum> e(m, name);
  for (const auto& [value_name, value] : values) e.value(value_name.c_str(), value);
}

void bind_params(py::module_& m) {
  bind_enum(m, "StageKind", kStageKinds);
  bind_enum(m, "DescriptorKind", kDescriptorKinds);
  bind_enum(m, "IcpMethod", kIcpMethods);
  // Status values under the core's own names (status_name), as PoseEstimate.status reports them.
  py::enum_<Status> status(m, "Status");
  for (const Status s : {Status::found, Status::empty_input, Status::no_finite_points, Status::empty_crop,
                         Status::too_few_points, Status::no_hypothesis, Status::low_score}) {
    status.value(status_name(s), s);
  }

  py::class_<CropBoxParams>(m, "CropBoxParams", "Axis-aligned crop box in the cloud's frame [m].")
      .def(py::init<>())
      .def_readwrite("enabled", &CropBoxParams::enabled)
      .def_readwrite("min_m", &CropBoxParams::min_m)
      .def_readwrite("max_m", &CropBoxParams::max_m);
  // Each core struct is its configured struct (config.*, params_py.cpp) plus the fields resolve() derives.
  py::class_<VoxelGridParams, config::VoxelGridParams>(m, "VoxelGridParams",
                                                       "Voxel-grid downsampling (centroid per voxel).")
      .def(py::init<>())
      .def_readwrite("leaf_m", &VoxelGridParams::leaf_m);
  py::class_<PlaneParams, config::PlaneParams>(m, "PlaneParams", "RANSAC support-plane removal.")
      .def(py::init<>())
      .def_readwrite("distance_m", &PlaneParams::distance_m);
  py::class_<PreprocessParams>(m, "PreprocessParams", "The preprocessing chain: stage order and stage parameters.")
      .def(py::init<>())
      .def_readwrite("order", &PreprocessParams::order)
      .def_readwrite("crop_box", &PreprocessParams::crop_box)
      .def_readwrite("voxel_grid", &PreprocessParams::voxel_grid)
      .def_readwrite("outlier_removal", &PreprocessParams::outlier_removal)
      .def_readwrite("plane_removal", &PreprocessParams::plane_removal);
  py::class_<FeatureParams, config::FeatureParams>(m, "FeatureParams", "Normals and descriptors.")
      .def(py::init<>())
      .def_readwrite("descriptor_kind", &FeatureParams::descriptor_kind)
      .def_readwrite("normal_radius_m", &FeatureParams::normal_radius_m)
      .def_readwrite("feature_radius_m", &FeatureParams::feature_radius_m)
      .def_readwrite("spin_image_width", &FeatureParams::spin_image_width)
      .def_readwrite("viewpoint_m", &FeatureParams::viewpoint_m)
      .def_readwrite("keypoint_leaf_m", &FeatureParams::keypoint_leaf_m);
  py::class_<RansacParams, config::RansacParams>(m, "RansacParams", "Seeded multi-threaded RANSAC on 3 correspondences.")
      .def(py::init<>())
      .def_readwrite("inlier_distance_m", &RansacParams::inlier_distance_m)
      .def_readwrite("edge_ratio_min", &RansacParams::edge_ratio_min)
      .def_readwrite("edge_ratio_max", &RansacParams::edge_ratio_max)
      .def_readwrite("min_edge_m", &RansacParams::min_edge_m);
  py::class_<IcpParams, config::IcpParams>(m, "IcpParams", "ICP refinement.")
      .def(py::init<>())
      .def_readwrite("method_kind", &IcpParams::method_kind)
      .def_readwrite("max_correspondence_distance_m", &IcpParams::max_correspondence_distance_m)
      .def_readwrite("leaf_m", &IcpParams::leaf_m)
      .def_readwrite("normal_radius_m", &IcpParams::normal_radius_m)
      .def_readwrite("mixture_min_sigma_m", &IcpParams::mixture_min_sigma_m);
  py::class_<UprightParams, config::UprightParams>(m, "UprightParams", "Upright prior and yaw search (resolved).")
      .def(py::init<>())
      .def_readwrite("yaw_search_period_rad", &UprightParams::yaw_search_period_rad);
  py::class_<ClusterParams, config::ClusterParams>(m, "ClusterParams",
                                                   "Euclidean clustering and the plausible-size check.")
      .def(py::init<>())
      .def_readwrite("tolerance_m", &ClusterParams::tolerance_m);
  py::class_<AcceptanceParams, config::AcceptanceParams>(m, "AcceptanceParams", "When an estimate counts as found.")
      .def(py::init<>())
      .def_readwrite("fitness_distance_m", &AcceptanceParams::fitness_distance_m)
      .def_readwrite("max_inlier_rmse_m", &AcceptanceParams::max_inlier_rmse_m);
  py::class_<EstimatorParams>(m, "EstimatorParams", "All parameters of DepthPoseEstimator (SI units).")
      .def(py::init<>())
      .def_readwrite("num_threads", &EstimatorParams::num_threads)
      .def_readwrite("preprocess", &EstimatorParams::preprocess)
      .def_readwrite("model_leaf_m", &EstimatorParams::model_leaf_m)
      .def_readwrite("features", &EstimatorParams::features)
      .def_readwrite("ransac", &EstimatorParams::ransac)
      .def_readwrite("icp", &EstimatorParams::icp)
      .def_readwrite("upright", &EstimatorParams::upright)
      .def_readwrite("cluster", &EstimatorParams::cluster)
      .def_readwrite("noise", &EstimatorParams::noise)
      .def_readwrite("acceptance", &EstimatorParams::acceptance);
  m.def("validate", &validate, py::arg("params"), "Raise ValueError naming the first invalid field.");
}

void bind_result(py::module_& m) {
  py::class_<PoseResult>(m, "PoseResult", "Outcome of DepthPoseEstimator.estimate.")
      .def_readonly("status", &PoseResult::status)
      .def_readonly("reason", &PoseResult::reason)
      .def_readonly("world_T_obj", &PoseResult::world_T_obj)
      .def_readonly("fitness", &PoseResult::fitness)
      .def_readonly("scene_inlier_ratio", &PoseResult::scene_inlier_ratio)
      .def_readonly("inlier_rmse_m", &PoseResult::inlier_rmse_m)
      .def_readonly("inliers", &PoseResult::inliers)
      .def_readonly("scene_points", &PoseResult::scene_points)
      .def_readonly("correspondences", &PoseResult::correspondences)
      .def_readonly("ransac_iterations", &PoseResult::ransac_iterations)
      .def_readonly("ransac_scored", &PoseResult::ransac_scored)
      .def_readonly("ransac_correspondence_inlier_ratio", &PoseResult::ransac_correspondence_inlier_ratio)
      .def_readonly("icp_converged", &PoseResult::icp_converged)
      .def_readonly("support_plane", &PoseResult::support_plane)
      .def_readonly("noise_sigma_m", &PoseResult::noise_sigma_m)
      .def_readonly("inlier_distance_m", &PoseResult::inlier_distance_m)
      .def_readonly("clusters", &PoseResult::clusters)
      .def_readonly("cluster_points", &PoseResult::cluster_points)
      .def_readonly("hypothesis", &PoseResult::hypothesis)
      .def_readonly("timings_s", &PoseResult::timings_s)
      .def_property_readonly("found", &PoseResult::found);
  m.def("status_name", &status_name, py::arg("status"));
}

void bind_functions(py::module_& m) {
  m.def("kabsch", &kabsch, py::arg("src"), py::arg("dst"),
        "dst_T_src (4,4): the proper rigid transform (det R = +1) minimising sum |R src_i + t - dst_i|^2.");
  m.def("remove_non_finite", &remove_non_finite, py::arg("cloud"), "Drop NaN/inf points.");
  m.def("crop_box", &crop_box, py::arg("cloud"), py::arg("params"), "Points inside the box.");
  m.def("voxel_grid", &voxel_grid, py::arg("cloud"), py::arg("params"), "Voxel centroids.");
  m.def("remove_statistical_outliers", &remove_statistical_outliers, py::arg("cloud"), py::arg("params"),
        "Statistical outlier removal.");
  m.def(
      "remove_plane",
      [](const Cloud& cloud, const PlaneParams& params) {
        Eigen::Vector4f plane;
        Cloud out = remove_plane(cloud, params, &plane);
        return py::make_tuple(out, plane);
      },
      py::arg("cloud"), py::arg("params"),
      "(kept points, plane coefficients (a, b, c, d), NaN if no plane was found).");
  m.def(
      "preprocess",
      [](const Cloud& cloud, const PreprocessParams& params) {
        std::vector<std::pair<std::string, double>> timings;
        Cloud out;
        {
          py::gil_scoped_release release;
          out = preprocess(cloud, params, &timings);
        }
        return py::make_tuple(out, timings);
      },
      py::arg("cloud"), py::arg("params"), "(preprocessed cloud, [(stage, seconds)]).");
  m.def("estimate_normals", &estimate_normals, py::arg("cloud"), py::arg("radius_m"), py::arg("viewpoint_m"),
        py::arg("orient_outward"), py::arg("num_threads") = 1, py::call_guard<py::gil_scoped_release>(),
        "Unit normals toward viewpoint_m (or away from the centroid).");
  m.def("compute_descriptors", &compute_descriptors, py::arg("cloud"), py::arg("normals"), py::arg("params"),
        py::arg("num_threads") = 1, py::call_guard<py::gil_scoped_release>(), "FPFH (N,33) or spin images (N,153).");
}

void bind_estimator(py::module_& m) {
  py::class_<DepthPoseEstimator>(m, "DepthPoseEstimator",
                                 "Model prepared once; estimate() runs the whole pipeline on a world-frame scene.")
      .def(py::init<const Cloud&, const EstimatorParams&>(), py::arg("model_xyz_obj"), py::arg("params"))
      .def("estimate", &DepthPoseEstimator::estimate, py::arg("scene_xyz_world"),
           py::call_guard<py::gil_scoped_release>(), "PoseResult for an (N,3) world-frame cloud (NaN allowed).")
      .def_property_readonly("params", &DepthPoseEstimator::params)
      .def("model_cloud", &DepthPoseEstimator::model_cloud, "The voxelised model (object frame).");
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "rovi_vision C++ core: depth-based pose estimation on PCL (private; use the rovi_vision package).";
  bind_config_params(m);  // first: the core's UprightParams derives from config.UprightParams
  // The structs the core uses as configured, under their core names too.
  for (const char* name : {"OutlierParams", "NoiseAdaptationParams"}) m.attr(name) = m.attr("config").attr(name);
  bind_params(m);
  bind_result(m);
  bind_functions(m);
  bind_estimator(m);
}
