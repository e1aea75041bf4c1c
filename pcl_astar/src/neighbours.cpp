/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * k nearest neighbours over PointData's box tree, and the per-sample areas built on them.
 */
#include "grid_neighbours.h"

#include <pcl_astar/core/neighbours.h>
#include <pcl_astar/core/threads.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace pcl_astar {
namespace core {
namespace {

/** The k best (squared distance, input index) pairs seen so far, as a max-heap. */
class BestK
{
public:
  explicit BestK(std::size_t k) : k_(k) { heap_.reserve(k + 1); }
  void
  clear()
  {
    heap_.clear();
  }
  /** The bound below which a candidate can still enter. */
  double
  worst() const
  {
    return heap_.size() < k_ ? std::numeric_limits<double>::infinity() : heap_.front().first;
  }
  void
  offer(double d2, std::uint32_t index)
  {
    const std::pair<double, std::uint32_t> item(d2, index);
    if (heap_.size() < k_) {
      heap_.push_back(item);
      std::push_heap(heap_.begin(), heap_.end());
    }
    else if (item < heap_.front()) { // (distance, index): ties go to the lower index
      std::pop_heap(heap_.begin(), heap_.end());
      heap_.back() = item;
      std::push_heap(heap_.begin(), heap_.end());
    }
  }
  /** The pairs, nearest first (the heap is consumed). */
  std::vector<std::pair<double, std::uint32_t>>&
  sorted()
  {
    std::sort_heap(heap_.begin(), heap_.end());
    return heap_;
  }

private:
  std::size_t k_;
  std::vector<std::pair<double, std::uint32_t>> heap_;
};

template <int D>
double
boxDistance2(const BoxNode<D>& node, const float* q)
{
  double d2 = 0.0;
  for (int j = 0; j < D; ++j) {
    const double below = static_cast<double>(node.lo[j]) - q[j];
    const double above = static_cast<double>(q[j]) - node.hi[j];
    const double e = std::max(0.0, std::max(below, above));
    d2 += e * e;
  }
  return d2;
}

/** The k nearest points to q, skipping the point at storage position \a skip (none: size()). */
template <int D>
void
searchOne(const PointData<D>& data,
          const float* q,
          std::size_t skip,
          BestK& best,
          std::vector<std::pair<double, std::uint32_t>>& stack)
{
  const auto& nodes = data.nodes();
  best.clear();
  stack.clear();
  stack.emplace_back(0.0, 0u);
  while (!stack.empty()) {
    const auto [near2, id] = stack.back();
    stack.pop_back();
    if (near2 > best.worst())
      continue;
    const BoxNode<D>& node = nodes[id];
    if (node.isLeaf()) {
      for (std::uint32_t i = node.begin; i < node.end; ++i) {
        if (i == skip)
          continue;
        const float* p = data.position(i);
        double d2 = 0.0;
        for (int j = 0; j < D; ++j) {
          const double e = static_cast<double>(p[j]) - q[j];
          d2 += e * e;
        }
        if (d2 <= best.worst())
          best.offer(d2, data.originalIndex(i));
      }
      continue;
    }
    // Children far to near on the stack, so that the nearest is opened first.
    const std::size_t first = stack.size();
    for (std::uint32_t c = 0; c < node.num_children; ++c) {
      const std::uint32_t child = node.first_child + c;
      const double d2 = boxDistance2(nodes[child], q);
      if (d2 <= best.worst())
        stack.emplace_back(d2, child);
    }
    std::sort(stack.begin() + static_cast<std::ptrdiff_t>(first), stack.end(),
              [](const auto& a, const auto& b) { return a.first > b.first; });
  }
}

} // namespace

template <int D>
Neighbours
nearestNeighbours(const PointData<D>& data, std::size_t k, int threads)
{
  const std::size_t n = data.size();
  std::vector<std::uint32_t> ids(n);
  for (std::size_t s = 0; s < n; ++s)
    ids[s] = static_cast<std::uint32_t>(data.originalIndex(s));
  return detail::gridNeighbours<D>(n > 0 ? data.position(0) : nullptr, n, ids.data(), k, threads);
}

template <int D>
Neighbours
nearestNeighbours(const float* positions, std::size_t n, std::size_t k, int threads)
{
  return detail::gridNeighbours<D>(positions, n, nullptr, k, threads);
}

template <int D>
std::vector<std::uint32_t>
nearestIndices(const float* fixed, std::size_t nf, const float* queries, std::size_t nq, int threads,
               std::size_t query_stride)
{
  return detail::gridNearestOf<D>(fixed, nf, queries, nq, threads, query_stride == 0 ? D : query_stride);
}

template std::vector<std::uint32_t>
nearestIndices<2>(const float*, std::size_t, const float*, std::size_t, int, std::size_t);
template std::vector<std::uint32_t>
nearestIndices<3>(const float*, std::size_t, const float*, std::size_t, int, std::size_t);
template std::vector<std::uint32_t>
nearestIndices<4>(const float*, std::size_t, const float*, std::size_t, int, std::size_t);

template <int D>
void
nearestTo(const PointData<D>& data,
          const float* q,
          std::size_t k,
          std::vector<std::pair<float, std::uint32_t>>& out)
{
  out.clear();
  if (data.size() == 0 || k == 0)
    return;
  if (!data.hasTree())
    throw std::invalid_argument("nearestTo: the PointData needs its box tree");
  BestK best(std::min(k, data.size()));
  std::vector<std::pair<double, std::uint32_t>> stack;
  searchOne(data, q, data.size(), best, stack);
  for (const auto& [d2, i] : best.sorted())
    out.emplace_back(static_cast<float>(std::sqrt(d2)), i);
}

template <int D>
double
inwardBall(const PointData<D>& data,
           const float* p,
           const float* n,
           double exclusion,
           double r_max,
           std::vector<std::pair<float, std::uint32_t>>& scratch)
{
  // Ma et al. 2012: the ball tangent at p on its inner side, shrunk to pass through the
  // nearest sample in it, until it holds none (at most 40 steps; it converges in a few).
  const double exclusion2 = exclusion * exclusion;
  double r = r_max;
  bool shrunk = false;
  for (int it = 0; it < 40; ++it) {
    float c[D];
    for (int j = 0; j < D; ++j)
      c[j] = static_cast<float>(p[j] - r * n[j]);
    const float* q = nullptr;
    double dq = 0.0;
    for (std::size_t k = 16; q == nullptr && k <= 256; k *= 4) {
      nearestTo(data, c, k, scratch);
      for (const auto& [d, i] : scratch) {
        const float* pi = data.position(data.storageIndex(i));
        double e2 = 0.0;
        for (int j = 0; j < D; ++j)
          e2 += (static_cast<double>(pi[j]) - p[j]) * (static_cast<double>(pi[j]) - p[j]);
        if (e2 > exclusion2) {
          q = pi;
          dq = d;
          break;
        }
      }
      if (scratch.size() < k)
        break; // the whole cloud was searched
    }
    if (q == nullptr || dq >= r * (1.0 - 1e-6))
      break; // empty ball: r is final
    double dd = 0.0, dn = 0.0;
    for (int j = 0; j < D; ++j) {
      const double v = static_cast<double>(q[j]) - p[j];
      dd += v * v;
      dn -= v * n[j];
    }
    if (!(dn > 0.0) || !(dd / (2.0 * dn) < r))
      break;
    r = dd / (2.0 * dn);
    shrunk = true;
  }
  return shrunk ? r : -1.0;
}

template <int D>
double
surfaceNoise(const PointData<D>& data, const Neighbours& nb)
{
  if (nb.count == 0 || data.size() == 0)
    return 0.0;
  std::vector<double> rms(data.size());
  for (std::size_t k = 0; k < data.size(); ++k) {
    const std::size_t i = data.storageIndex(k);
    const float* p = data.position(i);
    const float* n = data.normal(i);
    double sum = 0.0;
    for (std::size_t j = 0; j < nb.count; ++j) {
      const float* q = data.position(data.storageIndex(nb.index[k * nb.count + j]));
      double h = 0.0;
      for (int c = 0; c < D; ++c)
        h += (static_cast<double>(q[c]) - p[c]) * n[c];
      sum += h * h;
    }
    rms[k] = std::sqrt(sum / static_cast<double>(nb.count));
  }
  std::nth_element(rms.begin(), rms.begin() + rms.size() / 2, rms.end());
  return rms[rms.size() / 2] / std::sqrt(2.0);
}

template <int D>
std::vector<float>
pointAreas(const Neighbours& nb, std::size_t points)
{
  std::vector<float> areas(points, 0.f);
  if (nb.count == 0)
    return areas;
  const std::size_t j = std::min<std::size_t>(8, nb.count);
  for (std::size_t k = 0; k < points; ++k) {
    const double d = nb.kth(k, j);
    areas[k] = static_cast<float>(D == 2 ? d / 4.0 : M_PI * d * d / 8.0);
  }
  return areas;
}

template Neighbours
nearestNeighbours<2>(const PointData<2>&, std::size_t, int);
template Neighbours
nearestNeighbours<3>(const PointData<3>&, std::size_t, int);
template Neighbours
nearestNeighbours<4>(const PointData<4>&, std::size_t, int);
template Neighbours
nearestNeighbours<2>(const float*, std::size_t, std::size_t, int);
template Neighbours
nearestNeighbours<3>(const float*, std::size_t, std::size_t, int);
template Neighbours
nearestNeighbours<4>(const float*, std::size_t, std::size_t, int);
template void
nearestTo<2>(const PointData<2>&, const float*, std::size_t, std::vector<std::pair<float, std::uint32_t>>&);
template void
nearestTo<3>(const PointData<3>&, const float*, std::size_t, std::vector<std::pair<float, std::uint32_t>>&);
template void
nearestTo<4>(const PointData<4>&, const float*, std::size_t, std::vector<std::pair<float, std::uint32_t>>&);
template double
inwardBall<2>(const PointData<2>&, const float*, const float*, double, double,
              std::vector<std::pair<float, std::uint32_t>>&);
template double
inwardBall<3>(const PointData<3>&, const float*, const float*, double, double,
              std::vector<std::pair<float, std::uint32_t>>&);
template double
inwardBall<4>(const PointData<4>&, const float*, const float*, double, double,
              std::vector<std::pair<float, std::uint32_t>>&);
template std::vector<float>
pointAreas<2>(const Neighbours&, std::size_t);
template std::vector<float>
pointAreas<3>(const Neighbours&, std::size_t);
template double
surfaceNoise<2>(const PointData<2>&, const Neighbours&);
template double
surfaceNoise<3>(const PointData<3>&, const Neighbours&);
template double
surfaceNoise<4>(const PointData<4>&, const Neighbours&);

} // namespace core
} // namespace pcl_astar
