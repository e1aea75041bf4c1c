/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Isolated points of a sampled surface (outliers): points far from the surface their
 * neighbours sample, found by position alone, on plain arrays in 2D and 3D.
 */
#pragma once

#include <pcl_astar/pcl_astar_export.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pcl_astar {

/** \brief The tests of findOutliers(), with their defaults (measured in docs/bad_inputs.md
 * and test/test_outliers.cpp). Each is local: it compares a point with its own neighbours,
 * never with the whole cloud, so that the sparse side of a cloud whose density varies is not
 * taken for outliers (PCL's StatisticalOutlierRemoval compares every point with the cloud's
 * mean). */
struct PCL_ASTAR_EXPORTS OutlierOptions {
  /** Neighbours of each point, [8, 64]: its reference (their reach) and its surface (their
   * plane). */
  int neighbours = 16;
  /** The sparse test: a point whose reach (mean distance to its 5th to 8th nearest
   * neighbours, past a cluster of up to 5) is more than this many times the reach of the
   * surface nearest to it (the median reach of the planar points about the nearest planar
   * point: outliers among outliers are not compared with each other), > 1; unless it lies on
   * the surface its neighbours sample (within plane_floor of it, as they are). */
  double sparse_ratio = 3.5;
  /** The off-surface test: a point farther from the surface its neighbours sample (a quadric
   * over their plane, fitted without the one farthest from it) than this many times their own
   * spread about that surface, > 1 ... */
  double plane_ratio = 20.0;
  /** ... and than this fraction of the surface's reach, > 0 (0.6 of it for a point that its
   * neighbours do not surround, as beside a sharp edge whose other face they miss). */
  double plane_floor = 0.1;
  /** Clouds of fewer distinct finite positions are not examined, >= 2 * neighbours. */
  std::size_t min_positions = 100;
  int threads = 0; ///< 0: all hardware threads; the result does not depend on it

  /** \throws core::OptionError (a std::invalid_argument) naming the first option out of
   * range */
  void
  validate() const;
};

/** \brief What findOutliers() did. */
struct PCL_ASTAR_EXPORTS OutlierReport {
  std::size_t examined = 0;    ///< points with a finite position
  std::size_t positions = 0;   ///< distinct positions among them (each examined once)
  /** Examined: at least OutlierOptions::min_positions positions, not rounded by float32 on a
   * grid coarser than 5% of their median reach (a cloud far from the origin). */
  bool ran = false;
  std::size_t found = 0;       ///< points flagged (every copy of a flagged position)
  std::size_t sparse = 0;      ///< of those, flagged by the sparse test
  std::size_t off_surface = 0; ///< of those, flagged by the off-surface test alone
  double seconds = 0.0;        ///< time taken

  /** The rule in words, for the log and the JSON. */
  static std::string
  rule(const OutlierOptions& options);
};

/** \brief Per point of \a positions, 1 when it is isolated: far from the surface its
 * neighbours sample, by either of two local tests (OutlierOptions). The sparse test flags
 * points and small clusters (up to 5 points together) far from everything, whatever the
 * density elsewhere; the off-surface test flags a point hovering off a surface that its
 * neighbours sample closely, which the sparse test cannot tell from a surface point.
 *
 * Each distinct position is examined once (copies of one position share their flag), with
 * its OutlierOptions::neighbours nearest other positions (core::nearestNeighbours), so that
 * the result depends neither on the point order nor on the thread count. Points with a
 * non-finite coordinate are never flagged; nothing is flagged in clouds of fewer than
 * OutlierOptions::min_positions distinct positions, nor in clouds whose coordinates float32
 * rounds too coarsely to tell an outlier from the rounding (OutlierReport::ran).
 * \param positions \a dim floats per point, point i's at positions + i * stride
 * \param stride floats from one point to the next; 0: \a dim (packed). A stride reads the
 * points of a pcl::PointCloud in place (sizeof(PointT) / sizeof(float))
 * \param report optional: what was found, and the time taken
 * \throws std::invalid_argument for \a dim other than 2 or 3, a stride below it, or options
 * out of range (OutlierOptions::validate) */
PCL_ASTAR_EXPORTS std::vector<std::uint8_t>
findOutliers(const float* positions,
             std::size_t n,
             int dim,
             const OutlierOptions& options = {},
             OutlierReport* report = nullptr,
             std::size_t stride = 0);

} // namespace pcl_astar
