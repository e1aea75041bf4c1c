/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * k nearest neighbours of every point over a uniform grid (the search behind
 * core::nearestNeighbours): about k/2 points per occupied cell, each cell's 3^D block scanned
 * once for all its points.
 */
#include "grid_neighbours.h"

#include <pcl_astar/core/huge_pages.h>
#include <pcl_astar/core/sort_keys.h>
#include <pcl_astar/core/threads.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace pcl_astar {
namespace core {
namespace detail {
namespace {

/** The candidates of one query as (squared distance, id); reduced to the k best, nearest first
 * (ties to the lower id), by selection rather than by keeping them sorted while scanning: a
 * point's block holds six to eight times k candidates, and inserting each into a sorted list
 * cost four times the distances themselves. */
class Candidates
{
public:
  explicit Candidates(std::size_t k) : k_(k) {}
  /** Start a query whose k-th squared distance is known to be at most \a limit. */
  void
  clear(double limit = std::numeric_limits<double>::infinity())
  {
    items_.clear();
    worst_ = limit;
  }
  void
  add(double d2, std::uint32_t id)
  {
    if (!(d2 <= worst_))
      return;
    if (k_ == 1) { // the nearest only: kept as it comes
      const std::pair<double, std::uint32_t> item(d2, id);
      if (items_.empty())
        items_.push_back(item);
      else if (item < items_[0])
        items_[0] = item;
      worst_ = items_[0].first;
      return;
    }
    items_.emplace_back(d2, id);
  }
  /** Keep the k best, sorted. */
  void
  select()
  {
    if (k_ == 1) {
      worst_ = items_.empty() ? std::numeric_limits<double>::infinity() : items_[0].first;
      return;
    }
    if (items_.size() > k_) {
      std::nth_element(items_.begin(), items_.begin() + static_cast<std::ptrdiff_t>(k_ - 1), items_.end());
      items_.resize(k_);
    }
    std::sort(items_.begin(), items_.end());
    if (items_.size() == k_)
      worst_ = items_.back().first;
    else
      worst_ = std::numeric_limits<double>::infinity();
  }
  bool
  full() const
  {
    return items_.size() >= k_;
  }
  /** The k-th squared distance after select() (infinity while fewer than k). */
  double
  worst() const
  {
    return worst_;
  }
  const std::vector<std::pair<double, std::uint32_t>>&
  items() const
  {
    return items_;
  }

private:
  std::size_t k_;
  double worst_ = std::numeric_limits<double>::infinity();
  std::vector<std::pair<double, std::uint32_t>> items_;
};

template <int D>
class Grid
{
public:
  using Coords = std::array<std::int64_t, D>;

  Grid(const float* pos, std::size_t n, const std::uint32_t* ids, std::size_t k)
  : pos_(pos), n_(n), ids_(ids), k_(k)
  {
    bounds();
    h_ = cellSize();
    build();
  }

  /** Row ids[i] of \a nb for every point i of the cells [c0, c1). */
  void
  searchCells(std::size_t c0, std::size_t c1, Neighbours& nb, Candidates& best,
              std::vector<std::pair<std::uint32_t, std::uint32_t>>& ranges) const
  {
    const float* prev = nullptr;
    double prevworst_ = std::numeric_limits<double>::infinity();
    for (std::size_t c = c0; c < c1; ++c) {
      ranges.clear();
      addShell(c, 0, ranges);
      addShell(c, 1, ranges);
      for (std::uint32_t s = cell_start_[c]; s < cell_start_[c + 1]; ++s) {
        const float* q = sorted_pos_.data() + static_cast<std::size_t>(s) * D;
        // The previous query's k nearest lie within its k-th distance plus the step between
        // the two (the triangle inequality; the previous point itself stands in for this one if
        // it was among them): candidates beyond that are dropped at once.
        double limit = std::numeric_limits<double>::infinity();
        if (prev != nullptr) {
          double step2 = 0.0;
          for (int j = 0; j < D; ++j) {
            const double v = static_cast<double>(q[j]) - prev[j];
            step2 += v * v;
          }
          const double bound = (prevworst_ + std::sqrt(step2)) * (1.0 + 1e-9);
          limit = bound * bound;
        }
        best.clear(limit);
        for (const auto& [b, e] : ranges)
          scan(q, s, b, e, best);
        best.select();
        if (!best.full() && limit < std::numeric_limits<double>::infinity()) {
          best.clear(); // fewer than k within the bound (rounding, or a sparse spot): all of them
          for (const auto& [b, e] : ranges)
            scan(q, s, b, e, best);
          best.select();
        }
        widen(c, q, s, best);
        prev = q;
        prevworst_ = best.full() ? std::sqrt(best.worst()) : std::numeric_limits<double>::infinity();
        const std::size_t row = static_cast<std::size_t>(sorted_id_[s]) * nb.count;
        const auto& found = best.items();
        for (std::size_t j = 0; j < nb.count; ++j) {
          nb.index[row + j] = found[j].second;
          nb.distance[row + j] = static_cast<float>(std::sqrt(found[j].first));
        }
      }
    }
  }

  std::size_t
  cells() const
  {
    return cell_key_.size();
  }

  /** The cell an outside point \a q falls in (clamped to the grid), as a sort key. */
  std::uint64_t
  cellKeyOf(const float* q) const
  {
    return keyOf(q, h_, dims_);
  }

  /** The nearest of the grid's points to an outside point \a q (its id; ties to the lower
   * id), starting from cell \a c (the cell q is clamped into, or any occupied one near it);
   * \a ranges: that cell's block (shells 0 and 1), gathered once for all queries of the cell. */
  std::uint32_t
  nearestTo(const float* q, const Coords& cc,
            const std::vector<std::pair<std::uint32_t, std::uint32_t>>& ranges, Candidates& best) const
  {
    best.clear();
    for (const auto& [b, e] : ranges)
      scan(q, kNoSelf, b, e, best);
    best.select();
    for (int r = 1;; ++r) {
      if (best.full()) {
        const double sure = guaranteed(q, cc, r);
        if (best.worst() <= sure * sure)
          return best.items().front().second;
      }
      if (r == 3)
        break;
      std::vector<std::pair<std::uint32_t, std::uint32_t>> ring;
      addShellAt(cc, r + 1, ring);
      for (const auto& [b, e] : ring)
        scan(q, kNoSelf, b, e, best);
      best.select();
    }
    // Far from every point (or at the grid's edge): every cell that can hold a nearer one.
    for (std::size_t f = 0; f < cell_key_.size(); ++f) {
      double box2 = 0.0;
      for (int j = 0; j < D; ++j) {
        const double cell_lo = lo_[j] + static_cast<double>(cell_coords_[f][j]) * h_ - 1e-6 * h_;
        const double cell_hi = cell_lo + h_ * (1.0 + 2e-6);
        const double e = std::max(0.0, std::max(cell_lo - q[j], static_cast<double>(q[j]) - cell_hi));
        box2 += e * e;
      }
      if (box2 <= best.worst())
        scan(q, kNoSelf, cell_start_[f], cell_start_[f + 1], best);
    }
    best.select();
    return best.items().front().second;
  }

  /** The occupied cells of the block of radius 1 around coordinates \a cc, as point ranges. */
  void
  blockAt(const Coords& cc, std::vector<std::pair<std::uint32_t, std::uint32_t>>& ranges) const
  {
    ranges.clear();
    addShellAt(cc, 0, ranges);
    addShellAt(cc, 1, ranges);
  }

  /** The cell coordinates of an outside point, clamped to the grid. */
  Coords
  coordsOfPoint(const float* q) const
  {
    Coords c;
    coordsOf(q, h_, dims_, c);
    return c;
  }

  static constexpr std::uint32_t kNoSelf = 0xffffffffu;

private:
  /** How far from \a q every point is known to have been scanned, once the cells within
   * Chebyshev distance r of \a cc have been: the distance to the block's faces, a face on the
   * grid's edge not counting (nothing lies beyond it); a hair less, for rounding. */
  double
  guaranteed(const float* q, const Coords& cc, int r) const
  {
    double sure = std::numeric_limits<double>::infinity();
    for (int j = 0; j < D; ++j) {
      if (cc[j] - r > 0)
        sure = std::min(sure, static_cast<double>(q[j]) - (lo_[j] + static_cast<double>(cc[j] - r) * h_));
      if (cc[j] + r < dims_[j] - 1)
        sure = std::min(sure, lo_[j] + static_cast<double>(cc[j] + r + 1) * h_ - static_cast<double>(q[j]));
    }
    return sure - 1e-6 * h_;
  }


  void
  bounds()
  {
    std::fill(lo_, lo_ + D, std::numeric_limits<double>::infinity());
    double hi[D];
    std::fill(hi, hi + D, -std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < n_; ++i)
      for (int j = 0; j < D; ++j) {
        if (!std::isfinite(pos_[i * D + j]))
          throw std::invalid_argument("nearestNeighbours: point " + std::to_string(i) +
                                      " has a non-finite coordinate");
        lo_[j] = std::min(lo_[j], static_cast<double>(pos_[i * D + j]));
        hi[j] = std::max(hi[j], static_cast<double>(pos_[i * D + j]));
      }
    for (int j = 0; j < D; ++j)
      ext_[j] = hi[j] - lo_[j];
  }

  /** Mean points per occupied cell of width h, over every stride-th point. */
  double
  occupancy(double h, std::size_t stride) const
  {
    std::vector<std::uint64_t> keys;
    keys.reserve(n_ / stride + 1);
    Coords dims;
    gridDims(h, dims);
    for (std::size_t i = 0; i < n_; i += stride)
      keys.push_back(keyOf(pos_ + i * D, h, dims));
    std::sort(keys.begin(), keys.end());
    const auto cells = static_cast<double>(std::unique(keys.begin(), keys.end()) - keys.begin());
    return static_cast<double>(keys.size()) / cells;
  }

  /** A width with about max(2, k/2) points per occupied cell: found on a subsample of at most
   * 65,536 points, whose spacing is that of the whole set scaled by its fraction to the power
   * -1/(D-1) (the points sample a hypersurface: a curve in 2D, a surface in 3D). */
  double
  cellSize() const
  {
    double widest = 0.0, volume = 1.0;
    int spanned = 0;
    for (int j = 0; j < D; ++j)
      widest = std::max(widest, ext_[j]);
    if (!(widest > 0.0))
      return 1.0; // every point at one position: one cell
    for (int j = 0; j < D; ++j)
      if (ext_[j] > 1e-9 * widest) {
        volume *= ext_[j];
        ++spanned;
      }
    const std::size_t stride = std::max<std::size_t>(1, n_ / 65536);
    const double sample = static_cast<double>((n_ + stride - 1) / stride);
    const double target = std::max(2.0, 0.5 * static_cast<double>(k_));
    const double intrinsic = std::max(1, D - 1);
    double h = std::pow(volume / sample, 1.0 / spanned);
    for (int it = 0; it < 4; ++it) {
      const double m = occupancy(h, stride);
      if (m > 0.7 * target && m < 1.4 * target)
        break;
      h *= std::pow(target / m, 1.0 / intrinsic);
    }
    // From the subsample's spacing to the whole set's; at most 2^(62/D) cells per axis.
    h *= std::pow(sample / static_cast<double>(n_), 1.0 / intrinsic);
    const double per_axis = std::ldexp(1.0, 62 / D) - 2.0;
    return std::max(h, widest / per_axis);
  }

  void
  gridDims(double h, Coords& dims) const
  {
    for (int j = 0; j < D; ++j)
      dims[j] = static_cast<std::int64_t>(std::floor(ext_[j] / h)) + 1;
  }

  void
  coordsOf(const float* p, double h, const Coords& dims, Coords& c) const
  {
    for (int j = 0; j < D; ++j)
      c[j] = std::clamp(static_cast<std::int64_t>(std::floor((static_cast<double>(p[j]) - lo_[j]) / h)),
                        std::int64_t{0}, dims[j] - 1);
  }

  std::uint64_t
  keyOf(const float* p, double h, const Coords& dims) const
  {
    Coords c;
    coordsOf(p, h, dims, c);
    return keyOfCoords(c, dims);
  }

  static std::uint64_t
  keyOfCoords(const Coords& c, const Coords& dims)
  {
    std::uint64_t key = 0;
    for (int j = D - 1; j >= 0; --j)
      key = key * static_cast<std::uint64_t>(dims[j]) + static_cast<std::uint64_t>(c[j]);
    return key;
  }

  /** Points sorted by cell; the cells, their coordinates and a hash table over their keys. */
  void
  build()
  {
    gridDims(h_, dims_);
    std::vector<std::pair<std::uint64_t, std::uint32_t>> order;
    resizeHuge(order, n_);
    for (std::size_t i = 0; i < n_; ++i)
      order[i] = {keyOf(pos_ + i * D, h_, dims_), static_cast<std::uint32_t>(i)};
    sortKeyed(order);
    resizeHuge(sorted_pos_, n_ * D);
    resizeHuge(sorted_id_, n_);
    for (std::size_t s = 0; s < n_; ++s) {
      const std::uint32_t i = order[s].second;
      std::copy_n(pos_ + static_cast<std::size_t>(i) * D, D, sorted_pos_.data() + s * D);
      sorted_id_[s] = ids_ ? ids_[i] : i;
      if (s == 0 || order[s].first != order[s - 1].first) {
        cell_key_.push_back(order[s].first);
        cell_start_.push_back(static_cast<std::uint32_t>(s));
        Coords c;
        coordsOf(pos_ + static_cast<std::size_t>(i) * D, h_, dims_, c);
        cell_coords_.push_back(c);
      }
    }
    cell_start_.push_back(static_cast<std::uint32_t>(n_));
    std::size_t capacity = 16;
    while (capacity < 2 * cell_key_.size())
      capacity *= 2;
    hash_bits_ = 0;
    while ((std::size_t{1} << hash_bits_) < capacity)
      ++hash_bits_;
    table_.assign(capacity, 0);
    for (std::size_t c = 0; c < cell_key_.size(); ++c) {
      std::size_t slot = slotOf(cell_key_[c]);
      while (table_[slot] != 0)
        slot = (slot + 1) & (capacity - 1);
      table_[slot] = static_cast<std::uint32_t>(c + 1);
    }
  }

  std::size_t
  slotOf(std::uint64_t key) const
  {
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> (64 - hash_bits_));
  }

  /** The cell with these coordinates (the number of cells: none). */
  std::size_t
  find(const Coords& c) const
  {
    const std::uint64_t key = keyOfCoords(c, dims_);
    const std::size_t mask = table_.size() - 1;
    for (std::size_t slot = slotOf(key);; slot = (slot + 1) & mask) {
      const std::uint32_t v = table_[slot];
      if (v == 0)
        return cell_key_.size();
      if (cell_key_[v - 1] == key)
        return v - 1;
    }
  }

  /** The occupied cells at Chebyshev distance exactly r from cell c, as point ranges. */
  void
  addShell(std::size_t c, int r, std::vector<std::pair<std::uint32_t, std::uint32_t>>& ranges) const
  {
    addShellAt(cell_coords_[c], r, ranges);
  }

  void
  addShellAt(const Coords& cc, int r, std::vector<std::pair<std::uint32_t, std::uint32_t>>& ranges) const
  {
    std::array<int, D> o;
    o.fill(-r);
    for (;;) {
      bool on_shell = false, inside = true;
      Coords nc;
      for (int j = 0; j < D; ++j) {
        on_shell = on_shell || o[j] == r || o[j] == -r;
        nc[j] = cc[j] + o[j];
        inside = inside && nc[j] >= 0 && nc[j] < dims_[j];
      }
      if (on_shell && inside) {
        const std::size_t f = find(nc);
        if (f < cell_key_.size())
          ranges.emplace_back(cell_start_[f], cell_start_[f + 1]);
      }
      int j = 0;
      while (j < D && o[j] == r) {
        o[j] = -r;
        ++j;
      }
      if (j == D)
        break;
      ++o[j];
    }
  }

  void
  scan(const float* q, std::uint32_t self, std::uint32_t b, std::uint32_t e, Candidates& best) const
  {
    for (std::uint32_t t = b; t < e; ++t) {
      if (t == self)
        continue;
      const float* p = sorted_pos_.data() + static_cast<std::size_t>(t) * D;
      double d2 = 0.0;
      for (int j = 0; j < D; ++j) {
        const double v = static_cast<double>(p[j]) - q[j];
        d2 += v * v;
      }
      best.add(d2, sorted_id_[t]);
    }
  }

  /** Every point nearer than r cell widths (a hair less, for rounding) is in the cells within
   * Chebyshev distance r of the query's own: rings 2 and 3, then every occupied cell that can
   * still hold a nearer point, until the k-th distance is within what was scanned. */
  void
  widen(std::size_t c, const float* q, std::uint32_t self, Candidates& best) const
  {
    const double sure = h_ * (1.0 - 1e-6);
    if (best.full() && best.worst() <= sure * sure)
      return;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> ring;
    for (int r = 2; r <= 3; ++r) {
      ring.clear();
      addShell(c, r, ring);
      for (const auto& [b, e] : ring)
        scan(q, self, b, e, best);
      best.select();
      if (best.full() && best.worst() <= (r * sure) * (r * sure))
        return;
    }
    const Coords& cc = cell_coords_[c];
    for (std::size_t f = 0; f < cell_key_.size(); ++f) {
      double box2 = 0.0;
      bool near = true; // within Chebyshev distance 3: scanned already
      for (int j = 0; j < D; ++j) {
        near = near && std::abs(cell_coords_[f][j] - cc[j]) <= 3;
        const double cell_lo = lo_[j] + static_cast<double>(cell_coords_[f][j]) * h_ - 1e-6 * h_;
        const double cell_hi = cell_lo + h_ * (1.0 + 2e-6);
        const double e = std::max(0.0, std::max(cell_lo - q[j], static_cast<double>(q[j]) - cell_hi));
        box2 += e * e;
      }
      if (!near && box2 <= best.worst())
        scan(q, self, cell_start_[f], cell_start_[f + 1], best);
    }
    best.select();
  }

  const float* pos_;
  std::size_t n_;
  const std::uint32_t* ids_;
  std::size_t k_;
  double lo_[D] = {};
  double ext_[D] = {};
  double h_ = 1.0;
  Coords dims_{};
  std::vector<float> sorted_pos_;
  std::vector<std::uint32_t> sorted_id_;
  std::vector<std::uint64_t> cell_key_;
  std::vector<std::uint32_t> cell_start_;
  std::vector<Coords> cell_coords_;
  std::vector<std::uint32_t> table_;
  int hash_bits_ = 4;
};

} // namespace

template <int D>
Neighbours
gridNeighbours(const float* positions, std::size_t n, const std::uint32_t* ids, std::size_t k, int threads)
{
  Neighbours nb;
  nb.count = n > 0 ? std::min(k, n - 1) : 0;
  if (nb.count == 0)
    return nb;
  resizeHuge(nb.index, n * nb.count);
  resizeHuge(nb.distance, n * nb.count);
  const Grid<D> grid(positions, n, ids, nb.count);
  const auto cells = static_cast<std::int64_t>(grid.cells());
  const std::int64_t chunk = 64;
  const int t = resolveThreads(threads);
#pragma omp parallel num_threads(t)
  {
    Candidates best(nb.count);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> ranges;
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t c0 = 0; c0 < cells; c0 += chunk)
      grid.searchCells(static_cast<std::size_t>(c0),
                       static_cast<std::size_t>(std::min(cells, c0 + chunk)), nb, best, ranges);
  }
  return nb;
}

template <int D>
std::vector<std::uint32_t>
gridNearestOf(const float* fixed, std::size_t nf, const float* queries, std::size_t nq, int threads,
              std::size_t stride)
{
  std::vector<std::uint32_t> out(nq, 0xffffffffu);
  if (nf == 0 || nq == 0)
    return out;
  for (std::size_t i = 0; i < nq; ++i)
    for (int j = 0; j < D; ++j)
      if (!std::isfinite(queries[i * stride + j]))
        throw std::invalid_argument("nearestIndices: query " + std::to_string(i) +
                                    " has a non-finite coordinate");
  const Grid<D> grid(fixed, nf, nullptr, std::min<std::size_t>(std::max<std::size_t>(nf - 1, 1), 2));
  // Queries cell by cell: each cell's block is gathered once.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> order(nq);
  for (std::size_t i = 0; i < nq; ++i)
    order[i] = {grid.cellKeyOf(queries + i * stride), static_cast<std::uint32_t>(i)};
  // (In place: the queries are a dense cloud's, 10M at the peak of the labelling, where the
  // radix sort's second buffer would add 160 MB.)
  std::sort(order.begin(), order.end());
  const auto count = static_cast<std::int64_t>(nq);
  const std::int64_t chunk = 4096;
  const int t = resolveThreads(threads);
#pragma omp parallel num_threads(t)
  {
    Candidates best(1);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> ranges;
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t c0 = 0; c0 < count; c0 += chunk) {
      std::uint64_t key = ~std::uint64_t{0};
      typename Grid<D>::Coords cc{};
      for (std::int64_t k = c0; k < std::min(count, c0 + chunk); ++k) {
        const auto& [kk, i] = order[static_cast<std::size_t>(k)];
        const float* q = queries + static_cast<std::size_t>(i) * stride;
        if (kk != key || k == c0) {
          key = kk;
          cc = grid.coordsOfPoint(q);
          grid.blockAt(cc, ranges);
        }
        out[i] = grid.nearestTo(q, cc, ranges, best);
      }
    }
  }
  return out;
}

template std::vector<std::uint32_t>
gridNearestOf<2>(const float*, std::size_t, const float*, std::size_t, int, std::size_t);
template std::vector<std::uint32_t>
gridNearestOf<3>(const float*, std::size_t, const float*, std::size_t, int, std::size_t);
template std::vector<std::uint32_t>
gridNearestOf<4>(const float*, std::size_t, const float*, std::size_t, int, std::size_t);

template Neighbours
gridNeighbours<2>(const float*, std::size_t, const std::uint32_t*, std::size_t, int);
template Neighbours
gridNeighbours<3>(const float*, std::size_t, const std::uint32_t*, std::size_t, int);
template Neighbours
gridNeighbours<4>(const float*, std::size_t, const std::uint32_t*, std::size_t, int);

} // namespace detail
} // namespace core
} // namespace pcl_astar
