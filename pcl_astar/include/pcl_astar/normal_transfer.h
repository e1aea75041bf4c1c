/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_astar/pcl_astar_export.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

namespace pcl_astar {

/** \brief Exact nearest neighbour among fixed points by a uniform hash grid, for many queries
 * near the points.
 *
 * The 27 cells around a query are searched; the answer is exact when the best distance found
 * is within one cell (anything outside the block is farther). Otherwise, or for a query off
 * the grid, nearest() returns -1 and the caller asks a kd-tree. On the subsample of a dense
 * scan this answers nearly every query, several times faster than PCL's kd-tree.
 * The points are referenced, not copied: they must outlive the grid. */
class PCL_ASTAR_EXPORTS GridNearest {
public:
  /** \param points the fixed points (finite)
   * \param cell the cell side, > 0 (about twice the typical spacing works well) */
  GridNearest(const pcl::PointCloud<pcl::PointXYZ>& points, double cell);

  /** \brief Index of the nearest point, or -1 when the grid cannot tell for sure. Ties go to
   * the lower index. */
  long
  nearest(float x, float y, float z) const;

  /** \brief Whether the grid was built (false for no points, a bad cell or a huge extent:
   * then every query returns -1). */
  bool
  usable() const
  {
    return usable_;
  }

private:
  bool
  key(double x, double y, double z, int dx, int dy, int dz, std::uint64_t& k) const;

  const pcl::PointCloud<pcl::PointXYZ>& pts_;
  double cell_ = 0.0;
  double lo_[3] = {0, 0, 0};
  std::vector<std::uint32_t> order_;
  std::vector<float> sorted_; ///< the points in cell order, x y z each
  std::unordered_map<std::uint64_t, std::pair<std::uint32_t, std::uint32_t>> cells_;
  bool usable_ = false;
};

/** \brief For each of the \a n points \a queries (x y z floats each, query i's at queries + i *
 * stride; 0: 3, packed; non-finite ones get kNoPoint), the index of the nearest of \a fixed
 * (finite points), ties to the lower index, by core::nearestIndices's exact grid search. The
 * same answer for any \a threads (0: all hardware threads). */
constexpr std::uint32_t kNoPoint = 0xffffffffu;
PCL_ASTAR_EXPORTS std::vector<std::uint32_t>
nearestPoints(const pcl::PointCloud<pcl::PointXYZ>& fixed, const float* queries, std::size_t n, int threads = 0,
              std::size_t stride = 0);

/** What transferNormals does with the nearest subsample point's normal. */
enum class NormalTransfer {
  Copy,    ///< the point takes that normal (and curvature): normals estimated on the subsample
  SignOnly ///< the point keeps its own normal, flipped when it disagrees with that one
};

/** \brief Carry the normals of a subsample \a sub to every finite point of the dense cloud
 * \a full (the nearest point of \a sub with a finite position and normal).
 *
 * This is how a large cloud is handled: estimate and orient normals on a subsample (see
 * pcl::StarSubsample), carry them to every point, decompose the subsample, then label every
 * point with pcl::StarDecomposition::labelCloud. Points of \a full with a non-finite position
 * are left as they are. The answer does not depend on \a threads (0: all hardware threads).
 * \param nearest optional: per point of \a full, the index in \a sub of the point it took
 * from (kNoPoint: none), for pcl::StarDecomposition::labelCloud's \a nearest_input when \a sub
 * is what was decomposed
 * \return the number of points of \a full that got a normal (or a sign) */
PCL_ASTAR_EXPORTS std::size_t
transferNormals(const pcl::PointCloud<pcl::PointNormal>& sub,
                pcl::PointCloud<pcl::PointNormal>& full,
                NormalTransfer mode = NormalTransfer::Copy,
                int threads = 0,
                std::vector<std::uint32_t>* nearest = nullptr);

} // namespace pcl_astar
