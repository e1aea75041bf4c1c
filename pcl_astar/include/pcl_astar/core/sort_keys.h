/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_astar/pcl_astar_core_export.h>

#include <cstdint>
#include <utility>
#include <vector>

namespace pcl_astar {
namespace core {

/** \brief Sorts (key, index) pairs by key, keeping pairs with equal keys in the order they
 * come: a least-significant-digit radix sort, 16 bits per pass, skipping the passes whose digit
 * is the same for every key (std::stable_sort below 65,536 pairs). Built in index order, the
 * pairs come out exactly as std::sort would sort them.
 *
 * The grids' cell orders, the Morton order and the spread subsample sort one pair per point:
 * at 10M points this is several times faster than std::sort, for a second buffer of the same
 * size (adviseHugePages). */
PCL_ASTAR_CORE_EXPORTS void
sortKeyed(std::vector<std::pair<std::uint64_t, std::uint32_t>>& keyed);

} // namespace core
} // namespace pcl_astar
