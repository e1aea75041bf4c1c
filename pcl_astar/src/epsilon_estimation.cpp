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

const char*
toString(EpsilonRule rule)
{
  return rule == EpsilonRule::Paper ? "paper" : "robust";
}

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
  const std::size_t n = a.size();
  if (n < 5)
    throw std::invalid_argument("estimating epsilon needs at least 5 valid points, got " +
                                std::to_string(n));
  const int dim = a.dim;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize(n);
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (std::size_t i = 0; i < n; ++i) {
    float* c = (*cloud)[i].data;
    for (int j = 0; j < 3; ++j) {
      c[j] = j < dim ? a.positions[i * dim + j] : 0.f;
      lo[j] = std::min(lo[j], static_cast<double>(c[j]));
      hi[j] = std::max(hi[j], static_cast<double>(c[j]));
    }
  }
  const double diag =
      std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                (hi[2] - lo[2]) * (hi[2] - lo[2]));
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  KnnSearch knn = user_knn;
  if (!knn) {
    tree.setInputCloud(cloud);
    knn = [&tree](const std::array<float, 3>& q, int k, std::vector<std::size_t>& idx,
                  std::vector<float>& sd) {
      pcl::Indices nn;
      pcl::PointXYZ p(q[0], q[1], q[2]);
      const int found = tree.nearestKSearch(p, k, nn, sd);
      idx.assign(nn.begin(), nn.begin() + std::max(0, found));
      return found;
    };
  }
  auto nrm = [&](std::size_t i, int j) -> double {
    return j < dim ? a.normals[i * dim + j] : 0.0;
  };

  EpsilonEstimate e;
  e.rule = rule;
  e.quantile = quantile;
  e.points = n;
  std::vector<double> delta(n);
  std::vector<double> per_point;
  per_point.reserve(n);
  // 1. Sampling density: distance to the 4th nearest neighbour (k = 5 counts the point).
  // 2. The paper's gamma (Paper rule only): half the distance to the closest back point among
  //    64 neighbours.
  // The paper's rule evaluates every point (its delta and epsilon are maxima); the robust rule's
  // per-point epsilon is a median, so it is taken over a deterministic subset of at most
  // kMaxSamples points (every stride-th), which bounds its cost whatever the cloud's size.
  constexpr std::size_t kMaxSamples = 8000;
  const bool paper = rule == EpsilonRule::Paper;
  const std::size_t stride = paper ? 1 : (n + kMaxSamples - 1) / kMaxSamples;
  std::vector<double> gamma_paper(n, std::numeric_limits<double>::infinity());
  const auto count = static_cast<long>(n);
#pragma omp parallel for schedule(dynamic, 256) num_threads(core::resolveThreads(threads))
  for (long li = 0; li < count; li += static_cast<long>(stride)) {
    const auto i = static_cast<std::size_t>(li);
    std::vector<std::size_t> nn;
    std::vector<float> d2;
    const float* p = (*cloud)[i].data;
    const int found = knn({p[0], p[1], p[2]}, paper ? 64 : 5, nn, d2);
    delta[i] = found >= 5 ? std::sqrt(static_cast<double>(d2[4]))
                          : std::sqrt(static_cast<double>(d2.empty() ? 0.f : d2.back()));
    if (!paper)
      continue;
    for (int k = 1; k < found; ++k) {
      const std::size_t q = nn[static_cast<std::size_t>(k)];
      const float* pq = (*cloud)[q].data;
      double s = 0.0;
      for (int j = 0; j < 3; ++j)
        s += nrm(q, j) * (static_cast<double>(pq[j]) - p[j]);
      if (s < 0.0) { // q is a back point of p
        gamma_paper[i] = 0.5 * std::sqrt(static_cast<double>(d2[static_cast<std::size_t>(k)]));
        break;
      }
    }
  }
  {
    std::vector<double> sampled;
    for (std::size_t i = 0; i < n; i += stride)
      sampled.push_back(delta[i]);
    e.delta_max = *std::max_element(sampled.begin(), sampled.end());
    e.delta_median = quantileOf(sampled, 0.5);
  }

  if (paper) {
    double literal = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      if (std::isfinite(gamma_paper[i]) && gamma_paper[i] > 0.0) {
        const double v = 2.0 * std::atan(e.delta_max / (4.0 * gamma_paper[i]));
        per_point.push_back(v);
        literal = std::max(literal, v);
      }
      else if (gamma_paper[i] == 0.0)
        literal = M_PI; // coincident back point: the Lemma degenerates
    }
    e.literal_max = std::min(literal, M_PI / 2.0);
    e.finite_points = per_point.size();
    e.per_point_median = quantileOf(per_point, 0.5);
    e.epsilon = e.literal_max > 0.0 ? e.literal_max : M_PI / 180.0;
    return e;
  }

  // Robust: shrinking ball from outside (Ma et al. 2012): the largest ball tangent to p_i on
  // its outer side that holds no sample (beyond p_i's own neighbourhood).
  const double r_max = diag;
  // Samples within kExclusion * delta_i of p_i count as p_i's own wall (measured on the shared
  // models: 1, 2 and 4 give medians of 1.7/1.5/1.4 deg on horse, 6.4/5.3/3.7 on armadillo).
  constexpr double kExclusion = 4.0;
  const auto samples = static_cast<long>((n + stride - 1) / stride);
  std::vector<double> ball(static_cast<std::size_t>(samples), -1.0);
#pragma omp parallel for schedule(dynamic, 64) num_threads(core::resolveThreads(threads))
  for (long ls = 0; ls < samples; ++ls) {
    const std::size_t i = static_cast<std::size_t>(ls) * stride;
    std::vector<std::size_t> nn;
    std::vector<float> d2;
    const float* p = (*cloud)[i].data;
    double r = 0.25 * r_max;
    const double exclusion2 = (kExclusion * delta[i]) * (kExclusion * delta[i]);
    bool finite = false;
    for (int it = 0; it < 40; ++it) {
      std::array<float, 3> c;
      for (int j = 0; j < 3; ++j)
        c[j] = static_cast<float>(p[j] + r * nrm(i, j));
      // The nearest sample to the centre, ignoring p's own neighbourhood (within
      // kExclusion * delta_i): those are the same wall, and their noise would shrink the ball to
      // the scale of the sampling instead of the gap to the opposite wall.
      const int found = knn(c, 16, nn, d2);
      if (found < 1)
        break;
      std::size_t q = i;
      double dq = INFINITY;
      for (int t = 0; t < found; ++t) {
        const std::size_t cand = nn[static_cast<std::size_t>(t)];
        if (cand == i)
          continue;
        const float* pc = (*cloud)[cand].data;
        double dp2 = 0.0;
        for (int j = 0; j < 3; ++j)
          dp2 += (static_cast<double>(pc[j]) - p[j]) * (static_cast<double>(pc[j]) - p[j]);
        if (dp2 <= exclusion2)
          continue;
        q = cand;
        dq = std::sqrt(static_cast<double>(d2[static_cast<std::size_t>(t)]));
        break;
      }
      if (q == i || dq >= r * (1.0 - 1e-6))
        break; // empty ball: r is final
      // The ball through p and q tangent to p's tangent plane, on the outer side.
      const float* pq = (*cloud)[q].data;
      double dd = 0.0, dn = 0.0;
      for (int j = 0; j < 3; ++j) {
        const double v = static_cast<double>(pq[j]) - p[j];
        dd += v * v;
        dn += v * nrm(i, j);
      }
      if (!(dn > 0.0))
        break;
      const double r_new = dd / (2.0 * dn);
      if (!(r_new < r))
        break;
      r = r_new;
      finite = true;
    }
    if (finite && r > 0.0)
      ball[static_cast<std::size_t>(ls)] = 2.0 * std::atan(delta[i] / (4.0 * r));
  }
  for (const double b : ball)
    if (b >= 0.0)
      per_point.push_back(b);
  e.finite_points = per_point.size();
  e.per_point_median = quantileOf(per_point, 0.5);
  double eps = per_point.empty() ? 0.0 : quantileOf(per_point, quantile);
  eps = std::clamp(eps, 0.5 * M_PI / 180.0, 10.0 * M_PI / 180.0);
  e.epsilon = eps;
  return e;
}

} // namespace pcl_astar
