/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * pcl_astar: approximate star-shaped decomposition of point sets
 * (J.-M. Lien, "Approximate Star-Shaped Decomposition of Point Set Data",
 * Eurographics Symposium on Point-Based Graphics, 2007).
 */
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace pcl_astar {
namespace core {

/** \brief The radial partition of Lien 2007, Section 5.1: directions around a guard are
 * projected onto an enclosing axis-aligned box, whose 2*D faces are each cut into a regular
 * (D-1)-dimensional grid of m^(D-1) cells. A cell is one "epsilon-view" bucket.
 *
 * A direction d (from the guard to a point) goes to the face of its dominant axis a and sign
 * of d_a; on that face its coordinates are u_j = d_j / |d_a| in [-1, 1] (j != a), and the cell
 * index along axis j is floor((u_j + 1) * m / 2). This is exactly a regular grid on the box
 * face, as in the paper. The number of cells per axis is m = ceil((pi/2) / epsilon), so that a
 * face, which spans pi/2 radians through its centre, is cut into cells of epsilon on average
 * (a cell at a face centre spans about 1.27 epsilon, one at a face corner about 0.64 epsilon).
 *
 * Every cell is a convex cone with apex at the guard, which is what makes the box-tree fit test
 * (boxBucket) sound: a box lies in a cell when its extreme directions do.
 *
 * \tparam D the dimension of the space (2 or more).
 */
template <int D>
class BucketGrid
{
  static_assert(D >= 2, "BucketGrid needs a dimension of at least 2");

public:
  /** Relative safety margin, in cell units, used by boxBucket so that every point of a box
   * accepted for a cell is put in that same cell by bucketOf despite rounding. */
  static constexpr double kFitMargin = 1e-7;

  /** Largest number of buckets accepted. A query keeps one double per bucket, so this bounds
   * a query's bucket memory to 256 MiB (an epsilon of about 0.04 degrees in 3D); a decomposition
   * runs fewer queries at once when threads x that memory would exceed kBucketMemoryBudget. */
  static constexpr std::int64_t kMaxBuckets = std::int64_t{1} << 25;
  /** Bucket memory (bytes) that all the concurrent queries of one decomposition may hold. */
  static constexpr std::int64_t kBucketMemoryBudget = kMaxBuckets * 8;

  /** The smallest epsilon (radians) whose grid stays within kMaxBuckets in dimension D. */
  static double
  minimumEpsilon()
  {
    double m = std::floor(std::pow(static_cast<double>(kMaxBuckets) / (2.0 * D), 1.0 / (D - 1)));
    while (m > 1.0) {
      double total = 2.0 * D;
      for (int j = 1; j < D; ++j)
        total *= m;
      if (total <= static_cast<double>(kMaxBuckets))
        break;
      m -= 1.0;
    }
    // ceil((pi/2)/eps - 1e-9) <= m holds for eps = (pi/2)/m, up to rounding: nudge up a little.
    return (M_PI / 2.0) / m * (1.0 + 1e-12);
  }

  /** Bytes of one query's per-bucket minima. */
  std::int64_t
  bytesPerQuery() const
  {
    return size_ * static_cast<std::int64_t>(sizeof(double));
  }

  BucketGrid() : BucketGrid(2.0 * M_PI / 180.0) {}

  /** \param[in] epsilon the angular size of a bucket in radians, in (0, pi/2].
   * \throws std::invalid_argument for an epsilon outside (0, pi/2] or one that would need more
   * than kMaxBuckets buckets. */
  explicit BucketGrid(double epsilon) { setEpsilon(epsilon); }

  /** Change epsilon (radians), rebuilding the grid. */
  void
  setEpsilon(double epsilon)
  {
    if (!(epsilon > 0.0) || !(epsilon <= M_PI / 2.0 + 1e-12) || !std::isfinite(epsilon))
      throw std::invalid_argument("epsilon must be in (0, pi/2] radians, got " +
                                  std::to_string(epsilon));
    const double m = std::ceil((M_PI / 2.0) / epsilon - 1e-9);
    double total = 2.0 * D;
    for (int j = 1; j < D; ++j)
      total *= m;
    if (total > static_cast<double>(kMaxBuckets))
      throw std::invalid_argument(
          "epsilon " + std::to_string(epsilon) + " rad needs " + std::to_string(total) +
          " buckets in dimension " + std::to_string(D) + ", more than the limit of " +
          std::to_string(kMaxBuckets) + " (256 MiB of bucket minima per query); use an epsilon of "
          "at least " + std::to_string(minimumEpsilon() * 180.0 / M_PI) + " degrees");
    epsilon_ = epsilon;
    m_ = static_cast<int>(m);
    half_m_ = 0.5 * m;
    size_ = static_cast<std::int64_t>(total);
    face_stride_ = size_ / (2 * D);
  }

  /** The bucket size epsilon (radians). */
  double
  epsilon() const
  {
    return epsilon_;
  }
  /** Cells per axis on a face. */
  int
  cellsPerAxis() const
  {
    return m_;
  }
  /** Total number of buckets, 2*D*m^(D-1). */
  std::int64_t
  size() const
  {
    return size_;
  }

  /** \brief The bucket of direction d (guard to point), or -1 when d is the zero vector. */
  std::int64_t
  bucketOf(const double* d) const
  {
    if constexpr (D == 3) {
      // The same cell as the loop below, without a branch on the dominant axis (which changes
      // from point to point around a guard and so defeats branch prediction): maxima and
      // selects, ties to the lower axis as the loop.
      const double a0 = std::abs(d[0]), a1 = std::abs(d[1]), a2 = std::abs(d[2]);
      const double m01 = a1 > a0 ? a1 : a0;
      const int a = a2 > m01 ? 2 : (a1 > a0 ? 1 : 0);
      const double best = a2 > m01 ? a2 : m01;
      if (!(best > 0.0))
        return -1;
      const double scale = half_m_ / best;
      const int top = m_ - 1;
      const int c0 = std::min(std::max(static_cast<int>(d[a == 0 ? 1 : 0] * scale + half_m_), 0), top);
      const int c1 = std::min(std::max(static_cast<int>(d[a == 2 ? 1 : 2] * scale + half_m_), 0), top);
      const int face = 2 * a + (d[a] > 0.0 ? 1 : 0);
      return face * face_stride_ + static_cast<std::int64_t>(c0) * m_ + c1;
    }
    int a = 0;
    double best = std::abs(d[0]);
    for (int j = 1; j < D; ++j) {
      const double v = std::abs(d[j]);
      if (v > best) {
        best = v;
        a = j;
      }
    }
    if (!(best > 0.0))
      return -1;
    const double scale = half_m_ / best;
    std::int64_t idx = 0;
    for (int j = 0; j < D; ++j) {
      if (j == a)
        continue;
      const double t = d[j] * scale + half_m_; // in [0, m]
      int c = static_cast<int>(t);
      if (c >= m_)
        c = m_ - 1;
      if (c < 0)
        c = 0;
      idx = idx * m_ + c;
    }
    const int face = 2 * a + (d[a] > 0.0 ? 1 : 0);
    return face * face_stride_ + idx;
  }

  /** \brief The bucket that contains every point of the axis-aligned box [lo, hi] (coordinates
   * relative to the guard), or -1 when the box may touch more than one bucket.
   *
   * Uses the extreme values of d_j / |d_a| over the box, which for a convex cone are attained
   * at corners, so it costs O(D) and not O(2^D). A box is accepted only when it lies inside its
   * cell by kFitMargin cell units on every side, so rounding in bucketOf can never move one of
   * its points to a neighbouring cell. */
  std::int64_t
  boxBucket(const double* lo, const double* hi) const
  {
    // Candidate face: the dominant axis of the box centre.
    int a = 0;
    double best = -1.0;
    for (int j = 0; j < D; ++j) {
      const double c = std::abs(0.5 * (lo[j] + hi[j]));
      if (c > best) {
        best = c;
        a = j;
      }
    }
    double alo, ahi; // range of |d_a| over the box, must not straddle 0
    bool positive;
    if (lo[a] > 0.0) {
      alo = lo[a];
      ahi = hi[a];
      positive = true;
    }
    else if (hi[a] < 0.0) {
      alo = -hi[a];
      ahi = -lo[a];
      positive = false;
    }
    else
      return -1;
    std::int64_t idx = 0;
    for (int j = 0; j < D; ++j) {
      if (j == a)
        continue;
      const double umin = lo[j] >= 0.0 ? lo[j] / ahi : lo[j] / alo;
      const double umax = hi[j] >= 0.0 ? hi[j] / alo : hi[j] / ahi;
      const double tmin = umin * half_m_ + half_m_;
      const double tmax = umax * half_m_ + half_m_;
      if (!(tmin >= kFitMargin) || !(tmax <= m_ - kFitMargin))
        return -1;
      const double cell = std::floor(tmin);
      if (tmin < cell + kFitMargin || tmax > cell + 1.0 - kFitMargin)
        return -1;
      idx = idx * m_ + static_cast<std::int64_t>(cell);
    }
    const int face = 2 * a + (positive ? 1 : 0);
    return face * face_stride_ + idx;
  }

private:
  double epsilon_ = 0.0;
  int m_ = 1;
  double half_m_ = 0.5;
  std::int64_t size_ = 0;
  std::int64_t face_stride_ = 0;
};

} // namespace core
} // namespace pcl_astar
