// Descriptor matching and seeded multi-threaded RANSAC on triangle-similar samples (the RANSAC hypothesis
// of a cluster).
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>

#include "estimator_impl.hpp"
#include "rovi_vision/depth/kabsch.hpp"

namespace rovi_vision {
namespace depth {

namespace {

using internal::add_time;
using internal::orthonormalised;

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
    up_ = to_vector3f(p_.up_axis).normalized();
    const float max_tilt_rad = static_cast<float>(p_.max_tilt_rad);
    min_up_cos_ = max_tilt_rad >= static_cast<float>(M_PI) ? -2.0f : std::cos(max_tilt_rad);
    const float pre_tilt = max_tilt_rad + kPreTiltMargin;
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

}  // namespace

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

}  // namespace depth
}  // namespace rovi_vision
