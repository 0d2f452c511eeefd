// Validation of the configured parameters (one place, messages naming section, field and value, values
// written as Python writes them) and their resolution into the core's EstimatorParams. No PCL here.
#include <algorithm>
#include <charconv>
#include <set>
#include <sstream>
#include <stdexcept>

#include "rovi_vision/depth/params.hpp"
#include "rovi_vision/depth/pose_estimation.hpp"

namespace rovi_vision {
namespace depth {
namespace config {

namespace {

// The configured names of an enum's values (types.hpp), in the order the messages list them.
template <class Enum>
std::vector<std::string> names_of(const EnumNames<Enum>& table) {
  std::vector<std::string> names;
  for (const auto& [name, value] : table) names.push_back(name);
  return names;
}

const std::vector<std::string> kStages = names_of(kStageKinds);

// A double as Python's repr writes it (shortest round trip, "1.0" for integral values).
std::string repr(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto end = std::to_chars(buf, buf + sizeof(buf), v).ptr;
  std::string s(buf, end);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}
std::string repr(int v) { return std::to_string(v); }
std::string repr(const std::string& v) { return "'" + v + "'"; }

template <class T, std::size_t N>
std::string repr(const std::array<T, N>& values) {  // a tuple
  std::string s = "(";
  for (std::size_t i = 0; i < N; ++i) s += (i ? ", " : "") + repr(values[i]);
  return s + ")";
}

std::string repr(const std::vector<std::string>& values) {  // a list
  std::string s = "[";
  for (std::size_t i = 0; i < values.size(); ++i) s += (i ? ", " : "") + repr(values[i]);
  return s + "]";
}

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}

bool finite(const Vec3& v) { return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); }); }
bool nonzero(const Vec3& v) { return std::any_of(v.begin(), v.end(), [](double x) { return x != 0.0; }); }

// "<section>: <name> must be > 0" (or_equal: ">= 0"), for a finite value.
void require_above(const std::string& section, const char* name, double value, bool or_equal = false) {
  const bool ok = std::isfinite(value) && (or_equal ? value >= 0.0 : value > 0.0);
  require(ok, section + ": " + name + " must be " + (or_equal ? ">=" : ">") + " 0, got " + repr(value));
}

void require_one_of(const std::string& section, const char* name, const std::string& value,
                    const std::vector<std::string>& options) {
  require(std::find(options.begin(), options.end(), value) != options.end(),
          section + ": " + name + " must be one of " + repr(options) + ", got " + repr(value));
}

// The value of a validated name.
template <class Enum>
Enum enum_of(const std::string& name, const EnumNames<Enum>& table) {
  return std::find_if(table.begin(), table.end(), [&name](const auto& entry) { return entry.first == name; })->second;
}

}  // namespace

void validate(const CropBoxParams& p) {
  require(finite(p.min_xyz_m) && finite(p.max_xyz_m), "crop_box: min/max_xyz_m must be finite");
  bool below = true;
  for (std::size_t i = 0; i < 3; ++i) below = below && p.min_xyz_m[i] < p.max_xyz_m[i];
  require(below, "crop_box: min_xyz_m " + repr(p.min_xyz_m) + " must be below max_xyz_m " + repr(p.max_xyz_m));
}

void validate(const VoxelGridParams&) {}

void validate(const OutlierParams& p) {
  require(p.mean_k >= 1, "outlier_removal: mean_k must be >= 1, got " + repr(p.mean_k));
  require_above("outlier_removal", "stddev_mul", p.stddev_mul);
}

void validate(const PlaneParams& p) {
  require_above("plane_removal", "distance_voxels", p.distance_voxels);
  require(p.max_iterations >= 1, "plane_removal: max_iterations must be >= 1");
  require(finite(p.axis) && nonzero(p.axis),
          "plane_removal: axis must be a finite non-zero 3-vector, got " + repr(p.axis));
  require(std::isfinite(p.eps_angle_rad) && p.eps_angle_rad >= 0.0 && p.eps_angle_rad < M_PI / 2,
          "plane_removal: eps_angle_rad must be in [0, pi/2), got " + repr(p.eps_angle_rad));
  require(p.min_inliers >= 3, "plane_removal: min_inliers must be >= 3");
  require_above("plane_removal", "noise_band_m", p.noise_band_m, true);
  require_above("plane_removal", "noise_distance_k", p.noise_distance_k, true);
}

void validate(const PreprocessParams& p) {
  std::vector<std::string> unknown;
  for (const auto& stage : p.order) {
    if (std::find(kStages.begin(), kStages.end(), stage) == kStages.end()) unknown.push_back(stage);
  }
  require(unknown.empty(), "preprocess: unknown stage(s) " + repr(unknown) + "; stages are " + repr(kStages));
  require(std::set<std::string>(p.order.begin(), p.order.end()).size() == p.order.size(),
          "preprocess: a stage appears twice in " + repr(p.order));
  validate(p.crop_box);
  validate(p.voxel_grid);
  validate(p.outlier_removal);
  validate(p.plane_removal);
}

void validate(const FeatureParams& p) {
  require_one_of("features", "descriptor", p.descriptor, names_of(kDescriptorKinds));
  require_above("features", "normal_radius_voxels", p.normal_radius_voxels);
  require_above("features", "feature_radius_voxels", p.feature_radius_voxels);
  require(finite(p.viewpoint_xyz_m),
          "features: viewpoint_xyz_m must be 3 finite values, got " + repr(p.viewpoint_xyz_m));
  require_above("features", "keypoint_leaf_voxels", p.keypoint_leaf_voxels, true);
  require(p.max_correspondences >= 0, "features: max_correspondences must be an integer >= 0 (0: all), got " +
                                          repr(p.max_correspondences));
}

void validate(const RansacParams& p) {
  require(p.max_iterations >= 1, "ransac: max_iterations must be >= 1");
  require(std::isfinite(p.confidence) && p.confidence > 0.0 && p.confidence < 1.0,
          "ransac: confidence must be in (0, 1)");
  require_above("ransac", "inlier_voxels", p.inlier_voxels);
  const double lo = p.edge_ratio_range[0], hi = p.edge_ratio_range[1];
  require(std::isfinite(lo) && std::isfinite(hi) && 0.0 < lo && lo <= 1.0 && 1.0 <= hi,
          "ransac: edge_ratio_range must satisfy 0 < lo <= 1 <= hi, got " + repr(p.edge_ratio_range));
  require_above("ransac", "min_edge_voxels", p.min_edge_voxels, true);
  require_above("ransac", "max_tilt_rad", p.max_tilt_rad, true);
  require(finite(p.up_axis) && nonzero(p.up_axis),
          "ransac: up_axis must be a finite non-zero 3-vector, got " + repr(p.up_axis));
  require(p.batch_iterations >= 1, "ransac: batch_iterations must be >= 1");
}

void validate(const IcpParams& p) {
  require_one_of("icp", "method", p.method, names_of(kIcpMethods));
  require_above("icp", "max_correspondence_voxels", p.max_correspondence_voxels);
  require(p.max_iterations >= 1, "icp: max_iterations must be >= 1");
  require_above("icp", "transformation_epsilon", p.transformation_epsilon, true);
  require_above("icp", "leaf_voxels", p.leaf_voxels, true);
  require_above("icp", "normal_radius_voxels", p.normal_radius_voxels);
  require(std::isfinite(p.visible_min_cos) && p.visible_min_cos >= -1.0 && p.visible_min_cos < 1.0,
          "icp: visible_min_cos must be in [-1, 1), got " + repr(p.visible_min_cos));
  require_above("icp", "mixture_min_sigma_voxels", p.mixture_min_sigma_voxels, true);
  require(p.mixture_max_iterations >= 1,
          "icp: mixture_max_iterations must be an integer >= 1, got " + repr(p.mixture_max_iterations));
  require(p.whole_model_yaw_iterations >= 0,
          "icp: whole_model_yaw_iterations must be an integer >= 0, got " + repr(p.whole_model_yaw_iterations));
}

void validate(const UprightParams& p) {
  require(p.yaw_starts >= 1, "upright: yaw_starts must be an integer >= 1, got " + repr(p.yaw_starts));
  require(std::isfinite(p.yaw_start_step_rad), "upright: yaw_start_step_rad must be finite");
  const std::pair<const char*, int> counts[] = {{"yaw_search_starts", p.yaw_search_starts},
                                                {"coarse_iterations", p.coarse_iterations},
                                                {"coarse_max_points", p.coarse_max_points}};
  for (const auto& [name, value] : counts) {
    require(value >= 0, std::string("upright: ") + name + " must be an integer >= 0, got " + repr(value));
  }
  require(p.refine_candidates >= 1,
          "upright: refine_candidates must be an integer >= 1, got " + repr(p.refine_candidates));
}

void validate(const ClusterParams& p) {
  require_above("cluster", "tolerance_voxels", p.tolerance_voxels);
  require_above("cluster", "tolerance_k", p.tolerance_k, true);
  require(p.min_points >= 1, "cluster: min_points must be an integer >= 1, got " + repr(p.min_points));
  require(p.max_clusters >= 1, "cluster: max_clusters must be an integer >= 1, got " + repr(p.max_clusters));
  require_above("cluster", "max_spread_k", p.max_spread_k);
  require_above("cluster", "height_margin_m", p.height_margin_m, true);
}

void validate(const NoiseAdaptationParams& p) {
  require_above("noise", "leaf_k", p.leaf_k, true);
  require_above("noise", "inlier_k", p.inlier_k, true);
  require_above("noise", "rmse_k", p.rmse_k, true);
  require_above("noise", "icp_k", p.icp_k, true);
}

void validate(const AcceptanceParams& p) {
  require(p.min_scene_points >= 3, "acceptance: min_scene_points must be >= 3");
  require(std::isfinite(p.min_fitness) && p.min_fitness >= 0.0 && p.min_fitness <= 1.0,
          "acceptance: min_fitness must be in [0, 1]");
  require(p.min_inliers >= 0, "acceptance: min_inliers must be >= 0");
  require_above("acceptance", "fitness_voxels", p.fitness_voxels);
  require_above("acceptance", "max_rmse_voxels", p.max_rmse_voxels);
  require(std::isfinite(p.min_view_cos) && p.min_view_cos >= -1.0 && p.min_view_cos < 1.0,
          "acceptance: min_view_cos must be in [-1, 1)");
}

void validate(const DepthPoseParams& p) {
  require(std::isfinite(p.voxel_m) && p.voxel_m > 0.0, "voxel_m must be > 0, got " + repr(p.voxel_m));
  require(p.num_threads >= 1 && p.num_threads <= 256, "num_threads must be in [1, 256], got " + repr(p.num_threads));
  require(!p.symmetry_order || *p.symmetry_order >= 0,
          "symmetry_order must be None or >= 0 (0: continuous), got " +
              (p.symmetry_order ? repr(*p.symmetry_order) : std::string("None")));
  validate(p.preprocess);
  validate(p.features);
  validate(p.ransac);
  validate(p.icp);
  validate(p.upright);
  validate(p.cluster);
  validate(p.noise);
  validate(p.acceptance);
}

EstimatorParams resolve(const DepthPoseParams& p) {
  validate(p);
  const double v = p.voxel_m;
  EstimatorParams core;
  core.num_threads = p.num_threads;
  auto& pre = core.preprocess;
  pre.order.clear();
  for (const auto& stage : p.preprocess.order) {
    pre.order.push_back(enum_of(stage, kStageKinds));
  }
  const auto& pp = p.preprocess;
  pre.crop_box.enabled = pp.crop_box.enabled;
  pre.crop_box.min_m = to_vector3f(pp.crop_box.min_xyz_m);
  pre.crop_box.max_m = to_vector3f(pp.crop_box.max_xyz_m);
  // Each core struct is its configured struct (the unqualified names here) plus the fields derived here.
  static_cast<VoxelGridParams&>(pre.voxel_grid) = pp.voxel_grid;
  pre.voxel_grid.leaf_m = static_cast<float>(v);
  pre.outlier_removal = pp.outlier_removal;  // the same struct
  static_cast<PlaneParams&>(pre.plane_removal) = pp.plane_removal;
  pre.plane_removal.distance_m = pp.plane_removal.distance_voxels * v;
  core.model_leaf_m = static_cast<float>(v);
  const auto& f = p.features;
  static_cast<FeatureParams&>(core.features) = f;
  core.features.descriptor_kind = enum_of(f.descriptor, kDescriptorKinds);
  core.features.normal_radius_m = static_cast<float>(f.normal_radius_voxels * v);
  core.features.feature_radius_m = static_cast<float>(f.feature_radius_voxels * v);
  core.features.viewpoint_m = to_vector3f(f.viewpoint_xyz_m);
  core.features.keypoint_leaf_m = static_cast<float>(f.keypoint_leaf_voxels * v);
  const auto& r = p.ransac;
  static_cast<RansacParams&>(core.ransac) = r;
  core.ransac.inlier_distance_m = static_cast<float>(r.inlier_voxels * v);
  core.ransac.edge_ratio_min = static_cast<float>(r.edge_ratio_range[0]);
  core.ransac.edge_ratio_max = static_cast<float>(r.edge_ratio_range[1]);
  core.ransac.min_edge_m = static_cast<float>(r.min_edge_voxels * v);
  const auto& i = p.icp;
  static_cast<IcpParams&>(core.icp) = i;
  core.icp.method_kind = enum_of(i.method, kIcpMethods);
  core.icp.max_correspondence_distance_m = static_cast<float>(i.max_correspondence_voxels * v);
  core.icp.leaf_m = static_cast<float>(i.leaf_voxels * v);
  core.icp.normal_radius_m = static_cast<float>(i.normal_radius_voxels * v);
  core.icp.mixture_min_sigma_m = i.mixture_min_sigma_voxels * v;
  static_cast<UprightParams&>(core.upright) = p.upright;  // the core adds the model's symmetry period
  static_cast<ClusterParams&>(core.cluster) = p.cluster;
  core.cluster.tolerance_m = static_cast<float>(p.cluster.tolerance_voxels * v);
  core.noise = p.noise;  // the same struct
  static_cast<AcceptanceParams&>(core.acceptance) = p.acceptance;
  core.acceptance.fitness_distance_m = p.acceptance.fitness_voxels * v;
  core.acceptance.max_inlier_rmse_m = p.acceptance.max_rmse_voxels * v;
  depth::validate(core);
  return core;
}

}  // namespace config
}  // namespace depth
}  // namespace rovi_vision
