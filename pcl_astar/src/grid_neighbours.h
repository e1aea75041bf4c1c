/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Private to pcl_astar_core: the uniform-grid k-nearest-neighbour search behind
 * core::nearestNeighbours.
 */
#pragma once

#include <pcl_astar/core/neighbours.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pcl_astar {
namespace core {
namespace detail {

/** \brief The k nearest other points of each of \a n points (\a positions: D floats per point),
 * nearest first, ties in squared distance (computed in double) to the lower id. Point i is
 * known by ids[i] (null: i): row ids[i] of the result lists its neighbours' ids, so \a ids must
 * be a permutation of 0 .. n-1. k is clamped to n - 1.
 *
 * A uniform grid with about k/2 points per occupied cell: a point's 3^D block of cells holds
 * every point nearer than a cell width, which is where its k nearest are for all but sparse
 * spots; there the search widens ring by ring (up to three), then scans every occupied cell
 * that can still hold a nearer point. Exact, and the same lists as the box-tree search.
 * \throws std::invalid_argument for a non-finite coordinate */
template <int D>
Neighbours
gridNeighbours(const float* positions, std::size_t n, const std::uint32_t* ids, std::size_t k, int threads);

/** \brief For each of \a nq points \a queries (D floats each, query i's at queries + i * stride), the index of the nearest of the
 * \a nf points \a fixed, ties to the lower index; exact, over the same grid (the block of the
 * query's cell, widening where the answer may lie beyond it, also for queries off the grid).
 * \throws std::invalid_argument for a non-finite coordinate */
template <int D>
std::vector<std::uint32_t>
gridNearestOf(const float* fixed, std::size_t nf, const float* queries, std::size_t nq, int threads,
              std::size_t stride);

} // namespace detail
} // namespace core
} // namespace pcl_astar
