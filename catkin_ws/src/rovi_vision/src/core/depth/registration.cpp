// Descriptor matching, seeded multi-threaded RANSAC on triangle-similar samples, ICP refinement,
// scoring, and the DepthPoseEstimator that chains them with the preprocessing stages.
#include <pcl/common/common.h>
#include <pcl/common/io.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/transformation_estimation_point_to_plane_lls.h>
#include <pcl/search/kdtree.h>

#include <Eigen/Eigenvalues>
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
struct Match {
  int scene = -1;   // descriptor row
  int model = -1;   // model point
  float distance_sq = 0.0f;
};

// For each finite scene row, its nearest model row; sorted by descriptor distance (ascending, ties by
// scene row) and cut to max_matches (0: all).
std::vector<Match> match_descriptors(const Descriptors& scene, const Descriptors& model, int max_matches) {
  std::vector<Match> out;
  if (scene.rows() == 0 || model.rows() == 0) return out;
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
  // |s - m|^2 = |s|^2 + |m|^2 - 2 s.m
  const Eigen::MatrixXf cross = s * m.transpose();
  out.reserve(static_cast<std::size_t>(scene.rows()));
  for (Eigen::Index i = 0; i < scene.rows(); ++i) {
    if (!scene_ok(i)) continue;
    Eigen::Index best = 0;
    const float d = (m_norm.transpose() - 2.0f * cross.row(i)).minCoeff(&best);
    if (std::isfinite(m_norm(best))) {
      out.push_back({static_cast<int>(i), static_cast<int>(best), d + s.row(i).squaredNorm()});
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const Match& a, const Match& b) { return a.distance_sq < b.distance_sq; });
  if (max_matches > 0 && out.size() > static_cast<std::size_t>(max_matches)) {
    out.resize(static_cast<std::size_t>(max_matches));
  }
  return out;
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
  double model_footprint_m = 0.0;  // diameter of the model's footprint about its z axis
  double model_height_m = 0.0;     // top of the model above its origin

  // Everything estimate() derives from the preprocessing before registering a cluster.
  struct Context {
    internal::PreprocessTrace trace;
    UprightPrior prior;
    RansacParams ransac;
    float icp_distance_m = 0.0f;
    double sigma_m = 0.0;
  };
  struct Candidate {
    Eigen::Matrix4d world_T_obj = Eigen::Matrix4d::Identity();
    const char* source = "";
    double overlap = -1.0;
  };

  PoseResult estimate(const Cloud& scene) const;
  // The clusters of the preprocessed scene worth registering (the whole scene without clustering or
  // without a plane); why receives a summary when none is.
  std::vector<PointCloud::Ptr> select_clusters(const PointCloud::Ptr& scene, const Context& ctx,
                                               std::string& why) const;
  // Registers one cluster: the hypotheses (RANSAC, yaw search), coarse ICP and ranking, full ICP and
  // scoring of the best few. result gets the winner (status no_hypothesis if there was none).
  void register_cluster(const PointCloud::Ptr& cluster_in, const Context& ctx, Timings& timings,
                        PoseResult& result) const;
  bool ransac_hypothesis(const PointCloud& cluster, const Context& ctx, Timings& timings, PoseResult& result,
                         Eigen::Matrix4d& world_T_obj) const;
  // The pose with the given yaw (about the up axis) that puts the centroid of the sensor-facing model
  // points above the plane band on the cluster centroid, the origin on the plane.
  Eigen::Matrix4d yaw_search_pose(double yaw_rad, const Eigen::Vector3f& centroid, const Context& ctx) const;
  // Cheap soft two-way overlap on the registration clouds (cluster and model voxels), for the ranking.
  double quick_overlap(const PointCloud& cluster, const pcl::KdTreeFLANN<pcl::PointXYZ>& cluster_tree,
                       const Eigen::Matrix4d& world_T_obj, const Context& ctx) const;
  void refine(const PointCloud& fine_world, const UprightPrior& prior, float max_distance_m,
              Eigen::Matrix4d& world_T_obj, PoseResult& result) const;
  // The leaf of the finer scene: icp.leaf_m, grown to the noise sigma (finer cells would only keep noise).
  float fine_leaf_m(const internal::PreprocessTrace& trace) const {
    if (!(params.icp.leaf_m > 0.0f) || !params.noise.enabled || !std::isfinite(trace.noise_sigma_m)) {
      return params.icp.leaf_m;
    }
    return std::max(params.icp.leaf_m, static_cast<float>(trace.noise_sigma_m));
  }
  // The finer scene around a cluster: the last full-resolution cloud within margin_m of the cluster's
  // bounding box, minus the support-plane band, on the fine leaf (world frame).
  PointCloud::Ptr fine_scene_around(const internal::PreprocessTrace& trace, const PointCloud& cluster,
                                    float margin_m) const;
  // The points of fine_world within margin_m of the model's box at world_T_obj, in the object frame.
  PointCloud::Ptr fine_scene_near(const PointCloud& fine_world, const Eigen::Matrix4d& world_T_obj,
                                  float margin_m) const;
  double fitness_distance_m(float inlier_m) const {
    return std::max(params.acceptance.fitness_distance_m, static_cast<double>(inlier_m) *
                                                              params.acceptance.fitness_distance_m /
                                                              params.ransac.inlier_distance_m);
  }
  void score(const PointCloud::ConstPtr& scene, const PointCloud& fine_world, const Eigen::Matrix4d& world_T_obj,
             float inlier_m, const internal::PreprocessTrace& trace, PoseResult& result) const;
  bool model_point_visible(const Eigen::Vector3f& p_world, const Eigen::Vector3f& n_world,
                           const internal::PreprocessTrace& trace) const {
    const Eigen::Vector3f to_view = params.features.viewpoint_m - p_world;
    if (n_world.dot(to_view) <= static_cast<float>(params.acceptance.min_view_cos) * to_view.norm()) return false;
    // Model points inside the removed support-plane band cannot be explained by the scene.
    return !(trace.plane.allFinite() &&
             trace.plane.head<3>().dot(p_world) + trace.plane(3) <= static_cast<float>(trace.plane_band_m));
  }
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
  for (const auto& p : *raw) {
    m.model_footprint_m = std::max(m.model_footprint_m, 2.0 * std::hypot(p.x, p.y));
    m.model_height_m = std::max(m.model_height_m, static_cast<double>(p.z));
  }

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

namespace {

void add_time(Timings& timings, const std::string& name, double s) {
  for (auto& entry : timings) {
    if (entry.first == name) {
      entry.second += s;
      return;
    }
  }
  timings.emplace_back(name, s);
}

// Yaw of R2 relative to R1 about z, wrapped to [-period / 2, period / 2).
double relative_yaw(const Eigen::Matrix4d& T1, const Eigen::Matrix4d& T2, double period) {
  const Eigen::Matrix3d rel = T1.topLeftCorner<3, 3>().transpose() * T2.topLeftCorner<3, 3>();
  const double yaw = std::atan2(rel(1, 0), rel(0, 0));
  return yaw - period * std::floor((yaw + period / 2.0) / period);
}

}  // namespace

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
  Context ctx;
  internal::PreprocessTrace& trace = ctx.trace;
  PointCloud::Ptr scene = internal::preprocess(finite, params.preprocess, result.timings_s, trace);
  watch.lap_s();
  if (trace.crop_empty) {
    return fail(Status::empty_crop, "none of the " + std::to_string(finite->size()) +
                                        " finite scene points is inside the crop box " +
                                        format_vector(params.preprocess.crop_box.min_m) + " to " +
                                        format_vector(params.preprocess.crop_box.max_m) + " m");
  }
  result.scene_points = static_cast<int>(scene->size());
  if (scene->size() < static_cast<std::size_t>(params.acceptance.min_scene_points)) {
    return fail(Status::too_few_points, "only " + std::to_string(scene->size()) +
                                            " scene points left after preprocessing (need " +
                                            std::to_string(params.acceptance.min_scene_points) + ")");
  }

  // The upright prior and the noise-adapted thresholds (from the support plane, when one was found).
  const bool have_plane = trace.plane.allFinite();
  if (have_plane) result.support_plane = trace.plane.cast<double>();
  result.noise_sigma_m = trace.noise_sigma_m;
  ctx.sigma_m = params.noise.enabled && std::isfinite(trace.noise_sigma_m) ? trace.noise_sigma_m : 0.0;
  ctx.ransac = params.ransac;
  ctx.ransac.inlier_distance_m =
      static_cast<float>(std::max<double>(params.ransac.inlier_distance_m, params.noise.inlier_k * ctx.sigma_m));
  result.inlier_distance_m = ctx.ransac.inlier_distance_m;
  ctx.icp_distance_m = static_cast<float>(
      std::max<double>(params.icp.max_correspondence_distance_m, params.noise.icp_k * ctx.sigma_m));
  const double max_rmse_m = std::max(params.acceptance.max_inlier_rmse_m, params.noise.rmse_k * ctx.sigma_m);
  ctx.prior.enabled = params.upright.enabled;
  ctx.prior.has_plane = params.upright.on_support_plane && have_plane;
  ctx.prior.up = ctx.prior.has_plane ? Eigen::Vector3f(trace.plane.head<3>()) : params.ransac.up_axis.normalized();
  ctx.prior.plane = trace.plane;

  std::string why;
  const std::vector<PointCloud::Ptr> clusters = select_clusters(scene, ctx, why);
  result.clusters = static_cast<int>(clusters.size());
  result.timings_s.emplace_back("clustering", watch.lap_s());
  if (clusters.empty()) return fail(Status::no_hypothesis, why);

  // Register each candidate cluster; the best two-way overlap wins.
  Timings stage_times;
  PoseResult best;
  double best_overlap = -1.0;
  bool any = false;
  std::string no_hypothesis_reason;
  for (const PointCloud::Ptr& cluster : clusters) {
    PoseResult candidate = result;
    register_cluster(cluster, ctx, stage_times, candidate);
    if (candidate.status == Status::no_hypothesis) {
      if (no_hypothesis_reason.empty()) no_hypothesis_reason = candidate.reason;
      continue;
    }
    const double visible = candidate.fitness > 0.0 ? candidate.inliers / candidate.fitness : 0.0;
    const double denominator = visible + static_cast<double>(candidate.cluster_points);
    const double overlap = denominator > 0.0
                               ? (candidate.inliers + candidate.scene_inlier_ratio * candidate.cluster_points) /
                                     denominator
                               : 0.0;
    if (!any || overlap > best_overlap) {
      best_overlap = overlap;
      best = candidate;
      any = true;
    }
  }
  for (const auto& entry : stage_times) result.timings_s.push_back(entry);
  if (!any) {
    result.ransac_iterations = 0;
    return fail(Status::no_hypothesis, no_hypothesis_reason.empty() ? "no hypothesis" : no_hypothesis_reason);
  }
  best.timings_s = result.timings_s;
  result = best;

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
  result.reason.clear();
  result.timings_s.emplace_back("total", total.lap_s());
  return result;
}

std::vector<PointCloud::Ptr> DepthPoseEstimator::Impl::select_clusters(const PointCloud::Ptr& scene,
                                                                       const Context& ctx, std::string& why) const {
  const ClusterParams& cp = params.cluster;
  const Eigen::Vector4f& plane = ctx.trace.plane;
  if (!cp.enabled || !plane.allFinite()) return {scene};
  const double sigma = ctx.sigma_m;
  const float tolerance = static_cast<float>(std::max<double>(cp.tolerance_m, cp.tolerance_k * sigma));
  const std::vector<pcl::Indices> found = internal::euclidean_clusters(scene, tolerance, cp.min_points);
  const double max_spread = cp.max_spread_k * std::sqrt(model_footprint_m * model_footprint_m / 12.0 + sigma * sigma);
  const double max_height = model_height_m + std::max(cp.height_margin_m, 3.0 * sigma);
  // A basis of the plane for the horizontal spread.
  const Eigen::Vector3f n = plane.head<3>();
  const Eigen::Vector3f e1 = n.unitOrthogonal();
  const Eigen::Vector3f e2 = n.cross(e1);
  std::vector<PointCloud::Ptr> out;
  std::ostringstream rejected;
  rejected.precision(3);
  for (const pcl::Indices& indices : found) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    std::vector<float> height;
    height.reserve(indices.size());
    for (const auto i : indices) {
      const Eigen::Vector3f p = (*scene)[static_cast<std::size_t>(i)].getVector3fMap();
      mean += Eigen::Vector2d(e1.dot(p), e2.dot(p));
      height.push_back(n.dot(p) + plane(3));
    }
    mean /= static_cast<double>(indices.size());
    // The top: the 97th percentile of the heights (a few noise strays lie higher).
    const auto top_it = height.begin() + static_cast<long>(0.97 * static_cast<double>(height.size() - 1));
    std::nth_element(height.begin(), top_it, height.end());
    const double top = *top_it;
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto i : indices) {
      const Eigen::Vector3f p = (*scene)[static_cast<std::size_t>(i)].getVector3fMap();
      const Eigen::Vector2d d = Eigen::Vector2d(e1.dot(p), e2.dot(p)) - mean;
      cov += d * d.transpose();
    }
    cov /= static_cast<double>(indices.size());
    const double spread = std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvalues()(1)));
    if (spread > max_spread || top > max_height) {
      rejected << " " << indices.size() << " points with spread " << spread * 1000.0 << " mm and top "
               << top * 1000.0 << " mm;";
      continue;
    }
    if (static_cast<int>(out.size()) < cp.max_clusters) {
      PointCloud::Ptr cluster(new PointCloud);
      pcl::copyPointCloud(*scene, indices, *cluster);
      out.push_back(cluster);
    }
  }
  if (out.empty()) {
    std::ostringstream s;
    s.precision(3);
    s << "no cluster of plausible size for the model: " << found.size() << " cluster(s) of >= " << cp.min_points
      << " points (tolerance " << tolerance * 1000.0 << " mm) in " << scene->size()
      << " scene points; the model allows a horizontal spread <= " << max_spread * 1000.0 << " mm and a top <= "
      << max_height * 1000.0 << " mm above the plane;" << rejected.str();
    why = s.str();
  }
  return out;
}

bool DepthPoseEstimator::Impl::ransac_hypothesis(const PointCloud& cluster, const Context& ctx, Timings& timings,
                                                 PoseResult& result, Eigen::Matrix4d& world_T_obj) const {
  Stopwatch watch;
  PointCloud::Ptr points(new PointCloud(cluster));
  NormalCloud::Ptr normals = internal::estimate_normals(points, params.features.normal_radius_m,
                                                        params.features.viewpoint_m, false, params.num_threads);
  internal::drop_invalid_normals(*points, *normals);
  add_time(timings, "normals", watch.lap_s());
  if (points->size() < 3) {
    result.reason = "fewer than 3 cluster points with valid normals";
    return false;
  }
  const pcl::IndicesPtr keypoints =
      params.features.keypoint_leaf_m > 0.0f ? internal::grid_keypoints(*points, params.features.keypoint_leaf_m)
                                             : pcl::IndicesPtr();
  const Descriptors descriptors =
      internal::compute_descriptors(points, normals, params.features, params.num_threads, keypoints);
  add_time(timings, "descriptors", watch.lap_s());
  const std::vector<Match> matches =
      match_descriptors(descriptors, model_descriptors, params.features.max_correspondences);
  std::vector<std::pair<int, int>> correspondences;
  correspondences.reserve(matches.size());
  for (const Match& m : matches) {
    const int scene_index = keypoints ? static_cast<int>((*keypoints)[static_cast<std::size_t>(m.scene)]) : m.scene;
    correspondences.emplace_back(scene_index, m.model);
  }
  result.correspondences = static_cast<int>(correspondences.size());
  add_time(timings, "matching", watch.lap_s());

  const Ransac ransac(*points, correspondences, *model, model_tree, ctx.ransac, ctx.prior);
  const RansacOutcome outcome = ransac.run(params.num_threads);
  result.ransac_iterations = outcome.iterations;
  result.ransac_scored = static_cast<int>(std::min<long long>(outcome.scored, std::numeric_limits<int>::max()));
  result.ransac_correspondence_inlier_ratio = outcome.correspondence_inlier_ratio;
  add_time(timings, "ransac", watch.lap_s());
  if (outcome.best.inliers <= 0) {
    result.reason = "no RANSAC sample passed the similarity and consistency checks in " +
                    std::to_string(outcome.iterations) + " iterations (" + std::to_string(correspondences.size()) +
                    " correspondences)";
    return false;
  }
  world_T_obj.setIdentity();
  world_T_obj.topLeftCorner<3, 3>() = outcome.best.R.cast<double>();
  world_T_obj.topRightCorner<3, 1>() = outcome.best.t.cast<double>();
  world_T_obj = orthonormalised(world_T_obj);
  return true;
}

Eigen::Matrix4d DepthPoseEstimator::Impl::yaw_search_pose(double yaw_rad, const Eigen::Vector3f& centroid,
                                                          const Context& ctx) const {
  const Eigen::Matrix3f R = Eigen::Quaternionf::FromTwoVectors(Eigen::Vector3f::UnitZ(), ctx.prior.up).toRotationMatrix() *
                            Eigen::AngleAxisf(static_cast<float>(yaw_rad), Eigen::Vector3f::UnitZ()).toRotationMatrix();
  Eigen::Vector3f t = centroid;
  if (ctx.prior.has_plane) t -= (ctx.prior.plane.head<3>().dot(t) + ctx.prior.plane(3)) * ctx.prior.plane.head<3>();
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  int count = 0;
  for (std::size_t i = 0; i < model->size(); ++i) {
    const Eigen::Vector3f p = R * (*model)[i].getVector3fMap() + t;
    if (!model_point_visible(p, R * (*model_normals)[i].getNormalVector3fMap(), ctx.trace)) continue;
    sum += p;
    ++count;
  }
  if (count > 0) {
    Eigen::Vector3f shift = centroid - sum / static_cast<float>(count);
    shift -= shift.dot(ctx.prior.up) * ctx.prior.up;  // along the plane only
    t += shift;
  }
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R.cast<double>();
  T.topRightCorner<3, 1>() = t.cast<double>();
  return T;
}

double DepthPoseEstimator::Impl::quick_overlap(const PointCloud& cluster,
                                               const pcl::KdTreeFLANN<pcl::PointXYZ>& cluster_tree,
                                               const Eigen::Matrix4d& world_T_obj, const Context& ctx) const {
  const float inlier_sq = ctx.ransac.inlier_distance_m * ctx.ransac.inlier_distance_m;
  const Eigen::Matrix3f R = world_T_obj.topLeftCorner<3, 3>().cast<float>();
  const Eigen::Vector3f t = world_T_obj.topRightCorner<3, 1>().cast<float>();
  const Eigen::Matrix3f Rt = R.transpose();
  const Eigen::Vector3f t_obj = -(Rt * t);
  pcl::Indices index(1);
  std::vector<float> sq_dist(1);
  pcl::PointXYZ q;
  // A truncated quadratic: each point costs min(d^2, inlier^2) / inlier^2 (0 on the surface, 1 beyond
  // the inlier distance), so unlike an inlier count it still ranks poses when noise puts every point
  // within the (noise-adapted) inlier distance.
  auto cost = [inlier_sq](int found, float d_sq) { return found > 0 ? std::min(d_sq, inlier_sq) / inlier_sq : 1.0f; };
  double total = 0.0;
  for (const auto& p : cluster) {
    q.getVector3fMap() = Rt * p.getVector3fMap() + t_obj;
    total += cost(model_tree.nearestKSearch(q, 1, index, sq_dist), sq_dist[0]);
  }
  int visible = 0;
  for (std::size_t i = 0; i < model->size(); ++i) {
    const Eigen::Vector3f p = R * (*model)[i].getVector3fMap() + t;
    if (!model_point_visible(p, R * (*model_normals)[i].getNormalVector3fMap(), ctx.trace)) continue;
    ++visible;
    q.getVector3fMap() = p;
    total += cost(cluster_tree.nearestKSearch(q, 1, index, sq_dist), sq_dist[0]);
  }
  const double denominator = static_cast<double>(visible) + static_cast<double>(cluster.size());
  return denominator > 0.0 ? 1.0 - total / denominator : 0.0;
}

void DepthPoseEstimator::Impl::register_cluster(const PointCloud::Ptr& cluster_in, const Context& ctx,
                                                Timings& timings, PoseResult& result) const {
  const UprightParams& up = params.upright;
  // Under noise the voxels of a surface fill a shell a few sigma thick: register on a cloud thinned to
  // the noise (the scoring and the ICP use the finer scene anyway).
  const float leaf_m = static_cast<float>(std::max<double>(params.model_leaf_m, params.noise.leaf_k * ctx.sigma_m));
  PointCloud::Ptr cluster = leaf_m > 1.01f * params.model_leaf_m ? internal::voxel_grid(cluster_in, leaf_m) : cluster_in;
  result.cluster_points = static_cast<int>(cluster->size());
  std::vector<Candidate> candidates;
  Eigen::Matrix4d ransac_T;
  const bool search = ctx.prior.enabled && up.yaw_search_starts > 0;
  if ((up.ransac_enabled || !search) && ransac_hypothesis(*cluster, ctx, timings, result, ransac_T)) {
    // The RANSAC pose and, under the prior, its turns about the object's z axis (for a box with a
    // near-square footprint the 90-degree turn fits almost as well as the truth).
    const int turns = ctx.prior.enabled ? up.yaw_starts : 1;
    for (int k = 0; k < turns; ++k) {
      Candidate c;
      c.world_T_obj = ransac_T;
      if (k > 0) {
        Eigen::Matrix4d turn = Eigen::Matrix4d::Identity();
        turn.topLeftCorner<3, 3>() =
            Eigen::AngleAxisd(k * up.yaw_start_step_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        c.world_T_obj = ransac_T * turn;
      }
      c.source = "ransac";
      candidates.push_back(c);
    }
  }
  Stopwatch watch;
  if (search) {
    Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
    for (const auto& p : *cluster) centroid += p.getVector3fMap();
    centroid /= static_cast<float>(cluster->size());
    for (int k = 0; k < up.yaw_search_starts; ++k) {
      Candidate c;
      c.world_T_obj = yaw_search_pose(k * up.yaw_search_period_rad / up.yaw_search_starts, centroid, ctx);
      c.source = "yaw_search";
      candidates.push_back(c);
    }
  }
  if (candidates.empty()) {
    result.status = Status::no_hypothesis;
    if (result.reason.empty()) result.reason = "no hypothesis";
    return;
  }
  result.reason.clear();

  // At most coarse_max_points cluster points (an even stride) for the coarse ICP and the ranking.
  PointCloud::Ptr sparse = cluster;
  if (up.coarse_max_points > 0 && cluster->size() > static_cast<std::size_t>(up.coarse_max_points)) {
    sparse.reset(new PointCloud);
    const double stride = static_cast<double>(cluster->size()) / up.coarse_max_points;
    for (int i = 0; i < up.coarse_max_points; ++i) sparse->push_back((*cluster)[static_cast<std::size_t>(i * stride)]);
  }
  pcl::KdTreeFLANN<pcl::PointXYZ> cluster_tree;
  cluster_tree.setInputCloud(sparse);
  // Coarse ICP on the registration clouds and a cheap ranking (only when there is a choice to make).
  const bool rank = static_cast<int>(candidates.size()) > up.refine_candidates;
  if (rank) {
    IcpParams coarse = params.icp;
    coarse.max_iterations = up.coarse_iterations;
    for (Candidate& c : candidates) {
      if (ctx.prior.enabled && up.coarse_iterations > 0) {
        const Eigen::Matrix4f obj_T_world = c.world_T_obj.inverse().cast<float>();
        PointCloud source;
        source.resize(sparse->size());
        for (std::size_t i = 0; i < sparse->size(); ++i) {
          source[i].getVector3fMap() = obj_T_world.topLeftCorner<3, 3>() * (*sparse)[i].getVector3fMap() +
                                       obj_T_world.topRightCorner<3, 1>();
        }
        Eigen::Matrix4d correction;
        if (upright_icp(source, *model_fine, *model_fine_tree, coarse, ctx.icp_distance_m, !ctx.prior.has_plane,
                        correction)) {
          c.world_T_obj = orthonormalised(c.world_T_obj * orthonormalised(correction).inverse());
          ctx.prior.snap(c.world_T_obj);
          c.world_T_obj = orthonormalised(c.world_T_obj);
        }
      }
      c.overlap = quick_overlap(*sparse, cluster_tree, c.world_T_obj, ctx);
    }
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const Candidate& a, const Candidate& b) { return a.overlap > b.overlap; });
    // Keep the best refine_candidates that differ in yaw (modulo the search period) or position.
    std::vector<Candidate> kept;
    const double period = up.yaw_search_period_rad;
    const double min_yaw = up.yaw_search_starts > 0 ? 0.5 * period / up.yaw_search_starts : 0.0;
    const double min_shift = params.model_leaf_m;
    for (const Candidate& c : candidates) {
      bool duplicate = false;
      for (const Candidate& k : kept) {
        const double dyaw = std::abs(relative_yaw(k.world_T_obj, c.world_T_obj, period));
        const double shift = (k.world_T_obj.topRightCorner<3, 1>() - c.world_T_obj.topRightCorner<3, 1>()).norm();
        duplicate = duplicate || (dyaw < min_yaw && shift < min_shift);
      }
      if (!duplicate) kept.push_back(c);
      if (static_cast<int>(kept.size()) >= up.refine_candidates) break;
    }
    candidates = kept;
  }
  add_time(timings, "hypotheses", watch.lap_s());

  // Full refinement and scoring of the kept candidates; the largest two-way overlap (explained
  // sensor-facing model points on the fine scene plus explained cluster points) wins.
  const float fine_margin_m = static_cast<float>(
      std::max<double>(ctx.icp_distance_m, fitness_distance_m(ctx.ransac.inlier_distance_m)) + model_footprint_m / 2);
  const PointCloud::Ptr fine_world = fine_scene_around(ctx.trace, *cluster_in, fine_margin_m);
  double best_overlap = -1.0;
  PoseResult best = result;
  for (const Candidate& c : candidates) {
    PoseResult candidate = result;
    Eigen::Matrix4d T = c.world_T_obj;
    if (params.icp.enabled) refine(*fine_world, ctx.prior, ctx.icp_distance_m, T, candidate);
    if (ctx.prior.enabled) {
      ctx.prior.snap(T);
      T = orthonormalised(T);
    }
    add_time(timings, "icp", watch.lap_s());
    candidate.world_T_obj = T;
    candidate.hypothesis = c.source;
    score(cluster, *fine_world, T, ctx.ransac.inlier_distance_m, ctx.trace, candidate);
    add_time(timings, "scoring", watch.lap_s());
    const double visible = candidate.fitness > 0.0 ? candidate.inliers / candidate.fitness : 0.0;
    const double denominator = visible + static_cast<double>(cluster->size());
    const double overlap =
        denominator > 0.0 ? (candidate.inliers + candidate.scene_inlier_ratio * cluster->size()) / denominator : 0.0;
    if (overlap > best_overlap) {
      best_overlap = overlap;
      best = candidate;
    }
  }
  best.status = Status::low_score;  // provisional: acceptance decides
  result = best;
}

PointCloud::Ptr DepthPoseEstimator::Impl::fine_scene_around(const internal::PreprocessTrace& trace,
                                                            const PointCloud& cluster, float margin_m) const {
  Eigen::Vector4f lo, hi;
  pcl::getMinMax3D(cluster, lo, hi);
  const Eigen::Vector3f box_lo = lo.head<3>() - Eigen::Vector3f::Constant(margin_m);
  const Eigen::Vector3f box_hi = hi.head<3>() + Eigen::Vector3f::Constant(margin_m);
  const bool have_plane = trace.plane.allFinite();
  const float plane_d = static_cast<float>(trace.plane_band_m);
  PointCloud::Ptr near(new PointCloud);
  for (const auto& p : *trace.before_voxel_grid) {
    const Eigen::Vector3f v = p.getVector3fMap();
    if ((v.array() < box_lo.array()).any() || (v.array() > box_hi.array()).any()) continue;
    if (have_plane) {
      const float d = trace.plane.head<3>().dot(v) + trace.plane(3);
      if (std::abs(d) <= plane_d || (params.preprocess.plane_removal.remove_below && d < plane_d)) continue;
    }
    near->push_back(p);
  }
  const float leaf_m = fine_leaf_m(trace);
  return leaf_m > 0.0f ? internal::voxel_grid(near, leaf_m) : near;
}

PointCloud::Ptr DepthPoseEstimator::Impl::fine_scene_near(const PointCloud& fine_world,
                                                          const Eigen::Matrix4d& world_T_obj, float margin_m) const {
  const Eigen::Matrix4f obj_T_world = world_T_obj.inverse().cast<float>();
  Eigen::Vector4f lo, hi;
  pcl::getMinMax3D(*model, lo, hi);
  const Eigen::Vector3f margin = Eigen::Vector3f::Constant(margin_m);
  const Eigen::Vector3f box_lo = lo.head<3>() - margin;
  const Eigen::Vector3f box_hi = hi.head<3>() + margin;
  PointCloud::Ptr near(new PointCloud);
  for (const auto& p : fine_world) {
    pcl::PointXYZ q;
    q.getVector3fMap() = obj_T_world.topLeftCorner<3, 3>() * p.getVector3fMap() + obj_T_world.topRightCorner<3, 1>();
    if ((q.getVector3fMap().array() >= box_lo.array()).all() && (q.getVector3fMap().array() <= box_hi.array()).all()) {
      near->push_back(q);
    }
  }
  return near;
}

void DepthPoseEstimator::Impl::refine(const PointCloud& fine_world, const UprightPrior& prior, float max_distance_m,
                                      Eigen::Matrix4d& world_T_obj, PoseResult& result) const {
  const IcpParams& ip = params.icp;
  const PointCloud::Ptr source = fine_scene_near(fine_world, world_T_obj, max_distance_m);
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

void DepthPoseEstimator::Impl::score(const PointCloud::ConstPtr& scene, const PointCloud& fine_world,
                                     const Eigen::Matrix4d& world_T_obj, float inlier,
                                     const internal::PreprocessTrace& trace, PoseResult& result) const {
  const float inlier_sq = inlier * inlier;
  const Eigen::Matrix3f R = world_T_obj.topLeftCorner<3, 3>().cast<float>();
  const Eigen::Vector3f t = world_T_obj.topRightCorner<3, 1>().cast<float>();
  const Eigen::Vector3f& viewpoint = params.features.viewpoint_m;
  const bool have_plane = trace.plane.allFinite();
  const float band = static_cast<float>(trace.plane_band_m);
  // Fitness on the finer scene (the voxel centroids of the registration cloud lie up to ~0.7 voxel
  // apart, which would hide shape differences such as a cylinder's against a box's).
  const double fitness_m = fitness_distance_m(inlier);
  const float fitness_sq = static_cast<float>(fitness_m * fitness_m);
  const PointCloud::Ptr fine = fine_scene_near(fine_world, world_T_obj, static_cast<float>(fitness_m));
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
