// pybind11 bindings of rovi_vision/depth/params.hpp: the configured parameters, bound directly as
// rovi_vision._core.config.* (re-exported as rovi_vision.DepthPoseParams, RansacParams, ...).
// Conversions, names and docstrings only; validation lives in the core (config_params.cpp).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "rovi_vision/depth/params.hpp"
#include "rovi_vision/depth/types.hpp"

namespace py = pybind11;
namespace config = rovi_vision::depth::config;

namespace {

// Keyword construction (DepthPoseParams(voxel_m=0.008)), copies, validate() and the field order.
template <class T>
py::class_<T> params_class(py::module_& m, const char* name, const char* doc) {
  py::class_<T> c(m, name, doc);
  c.def(py::init([](const py::kwargs& kwargs) {
          py::object self = py::cast(T{});
          for (const auto& item : kwargs) py::setattr(self, item.first, item.second);  // unknown: AttributeError
          return self.cast<T>();
        }),
        "Defaults, then the given fields.")
      .def("__copy__", [](const T& self) { return T(self); })
      .def("__deepcopy__", [](const T& self, const py::dict&) { return T(self); }, py::arg("memo"))
      .def("validate", [](const T& self) { config::validate(self); },
           "Raise ValueError naming section, field and value of the first invalid field.");
  return c;
}

}  // namespace

void bind_config_params(py::module_& parent) {
  py::module_ m = parent.def_submodule("config", "The depth pipeline's parameters as configured (voxel units).");
  using namespace config;
  params_class<CropBoxParams>(m, "CropBoxParams",
                              "Keep the world-frame points inside [min_xyz_m, max_xyz_m] (default: the pick area).")
      .def_readwrite("enabled", &CropBoxParams::enabled, "bool")
      .def_readwrite("min_xyz_m", &CropBoxParams::min_xyz_m, "(x, y, z) [m], world frame; below max_xyz_m")
      .def_readwrite("max_xyz_m", &CropBoxParams::max_xyz_m, "(x, y, z) [m], world frame");
  params_class<VoxelGridParams>(m, "VoxelGridParams", "Voxel-grid downsampling of the scene at one voxel.")
      .def_readwrite("enabled", &VoxelGridParams::enabled, "bool");
  params_class<OutlierParams>(m, "OutlierParams", "Statistical outlier removal (report §4.1).")
      .def_readwrite("enabled", &OutlierParams::enabled, "bool")
      .def_readwrite("mean_k", &OutlierParams::mean_k, "neighbours, >= 1")
      .def_readwrite("stddev_mul", &OutlierParams::stddev_mul, "standard deviations, > 0");
  params_class<PlaneParams>(m, "PlaneParams", "RANSAC support-plane removal and the plane's noise estimate.")
      .def_readwrite("enabled", &PlaneParams::enabled, "bool")
      .def_readwrite("distance_voxels", &PlaneParams::distance_voxels, "removal band [voxels], > 0")
      .def_readwrite("max_iterations", &PlaneParams::max_iterations, ">= 1")
      .def_readwrite("axis", &PlaneParams::axis, "expected plane normal, finite non-zero 3-vector")
      .def_readwrite("eps_angle_rad", &PlaneParams::eps_angle_rad, "normal tolerance [rad], in [0, pi/2)")
      .def_readwrite("remove_below", &PlaneParams::remove_below, "bool: also remove everything below the plane")
      .def_readwrite("min_inliers", &PlaneParams::min_inliers, ">= 3")
      .def_readwrite("noise_band_m", &PlaneParams::noise_band_m, "[m], >= 0 (0: no noise estimate)")
      .def_readwrite("noise_distance_k", &PlaneParams::noise_distance_k, "band in noise sigmas, >= 0");
  params_class<PreprocessParams>(m, "PreprocessParams", "The preprocessing chain: stage order and stage parameters.")
      .def_readwrite("order", &PreprocessParams::order,
                     "stage names, each once: crop_box, voxel_grid, outlier_removal, plane_removal")
      .def_readwrite("crop_box", &PreprocessParams::crop_box)
      .def_readwrite("voxel_grid", &PreprocessParams::voxel_grid)
      .def_readwrite("outlier_removal", &PreprocessParams::outlier_removal)
      .def_readwrite("plane_removal", &PreprocessParams::plane_removal);
  params_class<FeatureParams>(m, "FeatureParams", "Normals and descriptors (FPFH or spin images) at keypoints.")
      .def_readwrite("descriptor", &FeatureParams::descriptor, "'fpfh' or 'spin_image'")
      .def_readwrite("normal_radius_voxels", &FeatureParams::normal_radius_voxels, "[voxels], > 0")
      .def_readwrite("feature_radius_voxels", &FeatureParams::feature_radius_voxels, "[voxels], > 0")
      .def_readwrite("viewpoint_xyz_m", &FeatureParams::viewpoint_xyz_m, "sensor origin (x, y, z) [m], world frame")
      .def_readwrite("keypoint_leaf_voxels", &FeatureParams::keypoint_leaf_voxels, "[voxels], >= 0 (0: every point)")
      .def_readwrite("max_correspondences", &FeatureParams::max_correspondences, ">= 0 (0: all)");
  params_class<RansacParams>(m, "RansacParams", "Seeded multi-threaded RANSAC on triangle-similar 3-samples.")
      .def_readwrite("max_iterations", &RansacParams::max_iterations, ">= 1")
      .def_readwrite("confidence", &RansacParams::confidence, "early-stop probability, in (0, 1)")
      .def_readwrite("inlier_voxels", &RansacParams::inlier_voxels, "[voxels], > 0")
      .def_readwrite("edge_ratio_range", &RansacParams::edge_ratio_range, "(lo, hi), 0 < lo <= 1 <= hi")
      .def_readwrite("min_edge_voxels", &RansacParams::min_edge_voxels, "[voxels], >= 0")
      .def_readwrite("max_tilt_rad", &RansacParams::max_tilt_rad, "[rad], >= 0 (>= pi: no tilt check)")
      .def_readwrite("up_axis", &RansacParams::up_axis, "world up, finite non-zero 3-vector")
      .def_readwrite("batch_iterations", &RansacParams::batch_iterations, "iterations per seeded chunk, >= 1")
      .def_readwrite("seed", &RansacParams::seed, "in [0, 2^64)");
  params_class<IcpParams>(m, "IcpParams", "ICP refinement on finer clouds.")
      .def_readwrite("enabled", &IcpParams::enabled, "bool")
      .def_readwrite("method", &IcpParams::method, "'gaussian_mixture', 'point_to_plane' or 'point_to_point'")
      .def_readwrite("max_correspondence_voxels", &IcpParams::max_correspondence_voxels, "[voxels], > 0")
      .def_readwrite("max_iterations", &IcpParams::max_iterations, ">= 1")
      .def_readwrite("transformation_epsilon", &IcpParams::transformation_epsilon, ">= 0")
      .def_readwrite("leaf_voxels", &IcpParams::leaf_voxels, "[voxels], >= 0 (0: the registration clouds)")
      .def_readwrite("normal_radius_voxels", &IcpParams::normal_radius_voxels, "[voxels], > 0")
      .def_readwrite("visible_only", &IcpParams::visible_only,
                     "bool: match the scene only to the model points facing the sensor at each hypothesis")
      .def_readwrite("visible_min_cos", &IcpParams::visible_min_cos,
                     "in [-1, 1): a model point faces the sensor when cos(normal, direction to it) exceeds this")
      .def_readwrite("mixture_min_sigma_voxels", &IcpParams::mixture_min_sigma_voxels,
                     "[voxels], >= 0: gaussian_mixture refines by EM only above this scene noise sigma")
      .def_readwrite("mixture_max_iterations", &IcpParams::mixture_max_iterations, ">= 1: EM steps at most")
      .def_readwrite("whole_model_yaw_iterations", &IcpParams::whole_model_yaw_iterations,
                     ">= 0: gaussian_mixture's point-to-plane steps on the whole model between the culled ones and the EM");
  params_class<UprightParams>(m, "UprightParams", "The upright-on-the-support-plane prior and the yaw search.")
      .def_readwrite("enabled", &UprightParams::enabled, "bool")
      .def_readwrite("on_support_plane", &UprightParams::on_support_plane, "bool: origin snapped onto the plane")
      .def_readwrite("yaw_starts", &UprightParams::yaw_starts, "ICP starts per hypothesis, >= 1")
      .def_readwrite("yaw_start_step_rad", &UprightParams::yaw_start_step_rad, "[rad], finite")
      .def_readwrite("yaw_search_starts", &UprightParams::yaw_search_starts, ">= 0 (0: no yaw search)")
      .def_readwrite("coarse_iterations", &UprightParams::coarse_iterations, ">= 0")
      .def_readwrite("coarse_max_points", &UprightParams::coarse_max_points, ">= 0 (0: all)")
      .def_readwrite("refine_candidates", &UprightParams::refine_candidates, ">= 1")
      .def_readwrite("ransac_enabled", &UprightParams::ransac_enabled, "bool");
  params_class<ClusterParams>(m, "ClusterParams", "Euclidean clustering and the plausible-size check.")
      .def_readwrite("enabled", &ClusterParams::enabled, "bool")
      .def_readwrite("tolerance_voxels", &ClusterParams::tolerance_voxels, "[voxels], > 0")
      .def_readwrite("tolerance_k", &ClusterParams::tolerance_k, "noise sigmas, >= 0")
      .def_readwrite("min_points", &ClusterParams::min_points, ">= 1")
      .def_readwrite("max_clusters", &ClusterParams::max_clusters, ">= 1")
      .def_readwrite("max_spread_k", &ClusterParams::max_spread_k, "> 0")
      .def_readwrite("height_margin_m", &ClusterParams::height_margin_m, "[m], >= 0");
  params_class<NoiseAdaptationParams>(m, "NoiseAdaptationParams", "Thresholds scaled by the plane's noise sigma.")
      .def_readwrite("enabled", &NoiseAdaptationParams::enabled, "bool")
      .def_readwrite("leaf_k", &NoiseAdaptationParams::leaf_k, "noise sigmas, >= 0")
      .def_readwrite("inlier_k", &NoiseAdaptationParams::inlier_k, "noise sigmas, >= 0")
      .def_readwrite("rmse_k", &NoiseAdaptationParams::rmse_k, "noise sigmas, >= 0")
      .def_readwrite("icp_k", &NoiseAdaptationParams::icp_k, "noise sigmas, >= 0");
  params_class<AcceptanceParams>(m, "AcceptanceParams", "When an estimate counts as found.")
      .def_readwrite("min_scene_points", &AcceptanceParams::min_scene_points, ">= 3")
      .def_readwrite("min_fitness", &AcceptanceParams::min_fitness, "share of sensor-facing model points, [0, 1]")
      .def_readwrite("fitness_voxels", &AcceptanceParams::fitness_voxels, "[voxels], > 0")
      .def_readwrite("min_inliers", &AcceptanceParams::min_inliers, ">= 0")
      .def_readwrite("max_rmse_voxels", &AcceptanceParams::max_rmse_voxels, "[voxels], > 0")
      .def_readwrite("min_view_cos", &AcceptanceParams::min_view_cos, "in [-1, 1)");
  params_class<DepthPoseParams>(m, "DepthPoseParams", "All parameters of the depth pipeline (lengths in voxels).")
      .def_readwrite("voxel_m", &DepthPoseParams::voxel_m, "the one voxel size [m], > 0")
      .def_readwrite("num_threads", &DepthPoseParams::num_threads, "in [1, 256]; results depend on seed and this")
      .def_readwrite("preprocess", &DepthPoseParams::preprocess)
      .def_readwrite("features", &DepthPoseParams::features)
      .def_readwrite("ransac", &DepthPoseParams::ransac)
      .def_readwrite("icp", &DepthPoseParams::icp)
      .def_readwrite("upright", &DepthPoseParams::upright)
      .def_readwrite("cluster", &DepthPoseParams::cluster)
      .def_readwrite("noise", &DepthPoseParams::noise)
      .def_readwrite("acceptance", &DepthPoseParams::acceptance)
      .def_readwrite("symmetry_order", &DepthPoseParams::symmetry_order,
                     "None (the model's own), 0 (continuous) or n >= 1 about z")
      .def("to_core", &resolve, "The core's EstimatorParams, every length resolved from voxel_m (validates).");
}
