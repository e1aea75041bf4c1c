/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Template bodies of EpsilonVisibilityQuery (the box tree is in point_data.hpp). The library instantiates them for
 * D = 2, 3 and 4; include this file to use another dimension.
 */
#pragma once

#include <pcl_astar/core/impl/point_data.hpp>
#include <pcl_astar/core/visibility.h>

#include <algorithm>
#include <utility>

#ifdef _OPENMP
#include <omp.h>
#endif
#include <cmath>
#include <stdexcept>
#include <string>

namespace pcl_astar {
namespace core {

// ---------------------------------------------------------------------------------------------

/** The one place where a point's offset from the guard, squared distance and normal product
 * are computed, so that every code path rounds identically. */
template <int D>
inline void
pointTerms(const float* p, const float* n, const double* x, double* d, double& d2, double& nd)
{
  d2 = 0.0;
  nd = 0.0;
  for (int j = 0; j < D; ++j) {
    d[j] = static_cast<double>(p[j]) - x[j];
    d2 += d[j] * d[j];
    nd += static_cast<double>(n[j]) * d[j];
  }
}

template <int D>
EpsilonVisibilityQuery<D>::EpsilonVisibilityQuery(const PointData<D>& data, double epsilon)
: data_(data), grid_(epsilon)
{
  closest_back2_.assign(static_cast<std::size_t>(grid_.size()), kInf);
}

template <int D>
void
EpsilonVisibilityQuery<D>::setEpsilon(double epsilon)
{
  grid_.setEpsilon(epsilon);
  closest_back2_.assign(static_cast<std::size_t>(grid_.size()), kInf);
  touched_.clear();
  num_visible_ = 0;
  std::fill(visible_.begin(), visible_.end(), 0);
}

template <int D>
void
EpsilonVisibilityQuery<D>::resetBuckets()
{
  for (const std::int64_t b : touched_)
    closest_back2_[static_cast<std::size_t>(b)] = kInf;
  touched_.clear();
}

template <int D>
std::size_t
EpsilonVisibilityQuery<D>::compute(const double* x, QueryMethod method)
{
  for (int j = 0; j < D; ++j)
    if (!std::isfinite(x[j]))
      throw std::invalid_argument("EpsilonVisibilityQuery: the guard has a non-finite coordinate");
  if (method == QueryMethod::BoxTree && !data_.hasTree() && data_.size() > 0)
    throw std::logic_error("EpsilonVisibilityQuery: box-tree query on data built without a tree");
  std::copy(x, x + D, guard_);
  resetBuckets();
  stats_ = QueryStats{};
  visible_.assign(data_.size(), 0);
  num_visible_ = 0;
  nearest_d2_ = kInf;
  nearest_back_ = false;
  if (data_.size() == 0)
    return 0;
  if (method == QueryMethod::FlatScan)
    computeFlat();
  else
    computeTree();
  return num_visible_;
}

/** The scan of points [begin, end) (storage order) from a guard: each point's bucket and key
 * (its squared distance, negated for a back point), the nearest point (the first of equal
 * ones), and onBack(bucket, d2) per back point. Everything it reads and writes is held in
 * locals: the stores would otherwise make the compiler reload the query's members at every
 * point. One body for the serial scan, the threads' parts and the box tree's loose leaves, so
 * that all round alike. */
template <int D, typename OnBack>
inline void
scanPoints(const PointData<D>& data, const BucketGrid<D>& grid, const double* x, std::size_t begin,
           std::size_t end, std::int32_t* bucket, double* key, ScanNearest& near, std::size_t& backs,
           OnBack&& onBack)
{
  const float* const pos = data.position(0);
  const float* const nrm = data.normal(0);
  double g[D];
  std::copy(x, x + D, g);
  double near_d2 = near.d2;
  std::size_t near_i = near.i;
  bool near_back = near.back;
  std::size_t nb = 0;
  for (std::size_t i = begin; i < end; ++i) {
    double d[D], d2, nd;
    pointTerms<D>(pos + i * D, nrm + i * D, g, d, d2, nd);
    const bool back = nd < 0.0;
    const std::int64_t b = grid.bucketOf(d);
    bucket[i] = static_cast<std::int32_t>(b);
    key[i] = back ? -d2 : d2;
    if (d2 < near_d2) {
      near_d2 = d2;
      near_i = i;
      near_back = back;
    }
    if (back) {
      ++nb;
      onBack(b, d2);
    }
  }
  near = {near_d2, near_i, near_back};
  backs += nb;
}

template <int D>
void
EpsilonVisibilityQuery<D>::scanRange(std::size_t begin, std::size_t end)
{
  ScanNearest near{nearest_d2_, 0, nearest_back_};
  double* const mins = closest_back2_.data();
  scanPoints<D>(data_, grid_, guard_, begin, end, bucket_.data(), key_.data(), near,
                stats_.back_points_seen,
                [&](std::int64_t b, double d2) { lowerMinimum(mins, touched_, b, d2); });
  nearest_d2_ = near.d2;
  nearest_back_ = near.back;
}

template <int D>
std::size_t
EpsilonVisibilityQuery<D>::classifyRange(std::size_t begin, std::size_t end)
{
  // (Locals only, as scanPoints: the visibility stores are bytes, which may alias anything.)
  const double* const key = key_.data();
  const std::int32_t* const bucket = bucket_.data();
  const double* const mins = closest_back2_.data();
  const std::uint32_t* const original = data_.originalIndices();
  std::uint8_t* const visible = visible_.data();
  std::size_t count = 0;
  for (std::size_t i = begin; i < end; ++i) {
    const double k = key[i];
    if (k < 0.0)
      continue;
    const std::int32_t b = bucket[i];
    if (b < 0 || k < mins[static_cast<std::size_t>(b)]) {
      visible[original[i]] = 1;
      ++count;
    }
  }
  return count;
}

// computeFlat and computeTree are the two hot loops of the library (every query of the
// decomposition runs one). Both must round every term exactly alike (the tests compare their
// results bit for bit), so their steps below are the same operations in the same order as
// when each was one function; they are members, in this header, and inline as before.
template <int D>
void
EpsilonVisibilityQuery<D>::computeFlat()
{
  const std::size_t n = data_.size();
  bucket_.resize(n);
  key_.resize(n);
  stats_.points_examined = n;
#ifdef _OPENMP
  const bool parallel = threads_ > 1 && n >= 20000 && !omp_in_parallel();
#else
  const bool parallel = false;
#endif
  if (!parallel) {
    scanRange(0, n);
    num_visible_ += classifyRange(0, n);
    return;
  }
  computeFlatOnThreads();
}

template <int D>
void
EpsilonVisibilityQuery<D>::computeFlatOnThreads()
{
#ifdef _OPENMP
  // Parallel flat scan: each thread scans a contiguous chunk and keeps its own per-bucket
  // minima (a list of touched buckets) and nearest point; the merge takes minima, which do not
  // depend on the order, and the nearest point by (distance, storage index), like the serial
  // loop. So the result is the same for any thread count.
  const std::size_t n = data_.size();
  const int threads = threads_;
  if (chunk_back_.size() < static_cast<std::size_t>(threads))
    chunk_back_.resize(static_cast<std::size_t>(threads));
  // Dense per-thread minima while they stay small (4M buckets, 32 MB a thread); otherwise a
  // list of (bucket, distance) per back point, merged below.
  const std::size_t num_buckets = closest_back2_.size();
  const bool dense = num_buckets <= (std::size_t{1} << 22);
  if (dense) {
    if (chunk_min_.size() < static_cast<std::size_t>(threads)) {
      chunk_min_.resize(static_cast<std::size_t>(threads));
      chunk_touched_.resize(static_cast<std::size_t>(threads));
    }
    for (int t = 0; t < threads; ++t)
      if (chunk_min_[static_cast<std::size_t>(t)].size() != num_buckets)
        chunk_min_[static_cast<std::size_t>(t)].assign(num_buckets, kInf);
  }
  std::vector<std::size_t> back_count(static_cast<std::size_t>(threads), 0);
  std::vector<ScanNearest> near(static_cast<std::size_t>(threads), ScanNearest{kInf, n, false});
#pragma omp parallel num_threads(threads)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    scanChunk(t, n * t / static_cast<std::size_t>(threads),
              n * (t + 1) / static_cast<std::size_t>(threads), dense, near[t], back_count[t]);
  }
  mergeChunks(dense, near, back_count);
  std::size_t visible = 0;
#pragma omp parallel num_threads(threads) reduction(+ : visible)
  {
    const int t = omp_get_thread_num();
    const std::size_t a = n * static_cast<std::size_t>(t) / static_cast<std::size_t>(threads);
    const std::size_t z = n * (static_cast<std::size_t>(t) + 1) / static_cast<std::size_t>(threads);
    visible += classifyRange(a, z);
  }
  num_visible_ = visible;
#endif
}

template <int D>
void
EpsilonVisibilityQuery<D>::scanChunk(std::size_t t, std::size_t a, std::size_t z, bool dense,
                                     ScanNearest& mine, std::size_t& nbacks)
{
  // One thread's part of the flat scan: its points [a, z), minima into its own scratch.
  auto& backs = chunk_back_[t];
  backs.clear();
  if (dense) {
    double* const mins = chunk_min_[t].data();
    std::vector<std::int64_t>& touched = chunk_touched_[t];
    touched.clear();
    scanPoints<D>(data_, grid_, guard_, a, z, bucket_.data(), key_.data(), mine, nbacks,
                  [&](std::int64_t b, double d2) { lowerMinimum(mins, touched, b, d2); });
  }
  else
    scanPoints<D>(data_, grid_, guard_, a, z, bucket_.data(), key_.data(), mine, nbacks,
                  [&](std::int64_t b, double d2) { backs.emplace_back(b, d2); });
}

template <int D>
void
EpsilonVisibilityQuery<D>::mergeChunks(bool dense, const std::vector<ScanNearest>& near,
                                       const std::vector<std::size_t>& back_count)
{
  // The threads' nearest points by (distance, storage index), and their minima, in thread
  // order; the dense scratch is reset for the next query as it is read.
  std::size_t best_i = data_.size();
  for (std::size_t u = 0; u < near.size(); ++u) {
    if (near[u].d2 < nearest_d2_ || (near[u].d2 == nearest_d2_ && near[u].i < best_i)) {
      nearest_d2_ = near[u].d2;
      nearest_back_ = near[u].back;
      best_i = near[u].i;
    }
    if (dense) {
      double* mins = chunk_min_[u].data();
      for (const std::int64_t b : chunk_touched_[u]) {
        updateBack(b, mins[static_cast<std::size_t>(b)]);
        mins[static_cast<std::size_t>(b)] = kInf;
      }
    }
    else
      for (const auto& [b, d2] : chunk_back_[u])
        updateBack(b, d2);
    stats_.back_points_seen += back_count[u];
  }
}

template <int D>
void
EpsilonVisibilityQuery<D>::computeTree()
{
  // Box-tree traversal of Section 5.2: prune nodes whose box cannot hold a back point closer
  // than the bucket minima found so far. Per-point scratch in storage order, written only for
  // the points actually evaluated.
  const std::size_t n = data_.size();
  bucket_.resize(n);
  key_.resize(n);
  partitionTree();
  if (!items_.empty()) {
    sortItemsNearToFar();
    openItems();
    classifyOpened();
  }
  // 4. Loose points, against the final per-bucket minimum.
  const auto& nodes = data_.nodes();
  for (const std::uint32_t id : loose_)
    num_visible_ += classifyRange(nodes[id].begin, nodes[id].end);
}

template <int D>
void
EpsilonVisibilityQuery<D>::partitionTree()
{
  // 1. Radial partition of the tree: boxes that fit a bucket, loose points of leaves that don't.
  const auto& nodes = data_.nodes();
  items_.clear();
  loose_.clear();
  stack_.clear();
  stack_.push_back(0);
  while (!stack_.empty()) {
    const std::uint32_t id = stack_.back();
    stack_.pop_back();
    const BoxNode<D>& node = nodes[id];
    double lo[D], hi[D];
    double near2 = 0.0;
    for (int j = 0; j < D; ++j) {
      lo[j] = static_cast<double>(node.lo[j]) - guard_[j];
      hi[j] = static_cast<double>(node.hi[j]) - guard_[j];
      const double g = lo[j] > 0.0 ? lo[j] : (hi[j] < 0.0 ? -hi[j] : 0.0);
      near2 += g * g;
    }
    const std::int64_t b = grid_.boxBucket(lo, hi);
    if (b >= 0) {
      // Shrink the bound a little so that rounding can never put a point below it.
      items_.push_back({b, near2 * (1.0 - 1e-12), node.begin, node.end});
      ++stats_.boxes_fitted;
      continue;
    }
    ++stats_.boxes_opened;
    if (node.isLeaf()) {
      scanRange(node.begin, node.end);
      loose_.push_back(id);
      stats_.points_examined += node.end - node.begin;
    }
    else {
      for (std::uint32_t c = 0; c < node.num_children; ++c)
        stack_.push_back(node.first_child + c);
    }
  }
}

template <int D>
void
EpsilonVisibilityQuery<D>::sortItemsNearToFar()
{
  // 2a. The fitted boxes near to far into sorted_. Any order gives the same (exact) answer,
  // because a box skipped once stays skippable as the minimum only decreases; the order only
  // decides how much is skipped. A counting sort on the distance (kBins bins) is near enough to
  // near-to-far and costs O(boxes), where a comparison sort dominated the query.
  constexpr std::size_t kBins = 512;
  double dmin = kInf, dmax = 0.0;
  for (const Item& it : items_) {
    dmin = std::min(dmin, it.near2);
    dmax = std::max(dmax, it.near2);
  }
  const double lo = std::sqrt(dmin), span = std::sqrt(dmax) - lo;
  const double scale = span > 0.0 ? (kBins - 1) / span : 0.0;
  bin_count_.assign(kBins + 1, 0);
  for (const Item& it : items_)
    ++bin_count_[1 + static_cast<std::size_t>((std::sqrt(it.near2) - lo) * scale)];
  for (std::size_t k = 1; k <= kBins; ++k)
    bin_count_[k] += bin_count_[k - 1];
  sorted_.resize(items_.size());
  for (const Item& it : items_)
    sorted_[bin_count_[static_cast<std::size_t>((std::sqrt(it.near2) - lo) * scale)]++] = it;
}

template <int D>
void
EpsilonVisibilityQuery<D>::openItems()
{
  // 2b. A box is opened only while it may hold a point closer than the closest back point
  // found so far in its bucket.
  std::size_t examined = 0, back_seen = 0, skipped = 0;
  opened_.clear();
  for (const Item& it : sorted_) {
    const auto b = static_cast<std::size_t>(it.bucket);
    if (!(it.near2 < closest_back2_[b])) {
      ++skipped;
      continue;
    }
    for (std::uint32_t i = it.begin; i < it.end; ++i) {
      double d[D], d2, nd;
      pointTerms<D>(data_.position(i), data_.normal(i), guard_, d, d2, nd);
      const bool back = nd < 0.0;
      key_[i] = back ? -d2 : d2;
      updateNearest(d2, back);
      if (back) {
        ++back_seen;
        updateBack(it.bucket, d2);
      }
    }
    examined += it.end - it.begin;
    opened_.push_back(it);
  }
  stats_.points_examined += examined;
  stats_.back_points_seen += back_seen;
  stats_.boxes_skipped += skipped;
}

template <int D>
void
EpsilonVisibilityQuery<D>::classifyOpened()
{
  // 3. Classify the points of the opened boxes that may hold visible points.
  for (const Item& it : opened_) {
    const double best = closest_back2_[static_cast<std::size_t>(it.bucket)];
    if (!(it.near2 < best))
      continue;
    for (std::uint32_t i = it.begin; i < it.end; ++i) {
      const double key = key_[i];
      if (key >= 0.0 && key < best) {
        visible_[data_.originalIndex(i)] = 1;
        ++num_visible_;
      }
    }
  }
}

template <int D>
double
EpsilonVisibilityQuery<D>::closestBackDistance(std::int64_t b) const
{
  if (b < 0 || b >= grid_.size())
    throw std::out_of_range("EpsilonVisibilityQuery: bucket index out of range");
  return std::sqrt(closest_back2_[static_cast<std::size_t>(b)]);
}

template <int D>
std::int64_t
EpsilonVisibilityQuery<D>::bucketOfPoint(std::size_t k) const
{
  if (k >= data_.size())
    throw std::out_of_range("EpsilonVisibilityQuery: point index out of range");
  const float* p = data_.position(data_.storageIndex(k));
  double d[D];
  for (int j = 0; j < D; ++j)
    d[j] = static_cast<double>(p[j]) - guard_[j];
  return grid_.bucketOf(d);
}

} // namespace core
} // namespace pcl_astar
