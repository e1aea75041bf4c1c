/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_astar/core/point_data.h>
#include <pcl_astar/pcl_astar_core_export.h>

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace pcl_astar {
namespace core {

/** \brief The k nearest other points of every point, in input order.
 *
 * Row k of each array (k * count .. k * count + count - 1) belongs to input point k, nearest
 * first; ties in distance go to the lower input index, so the result is the same whatever the
 * threads. A point never lists itself, but does list other points at its position. */
struct Neighbours {
  /** Neighbours per point (at most size() - 1 of the cloud). */
  std::size_t count = 0;
  /** Input indices of the neighbours. */
  std::vector<std::uint32_t> index;
  /** Their distances. */
  std::vector<float> distance;

  /** Distance from input point k to its j-th nearest neighbour (j = 1 .. count). */
  float
  kth(std::size_t k, std::size_t j) const
  {
    return distance[k * count + j - 1];
  }
};

/** \brief The \a k nearest neighbours of every point of \a data (rows and indices in input
 * order). k is clamped to size() - 1.
 *
 * Over a uniform grid of about k/2 points per occupied cell, each cell's 3^D block scanned once
 * for all its points, widening only in sparse spots: exact, and 3 to 4 times faster than a
 * best-first descent of the box tree (which it replaced, with the same lists) on a 1M-point
 * surface. It needs no box tree.
 * \param threads 0: all hardware threads */
template <int D>
PCL_ASTAR_CORE_EXPORTS Neighbours
nearestNeighbours(const PointData<D>& data, std::size_t k, int threads = 0);

/** \brief For each of \a nq points \a queries (D floats each, query i's at queries + i *
 * query_stride; 0: D, packed), the index of the nearest of the \a nf points \a fixed (ties to
 * the lower index; none: 0xffffffff when \a fixed is empty), by the same grid search: exact,
 * also for queries far from every fixed point. A stride reads the queries in place, as the
 * points of a pcl::PointCloud (sizeof(PointT) / sizeof(float)), without a copy.
 * \throws std::invalid_argument for a non-finite coordinate */
template <int D>
PCL_ASTAR_CORE_EXPORTS std::vector<std::uint32_t>
nearestIndices(const float* fixed, std::size_t nf, const float* queries, std::size_t nq, int threads = 0,
               std::size_t query_stride = 0);

/** \brief The \a k nearest other points of each of \a n points given as D floats each
 * (\a positions), rows and indices in array order, by the same grid search.
 * \throws std::invalid_argument for a non-finite coordinate */
template <int D>
PCL_ASTAR_CORE_EXPORTS Neighbours
nearestNeighbours(const float* positions, std::size_t n, std::size_t k, int threads = 0);

/** \brief The \a k points of \a data nearest to the location \a q (D coordinates), nearest
 * first, as (distance, input index); ties go to the lower input index.
 * \throws std::invalid_argument when \a data has no box tree (and at least one point) */
template <int D>
PCL_ASTAR_CORE_EXPORTS void
nearestTo(const PointData<D>& data,
          const float* q,
          std::size_t k,
          std::vector<std::pair<float, std::uint32_t>>& out);

/** \brief The radius of the inward shrinking ball at \a p (Ma et al. 2012): the largest ball
 * tangent to p's plane on the side opposite its outward normal \a n (unit), centre p - r n,
 * that holds no sample farther than \a exclusion from p (the nearer ones are p's own wall: their
 * noise would shrink the ball to the sampling scale). Its centre approximates the inner medial
 * point below p. Starts from \a r_max; -1 when the ball never met a sample within r_max.
 * \param scratch reused between calls
 * \throws std::invalid_argument when \a data has no box tree */
template <int D>
PCL_ASTAR_CORE_EXPORTS double
inwardBall(const PointData<D>& data,
           const float* p,
           const float* n,
           double exclusion,
           double r_max,
           std::vector<std::pair<float, std::uint32_t>>& scratch);

/** \brief The area each sample stands for, pi d8^2 / 8 in 3D (d8: distance to its 8th nearest
 * neighbour) and d8 / 4 in 2D: the area rule of the winding number (Barill et al. 2018's
 * measurements on the shared models, bench_winding_number), in input order. Needs at least 8
 * neighbours in \a nb (fewer points: the farthest one is used). */
template <int D>
PCL_ASTAR_CORE_EXPORTS std::vector<float>
pointAreas(const Neighbours& nb, std::size_t points);

/** \brief The noise across a sampled surface: per point, the root mean square of
 * (p_j - p_i) . n_i over its neighbours j in \a nb; the median over the points, over sqrt 2
 * (both points are noisy). Within about 25% of the sigma of Gaussian noise on the positions
 * (the plane fits of estimated normals absorb a little of it); on a clean smooth surface, the
 * small offsets of its curvature. 0 without neighbours. */
template <int D>
PCL_ASTAR_CORE_EXPORTS double
surfaceNoise(const PointData<D>& data, const Neighbours& nb);

extern template PCL_ASTAR_CORE_EXPORTS double
surfaceNoise<2>(const PointData<2>&, const Neighbours&);
extern template PCL_ASTAR_CORE_EXPORTS double
surfaceNoise<3>(const PointData<3>&, const Neighbours&);
extern template PCL_ASTAR_CORE_EXPORTS double
surfaceNoise<4>(const PointData<4>&, const Neighbours&);
extern template PCL_ASTAR_CORE_EXPORTS Neighbours
nearestNeighbours<2>(const PointData<2>&, std::size_t, int);
extern template PCL_ASTAR_CORE_EXPORTS Neighbours
nearestNeighbours<3>(const PointData<3>&, std::size_t, int);
extern template PCL_ASTAR_CORE_EXPORTS Neighbours
nearestNeighbours<4>(const PointData<4>&, std::size_t, int);
extern template PCL_ASTAR_CORE_EXPORTS std::vector<std::uint32_t>
nearestIndices<2>(const float*, std::size_t, const float*, std::size_t, int, std::size_t);
extern template PCL_ASTAR_CORE_EXPORTS std::vector<std::uint32_t>
nearestIndices<3>(const float*, std::size_t, const float*, std::size_t, int, std::size_t);
extern template PCL_ASTAR_CORE_EXPORTS std::vector<std::uint32_t>
nearestIndices<4>(const float*, std::size_t, const float*, std::size_t, int, std::size_t);
extern template PCL_ASTAR_CORE_EXPORTS Neighbours
nearestNeighbours<2>(const float*, std::size_t, std::size_t, int);
extern template PCL_ASTAR_CORE_EXPORTS Neighbours
nearestNeighbours<3>(const float*, std::size_t, std::size_t, int);
extern template PCL_ASTAR_CORE_EXPORTS Neighbours
nearestNeighbours<4>(const float*, std::size_t, std::size_t, int);
extern template PCL_ASTAR_CORE_EXPORTS void
nearestTo<2>(const PointData<2>&, const float*, std::size_t, std::vector<std::pair<float, std::uint32_t>>&);
extern template PCL_ASTAR_CORE_EXPORTS void
nearestTo<3>(const PointData<3>&, const float*, std::size_t, std::vector<std::pair<float, std::uint32_t>>&);
extern template PCL_ASTAR_CORE_EXPORTS void
nearestTo<4>(const PointData<4>&, const float*, std::size_t, std::vector<std::pair<float, std::uint32_t>>&);
extern template PCL_ASTAR_CORE_EXPORTS double
inwardBall<2>(const PointData<2>&, const float*, const float*, double, double,
              std::vector<std::pair<float, std::uint32_t>>&);
extern template PCL_ASTAR_CORE_EXPORTS double
inwardBall<3>(const PointData<3>&, const float*, const float*, double, double,
              std::vector<std::pair<float, std::uint32_t>>&);
extern template PCL_ASTAR_CORE_EXPORTS double
inwardBall<4>(const PointData<4>&, const float*, const float*, double, double,
              std::vector<std::pair<float, std::uint32_t>>&);
extern template PCL_ASTAR_CORE_EXPORTS std::vector<float>
pointAreas<2>(const Neighbours&, std::size_t);
extern template PCL_ASTAR_CORE_EXPORTS std::vector<float>
pointAreas<3>(const Neighbours&, std::size_t);

} // namespace core
} // namespace pcl_astar
