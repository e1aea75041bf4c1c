/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * findOutliers(): the distinct finite positions in an order of their own, their nearest
 * neighbours (core::nearestNeighbours), then two local tests per position: its reach against
 * its neighbours' (sparse), its distance from their plane against their spread (off-surface).
 */
#include <pcl_astar/outliers.h>

#include <pcl_astar/core/decomposition_options.h>
#include <pcl_astar/core/neighbours.h>
#include <pcl_astar/core/threads.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace pcl_astar {

namespace {

/** The reach of a point: the mean distance to its kReachFirst-th to kReachLast-th nearest
 * neighbours, past the other points of a cluster of up to 5. */
constexpr std::size_t kReachFirst = 5, kReachLast = 8;
/** The off-surface test refits the plane without this many of the neighbours. */
constexpr std::size_t kTrimmed = 1;
/** The off-surface test's floor, in reaches, for a point its neighbours do not surround. */
constexpr double kBesideFloor = 0.6;
/** Positions rounded on a grid coarser than this fraction of the median reach are not examined. */
constexpr double kCoarseRounding = 0.05;
/** The surrounded test's largest angle without a neighbour (radians). */
constexpr double kLargestGap = 0.75 * M_PI;
/** A position is planar when its least spread (squared) is under this fraction of the whole. */
constexpr double kPlanar = 0.05;

/** The distinct finite positions (D floats each) in lexicographic order, and per input point
 * the index of its position among them (kNone: not finite). */
struct Distinct {
  static constexpr std::uint32_t kNone = 0xffffffffu;
  std::vector<float> pos;
  std::vector<std::uint32_t> of;
  std::size_t finite = 0;

  std::size_t
  size(int dim) const
  {
    return pos.size() / static_cast<std::size_t>(dim);
  }
};

Distinct
distinctPositions(const float* positions, std::size_t n, int dim, std::size_t stride)
{
  Distinct d;
  d.of.assign(n, Distinct::kNone);
  const auto at = [&](std::uint32_t i) { return positions + static_cast<std::size_t>(i) * stride; };
  std::vector<std::uint32_t> order;
  order.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float* p = at(static_cast<std::uint32_t>(i));
    if (std::all_of(p, p + dim, [](float v) { return std::isfinite(v); }))
      order.push_back(static_cast<std::uint32_t>(i));
  }
  d.finite = order.size();
  // Lexicographic, ties (copies of one position) by index: the positions' order does not
  // depend on the points' order.
  std::sort(order.begin(), order.end(), [&](std::uint32_t i, std::uint32_t j) {
    const float *a = at(i), *b = at(j);
    for (int k = 0; k < dim; ++k)
      if (a[k] != b[k])
        return a[k] < b[k];
    return i < j;
  });
  d.pos.reserve(order.size() * dim);
  for (std::size_t t = 0; t < order.size(); ++t) {
    const float* p = at(order[t]);
    if (t == 0 || !std::equal(p, p + dim, at(order[t - 1])))
      d.pos.insert(d.pos.end(), p, p + dim);
    d.of[order[t]] = static_cast<std::uint32_t>(d.size(dim) - 1);
  }
  return d;
}

/** Per position, its reach (kReachFirst-th to kReachLast-th neighbours' mean distance). */
std::vector<float>
reaches(const core::Neighbours& nb, std::size_t m)
{
  std::vector<float> reach(m);
  const std::size_t last = std::min(kReachLast, nb.count);
  const std::size_t first = std::min(kReachFirst, last);
  for (std::size_t i = 0; i < m; ++i) {
    double sum = 0.0;
    for (std::size_t j = first; j <= last; ++j)
      sum += nb.kth(i, j);
    reach[i] = static_cast<float>(sum / static_cast<double>(last - first + 1));
  }
  return reach;
}

/** The plane (a line in 2D) of some of a position's neighbours: their centroid, the unit normal
 * of least spread, and their spread (root mean square distance) about it. */
template <int D>
struct Plane {
  Eigen::Matrix<double, D, 1> centre, normal;
  Eigen::Matrix<double, D, D> frame; ///< the directions of least to most spread, as columns
  double spread = 0.0;
};

/** The least-squares plane of the neighbours \a rows[0, count) of a position, about \a origin
 * (the position itself), in units of \a scale. */
template <int D>
Plane<D>
fitPlane(const float* pos, const std::uint32_t* rows, std::size_t count, const float* origin,
         double scale)
{
  using Vec = Eigen::Matrix<double, D, 1>;
  Vec mean = Vec::Zero();
  Eigen::Matrix<double, D, D> cov = Eigen::Matrix<double, D, D>::Zero();
  std::array<Vec, 64> q;
  for (std::size_t k = 0; k < count; ++k) {
    for (int j = 0; j < D; ++j)
      q[k][j] = (static_cast<double>(pos[D * rows[k] + j]) - origin[j]) / scale;
    mean += q[k];
  }
  mean /= static_cast<double>(count);
  for (std::size_t k = 0; k < count; ++k)
    cov += (q[k] - mean) * (q[k] - mean).transpose();
  cov /= static_cast<double>(count);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, D, D>> eig;
  eig.computeDirect(cov);
  Plane<D> plane;
  plane.centre = mean;
  plane.frame = eig.eigenvectors();
  plane.normal = plane.frame.col(0).normalized();
  plane.spread = std::sqrt(std::max(0.0, eig.eigenvalues()[0]));
  return plane;
}

/** The height of the origin (the position) above the quadric surface (a parabola in 2D) fitted
 * to the neighbours \a rows[0, count) over their plane, and their spread about it (root mean
 * square residual per degree of freedom), in units of \a scale: a curved surface is no spread.
 * Neighbours that do not span their plane fall back to the plane's height and spread. */
template <int D>
std::pair<double, double>
offQuadric(const float* pos, const std::uint32_t* rows, std::size_t count, const float* origin,
           double scale, const Plane<D>& plane)
{
  constexpr int kTerms = D == 3 ? 6 : 3; // 1, u, v, u^2, uv, v^2 (2D: 1, u, u^2)
  const auto terms = [](const Eigen::Matrix<double, D, 1>& t, double* row) {
    row[0] = 1.0;
    row[1] = t[1];
    if (D == 3) {
      row[2] = t[D - 1];
      row[3] = t[1] * t[1];
      row[4] = t[1] * t[D - 1];
      row[5] = t[D - 1] * t[D - 1];
    }
    else
      row[2] = t[1] * t[1];
  };
  const std::pair<double, double> flat{std::abs(plane.normal.dot(plane.centre)), plane.spread};
  if (count < static_cast<std::size_t>(kTerms) + 3)
    return flat;
  // The normal equations, on the stack (a QR of the count x kTerms system allocated per point).
  using Row = Eigen::Matrix<double, kTerms, 1>;
  std::array<Row, 64> rows_of;
  std::array<double, 64> w;
  Eigen::Matrix<double, kTerms, kTerms> ata = Eigen::Matrix<double, kTerms, kTerms>::Zero();
  Row atw = Row::Zero();
  for (std::size_t k = 0; k < count; ++k) {
    Eigen::Matrix<double, D, 1> q;
    for (int j = 0; j < D; ++j)
      q[j] = (static_cast<double>(pos[D * rows[k] + j]) - origin[j]) / scale;
    const Eigen::Matrix<double, D, 1> t = plane.frame.transpose() * (q - plane.centre);
    terms(t, rows_of[k].data());
    w[k] = t[0];
    ata += rows_of[k] * rows_of[k].transpose();
    atw += w[k] * rows_of[k];
  }
  const Eigen::ColPivHouseholderQR<Eigen::Matrix<double, kTerms, kTerms>> qr(ata);
  if (qr.rank() < kTerms)
    return flat;
  const Row c = qr.solve(atw);
  double ssr = 0.0;
  for (std::size_t k = 0; k < count; ++k)
    ssr += (rows_of[k].dot(c) - w[k]) * (rows_of[k].dot(c) - w[k]);
  const Eigen::Matrix<double, D, 1> t0 = -plane.frame.transpose() * plane.centre;
  Row at0;
  terms(t0, at0.data());
  return {std::abs(t0[0] - at0.dot(c)), std::sqrt(ssr / static_cast<double>(count - kTerms))};
}

/** Whether the neighbours \a rows[0, count) surround the foot of the origin (the position) on
 * their plane: no angle about it larger than kLargestGap without one of them (2D: at least
 * two on either side). A point beside a sharp edge, whose neighbours happen to lie all on the
 * other face, is not surrounded by them: it is not taken for a point off that face. */
template <int D>
bool
surrounded(const float* pos, const std::uint32_t* rows, std::size_t count, const float* origin,
           double scale, const Plane<D>& plane)
{
  const Eigen::Matrix<double, D, 1> foot = -plane.frame.transpose() * plane.centre;
  std::array<double, 64> angle;
  std::size_t below = 0;
  for (std::size_t k = 0; k < count; ++k) {
    Eigen::Matrix<double, D, 1> q;
    for (int j = 0; j < D; ++j)
      q[j] = (static_cast<double>(pos[D * rows[k] + j]) - origin[j]) / scale;
    const Eigen::Matrix<double, D, 1> t = plane.frame.transpose() * (q - plane.centre) - foot;
    below += t[1] < 0.0;
    angle[k] = D == 3 ? std::atan2(t[D - 1], t[1]) : 0.0;
  }
  if (D == 2)
    return below >= 2 && count - below >= 2;
  std::sort(angle.begin(), angle.begin() + count);
  double gap = angle[0] + 2.0 * M_PI - angle[count - 1];
  for (std::size_t k = 1; k < count; ++k)
    gap = std::max(gap, angle[k] - angle[k - 1]);
  return gap <= kLargestGap;
}

/** What the off-surface test measures about a position, in units of the surface's reach. */
struct OffSurface {
  double height = 0.0; ///< above the quadric of its neighbours
  double spread = 0.0; ///< theirs about it
  bool surrounded = false; ///< they surround its foot on their plane
};

/** The off-surface test's measures: the plane of the neighbours, refitted without the
 * kTrimmed farthest from it (another outlier among the neighbours, as a pair of outliers side
 * by side, does not tilt it), then the quadric over it. */
template <int D>
OffSurface
offSurface(const float* pos, const core::Neighbours& nb, std::size_t i, double scale)
{
  const std::size_t k = nb.count, keep = k - kTrimmed;
  const std::uint32_t* row = nb.index.data() + i * k;
  const float* origin = pos + D * i;
  const Plane<D> all = fitPlane<D>(pos, row, k, origin, scale);
  std::array<std::pair<double, std::uint32_t>, 64> by_residual;
  for (std::size_t t = 0; t < k; ++t) {
    Eigen::Matrix<double, D, 1> q;
    for (int j = 0; j < D; ++j)
      q[j] = (static_cast<double>(pos[D * row[t] + j]) - origin[j]) / scale;
    by_residual[t] = {std::abs(all.normal.dot(q - all.centre)), row[t]};
  }
  // Ties in residual by position index: the kept set does not depend on the neighbours' order.
  std::sort(by_residual.begin(), by_residual.begin() + k);
  std::array<std::uint32_t, 64> kept;
  for (std::size_t t = 0; t < keep; ++t)
    kept[t] = by_residual[t].second;
  std::sort(kept.begin(), kept.begin() + keep);
  const Plane<D> near = fitPlane<D>(pos, kept.data(), keep, origin, scale);
  const auto [height, spread] = offQuadric<D>(pos, kept.data(), keep, origin, scale, near);
  return {height, spread, surrounded<D>(pos, kept.data(), keep, origin, scale, near)};
}

/** Per position, whether it and its neighbours lie close to one plane (a line in 2D): their
 * least spread is under kPlanar of their whole spread (squared). Surface samples are; points
 * scattered in space, as outliers among outliers, are not. */
template <int D>
std::vector<std::uint8_t>
planarPositions(const std::vector<float>& pos, const core::Neighbours& nb, int threads)
{
  const std::size_t m = pos.size() / D, k = nb.count;
  std::vector<std::uint8_t> planar(m, 0);
#pragma omp parallel for schedule(dynamic, 1024) num_threads(threads)
  for (std::ptrdiff_t s = 0; s < static_cast<std::ptrdiff_t>(m); ++s) {
    const std::size_t i = static_cast<std::size_t>(s);
    std::array<std::uint32_t, 65> rows;
    std::copy_n(nb.index.data() + i * k, k, rows.begin());
    rows[k] = static_cast<std::uint32_t>(i);
    const double scale = std::max(nb.kth(i, k), 1e-30f);
    using Mat = Eigen::Matrix<double, D, D>;
    Eigen::Matrix<double, D, 1> mean = Eigen::Matrix<double, D, 1>::Zero();
    Mat cov = Mat::Zero();
    for (std::size_t t = 0; t <= k; ++t) {
      Eigen::Matrix<double, D, 1> q;
      for (int j = 0; j < D; ++j)
        q[j] = (static_cast<double>(pos[D * rows[t] + j]) - pos[D * i + j]) / scale;
      mean += q;
      cov += q * q.transpose();
    }
    mean /= static_cast<double>(k + 1);
    cov = cov / static_cast<double>(k + 1) - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Mat> eig;
    eig.computeDirect(cov, Eigen::EigenvaluesOnly);
    const auto& l = eig.eigenvalues();
    planar[i] = l[0] <= kPlanar * l.sum();
  }
  return planar;
}

/** Per position, the reach a surface sample has there: at a planar position, the median
 * reach of the planar positions among it and its neighbours; elsewhere that of the nearest
 * planar position (the surface nearest to an outlier amid other outliers, whose own
 * neighbours are outliers as sparse as itself). Without any planar position, the median
 * reach of each position's neighbours. */
template <int D>
std::vector<float>
surfaceReach(const std::vector<float>& pos, const core::Neighbours& nb,
             const std::vector<float>& reach, const std::vector<std::uint8_t>& planar, int threads)
{
  const std::size_t m = reach.size(), k = nb.count;
  const bool none = std::find(planar.begin(), planar.end(), 1) == planar.end();
  std::vector<float> ref(m, 0.f);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::ptrdiff_t s = 0; s < static_cast<std::ptrdiff_t>(m); ++s) {
    const std::size_t i = static_cast<std::size_t>(s);
    if (!none && !planar[i])
      continue;
    std::array<float, 65> around;
    std::size_t count = 0;
    if (!none)
      around[count++] = reach[i];
    for (std::size_t t = 0; t < k; ++t)
      if (none || planar[nb.index[i * k + t]])
        around[count++] = reach[nb.index[i * k + t]];
    std::nth_element(around.begin(), around.begin() + count / 2, around.begin() + count);
    ref[i] = around[count / 2];
  }
  if (none)
    return ref;
  std::vector<float> fixed, queries;
  std::vector<std::uint32_t> fixed_index, query_index;
  for (std::size_t i = 0; i < m; ++i) {
    auto& to = planar[i] ? fixed : queries;
    to.insert(to.end(), pos.begin() + D * i, pos.begin() + D * (i + 1));
    (planar[i] ? fixed_index : query_index).push_back(static_cast<std::uint32_t>(i));
  }
  const std::vector<std::uint32_t> nearest = core::nearestIndices<D>(
      fixed.data(), fixed_index.size(), queries.data(), query_index.size(), threads);
  for (std::size_t t = 0; t < query_index.size(); ++t)
    ref[query_index[t]] = ref[fixed_index[nearest[t]]];
  return ref;
}

/** Whether float32 rounds the positions on a grid too coarse for the tests: its step (at the
 * largest coordinate) above kCoarseRounding of the median reach (a cloud 4e6 from the origin,
 * whose 0.25 to 0.5 steps make a lattice of its surface). */
bool
coarselyRounded(const std::vector<float>& pos, const std::vector<float>& reach)
{
  float largest = 0.f;
  for (const float v : pos)
    largest = std::max(largest, std::abs(v));
  std::vector<float> sorted = reach;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double step = std::numeric_limits<float>::epsilon() * static_cast<double>(largest);
  return step > kCoarseRounding * sorted[sorted.size() / 2];
}

/** Per distinct position: 0 kept, 1 sparse, 2 off the surface; empty when the positions are
 * rounded too coarsely to examine (coarselyRounded). */
template <int D>
std::vector<std::uint8_t>
flagPositions(const std::vector<float>& pos, const OutlierOptions& o)
{
  const std::size_t m = pos.size() / D;
  const int threads = core::resolveThreads(o.threads);
  const core::Neighbours nb =
      core::nearestNeighbours<D>(pos.data(), m, static_cast<std::size_t>(o.neighbours), threads);
  const std::vector<float> reach = reaches(nb, m);
  if (coarselyRounded(pos, reach))
    return {};
  const std::vector<float> ref =
      surfaceReach<D>(pos, nb, reach, planarPositions<D>(pos, nb, threads), threads);
  std::vector<std::uint8_t> flag(m, 0);
#pragma omp parallel for schedule(dynamic, 1024) num_threads(threads)
  for (std::ptrdiff_t s = 0; s < static_cast<std::ptrdiff_t>(m); ++s) {
    const std::size_t i = static_cast<std::size_t>(s);
    const double local = ref[i];
    if (!(local > 0.0))
      continue; // no scale to judge by
    const auto [h, spread, around] = offSurface<D>(pos.data(), nb, i, local);
    // A point on a surface that its neighbours sample closely is no outlier, however sparse
    // (a gap along a curve in 2D).
    const bool on_surface = h <= o.plane_floor && spread <= o.plane_floor;
    if (reach[i] > o.sparse_ratio * local && !on_surface)
      flag[i] = 1;
    // Beside its neighbours rather than above them (a sharp edge whose other face they
    // happen to miss), a point must be farther than a reach from their surface.
    else if (h > o.plane_ratio * spread && h > (around ? o.plane_floor : kBesideFloor))
      flag[i] = 2;
  }
  return flag;
}

} // namespace

void
OutlierOptions::validate() const
{
  const auto check = [](bool ok, const char* field, const std::string& rule) {
    if (!ok)
      throw core::OptionError(field, "must be " + rule);
  };
  check(neighbours >= 8 && neighbours <= 64, "neighbours",
        "a whole number in [8, 64], got " + std::to_string(neighbours));
  check(std::isfinite(sparse_ratio) && sparse_ratio > 1.0, "sparse_ratio",
        "a finite number above 1, got " + std::to_string(sparse_ratio));
  check(std::isfinite(plane_ratio) && plane_ratio > 1.0, "plane_ratio",
        "a finite number above 1, got " + std::to_string(plane_ratio));
  check(std::isfinite(plane_floor) && plane_floor > 0.0, "plane_floor",
        "a finite number above 0, got " + std::to_string(plane_floor));
  check(min_positions >= 2 * static_cast<std::size_t>(neighbours), "min_positions",
        "at least twice neighbours, got " + std::to_string(min_positions));
  check(threads >= 0, "threads", "0 (all cores) or positive, got " + std::to_string(threads));
}

std::string
OutlierReport::rule(const OutlierOptions& o)
{
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "of %d neighbours: a reach (mean distance to the 5th to 8th nearest) above %g "
                "times the nearest planar points' median reach, off the quadric the neighbours "
                "sample; or off that quadric by %g times their spread about it and %g times "
                "that reach (%g beside them)",
                o.neighbours, o.sparse_ratio, o.plane_ratio, o.plane_floor, kBesideFloor);
  return buf;
}

std::vector<std::uint8_t>
findOutliers(const float* positions, std::size_t n, int dim, const OutlierOptions& options,
             OutlierReport* report, std::size_t stride)
{
  const auto t0 = std::chrono::steady_clock::now();
  if (dim != 2 && dim != 3)
    throw std::invalid_argument("findOutliers: dim must be 2 or 3, got " + std::to_string(dim));
  if (stride == 0)
    stride = static_cast<std::size_t>(dim);
  if (stride < static_cast<std::size_t>(dim))
    throw std::invalid_argument("findOutliers: a stride of " + std::to_string(stride) +
                                " floats is below the dimension");
  options.validate();
  OutlierReport r;
  std::vector<std::uint8_t> out(n, 0);
  const Distinct d = distinctPositions(positions, n, dim, stride);
  r.examined = d.finite;
  r.positions = d.size(dim);
  r.ran = r.positions >= options.min_positions;
  if (r.ran) {
    const std::vector<std::uint8_t> flag =
        dim == 2 ? flagPositions<2>(d.pos, options) : flagPositions<3>(d.pos, options);
    r.ran = !flag.empty();
    for (std::size_t i = 0; i < n && r.ran; ++i) {
      if (d.of[i] == Distinct::kNone || flag[d.of[i]] == 0)
        continue;
      out[i] = 1;
      ++r.found;
      r.sparse += flag[d.of[i]] == 1;
      r.off_surface += flag[d.of[i]] == 2;
    }
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (report)
    *report = r;
  return out;
}

} // namespace pcl_astar
