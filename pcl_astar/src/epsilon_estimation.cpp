/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_astar/core/threads.h>
#include <pcl_astar/epsilon_estimation.h>

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace pcl_astar {

namespace {

double
quantileOf(std::vector<double> v, double q)
{
  if (v.empty())
    return 0.0;
  const std::size_t k =
      std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())) - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

/** One run of estimateEpsilon: the points as a cloud for the k-NN search, the sampling density
 * delta_i, then the paper's rule or the robust one (each a method). */
class EpsilonEstimator {
public:
  EpsilonEstimator(const CloudArrays& a, const KnnSearch& user_knn, int threads)
  : a_(a), dim_(a.dim), threads_(core::resolveThreads(threads)), cloud_(new pcl::PointCloud<pcl::PointXYZ>)
  {
    const std::size_t n = a.size();
    cloud_->resize(n);
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (std::size_t i = 0; i < n; ++i) {
      float* c = (*cloud_)[i].data;
      for (int j = 0; j < 3; ++j) {
        c[j] = j < dim_ ? a.positions[i * dim_ + j] : 0.f;
        lo[j] = std::min(lo[j], static_cast<double>(c[j]));
        hi[j] = std::max(hi[j], static_cast<double>(c[j]));
      }
    }
    diag_ = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                      (hi[2] - lo[2]) * (hi[2] - lo[2]));
    knn_ = user_knn;
    if (!knn_) {
      tree_.setInputCloud(cloud_);
      knn_ = [this](const std::array<float, 3>& q, int k, std::vector<std::size_t>& idx,
                    std::vector<float>& sd) {
        pcl::Indices nn;
        const int found = tree_.nearestKSearch(pcl::PointXYZ(q[0], q[1], q[2]), k, nn, sd);
        idx.assign(nn.begin(), nn.begin() + std::max(0, found));
        return found;
      };
    }
  }

  EpsilonEstimate
  run(EpsilonRule rule, double quantile)
  {
    EpsilonEstimate e;
    e.rule = rule;
    e.quantile = quantile;
    e.points = a_.size();
    // The paper's rule evaluates every point (its delta and epsilon are maxima); the robust
    // rule's per-point epsilon is a median, so it is taken over a deterministic subset of at
    // most kMaxSamples points (every stride-th), which bounds its cost whatever the size.
    constexpr std::size_t kMaxSamples = 8000;
    const bool paper = rule == EpsilonRule::Paper;
    stride_ = paper ? 1 : (a_.size() + kMaxSamples - 1) / kMaxSamples;
    std::vector<double> gamma_paper;
    density(paper, gamma_paper);
    std::vector<double> sampled;
    for (std::size_t i = 0; i < a_.size(); i += stride_)
      sampled.push_back(delta_[i]);
    e.delta_max = *std::max_element(sampled.begin(), sampled.end());
    e.delta_median = quantileOf(sampled, 0.5);
    if (paper)
      paperEpsilon(gamma_paper, e);
    else
      robustEpsilon(quantile, e);
    return e;
  }

private:
  double
  nrm(std::size_t i, int j) const
  {
    return j < dim_ ? a_.normals[i * dim_ + j] : 0.0;
  }

  /** 1. Sampling density: delta_i, the distance to the 4th nearest neighbour (k = 5 counts the
   * point). 2. For the paper's rule, gamma_i: half the distance to the closest back point among
   * 64 neighbours (infinite when there is none). */
  void
  density(bool paper, std::vector<double>& gamma_paper)
  {
    const std::size_t n = a_.size();
    delta_.assign(n, 0.0);
    gamma_paper.assign(paper ? n : 0, std::numeric_limits<double>::infinity());
    const auto count = static_cast<long>(n);
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads_)
    for (long li = 0; li < count; li += static_cast<long>(stride_)) {
      const auto i = static_cast<std::size_t>(li);
      std::vector<std::size_t> nn;
      std::vector<float> d2;
      const float* p = (*cloud_)[i].data;
      const int found = knn_({p[0], p[1], p[2]}, paper ? 64 : 5, nn, d2);
      delta_[i] = found >= 5 ? std::sqrt(static_cast<double>(d2[4]))
                             : std::sqrt(static_cast<double>(d2.empty() ? 0.f : d2.back()));
      if (!paper)
        continue;
      for (int k = 1; k < found; ++k) {
        const std::size_t q = nn[static_cast<std::size_t>(k)];
        const float* pq = (*cloud_)[q].data;
        double s = 0.0;
        for (int j = 0; j < 3; ++j)
          s += nrm(q, j) * (static_cast<double>(pq[j]) - p[j]);
        if (s < 0.0) { // q is a back point of p
          gamma_paper[i] = 0.5 * std::sqrt(static_cast<double>(d2[static_cast<std::size_t>(k)]));
          break;
        }
      }
    }
  }

  /** Lemma 6.1 literally: the max over the points of 2 atan(delta_max / (4 gamma_i)). */
  void
  paperEpsilon(const std::vector<double>& gamma_paper, EpsilonEstimate& e) const
  {
    std::vector<double> per_point;
    double literal = 0.0;
    for (const double g : gamma_paper) {
      if (std::isfinite(g) && g > 0.0) {
        const double v = 2.0 * std::atan(e.delta_max / (4.0 * g));
        per_point.push_back(v);
        literal = std::max(literal, v);
      }
      else if (g == 0.0)
        literal = M_PI; // coincident back point: the Lemma degenerates
    }
    e.literal_max = std::min(literal, M_PI / 2.0);
    e.finite_points = per_point.size();
    e.per_point_median = quantileOf(per_point, 0.5);
    e.epsilon = e.literal_max > 0.0 ? e.literal_max : M_PI / 180.0;
  }

  /** The radius of the largest ball tangent to p_i on its outer side that holds no sample
   * beyond p_i's own neighbourhood (the shrinking ball of Ma et al. 2012); -1 when the ball
   * never met a sample (an unbounded outside). */
  double
  shrinkingBall(std::size_t i) const
  {
    // Samples within kExclusion * delta_i of p_i count as p_i's own wall (measured on the
    // shared models: 1, 2 and 4 give medians of 1.7/1.5/1.4 deg on horse, 6.4/5.3/3.7 on
    // armadillo): their noise would shrink the ball to the scale of the sampling instead of the
    // gap to the opposite wall.
    constexpr double kExclusion = 4.0;
    std::vector<std::size_t> nn;
    std::vector<float> d2;
    const float* p = (*cloud_)[i].data;
    double r = 0.25 * diag_;
    const double exclusion2 = (kExclusion * delta_[i]) * (kExclusion * delta_[i]);
    bool finite = false;
    for (int it = 0; it < 40; ++it) {
      std::array<float, 3> c;
      for (int j = 0; j < 3; ++j)
        c[j] = static_cast<float>(p[j] + r * nrm(i, j));
      const int found = knn_(c, 16, nn, d2);
      if (found < 1)
        break;
      std::size_t q = i;
      double dq = INFINITY;
      for (int t = 0; t < found && q == i; ++t) {
        const std::size_t cand = nn[static_cast<std::size_t>(t)];
        if (cand == i || squaredDistance(cand, p) <= exclusion2)
          continue;
        q = cand;
        dq = std::sqrt(static_cast<double>(d2[static_cast<std::size_t>(t)]));
      }
      if (q == i || dq >= r * (1.0 - 1e-6))
        break; // empty ball: r is final
      // The ball through p and q tangent to p's tangent plane, on the outer side.
      const float* pq = (*cloud_)[q].data;
      double dd = 0.0, dn = 0.0;
      for (int j = 0; j < 3; ++j) {
        const double v = static_cast<double>(pq[j]) - p[j];
        dd += v * v;
        dn += v * nrm(i, j);
      }
      if (!(dn > 0.0) || !(dd / (2.0 * dn) < r))
        break;
      r = dd / (2.0 * dn);
      finite = true;
    }
    return finite && r > 0.0 ? r : -1.0;
  }

  double
  squaredDistance(std::size_t k, const float* p) const
  {
    const float* pk = (*cloud_)[k].data;
    double d2 = 0.0;
    for (int j = 0; j < 3; ++j)
      d2 += (static_cast<double>(pk[j]) - p[j]) * (static_cast<double>(pk[j]) - p[j]);
    return d2;
  }

  /** The robust rule: a quantile of 2 atan(delta_i / (4 r_i)) over the sampled points with a
   * finite ball, clamped to [0.5, 10] degrees. */
  void
  robustEpsilon(double quantile, EpsilonEstimate& e) const
  {
    const auto samples = static_cast<long>((a_.size() + stride_ - 1) / stride_);
    std::vector<double> ball(static_cast<std::size_t>(samples), -1.0);
#pragma omp parallel for schedule(dynamic, 64) num_threads(threads_)
    for (long ls = 0; ls < samples; ++ls) {
      const std::size_t i = static_cast<std::size_t>(ls) * stride_;
      const double r = shrinkingBall(i);
      if (r > 0.0)
        ball[static_cast<std::size_t>(ls)] = 2.0 * std::atan(delta_[i] / (4.0 * r));
    }
    std::vector<double> per_point;
    for (const double b : ball)
      if (b >= 0.0)
        per_point.push_back(b);
    e.finite_points = per_point.size();
    e.per_point_median = quantileOf(per_point, 0.5);
    const double eps = per_point.empty() ? 0.0 : quantileOf(per_point, quantile);
    e.epsilon = std::clamp(eps, 0.5 * M_PI / 180.0, 10.0 * M_PI / 180.0);
  }

  const CloudArrays& a_;
  const int dim_;
  const int threads_;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud_;
  double diag_ = 0.0;
  pcl::KdTreeFLANN<pcl::PointXYZ> tree_;
  KnnSearch knn_;
  std::size_t stride_ = 1;
  std::vector<double> delta_;
};

} // namespace

EpsilonEstimate
estimateEpsilon(const CloudArrays& a,
                EpsilonRule rule,
                double quantile,
                const KnnSearch& user_knn,
                int threads)
{
  if (!(quantile > 0.0) || !(quantile <= 1.0))
    throw std::invalid_argument("the epsilon quantile must be in (0, 1]");
  if (a.size() < 5)
    throw std::invalid_argument("estimating epsilon needs at least 5 valid points, got " +
                                std::to_string(a.size()));
  return EpsilonEstimator(a, user_knn, threads).run(rule, quantile);
}

} // namespace pcl_astar
