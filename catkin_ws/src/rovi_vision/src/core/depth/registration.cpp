// Descriptor matching, seeded multi-threaded RANSAC on triangle-similar samples, ICP refinement,
// scoring, and the DepthPoseEstimator that chains them with the preprocessing stages.
#include <pcl/common/common.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/transformation_estimation_point_to_plane_lls.h>
#include <pcl/search/kdtree.h>

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>

#include "pcl_internal.hpp"
#include "rovi_vision/depth/kabsch.hpp"

namespace rovi_vision {
namespace depth {

namespace {

using internal::NormalCloud;
using internal::PointCloud;
using internal::Stopwatch;
using Timings = std::vector<std::pair<std::string, double>>;

// ---- Descriptor matching: exact nearest neighbour in descriptor space, by one matrix product. ----
// Returns, for each scene row, the index of the nearest model row (-1 where the scene row is not finite).
std::vector<int> match_descriptors(const Descriptors& scene, const Descriptors& model) {
  std::vector<int> match(static_cast<std::size_t>(scene.rows()), -1);
  if (scene.rows() == 0 || model.rows() == 0) return match;
  const Eigen::Array<bool, Eigen::Dynamic, 1> scene_ok = scene.array().isFinite().rowwise().all();
  const Eigen::Array<bool, Eigen::Dynamic, 1> model_ok = model.array().isFinite().rowwise().all();
  Descriptors s = scene;
  for (Eigen::Index i = 0; i < scene.rows(); ++i) {
    if (!scene_ok(i)) s.row(i).setZero();
  }
  Descriptors m = model;
  Eigen::VectorXf m_norm(model.rows());
  for (Eigen::Index j = 0; j < model.rows(); ++j) {
    if (!model_ok(j)) m.row(j).setZero();
    m_norm(j) = model_ok(j) ? m.row(j).squaredNorm() : std::numeric_limits<float>::infinity();
  }
  // |s - m|^2 = |s|^2 + |m|^2 - 2 s.m; |s|^2 does not change the argmin over m.
  const Eigen::MatrixXf cross = s * m.transpose();
  for (Eigen::Index i = 0; i < scene.rows(); ++i) {
    if (!scene_ok(i)) continue;
    Eigen::Index best = 0;
    (m_norm.transpose() - 2.0f * cross.row(i)).minCoeff(&best);
    if (std::isfinite(m_norm(best))) match[static_cast<std::size_t>(i)] = static_cast<int>(best);
  }
  return match;
}

// ---- The upright prior ----
// The nearest upright pose to (R, t): R turned by the smallest rotation that takes its z axis onto
// up, and, with a support plane, the origin moved along the plane normal onto the plane.
struct UprightPrior {
  bool enabled = false;
  bool has_plane = false;
  Eigen::Vector3f up = Eigen::Vector3f::UnitZ();
  Eigen::Vector4f plane = Eigen::Vector4f::Zero();

  void snap(Eigen::Matrix3f& R, Eigen::Vector3f& t) const {
    R = Eigen::Quaternionf::FromTwoVectors(R.col(2), up).toRotationMatrix() * R;
    if (has_plane) t -= (plane.head<3>().dot(t) + plane(3)) * plane.head<3>();
  }
  void snap(Eigen::Matrix4d& T) const {
    Eigen::Matrix3f R = T.topLeftCorner<3, 3>().cast<float>();
    Eigen::Vector3f t = T.topRightCorner<3, 1>().cast<float>();
    snap(R, t);
    T.topLeftCorner<3, 3>() = R.cast<double>();
    T.topRightCorner<3, 1>() = t.cast<double>();
  }
};

// ---- RANSAC ----
struct Hypothesis {
  int inliers = -1;
  long long scored = 0;  // per-thread counter, carried in the batch result
  Eigen::Matrix3f R = Eigen::Matrix3f::Identity();  // world_T_obj rotation
  Eigen::Vector3f t = Eigen::Vector3f::Zero();
};

struct RansacOutcome {
  Hypothesis best;
  int iterations = 0;
  long long scored = 0;
  double correspondence_inlier_ratio = 0.0;
};

class Ransac {
 public:
  static constexpr int kChunksPerRound = 8;
  static constexpr float kPreTiltMargin = 0.5f;  // rad
  static constexpr int kPretestPoints = 32;

  Ransac(const PointCloud& scene_world, const std::vector<std::pair<int, int>>& correspondences,
         const PointCloud& model_obj, const pcl::KdTreeFLANN<pcl::PointXYZ>& model_tree, const RansacParams& params,
         const UprightPrior& prior)
      : scene_(scene_world), corr_(correspondences), model_(model_obj), tree_(model_tree), p_(params), prior_(prior) {
    ratio_min_sq_ = p_.edge_ratio_min * p_.edge_ratio_min;
    ratio_max_sq_ = p_.edge_ratio_max * p_.edge_ratio_max;
    min_edge_sq_ = p_.min_edge_m * p_.min_edge_m;
    inlier_sq_ = p_.inlier_distance_m * p_.inlier_distance_m;
    up_ = p_.up_axis.normalized();
    min_up_cos_ = p_.max_tilt_rad >= static_cast<float>(M_PI) ? -2.0f : std::cos(p_.max_tilt_rad);
    const float pre_tilt = p_.max_tilt_rad + kPreTiltMargin;
    min_pre_up_cos_ = pre_tilt >= static_cast<float>(M_PI) ? -2.0f : std::cos(pre_tilt);
    build_compatibility();
    order_.resize(scene_.size());
    for (std::size_t i = 0; i < order_.size(); ++i) order_[i] = static_cast<int>(i);
    std::mt19937_64 shuffle_rng(p_.seed ^ 0x9e3779b97f4a7c15ull);
    std::shuffle(order_.begin(), order_.end(), shuffle_rng);
  }

  RansacOutcome run(int num_threads) const {
    RansacOutcome out;
    if (corr_.size() < 3 || scene_.empty()) return out;
    // The iterations are cut into chunks of batch_iterations, each with its own generator seeded
    // from (seed, chunk index). A round runs chunks_per_round chunks on the threads in any order,
    // each bounded only by the best of the previous rounds; the chunk bests are then merged in chunk
    // order. So the result depends on the seed alone, not on the thread count or the scheduling.
    const int chunks_per_round = kChunksPerRound;
    std::vector<Hypothesis> local(static_cast<std::size_t>(chunks_per_round));
    Hypothesis global;
    long long done = 0;
    long long chunk_index = 0;
    while (done < p_.max_iterations) {
      const long long left = p_.max_iterations - done;
      const int bound = global.inliers;
      std::vector<int> sizes(static_cast<std::size_t>(chunks_per_round), 0);
      long long planned = 0;
      for (int c = 0; c < chunks_per_round && planned < left; ++c) {
        sizes[static_cast<std::size_t>(c)] = static_cast<int>(std::min<long long>(p_.batch_iterations, left - planned));
        planned += sizes[static_cast<std::size_t>(c)];
      }
      const long long first_chunk = chunk_index;
#pragma omp parallel for num_threads(num_threads) schedule(dynamic, 1)
      for (int c = 0; c < chunks_per_round; ++c) {
        local[static_cast<std::size_t>(c)] = Hypothesis();
        if (sizes[static_cast<std::size_t>(c)] == 0) continue;
        const long long k = first_chunk + c;
        std::seed_seq seq{static_cast<std::uint32_t>(p_.seed), static_cast<std::uint32_t>(p_.seed >> 32),
                          static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(k >> 32)};
        std::mt19937_64 rng(seq);
        run_batch(rng, sizes[static_cast<std::size_t>(c)], bound, local[static_cast<std::size_t>(c)]);
      }
      chunk_index += chunks_per_round;
      done += planned;
      for (const Hypothesis& h : local) {
        out.scored += h.scored;
        if (h.inliers > global.inliers) global = h;
      }
      if (global.inliers > 0) {
        const double q = all_inlier_sample_probability(global);
        if (q >= 1.0) break;
        if (q > 0.0) {
          const double needed = std::log(1.0 - p_.confidence) / std::log(1.0 - q);
          if (static_cast<double>(done) >= needed) break;
        }
      }
    }
    out.best = global;
    out.best.scored = out.scored;
    out.iterations = static_cast<int>(std::min<long long>(done, std::numeric_limits<int>::max()));
    out.correspondence_inlier_ratio = global.inliers > 0 ? correspondence_inlier_ratio(global) : 0.0;
    return out;
  }

 private:
  Eigen::Vector3f scene_point(int i) const { return scene_[static_cast<std::size_t>(i)].getVector3fMap(); }
  Eigen::Vector3f model_point(int i) const { return model_[static_cast<std::size_t>(i)].getVector3fMap(); }

  bool similar_edge(const Eigen::Vector3f& sa, const Eigen::Vector3f& sb, const Eigen::Vector3f& ma,
                    const Eigen::Vector3f& mb) const {
    const float ds = (sa - sb).squaredNorm();
    const float dm = (ma - mb).squaredNorm();
    if (ds < min_edge_sq_ || dm < min_edge_sq_) return false;
    return ds >= ratio_min_sq_ * dm && ds <= ratio_max_sq_ * dm;
  }

  // Cheap pre-check of the upright prior before the SVD: the rotation that maps the model
  // triangle's frame onto the scene triangle's frame, with a margin for the difference to Kabsch.
  static Eigen::Matrix3f triangle_frame(const Eigen::Matrix3f& p) {
    Eigen::Matrix3f f;
    f.col(0) = (p.col(1) - p.col(0)).normalized();
    f.col(2) = f.col(0).cross(p.col(2) - p.col(0)).normalized();
    f.col(1) = f.col(2).cross(f.col(0));
    return f;
  }

  bool roughly_upright(const Eigen::Matrix3f& src, const Eigen::Matrix3f& dst) const {
    const Eigen::Matrix3f fs = triangle_frame(src);
    const Eigen::Matrix3f fd = triangle_frame(dst);
    const Eigen::Vector3f z_world = fd * (fs.transpose() * Eigen::Vector3f::UnitZ());
    return !(z_world.dot(up_) < min_pre_up_cos_);  // NaN (degenerate) passes on to kabsch3
  }

  // Probability that one guided sample consists of three inlier correspondences of h (the
  // early-stop criterion: stop once 1 - (1 - q)^iterations reaches the confidence).
  double all_inlier_sample_probability(const Hypothesis& h) const {
    std::vector<char> inlier(corr_.size(), 0);
    for (std::size_t i = 0; i < corr_.size(); ++i) {
      inlier[i] = (h.R * model_point(corr_[i].second) + h.t - scene_point(corr_[i].first)).squaredNorm() < inlier_sq_;
    }
    double q = 0.0;
    for (int a : starts_) {
      if (!inlier[static_cast<std::size_t>(a)]) continue;
      const std::vector<int>& list = partners_[static_cast<std::size_t>(a)];
      double k = 0.0;
      for (int b : list) k += inlier[static_cast<std::size_t>(b)];
      const double d = static_cast<double>(list.size());
      q += (k / d) * (k / d);  // b and c inliers (and then mostly compatible with each other)
    }
    return q / static_cast<double>(starts_.size());
  }

  double correspondence_inlier_ratio(const Hypothesis& h) const {
    std::size_t n = 0;
    for (const auto& c : corr_) {
      if ((h.R * model_point(c.second) + h.t - scene_point(c.first)).squaredNorm() < inlier_sq_) ++n;
    }
    return static_cast<double>(n) / static_cast<double>(corr_.size());
  }

  // Number of scene points with a model point within the inlier distance (kd-tree), visiting the
  // points in a fixed shuffled order. Returns early, with a value <= bound, when the hypothesis
  // cannot or very likely will not beat bound (a sequential test on growing prefixes).
  int count_inliers(const Hypothesis& h, int bound, pcl::Indices& index, std::vector<float>& sq_dist) const {
    const Eigen::Matrix3f Rt = h.R.transpose();
    const Eigen::Vector3f t_obj = -(Rt * h.t);
    const int n = static_cast<int>(order_.size());
    int inliers = 0;
    pcl::PointXYZ q;
    for (int i = 0; i < n; ++i) {
      if (inliers + (n - i) <= bound) return inliers;
      // Sequential test every kPretestPoints points: fewer than half the inliers that the best
      // hypothesis averages over the same number of points.
      if (i > 0 && i % kPretestPoints == 0 && 2LL * inliers * n < static_cast<long long>(bound) * i) {
        return std::min(inliers, bound);
      }
      q.getVector3fMap() = Rt * scene_point(order_[static_cast<std::size_t>(i)]) + t_obj;
      if (tree_.nearestKSearch(q, 1, index, sq_dist) > 0 && sq_dist[0] < inlier_sq_) ++inliers;
    }
    return inliers;
  }

  // Pairwise triangle-edge compatibility of the correspondences: (i, j) is compatible when both
  // edge lengths exceed min_edge and their ratio is within [edge_ratio_min, edge_ratio_max]. A
  // sample is drawn as a random first correspondence a and two distinct compatible partners b, c
  // of a, and kept if (b, c) is compatible too: exactly the triangle-similarity test on all three
  // edges, but without drawing the many triples that would fail it.
  void build_compatibility() {
    const int n = static_cast<int>(corr_.size());
    words_ = (n + 63) / 64;
    bits_.assign(static_cast<std::size_t>(n) * words_, 0);
    partners_.assign(static_cast<std::size_t>(n), {});
#pragma omp parallel for schedule(dynamic, 16)
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3f si = scene_point(corr_[i].first);
      const Eigen::Vector3f mi = model_point(corr_[i].second);
      auto& list = partners_[static_cast<std::size_t>(i)];
      for (int j = 0; j < n; ++j) {
        if (j == i || corr_[i].second == corr_[j].second) continue;
        if (similar_edge(si, scene_point(corr_[j].first), mi, model_point(corr_[j].second))) {
          bits_[static_cast<std::size_t>(i) * words_ + j / 64] |= (std::uint64_t{1} << (j % 64));
          list.push_back(j);
        }
      }
    }
    for (int i = 0; i < n; ++i) {
      if (partners_[static_cast<std::size_t>(i)].size() >= 2) starts_.push_back(i);
    }
  }

  bool compatible(int i, int j) const {
    return (bits_[static_cast<std::size_t>(i) * words_ + j / 64] >> (j % 64)) & 1u;
  }

  void run_batch(std::mt19937_64& rng, int iterations, int global_bound, Hypothesis& best) const {
    best = Hypothesis();
    long long scored = 0;
    if (starts_.empty()) return;
    std::uniform_int_distribution<std::size_t> pick_start(0, starts_.size() - 1);
    pcl::Indices index(1);
    std::vector<float> sq_dist(1);
    Eigen::Matrix3f src, dst;
    for (int it = 0; it < iterations; ++it) {
      const int a = starts_[pick_start(rng)];
      const std::vector<int>& list = partners_[static_cast<std::size_t>(a)];
      std::uniform_int_distribution<std::size_t> pick(0, list.size() - 1);
      const int b = list[pick(rng)];
      const int c = list[pick(rng)];
      if (b == c || !compatible(b, c)) continue;  // the third edge of the similar triangle
      const auto& ca = corr_[static_cast<std::size_t>(a)];
      const auto& cb = corr_[static_cast<std::size_t>(b)];
      const auto& cc = corr_[static_cast<std::size_t>(c)];
      dst.col(0) = scene_point(ca.first);
      dst.col(1) = scene_point(cb.first);
      dst.col(2) = scene_point(cc.first);
      src.col(0) = model_point(ca.second);
      src.col(1) = model_point(cb.second);
      src.col(2) = model_point(cc.second);
      if (min_pre_up_cos_ > -1.5f && !roughly_upright(src, dst)) continue;
      Hypothesis h;
      if (!kabsch3(src, dst, h.R, h.t)) continue;
      if (h.R.col(2).dot(up_) < min_up_cos_) continue;  // upright prior
      // The sample itself must be consistent with its own transform.
      bool consistent = true;
      for (int k = 0; k < 3 && consistent; ++k) {
        consistent = (h.R * src.col(k) + h.t - dst.col(k)).squaredNorm() < inlier_sq_;
      }
      if (!consistent) continue;
      if (prior_.enabled) prior_.snap(h.R, h.t);
      ++scored;
      h.inliers = count_inliers(h, std::max(best.inliers, global_bound), index, sq_dist);
      if (h.inliers > best.inliers && h.inliers > global_bound) best = h;
    }
    best.scored = scored;
  }

  std::vector<std::uint64_t> bits_;
  int words_ = 0;
  std::vector<std::vector<int>> partners_;
  std::vector<int> starts_;
  std::vector<int> order_;  // scene points in a fixed shuffled order for scoring
  const PointCloud& scene_;
  const std::vector<std::pair<int, int>>& corr_;
  const PointCloud& model_;
  const pcl::KdTreeFLANN<pcl::PointXYZ>& tree_;
  const RansacParams& p_;
  const UprightPrior& prior_;
  float ratio_min_sq_, ratio_max_sq_, min_edge_sq_, inlier_sq_, min_up_cos_, min_pre_up_cos_;
  Eigen::Vector3f up_;
};

// Nearest rotation (det +1) to a numerically rotation-like matrix.
Eigen::Matrix4d orthonormalised(const Eigen::Matrix4d& T) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(T.topLeftCorner<3, 3>(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0.0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) = -U.col(2);
    R = U * svd.matrixV().transpose();
  }
  Eigen::Matrix4d out = Eigen::Matrix4d::Identity();
  out.topLeftCorner<3, 3>() = R;
  out.topRightCorner<3, 1>() = T.topRightCorner<3, 1>();
  return out;
}

std::string format_vector(const Eigen::Vector3f& v) {
  std::ostringstream s;
  s.precision(3);
  s << std::fixed << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

pcl::PointCloud<pcl::PointNormal>::Ptr with_normals(const PointCloud& cloud, const NormalCloud* normals) {
  pcl::PointCloud<pcl::PointNormal>::Ptr out(new pcl::PointCloud<pcl::PointNormal>);
  out->resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    (*out)[i].getVector3fMap() = cloud[i].getVector3fMap();
    if (normals) {
      (*out)[i].getNormalVector3fMap() = (*normals)[i].getNormalVector3fMap();
    } else {
      (*out)[i].getNormalVector3fMap().setZero();
    }
    (*out)[i].curvature = 0.0f;
  }
  return out;
}


// ICP over x, y and the yaw about the object's z axis (the upright prior), plus z when z_free, in the
// object frame: the scene points (object frame) are matched to the fine model, and each iteration
// solves for the correction D = [Rz(yaw), (x, y, z)] that moves them onto it: exactly by 2-D
// Procrustes (point-to-point) or linearised (point-to-plane). Returns false with fewer than three
// matches; delta receives obj'_T_obj (as PCL's final transformation).
bool upright_icp(const PointCloud& source_obj, const pcl::PointCloud<pcl::PointNormal>& model,
                 const pcl::search::KdTree<pcl::PointNormal>& tree, const IcpParams& ip, float max_distance_m,
                 bool z_free, Eigen::Matrix4d& delta) {
  delta.setIdentity();
  const float max_sq = max_distance_m * max_distance_m;
  pcl::Indices index(1);
  std::vector<float> sq_dist(1);
  std::vector<Eigen::Vector3d> q, m, n;
  bool any = false;
  for (int it = 0; it < ip.max_iterations; ++it) {
    q.clear();
    m.clear();
    n.clear();
    const Eigen::Matrix3d R = delta.topLeftCorner<3, 3>();
    const Eigen::Vector3d t = delta.topRightCorner<3, 1>();
    pcl::PointNormal query;
    for (const auto& p : source_obj) {
      const Eigen::Vector3d qi = R * p.getVector3fMap().cast<double>() + t;
      query.getVector3fMap() = qi.cast<float>();
      if (tree.nearestKSearch(query, 1, index, sq_dist) < 1 || sq_dist[0] > max_sq) continue;
      const auto& mi = model[static_cast<std::size_t>(index[0])];
      q.push_back(qi);
      m.push_back(mi.getVector3fMap().cast<double>());
      n.push_back(mi.getNormalVector3fMap().cast<double>());
    }
    if (q.size() < 3) return any;
    double yaw = 0.0;
    Eigen::Vector3d dt = Eigen::Vector3d::Zero();
    const double count = static_cast<double>(q.size());
    if (ip.method == IcpMethod::point_to_point) {
      Eigen::Vector3d cq = Eigen::Vector3d::Zero(), cm = Eigen::Vector3d::Zero();
      for (std::size_t i = 0; i < q.size(); ++i) {
        cq += q[i];
        cm += m[i];
      }
      cq /= count;
      cm /= count;
      double sxx = 0.0, sxy = 0.0;  // sum of dot and cross products of the centred xy coordinates
      for (std::size_t i = 0; i < q.size(); ++i) {
        const Eigen::Vector2d a = (q[i] - cq).head<2>(), b = (m[i] - cm).head<2>();
        sxx += a.dot(b);
        sxy += a.x() * b.y() - a.y() * b.x();
      }
      yaw = std::atan2(sxy, sxx);
      const Eigen::Matrix2d R2 = Eigen::Rotation2Dd(yaw).toRotationMatrix();
      dt.head<2>() = cm.head<2>() - R2 * cq.head<2>();
      if (z_free) dt.z() = cm.z() - cq.z();
    } else {
      const int k = z_free ? 4 : 3;  // unknowns x, y, yaw (, z)
      Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
      Eigen::Vector4d b = Eigen::Vector4d::Zero();
      for (std::size_t i = 0; i < q.size(); ++i) {
        if (!n[i].allFinite()) continue;
        const Eigen::Vector4d J(n[i].x(), n[i].y(), n[i].y() * q[i].x() - n[i].x() * q[i].y(), n[i].z());
        const double r = n[i].dot(q[i] - m[i]);
        A += J * J.transpose();
        b += J * r;
      }
      const Eigen::MatrixXd Ak = A.topLeftCorner(k, k) + 1e-9 * Eigen::MatrixXd::Identity(k, k);
      const Eigen::VectorXd x = -Ak.ldlt().solve(b.head(k));
      if (!x.allFinite()) return any;
      dt.x() = x(0);
      dt.y() = x(1);
      yaw = x(2);
      if (z_free) dt.z() = x(3);
    }
    Eigen::Matrix4d step = Eigen::Matrix4d::Identity();
    step.topLeftCorner<3, 3>() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    step.topRightCorner<3, 1>() = dt;
    delta = step * delta;
    any = true;
    if (dt.squaredNorm() + yaw * yaw < ip.transformation_epsilon) break;
  }
  return any;
}
}  // namespace

// ---- DepthPoseEstimator ----

struct DepthPoseEstimator::Impl {
  EstimatorParams params;
  PointCloud::Ptr model;           // voxelised, object frame
  NormalCloud::Ptr model_normals;  // outward
  Descriptors model_descriptors;
  pcl::KdTreeFLANN<pcl::PointXYZ> model_tree;
  pcl::PointCloud<pcl::PointNormal>::Ptr model_fine;  // ICP target
  pcl::search::KdTree<pcl::PointNormal>::Ptr model_fine_tree;

  PoseResult estimate(const Cloud& scene) const;
  void refine(const internal::PreprocessTrace& trace, const UprightPrior& prior, float max_distance_m,
              Eigen::Matrix4d& world_T_obj, PoseResult& result) const;
  // The leaf of the finer scene: icp.leaf_m, grown to the noise sigma (finer cells would only keep noise).
  float fine_leaf_m(const internal::PreprocessTrace& trace) const {
    if (!(params.icp.leaf_m > 0.0f) || !params.noise.enabled || !std::isfinite(trace.noise_sigma_m)) {
      return params.icp.leaf_m;
    }
    return std::max(params.icp.leaf_m, static_cast<float>(trace.noise_sigma_m));
  }
  PointCloud::Ptr fine_scene_near(const internal::PreprocessTrace& trace, const Eigen::Matrix4d& world_T_obj,
                                  float margin_m) const;
  void score(const PointCloud::ConstPtr& scene, const Eigen::Matrix4d& world_T_obj, float inlier_m,
             const internal::PreprocessTrace& trace, PoseResult& result) const;
};

DepthPoseEstimator::DepthPoseEstimator(const Cloud& model_xyz_obj, const EstimatorParams& params)
    : impl_(new Impl) {
  validate(params);
  if (model_xyz_obj.rows() == 0) throw std::invalid_argument("DepthPoseEstimator: the model cloud is empty");
  if (!model_xyz_obj.allFinite()) {
    throw std::invalid_argument("DepthPoseEstimator: the model cloud contains NaN or infinite values");
  }
  Impl& m = *impl_;
  m.params = params;
  const PointCloud::Ptr raw = internal::to_pcl(model_xyz_obj);
  raw->is_dense = true;
  m.model = internal::voxel_grid(raw, params.model_leaf_m);
  const Eigen::Vector3f unused_viewpoint = Eigen::Vector3f::Zero();
  m.model_normals =
      internal::estimate_normals(m.model, params.features.normal_radius_m, unused_viewpoint, true, params.num_threads);
  internal::drop_invalid_normals(*m.model, *m.model_normals);
  if (m.model->size() < 3) {
    throw std::invalid_argument("DepthPoseEstimator: fewer than 3 model points with normals after the voxel grid (" +
                                std::to_string(m.model->size()) + "); is model_leaf_m too large?");
  }
  m.model_descriptors = internal::compute_descriptors(m.model, m.model_normals, params.features, params.num_threads);
  m.model_tree.setInputCloud(m.model);

  PointCloud::Ptr fine = params.icp.leaf_m > 0.0f ? internal::voxel_grid(raw, params.icp.leaf_m) : m.model;
  NormalCloud::Ptr fine_normals =
      internal::estimate_normals(fine, params.icp.normal_radius_m, unused_viewpoint, true, params.num_threads);
  PointCloud::Ptr fine_kept(new PointCloud(*fine));
  internal::drop_invalid_normals(*fine_kept, *fine_normals);
  m.model_fine = with_normals(*fine_kept, fine_normals.get());
  m.model_fine_tree.reset(new pcl::search::KdTree<pcl::PointNormal>);
  m.model_fine_tree->setInputCloud(m.model_fine);
}

DepthPoseEstimator::~DepthPoseEstimator() = default;

const EstimatorParams& DepthPoseEstimator::params() const { return impl_->params; }

Cloud DepthPoseEstimator::model_cloud() const { return internal::from_pcl(*impl_->model); }

PoseResult DepthPoseEstimator::estimate(const Cloud& scene_xyz_world) const { return impl_->estimate(scene_xyz_world); }

PoseResult DepthPoseEstimator::Impl::estimate(const Cloud& scene_xyz_world) const {
  PoseResult result;
  Stopwatch total;
  Stopwatch watch;
  auto fail = [&](Status status, const std::string& reason) {
    result.status = status;
    result.reason = reason;
    result.timings_s.emplace_back("total", total.lap_s());
    return result;
  };
  if (scene_xyz_world.rows() == 0) return fail(Status::empty_input, "the scene cloud is empty");
  PointCloud::Ptr finite = internal::remove_non_finite(*internal::to_pcl(scene_xyz_world));
  result.timings_s.emplace_back("convert", watch.lap_s());
  if (finite->empty()) {
    return fail(Status::no_finite_points,
                "all " + std::to_string(scene_xyz_world.rows()) + " scene points are NaN or infinite");
  }
  internal::PreprocessTrace trace;
  PointCloud::Ptr scene = internal::preprocess(finite, params.preprocess, result.timings_s, trace);
  watch.lap_s();
  if (trace.crop_empty) {
    return fail(Status::empty_crop, "none of the " + std::to_string(finite->size()) +
                                        " finite scene points is inside the crop box " +
                                        format_vector(params.preprocess.crop_box.min_m) + " to " +
                                        format_vector(params.preprocess.crop_box.max_m) + " m");
  }
  const auto too_few = [&](const std::string& where) {
    return fail(Status::too_few_points, "only " + std::to_string(scene->size()) + " scene points left " + where +
                                            " (need " + std::to_string(params.acceptance.min_scene_points) + ")");
  };
  if (scene->size() < static_cast<std::size_t>(params.acceptance.min_scene_points)) {
    result.scene_points = static_cast<int>(scene->size());
    return too_few("after preprocessing");
  }

  NormalCloud::Ptr normals = internal::estimate_normals(scene, params.features.normal_radius_m,
                                                        params.features.viewpoint_m, false, params.num_threads);
  internal::drop_invalid_normals(*scene, *normals);
  result.scene_points = static_cast<int>(scene->size());
  result.timings_s.emplace_back("normals", watch.lap_s());
  if (scene->size() < static_cast<std::size_t>(params.acceptance.min_scene_points)) {
    return too_few("with valid normals");
  }
  const Descriptors descriptors = internal::compute_descriptors(scene, normals, params.features, params.num_threads);
  result.timings_s.emplace_back("descriptors", watch.lap_s());

  const std::vector<int> match = match_descriptors(descriptors, model_descriptors);
  std::vector<std::pair<int, int>> correspondences;
  correspondences.reserve(match.size());
  for (std::size_t i = 0; i < match.size(); ++i) {
    if (match[i] >= 0) correspondences.emplace_back(static_cast<int>(i), match[i]);
  }
  result.correspondences = static_cast<int>(correspondences.size());
  result.timings_s.emplace_back("matching", watch.lap_s());

  // The upright prior and the noise-adapted thresholds (from the support plane, when one was found).
  const bool have_plane = trace.plane.allFinite();
  if (have_plane) result.support_plane = trace.plane.cast<double>();
  result.noise_sigma_m = trace.noise_sigma_m;
  const double sigma = params.noise.enabled && std::isfinite(trace.noise_sigma_m) ? trace.noise_sigma_m : 0.0;
  RansacParams ransac_params = params.ransac;
  ransac_params.inlier_distance_m =
      static_cast<float>(std::max<double>(params.ransac.inlier_distance_m, params.noise.inlier_k * sigma));
  result.inlier_distance_m = ransac_params.inlier_distance_m;
  const float icp_distance_m = static_cast<float>(
      std::max<double>(params.icp.max_correspondence_distance_m, params.noise.icp_k * sigma));
  const double max_rmse_m = std::max(params.acceptance.max_inlier_rmse_m, params.noise.rmse_k * sigma);
  UprightPrior prior;
  prior.enabled = params.upright.enabled;
  prior.has_plane = params.upright.on_support_plane && have_plane;
  prior.up = prior.has_plane ? Eigen::Vector3f(trace.plane.head<3>()) : params.ransac.up_axis.normalized();
  prior.plane = trace.plane;

  const Ransac ransac(*scene, correspondences, *model, model_tree, ransac_params, prior);
  const RansacOutcome outcome = ransac.run(params.num_threads);
  result.ransac_iterations = outcome.iterations;
  result.ransac_scored = static_cast<int>(std::min<long long>(outcome.scored, std::numeric_limits<int>::max()));
  result.ransac_correspondence_inlier_ratio = outcome.correspondence_inlier_ratio;
  result.timings_s.emplace_back("ransac", watch.lap_s());
  if (outcome.best.inliers <= 0) {
    return fail(Status::no_hypothesis, "no RANSAC sample passed the similarity and consistency checks in " +
                                           std::to_string(outcome.iterations) + " iterations (" +
                                           std::to_string(correspondences.size()) + " correspondences)");
  }
  Eigen::Matrix4d world_T_obj = Eigen::Matrix4d::Identity();
  world_T_obj.topLeftCorner<3, 3>() = outcome.best.R.cast<double>();
  world_T_obj.topRightCorner<3, 1>() = outcome.best.t.cast<double>();
  world_T_obj = orthonormalised(world_T_obj);

  // Refine and score the RANSAC pose and, under the upright prior, its turns about the object's z
  // axis by multiples of yaw_start_step_rad (for a box with a near-square footprint the 90-degree turn
  // fits almost as well as the truth). Keep the candidate with the largest two-way overlap: the
  // explained sensor-facing model points plus the explained scene points, over both counts.
  const int starts = prior.enabled ? params.upright.yaw_starts : 1;
  double best_overlap = -1.0;
  PoseResult best = result;
  double icp_s = 0.0, score_s = 0.0;
  for (int k = 0; k < starts; ++k) {
    PoseResult candidate = result;
    Eigen::Matrix4d T = world_T_obj;
    if (k > 0) {
      Eigen::Matrix4d turn = Eigen::Matrix4d::Identity();
      turn.topLeftCorner<3, 3>() =
          Eigen::AngleAxisd(k * params.upright.yaw_start_step_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      T = T * turn;
    }
    if (params.icp.enabled) refine(trace, prior, icp_distance_m, T, candidate);
    if (prior.enabled) {
      prior.snap(T);
      T = orthonormalised(T);
    }
    icp_s += watch.lap_s();
    candidate.world_T_obj = T;
    score(scene, T, ransac_params.inlier_distance_m, trace, candidate);
    score_s += watch.lap_s();
    const double visible = candidate.fitness > 0.0 ? candidate.inliers / candidate.fitness : 0.0;
    const double denominator = visible + static_cast<double>(scene->size());
    const double overlap =
        denominator > 0.0 ? (candidate.inliers + candidate.scene_inlier_ratio * scene->size()) / denominator : 0.0;
    if (overlap > best_overlap) {
      best_overlap = overlap;
      best = candidate;
    }
  }
  result = best;
  if (params.icp.enabled) result.timings_s.emplace_back("icp", icp_s);
  result.timings_s.emplace_back("scoring", score_s);

  const AcceptanceParams& acc = params.acceptance;
  if (result.fitness < acc.min_fitness || result.inliers < acc.min_inliers || result.inlier_rmse_m > max_rmse_m) {
    std::ostringstream s;
    s.precision(3);
    s << "score too low: fitness " << result.fitness << " (need >= " << acc.min_fitness << "), " << result.inliers
      << " inliers (need >= " << acc.min_inliers << "), inlier RMSE " << result.inlier_rmse_m * 1000.0
      << " mm (need <= " << max_rmse_m * 1000.0 << "); the object is absent, occluded or another object";
    return fail(Status::low_score, s.str());
  }
  result.status = Status::found;
  result.timings_s.emplace_back("total", total.lap_s());
  return result;
}

PointCloud::Ptr DepthPoseEstimator::Impl::fine_scene_near(const internal::PreprocessTrace& trace,
                                                          const Eigen::Matrix4d& world_T_obj, float margin_m) const {
  // The last full-resolution cloud within margin_m of the model's box at world_T_obj, minus the
  // support-plane band, in the object frame.
  const Eigen::Matrix4f obj_T_world = world_T_obj.inverse().cast<float>();
  Eigen::Vector4f lo, hi;
  pcl::getMinMax3D(*model, lo, hi);
  const Eigen::Vector3f margin = Eigen::Vector3f::Constant(margin_m);
  const Eigen::Vector3f box_lo = lo.head<3>() - margin;
  const Eigen::Vector3f box_hi = hi.head<3>() + margin;
  const bool have_plane = trace.plane.allFinite();
  const float plane_d = static_cast<float>(trace.plane_band_m);
  PointCloud::Ptr near(new PointCloud);
  for (const auto& p : *trace.before_voxel_grid) {
    if (have_plane) {
      const float d = trace.plane.head<3>().dot(p.getVector3fMap()) + trace.plane(3);
      if (std::abs(d) <= plane_d || (params.preprocess.plane_removal.remove_below && d < plane_d)) continue;
    }
    pcl::PointXYZ q;
    q.getVector3fMap() = obj_T_world.topLeftCorner<3, 3>() * p.getVector3fMap() + obj_T_world.topRightCorner<3, 1>();
    if ((q.getVector3fMap().array() >= box_lo.array()).all() && (q.getVector3fMap().array() <= box_hi.array()).all()) {
      near->push_back(q);
    }
  }
  return near;
}

void DepthPoseEstimator::Impl::refine(const internal::PreprocessTrace& trace, const UprightPrior& prior,
                                      float max_distance_m, Eigen::Matrix4d& world_T_obj, PoseResult& result) const {
  const IcpParams& ip = params.icp;
  const PointCloud::Ptr near = fine_scene_near(trace, world_T_obj, max_distance_m);
  const float leaf_m = fine_leaf_m(trace);
  PointCloud::Ptr source = leaf_m > 0.0f ? internal::voxel_grid(near, leaf_m) : near;
  if (source->size() < 3) return;
  Eigen::Matrix4d correction;  // obj'_T_obj
  if (prior.enabled) {
    result.icp_converged = upright_icp(*source, *model_fine, *model_fine_tree, ip, max_distance_m, !prior.has_plane,
                                       correction);
  } else {
    pcl::IterativeClosestPoint<pcl::PointNormal, pcl::PointNormal> icp;
    if (ip.method == IcpMethod::point_to_plane) {
      icp.setTransformationEstimation(
          pcl::make_shared<pcl::registration::TransformationEstimationPointToPlaneLLS<pcl::PointNormal,
                                                                                     pcl::PointNormal>>());
    }
    icp.setSearchMethodTarget(model_fine_tree, true);
    icp.setInputTarget(model_fine);
    icp.setInputSource(with_normals(*source, nullptr));
    icp.setMaxCorrespondenceDistance(max_distance_m);
    icp.setMaximumIterations(ip.max_iterations);
    icp.setTransformationEpsilon(ip.transformation_epsilon);
    icp.setEuclideanFitnessEpsilon(0.0);
    pcl::PointCloud<pcl::PointNormal> aligned;
    icp.align(aligned);
    result.icp_converged = icp.hasConverged();
    correction = icp.getFinalTransformation().cast<double>();
  }
  if (!result.icp_converged) return;
  world_T_obj = orthonormalised(world_T_obj * orthonormalised(correction).inverse());
}

void DepthPoseEstimator::Impl::score(const PointCloud::ConstPtr& scene, const Eigen::Matrix4d& world_T_obj,
                                     float inlier, const internal::PreprocessTrace& trace,
                                     PoseResult& result) const {
  const float inlier_sq = inlier * inlier;
  const Eigen::Matrix3f R = world_T_obj.topLeftCorner<3, 3>().cast<float>();
  const Eigen::Vector3f t = world_T_obj.topRightCorner<3, 1>().cast<float>();
  const Eigen::Vector3f& viewpoint = params.features.viewpoint_m;
  const bool have_plane = trace.plane.allFinite();
  const float band = static_cast<float>(trace.plane_band_m);
  // Fitness on the finer scene (the voxel centroids of the registration cloud lie up to ~0.7 voxel
  // apart, which would hide shape differences such as a cylinder's against a box's).
  const double fitness_m = std::max(params.acceptance.fitness_distance_m, static_cast<double>(inlier) *
                                        params.acceptance.fitness_distance_m / params.ransac.inlier_distance_m);
  const float fitness_sq = static_cast<float>(fitness_m * fitness_m);
  PointCloud::Ptr fine = fine_scene_near(trace, world_T_obj, static_cast<float>(fitness_m));
  const float leaf_m = fine_leaf_m(trace);
  if (leaf_m > 0.0f) fine = internal::voxel_grid(fine, leaf_m);
  pcl::KdTreeFLANN<pcl::PointXYZ> scene_tree;
  if (!fine->empty()) scene_tree.setInputCloud(fine);
  pcl::Indices index(1);
  std::vector<float> sq_dist(1);
  int visible = 0;
  int explained = 0;
  for (std::size_t i = 0; i < model->size(); ++i) {
    const Eigen::Vector3f p = R * (*model)[i].getVector3fMap() + t;
    const Eigen::Vector3f n = R * (*model_normals)[i].getNormalVector3fMap();
    const Eigen::Vector3f to_view = viewpoint - p;
    if (n.dot(to_view) <= static_cast<float>(params.acceptance.min_view_cos) * to_view.norm()) continue;
    // Model points inside the removed support-plane band cannot be explained by the scene.
    if (have_plane && trace.plane.head<3>().dot(p) + trace.plane(3) <= band) continue;
    ++visible;
    if (fine->empty()) continue;
    pcl::PointXYZ q;
    q.getVector3fMap() = (*model)[i].getVector3fMap();  // the fine scene is in the object frame
    if (scene_tree.nearestKSearch(q, 1, index, sq_dist) > 0 && sq_dist[0] < fitness_sq) ++explained;
  }
  result.inliers = explained;
  result.fitness = visible > 0 ? static_cast<double>(explained) / visible : 0.0;

  const Eigen::Matrix3f Rt = R.transpose();
  const Eigen::Vector3f t_obj = -(Rt * t);
  int scene_inliers = 0;
  double sum_sq = 0.0;
  for (const auto& s : *scene) {
    pcl::PointXYZ q;
    q.getVector3fMap() = Rt * s.getVector3fMap() + t_obj;
    if (model_tree.nearestKSearch(q, 1, index, sq_dist) > 0 && sq_dist[0] < inlier_sq) {
      ++scene_inliers;
      sum_sq += sq_dist[0];
    }
  }
  result.scene_inlier_ratio = scene->empty() ? 0.0 : static_cast<double>(scene_inliers) / scene->size();
  result.inlier_rmse_m = scene_inliers > 0 ? std::sqrt(sum_sq / scene_inliers) : 0.0;
}

}  // namespace depth
}  // namespace rovi_vision
