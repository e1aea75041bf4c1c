/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_astar/core/huge_pages.h>
#include <pcl_astar/core/sort_keys.h>
#include <pcl_astar/core/threads.h>
#include <pcl_astar/normal_orientation.h>

#include "normal_repair.h"

#include <pcl_astar/core/neighbours.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cstring>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <utility>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pcl_astar {

std::string
OrientationReport::summary() const
{
  char buf[400];
  std::snprintf(buf, sizeof(buf),
                "%zu points oriented in %zu part(s) (%zu of under 10 points), %zu flipped; "
                "%.2f%% of %zu neighbour pairs still disagree; weakest outward vote %.2f; "
                "confidence %.3f",
                points, components, small_components, flipped, 100.0 * disagreement(), edges,
                weakest_sign_vote, confidence());
  std::string out = buf;
  std::snprintf(buf, sizeof(buf), "; noise estimate %.3g; %zu sign(s) changed by the winding-number check",
                noise, repaired);
  out += buf;
  if (duplicates > 0)
    out += "; " + std::to_string(duplicates) + " exact duplicates given their point's normal";
  return out;
}

namespace {

constexpr std::uint32_t kNone = 0xffffffffu;
/** The fewest points the winding-number check and the noise slack run on: a sparser cloud
 * (a mesh's few vertices, each corner with one face's normal) samples its surface too coarsely
 * for a winding number or a noise estimate to mean anything. */
constexpr std::size_t kCheckFrom = 1000;
/** The slack of the propagation test, in noise levels. */
constexpr double kSlack = 3.0;

/** Least-significant-digit radix sort of 64-bit keys, 16 bits a pass (a pass whose digit is
 * the same for every key is skipped). */
void
radixSort(std::vector<std::uint64_t>& keys)
{
  std::vector<std::uint64_t> tmp;
  core::resizeHuge(tmp, keys.size());
  std::vector<std::size_t> count(65537);
  for (int shift = 0; shift < 64; shift += 16) {
    std::fill(count.begin(), count.end(), 0);
    for (const std::uint64_t k : keys)
      ++count[((k >> shift) & 0xffffu) + 1];
    if (std::any_of(count.begin() + 1, count.end(), [&](std::size_t c) { return c == keys.size(); }))
      continue;
    for (std::size_t d = 0; d < 65536; ++d)
      count[d + 1] += count[d];
    for (const std::uint64_t k : keys)
      tmp[count[(k >> shift) & 0xffffu]++] = k;
    keys.swap(tmp);
  }
}

struct Vec3 {
  double x = 0, y = 0, z = 0;
};

inline double
dot(const Vec3& a, const Vec3& b)
{
  return a.x * b.x + a.y * b.y + a.z * b.z;
}

/** s_ij = n_i . R(n_j), R the reflection across the bisector plane of p_i p_j. The part of
 * p_j - p_i along n_i within \a slack (about twice the noise level) is no evidence of
 * curvature on a noisy scan: it is taken off before the reflection, so that noise across the
 * surface does not tilt the reflection plane (slack 0: the test of a clean surface). */
inline double
propagationTest(const Vec3& pi, const Vec3& ni, const Vec3& pj, const Vec3& nj, double slack)
{
  Vec3 e{pj.x - pi.x, pj.y - pi.y, pj.z - pi.z};
  if (slack > 0.0) {
    const double x = dot(e, ni);
    const double cut = std::copysign(std::max(0.0, std::abs(x) - slack), x) - x;
    e = Vec3{e.x + cut * ni.x, e.y + cut * ni.y, e.z + cut * ni.z};
  }
  const double len2 = dot(e, e);
  if (!(len2 > 0.0))
    return dot(ni, nj); // coincident points: plain agreement
  const double f = 2.0 * dot(nj, e) / len2;
  const Vec3 r{nj.x - f * e.x, nj.y - f * e.y, nj.z - f * e.z};
  return dot(ni, r);
}


} // namespace

namespace {

/** The 21 low bits of \a v spread to every third bit (bit b to bit 3b). */
inline std::uint64_t
spreadBits(std::uint64_t v)
{
  v &= 0x1fffffu;
  v = (v | v << 32) & 0x1f00000000ffffull;
  v = (v | v << 16) & 0x1f0000ff0000ffull;
  v = (v | v << 8) & 0x100f00f00f00f00full;
  v = (v | v << 4) & 0x10c30c30c30c30c3ull;
  v = (v | v << 2) & 0x1249249249249249ull;
  return v;
}

} // namespace

namespace detail {

std::vector<std::pair<std::uint64_t, std::uint32_t>>
mortonKeys(const float* positions, std::size_t n, int dim)
{
  if (n >= kNone)
    throw std::invalid_argument("mortonOrder: more than 4 billion points");
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  const int d = std::min(dim, 3);
  auto finite = [&](std::size_t i) {
    for (int j = 0; j < d; ++j)
      if (!std::isfinite(positions[i * dim + j]))
        return false;
    return true;
  };
  for (std::size_t i = 0; i < n; ++i)
    if (finite(i))
      for (int j = 0; j < d; ++j) {
        lo[j] = std::min<double>(lo[j], positions[i * dim + j]);
        hi[j] = std::max<double>(hi[j], positions[i * dim + j]);
      }
  double scale = 0.0;
  for (int j = 0; j < d; ++j)
    scale = std::max(scale, hi[j] - lo[j]);
  scale = scale > 0.0 ? 2097151.0 / scale : 0.0;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;
  core::resizeHuge(keyed, n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t key = ~std::uint64_t{0};
    if (finite(i)) {
      // Bits interleaved from the top, x first: bit b of axis j goes to bit 3b + 2 - j.
      key = 0;
      for (int j = 0; j < d; ++j)
        key |= spreadBits(static_cast<std::uint64_t>((positions[i * dim + j] - lo[j]) * scale))
               << (2 - j);
    }
    keyed[i] = {key, static_cast<std::uint32_t>(i)};
  }
  return keyed;
}

} // namespace detail

std::vector<std::uint32_t>
mortonOrder(const float* positions, std::size_t n, int dim)
{
  auto keyed = detail::mortonKeys(positions, n, dim);
  core::sortKeyed(keyed);
  std::vector<std::uint32_t> order;
  core::resizeHuge(order, n);
  for (std::size_t i = 0; i < n; ++i)
    order[i] = keyed[i].second;
  return order;
}

namespace {



/** One run of orientNormals, in its steps (each a method): the valid points in Morton order,
 * the neighbour graph, its weights, the minimum spanning forest and the propagation of signs
 * along it, the outward vote per part, the report and the write-back. */
class Orientation {
public:
  Orientation(const std::vector<float>& positions,
              std::vector<float>& normals,
              int dim,
              const OrientationOptions& options,
              const core::Neighbours* given)
  : positions_(positions), normals_(normals), dim_(dim), options_(options), given_(given)
  {}

  OrientationReport
  run(const std::function<void(const char*)>& progress)
  {
    const auto t0 = std::chrono::steady_clock::now();
    validPoints();
    const std::size_t n = ids_.size();
    if (n == 0)
      return report_;
    sign_.assign(n, 1); // relative to the input normal: +1 keep, -1 flip
    if (progress)
      progress("neighbours");
    const std::vector<std::uint64_t> keys = neighbourPairs(given_);
    report_.noise = noiseLevel(keys);
    weighEdges(keys);
    if (progress)
      progress("tree");
    propagate(spanningForest());
    if (progress)
      progress("signs");
    voteOutward();
    if (options_.winding_repair)
      repair();
    writeBack();
    report_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return report_;
  }

private:
  Vec3
  point(std::size_t i) const
  {
    return Vec3{positions_[i * dim_], positions_[i * dim_ + 1],
                dim_ == 3 ? positions_[i * dim_ + 2] : 0.f};
  }
  Vec3
  normal(std::size_t i) const
  {
    return Vec3{normals_[i * dim_], normals_[i * dim_ + 1], dim_ == 3 ? normals_[i * dim_ + 2] : 0.f};
  }

  /** ids_: the points with a finite position and a non-zero finite normal, in Morton order
   * (the neighbour search and the tree walk then stay in cache). */
  void
  validPoints()
  {
    const std::size_t total = positions_.size() / dim_;
    std::vector<std::uint32_t> ids;
    ids.reserve(total);
    for (std::size_t i = 0; i < total; ++i) {
      const Vec3 p = point(i), n = normal(i);
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(n.x) &&
          std::isfinite(n.y) && std::isfinite(n.z) && dot(n, n) > 1e-12)
        ids.push_back(static_cast<std::uint32_t>(i));
    }
    report_.points = ids.size();
    report_.skipped = total - ids.size();
    std::vector<float> valid_pos(ids.size() * 3);
    for (std::size_t k = 0; k < ids.size(); ++k) {
      const Vec3 p = point(ids[k]);
      valid_pos[3 * k] = static_cast<float>(p.x);
      valid_pos[3 * k + 1] = static_cast<float>(p.y);
      valid_pos[3 * k + 2] = static_cast<float>(p.z);
    }
    const std::vector<std::uint32_t> order = mortonOrder(valid_pos.data(), ids.size(), 3);
    ids_.resize(ids.size());
    for (std::size_t k = 0; k < ids.size(); ++k)
      ids_[k] = ids[order[k]];
  }

  /** Step 1a: each valid point's nearest valid points, as Morton positions (kNone: a given
   * neighbour that is not valid), \a per to a point. From \a given when there is one (rows and
   * indices in input order), else by the grid search over the valid points. */
  std::vector<std::uint32_t>
  neighbourLists(const core::Neighbours* given, std::size_t& per) const
  {
    const std::size_t n = ids_.size();
    const std::size_t want = std::min<std::size_t>(static_cast<std::size_t>(options_.neighbours), n - 1);
    if (given != nullptr && given->count > 0) {
      per = std::min(want, given->count);
      std::vector<std::uint32_t> at, list;
      core::assignHuge(at, positions_.size() / dim_, kNone);
      for (std::size_t k = 0; k < n; ++k)
        at[ids_[k]] = static_cast<std::uint32_t>(k);
      core::resizeHuge(list, n * per);
      for (std::size_t k = 0; k < n; ++k)
        for (std::size_t j = 0; j < per; ++j)
          list[k * per + j] = at[given->index[static_cast<std::size_t>(ids_[k]) * given->count + j]];
      return list;
    }
    std::vector<float> valid_pos(n * 3);
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3 p = point(ids_[k]);
      valid_pos[3 * k] = static_cast<float>(p.x);
      valid_pos[3 * k + 1] = static_cast<float>(p.y);
      valid_pos[3 * k + 2] = static_cast<float>(p.z);
    }
    core::Neighbours nb = core::nearestNeighbours<3>(valid_pos.data(), n, want, options_.threads);
    per = nb.count;
    return std::move(nb.index);
  }

  /** Step 1b: the symmetrised pairs (a < b, as a << 32 | b), sorted: counted into buckets by
   * a, each bucket's few b sorted and made unique (a full sort of the n k keys cost as much as
   * the search). */
  std::vector<std::uint64_t>
  neighbourPairs(const core::Neighbours* given) const
  {
    const std::size_t n = ids_.size();
    if (n < 2)
      return {};
    std::size_t per = 0;
    const std::vector<std::uint32_t> list = neighbourLists(given, per);
    std::vector<std::uint32_t> start(n + 1, 0);
    auto each = [&](auto&& f) {
      for (std::size_t k = 0; k < n; ++k)
        for (std::size_t j = 0; j < per; ++j) {
          const std::uint32_t b = list[k * per + j];
          if (b != kNone && b != k)
            f(std::min<std::uint32_t>(static_cast<std::uint32_t>(k), b),
              std::max<std::uint32_t>(static_cast<std::uint32_t>(k), b));
        }
    };
    each([&](std::uint32_t a, std::uint32_t) { ++start[a + 1]; });
    for (std::size_t a = 0; a < n; ++a)
      start[a + 1] += start[a];
    std::vector<std::uint32_t> other, fill(start.begin(), start.end() - 1);
    core::resizeHuge(other, start[n]);
    each([&](std::uint32_t a, std::uint32_t b) { other[fill[a]++] = b; });
    std::vector<std::uint64_t> keys;
    core::reserveHuge(keys, other.size());
    for (std::size_t a = 0; a < n; ++a) {
      const auto b0 = other.begin() + start[a], b1 = other.begin() + start[a + 1];
      std::sort(b0, b1);
      const auto last = std::unique(b0, b1);
      for (auto it = b0; it != last; ++it)
        keys.push_back((static_cast<std::uint64_t>(a) << 32) | *it);
    }
    return keys;
  }

  /** Step 1c: the noise across the surface. Per point, its neighbours' offsets h along its
   * normal are fitted by a quadric of their tangential coordinates (x, y): h = a x^2 + b xy +
   * c y^2 + d x + e y + f (in 2D, a x^2 + d x + f), so that neither the surface's curvature nor a
   * tilt of the normal nor the point's own offset counts; the fit's residual, over its degrees
   * of freedom, is the noise of the neighbours. The median over the points is the estimate: 0 on
   * a clean smooth surface, the Gaussian sigma of a noisy one. */
  double
  noiseLevel(const std::vector<std::uint64_t>& keys) const
  {
    const std::size_t n = ids_.size();
    if (keys.empty())
      return 0.0;
    std::vector<std::uint32_t> start(n + 1, 0), adj(2 * keys.size());
    for (const std::uint64_t key : keys) {
      ++start[(key >> 32) + 1];
      ++start[(key & 0xffffffffu) + 1];
    }
    for (std::size_t v = 0; v < n; ++v)
      start[v + 1] += start[v];
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (const std::uint64_t key : keys) {
      const auto a = static_cast<std::uint32_t>(key >> 32), b = static_cast<std::uint32_t>(key & 0xffffffffu);
      adj[fill[a]++] = b;
      adj[fill[b]++] = a;
    }
    std::vector<double> rms(n, -1.0);
#pragma omp parallel for schedule(static) num_threads(core::resolveThreads(options_.threads))
    for (std::int64_t vs = 0; vs < static_cast<std::int64_t>(n); ++vs) {
      const std::size_t v = static_cast<std::size_t>(vs);
      rms[v] = quadricResidual(v, adj.data() + start[v], start[v + 1] - start[v]);
    }
    rms.erase(std::remove_if(rms.begin(), rms.end(), [](double r) { return !(r >= 0.0); }), rms.end());
    if (rms.empty())
      return 0.0;
    std::nth_element(rms.begin(), rms.begin() + rms.size() / 2, rms.end());
    return rms[rms.size() / 2];
  }

  /** noiseLevel()'s fit at point \a v over its \a m neighbours \a nb: the residual's root mean
   * square over the degrees of freedom; -1 when there are too few neighbours. */
  double
  quadricResidual(std::size_t v, const std::uint32_t* nb, std::size_t m) const
  {
    const int terms = dim_ == 3 ? 6 : 3;
    if (m < static_cast<std::size_t>(terms) + 3)
      return -1.0;
    const Vec3 p = point(ids_[v]), q = normal(ids_[v]);
    const double ql = std::sqrt(dot(q, q));
    const Vec3 nv{q.x / ql, q.y / ql, q.z / ql};
    // A tangent basis: t1 across the normal from the axis least along it, t2 = n x t1.
    const Vec3 axis = std::abs(nv.x) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    Vec3 t1{axis.y * nv.z - axis.z * nv.y, axis.z * nv.x - axis.x * nv.z, axis.x * nv.y - axis.y * nv.x};
    const double tl = std::sqrt(dot(t1, t1));
    t1 = Vec3{t1.x / tl, t1.y / tl, t1.z / tl};
    const Vec3 t2{nv.y * t1.z - nv.z * t1.y, nv.z * t1.x - nv.x * t1.z, nv.x * t1.y - nv.y * t1.x};
    Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
    double bb = 0.0;
    for (std::size_t k = 0; k < m; ++k) {
      const Vec3 pj = point(ids_[nb[k]]);
      const Vec3 e{pj.x - p.x, pj.y - p.y, pj.z - p.z};
      const double x = dot(e, t1), y = dim_ == 3 ? dot(e, t2) : 0.0, h = dot(e, nv);
      Eigen::Matrix<double, 6, 1> row;
      if (dim_ == 3)
        row << x * x, x * y, y * y, x, y, 1.0;
      else
        row << x * x, x, 1.0, 0.0, 0.0, 0.0;
      ata.noalias() += row * row.transpose();
      atb.noalias() += row * h;
      bb += h * h;
    }
    const auto block = ata.topLeftCorner(terms, terms);
    const Eigen::VectorXd coef = block.ldlt().solve(atb.head(terms));
    // Residual sum of squares of the least-squares fit: b.b - coef . (A^T b).
    const double rss = std::max(0.0, bb - coef.dot(atb.head(terms)));
    if (!std::isfinite(rss))
      return -1.0;
    return std::sqrt(rss / static_cast<double>(m - static_cast<std::size_t>(terms)));
  }

  /** Whether the noise estimate is that of a noisy cloud: at least kSmoothFrom of the median
   * neighbour distance (a clean surface's is far below: the higher-order terms of its shape). */
  bool
  noisy(const std::vector<std::uint64_t>& keys) const
  {
    if (keys.empty() || !(report_.noise > 0.0) || ids_.size() < kCheckFrom)
      return false;
    std::vector<float> len(keys.size());
    for (std::size_t e = 0; e < keys.size(); ++e) {
      const Vec3 a = point(ids_[keys[e] >> 32]), b = point(ids_[keys[e] & 0xffffffffu]);
      const Vec3 d{b.x - a.x, b.y - a.y, b.z - a.z};
      len[e] = static_cast<float>(std::sqrt(dot(d, d)));
    }
    std::nth_element(len.begin(), len.begin() + len.size() / 2, len.end());
    return report_.noise >= kSmoothFrom * len[len.size() / 2];
  }

  /** Step 2: per pair, the propagation test s_ij and the weight 1 - |s_ij|. */
  void
  weighEdges(const std::vector<std::uint64_t>& keys)
  {
    const std::size_t m = keys.size();
    const double slack = noisy(keys) ? kSlack * report_.noise : 0.0;
    core::resizeHuge(pairs_, m);
    core::resizeHuge(weights_, m);
    core::resizeHuge(test_, m);
#pragma omp parallel for schedule(static) num_threads(core::resolveThreads(options_.threads))
    for (std::int64_t es = 0; es < static_cast<std::int64_t>(m); ++es) {
      const std::size_t e = static_cast<std::size_t>(es);
      const std::uint32_t a = static_cast<std::uint32_t>(keys[e] >> 32);
      const std::uint32_t b = static_cast<std::uint32_t>(keys[e] & 0xffffffffu);
      pairs_[e] = {a, b};
      const Vec3 na = normal(ids_[a]), nb = normal(ids_[b]);
      const double la = std::sqrt(dot(na, na)), lb = std::sqrt(dot(nb, nb));
      const Vec3 ua{na.x / la, na.y / la, na.z / la}, ub{nb.x / lb, nb.y / lb, nb.z / lb};
      const double s = propagationTest(point(ids_[a]), ua, point(ids_[b]), ub, slack);
      test_[e] = static_cast<float>(s);
      weights_[e] = static_cast<float>(1.0 - std::min(1.0, std::abs(s)));
    }
  }

  /** Step 3a: Kruskal's minimum spanning forest: edges by increasing weight (ties by index, so
   * the forest is deterministic), a union-find with path halving and union by size. */
  std::vector<std::uint32_t>
  spanningForest() const
  {
    const std::size_t n = ids_.size(), m = pairs_.size();
    // Weights are in [0, 1]: their bits order as they do, so (weight, edge) sorts as one
    // 64-bit key, by a radix sort.
    std::vector<std::uint64_t> keyed;
    core::resizeHuge(keyed, m);
    for (std::size_t e = 0; e < m; ++e) {
      std::uint32_t bits;
      const float w = weights_[e] > 0.f ? weights_[e] : 0.f; // (-0 and NaN as 0)
      std::memcpy(&bits, &w, sizeof bits);
      keyed[e] = (static_cast<std::uint64_t>(bits) << 32) | e;
    }
    radixSort(keyed);
    std::vector<std::uint32_t> by_weight;
    core::resizeHuge(by_weight, m);
    for (std::size_t e = 0; e < m; ++e)
      by_weight[e] = static_cast<std::uint32_t>(keyed[e] & 0xffffffffu);
    std::vector<std::uint32_t> parent(n), size(n, 1);
    for (std::size_t v = 0; v < n; ++v)
      parent[v] = static_cast<std::uint32_t>(v);
    auto find = [&parent](std::uint32_t v) {
      while (parent[v] != v) {
        parent[v] = parent[parent[v]];
        v = parent[v];
      }
      return v;
    };
    std::vector<std::uint32_t> forest; // edge indices into pairs_
    forest.reserve(n);
    for (const std::uint32_t e : by_weight) {
      std::uint32_t a = find(pairs_[e].first), b = find(pairs_[e].second);
      if (a == b)
        continue;
      if (size[a] < size[b])
        std::swap(a, b);
      parent[b] = a;
      size[a] += size[b];
      forest.push_back(e);
      if (forest.size() + 1 == n)
        break;
    }
    return forest;
  }

  /** Step 3b: signs propagated breadth first from each part's root along the forest; queue_
   * lists each part's members, part c at queue_[part_start_[c] ..]. */
  void
  propagate(const std::vector<std::uint32_t>& forest)
  {
    const std::size_t n = ids_.size();
    std::vector<std::uint32_t> start(n + 1, 0), adj(2 * forest.size());
    for (const std::uint32_t e : forest) {
      ++start[pairs_[e].first + 1];
      ++start[pairs_[e].second + 1];
    }
    for (std::size_t v = 0; v < n; ++v)
      start[v + 1] += start[v];
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (const std::uint32_t e : forest) {
      adj[fill[pairs_[e].first]++] = e;
      adj[fill[pairs_[e].second]++] = e;
    }
    std::vector<std::uint32_t> component(n, kNone);
    queue_.reserve(n);
    for (std::uint32_t root = 0; root < n; ++root) {
      if (component[root] != kNone)
        continue;
      const auto c = static_cast<std::uint32_t>(part_start_.size());
      part_start_.push_back(static_cast<std::uint32_t>(queue_.size()));
      component[root] = c;
      queue_.push_back(root);
      for (std::size_t head = part_start_.back(); head < queue_.size(); ++head) {
        const std::uint32_t v = queue_[head];
        for (std::uint32_t a = start[v]; a < start[v + 1]; ++a) {
          const std::uint32_t e = adj[a];
          const std::uint32_t w = pairs_[e].first == v ? pairs_[e].second : pairs_[e].first;
          if (component[w] != kNone)
            continue;
          component[w] = c;
          // test_[e] was computed on the input signs; the oriented test is sign_v*sign_w*test.
          sign_[w] = static_cast<signed char>(test_[e] >= 0.f ? sign_[v] : -sign_[v]);
          queue_.push_back(w);
        }
      }
    }
    part_start_.push_back(static_cast<std::uint32_t>(queue_.size()));
    report_.components = part_start_.size() - 1;
  }

  /** hull_directions directions on a Fibonacci sphere (3D) or circle (2D). */
  std::vector<Vec3>
  directions() const
  {
    const int nd = options_.hull_directions;
    std::vector<Vec3> dirs(nd);
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int k = 0; k < nd; ++k) {
      if (dim_ == 3) {
        const double z = 1.0 - (2.0 * k + 1.0) / nd;
        const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
        dirs[k] = {r * std::cos(golden * k), r * std::sin(golden * k), z};
      }
      else {
        const double a = 2.0 * M_PI * k / nd;
        dirs[k] = {std::cos(a), std::sin(a), 0.0};
      }
    }
    return dirs;
  }

  /** Step 4: each part made outward on its own: its extreme point along each direction d lies
   * on its convex hull, where an outward normal has n . d >= 0; the sum of the votes decides. */
  void
  voteOutward()
  {
    const std::vector<Vec3> dirs = directions();
    const std::size_t nd = dirs.size();
    std::vector<double> best(nd);
    std::vector<std::uint32_t> arg(nd);
    for (std::size_t c = 0; c + 1 < part_start_.size(); ++c) {
      const std::uint32_t b = part_start_[c], e = part_start_[c + 1];
      std::fill(best.begin(), best.end(), -HUGE_VAL);
      for (std::uint32_t q = b; q < e; ++q) {
        const Vec3 p = point(ids_[queue_[q]]);
        for (std::size_t k = 0; k < nd; ++k) {
          const double h = dot(p, dirs[k]);
          if (h > best[k]) {
            best[k] = h;
            arg[k] = queue_[q];
          }
        }
      }
      double vote = 0.0, weight = 0.0;
      for (std::size_t k = 0; k < nd; ++k) {
        const Vec3 nv = normal(ids_[arg[k]]);
        const double v = sign_[arg[k]] * dot(nv, dirs[k]) / std::sqrt(dot(nv, nv));
        vote += v;
        weight += std::abs(v);
      }
      if (e - b < 10)
        ++report_.small_components;
      else if (weight > 0.0)
        report_.weakest_sign_vote = std::min(report_.weakest_sign_vote, std::abs(vote) / weight);
      else
        report_.weakest_sign_vote = 0.0;
      if (vote < 0.0)
        for (std::uint32_t q = b; q < e; ++q)
          sign_[queue_[q]] = static_cast<signed char>(-sign_[queue_[q]]);
    }
  }

  /** Step 5: the signs checked against the winding number of the oriented points
   * (windingRepair), which sees the whole shape where the forest sees only neighbours. */
  void
  repair()
  {
    const std::size_t n = ids_.size();
    if (n < kCheckFrom)
      return;
    std::vector<float> reach(n, 0.f);
    std::vector<double> agreement(n, 0.0); // the sum of a point's oriented tests
    for (std::size_t e = 0; e < pairs_.size(); ++e) {
      const auto& pr = pairs_[e];
      const double t = test_[e] * sign_[pr.first] * sign_[pr.second];
      agreement[pr.first] += t;
      agreement[pr.second] += t;
      const Vec3 a = point(ids_[pr.first]), b = point(ids_[pr.second]);
      const Vec3 d3{b.x - a.x, b.y - a.y, b.z - a.z};
      const float d = static_cast<float>(std::sqrt(dot(d3, d3)));
      reach[pr.first] = std::max(reach[pr.first], d);
      reach[pr.second] = std::max(reach[pr.second], d);
    }
    std::vector<float> pos(n * dim_), nrm(n * dim_);
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3 p = point(ids_[k]), q = normal(ids_[k]);
      const double len = std::sqrt(dot(q, q)) * sign_[k];
      const double pv[3] = {p.x, p.y, p.z}, qv[3] = {q.x / len, q.y / len, q.z / len};
      for (int j = 0; j < dim_; ++j) {
        pos[k * dim_ + j] = static_cast<float>(pv[j]);
        nrm[k * dim_ + j] = static_cast<float>(qv[j]);
      }
    }
    std::vector<std::uint32_t> suspects;
    for (std::size_t k = 0; k < n; ++k)
      if (agreement[k] < 0.0)
        suspects.push_back(static_cast<std::uint32_t>(k));
    if (suspects.empty())
      return;
    std::vector<signed char> flipped;
    report_.repaired = dim_ == 3 ? detail::windingRepair<3>(pos, std::move(nrm), reach, suspects, report_.noise,
                                                    options_.threads, flipped)
                                 : detail::windingRepair<2>(pos, std::move(nrm), reach, suspects, report_.noise,
                                                    options_.threads, flipped);
    for (std::size_t k = 0; k < n; ++k)
      if (flipped[k])
        sign_[k] = static_cast<signed char>(-sign_[k]);
  }

  /** The disagreement left on confident edges (and that of the signs as given), and the
   * flipped normals written back. */
  void
  writeBack()
  {
    for (std::size_t e = 0; e < pairs_.size(); ++e) {
      const float s = test_[e] * sign_[pairs_[e].first] * sign_[pairs_[e].second];
      if (std::abs(s) >= 0.5f) {
        ++report_.edges;
        report_.disagreeing_edges += s < 0.f;
        report_.input_disagreeing_edges += test_[e] < 0.f;
      }
    }
    for (std::size_t k = 0; k < ids_.size(); ++k)
      if (sign_[k] < 0) {
        ++report_.flipped;
        for (int j = 0; j < dim_; ++j)
          normals_[static_cast<std::size_t>(ids_[k]) * dim_ + j] *= -1.f;
      }
  }

  const std::vector<float>& positions_;
  std::vector<float>& normals_;
  const int dim_;
  const OrientationOptions& options_;
  const core::Neighbours* given_;
  OrientationReport report_;
  std::vector<std::uint32_t> ids_; ///< valid point (Morton order) -> input index
  std::vector<signed char> sign_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs_;
  std::vector<float> weights_, test_;
  std::vector<std::uint32_t> queue_, part_start_;
};

} // namespace


OrientationReport
orientNormals(const std::vector<float>& positions,
              std::vector<float>& normals,
              int dim,
              const OrientationOptions& options,
              const std::function<void(const char*)>& progress,
              const core::Neighbours* neighbours)
{
  if (dim != 2 && dim != 3)
    throw std::invalid_argument("orientNormals: dim must be 2 or 3");
  if (positions.size() % dim != 0 || normals.size() != positions.size())
    throw std::invalid_argument(
        "orientNormals: positions and normals must hold dim floats per point, alike");
  if (options.neighbours < 1 || options.neighbours > 100)
    throw std::invalid_argument("orientNormals: neighbours must be in [1, 100]");
  if (options.hull_directions < 6 || options.hull_directions > 100000)
    throw std::invalid_argument("orientNormals: hull_directions must be in [6, 100000]");
  if (positions.size() / dim >= kNone)
    throw std::invalid_argument("orientNormals: more than 4 billion points");
  if (neighbours != nullptr && neighbours->count > 0 &&
      neighbours->index.size() != positions.size() / dim * neighbours->count)
    throw std::invalid_argument("orientNormals: the neighbour lists are not those of these points");
  return Orientation(positions, normals, dim, options, neighbours).run(progress);
}

} // namespace pcl_astar
