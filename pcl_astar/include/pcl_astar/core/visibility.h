/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_astar/core/bucket_grid.h>
#include <pcl_astar/core/point_data.h>
#include <pcl_astar/pcl_astar_core_export.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace pcl_astar {
namespace core {

/** \brief The indices k with mask[k] set, ascending; \a count of them are expected (a reserve
 * hint). The visible sets of both visibility queries, from their per-point masks. */
inline std::vector<std::uint32_t>
maskIndices(const std::vector<std::uint8_t>& mask, std::size_t count)
{
  std::vector<std::uint32_t> out;
  out.reserve(count);
  for (std::size_t k = 0; k < mask.size(); ++k)
    if (mask[k])
      out.push_back(static_cast<std::uint32_t>(k));
  return out;
}

/** \brief What the last query found, the results both visibility queries (EpsilonVisibilityQuery,
 * DiscVisibilityQuery) give: which points are visible from the viewpoint (the guard), and
 * whether the sample nearest to it is one of its back points. */
class PCL_ASTAR_CORE_EXPORTS VisibilityResult
{
public:
  /** Visibility of each input point (input order, as given to PointData): 1 visible, 0 not. */
  const std::vector<std::uint8_t>&
  visibleMask() const
  {
    return visible_;
  }
  /** Input indices of the visible points, ascending. */
  std::vector<std::uint32_t>
  visibleIndices() const
  {
    return maskIndices(visible_, num_visible_);
  }
  /** Number of points visible in the last query. */
  std::size_t
  numVisible() const
  {
    return num_visible_;
  }
  /** \brief Whether the sample nearest to the last viewpoint is one of its back points: the
   * viewpoint is then on the outer side of the surface nearest to it, i.e. outside the shape
   * (the sign test of an oriented point cloud). */
  bool
  nearestIsBackPoint() const
  {
    return nearest_back_;
  }
  /** Distance from the last viewpoint to the nearest sample. */
  double
  nearestDistance() const
  {
    return std::sqrt(nearest_d2_);
  }

protected:
  std::vector<std::uint8_t> visible_; ///< per input point, 1 when visible
  std::size_t num_visible_ = 0;       ///< the points set in visible_
  /** Squared distance from the viewpoint to the nearest sample. */
  double nearest_d2_ = std::numeric_limits<double>::infinity();
  bool nearest_back_ = false; ///< whether that sample is a back point
};

/** How a query finds the closest back point of every bucket. */
enum class QueryMethod {
  FlatScan, ///< Algorithm 5.1 over all points: the reference
  BoxTree   ///< Section 5.2: whole boxes per bucket, near to far, stopping at the first back point
};

/** Counters of the last query, to measure output sensitivity. */
struct QueryStats {
  std::size_t points_examined = 0; ///< point evaluations (a point may be evaluated twice)
  std::size_t boxes_fitted = 0;    ///< tree nodes handed whole to a bucket
  std::size_t boxes_opened = 0;    ///< tree nodes that straddled buckets
  std::size_t boxes_skipped = 0;   ///< fitted boxes never opened (hidden behind a back point)
  /** Back points met by the query. */
  std::size_t back_points_seen = 0;
};

/** The sample nearest to a guard among those scanned so far. */
struct ScanNearest {
  double d2;     ///< its squared distance
  std::size_t i; ///< its storage position
  bool back;     ///< whether it is a back point of the guard
};

/** \brief epsilon-visibility from a guard (Lien 2007, Definitions 3.4 to 3.7, Algorithm 5.1).
 *
 * A point p is epsilon-visible from x when it is not a back point of x and it is strictly closer
 * to x than the closest back point in p's bucket of the radial partition (BucketGrid). A point
 * at exactly the position of x is visible (it lies in no bucket and is no back point).
 *
 * The flat scan and the box-tree query give exactly the same visible set and the same per-bucket
 * closest back distances (the tests check it over many shapes, guards and epsilons). They also
 * agree on nearestIsBackPoint() and nearestDistance(), except for exact distance ties: the box
 * tree sees only the points it examines, but a point it skips lies behind a back point at least
 * as near.
 *
 * The object holds the per-query scratch and results, reused across queries without
 * allocation once warm; it reads the PointData, which must outlive it. Use one object per
 * thread: queries on different objects over the same PointData may run concurrently.
 */
template <int D>
class PCL_ASTAR_CORE_EXPORTS EpsilonVisibilityQuery : public VisibilityResult
{
public:
  /** \throws std::invalid_argument for an epsilon outside (0, pi/2] */
  EpsilonVisibilityQuery(const PointData<D>& data, double epsilon);

  /** Change epsilon (radians). */
  void
  setEpsilon(double epsilon);
  /** The bucket size epsilon (radians). */
  double
  epsilon() const
  {
    return grid_.epsilon();
  }
  /** The epsilon-view bucket grid. */
  const BucketGrid<D>&
  grid() const
  {
    return grid_;
  }
  /** The points queried. */
  const PointData<D>&
  data() const
  {
    return data_;
  }

  /** \brief Threads for one flat-scan query (default 1). Used only when the library is built
   * with OpenMP, the cloud has at least 20,000 points and the call is not already inside a
   * parallel region; the result is the same for any count. */
  void
  setThreads(int threads)
  {
    threads_ = threads < 1 ? 1 : threads;
  }

  /** \brief Compute the visible set of guard x (D finite coordinates).
   * \return the number of visible points
   * \throws std::invalid_argument for a non-finite guard, std::logic_error for BoxTree on data
   * built without a tree */
  std::size_t
  compute(const double* x, QueryMethod method = QueryMethod::FlatScan);

  /** Distance from the guard to the closest back point of bucket b, +infinity when none. */
  double
  closestBackDistance(std::int64_t b) const;
  /** Bucket of input point k as seen from the last guard (-1 if at the guard). */
  std::int64_t
  bucketOfPoint(std::size_t k) const;
  /** Counters of the last query. */
  const QueryStats&
  stats() const
  {
    return stats_;
  }
  /** The guard of the last query. */
  const double*
  guard() const
  {
    return guard_;
  }

private:
  struct Item {
    std::int64_t bucket;
    double near2; // lower bound on the squared distance of the box's points to the guard
    std::uint32_t begin, end; // the box's points (storage order): no node load when opening
  };

  void
  resetBuckets();
  void
  updateNearest(double d2, bool back)
  {
    if (d2 < nearest_d2_) {
      nearest_d2_ = d2;
      nearest_back_ = back;
    }
  }
  /** Lower bucket b's minimum in \a mins to d2, listing b in \a touched on its first update
   * (mins start at +infinity), so that a reset visits only the buckets used. */
  static void
  lowerMinimum(double* mins, std::vector<std::int64_t>& touched, std::int64_t b, double d2)
  {
    double& m = mins[static_cast<std::size_t>(b)];
    if (m == kInf) {
      touched.push_back(b);
      m = d2;
    }
    else if (d2 < m)
      m = d2;
  }
  void
  updateBack(std::int64_t b, double d2)
  {
    lowerMinimum(closest_back2_.data(), touched_, b, d2);
  }
  /** Evaluate the points at storage positions [begin, end): key, bucket, nearest, back minima. */
  void
  scanRange(std::size_t begin, std::size_t end);
  /** Mark the points of [begin, end) that are in front of their bucket's closest back point;
   * returns how many. */
  std::size_t
  classifyRange(std::size_t begin, std::size_t end);
  /** The flat scan, on one thread or (computeFlatOnThreads) several. */
  void
  computeFlat();
  void
  computeFlatOnThreads();
  /** Thread \a t's part [a, z) of the flat scan, into its own scratch. */
  void
  scanChunk(std::size_t t, std::size_t a, std::size_t z, bool dense, ScanNearest& mine,
            std::size_t& nbacks);
  /** The threads' nearest points and back minima, merged. */
  void
  mergeChunks(bool dense, const std::vector<ScanNearest>& near,
              const std::vector<std::size_t>& back_count);
  /** The box-tree query, in its steps. */
  void
  computeTree();
  /** 1. items_ (boxes that fit a bucket) and loose_ (leaves that do not, scanned). */
  void
  partitionTree();
  /** 2a. items_ near to far into sorted_. */
  void
  sortItemsNearToFar();
  /** 2b. The boxes of sorted_ that may hold a closer back point, opened into opened_. */
  void
  openItems();
  /** 3. The opened boxes' visible points. */
  void
  classifyOpened();

  static constexpr double kInf = std::numeric_limits<double>::infinity();

  const PointData<D>& data_;
  BucketGrid<D> grid_;
  double guard_[D] = {};
  std::vector<double> closest_back2_;
  std::vector<std::int64_t> touched_;
  // per-point scratch (storage order), for both methods
  std::vector<std::int32_t> bucket_; // a grid has at most 2^25 buckets
  std::vector<double> key_; // squared distance, negated for back points
  // box-tree scratch
  std::vector<Item> items_, sorted_, opened_;
  std::vector<std::size_t> bin_count_;
  std::vector<std::uint32_t> stack_;
  std::vector<std::uint32_t> loose_; // leaves whose points were evaluated one by one
  QueryStats stats_;
  int threads_ = 1;
  std::vector<std::vector<std::pair<std::int64_t, double>>> chunk_back_;
  // Per-thread dense per-bucket minima and their touched buckets (when the grid is small
  // enough): a thread then updates a minimum in place instead of listing every back point.
  std::vector<std::vector<double>> chunk_min_;
  std::vector<std::vector<std::int64_t>> chunk_touched_;
};

extern template class EpsilonVisibilityQuery<2>;
extern template class EpsilonVisibilityQuery<3>;
extern template class EpsilonVisibilityQuery<4>;

} // namespace core
} // namespace pcl_astar
