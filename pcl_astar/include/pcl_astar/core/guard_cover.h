/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_astar/pcl_astar_core_export.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pcl_astar {
namespace core {

/** \brief Greedy set cover: candidates chosen one at a time, each the one that sees the most
 * points still uncovered, until every point that some candidate sees and \a need marks is
 * covered (Chvátal's greedy rule: within a factor 1 + ln(max set) of the smallest cover of the
 * pool, never claimed optimal). Ties go to the lower candidate index, so the result depends on
 * nothing but the sets.
 * \param sets per candidate, the point indices it sees (ascending, each below \a points)
 * \param need per point, 1 when it must be covered; empty: every point some set holds
 * \return the chosen candidates, in the order chosen */
PCL_ASTAR_CORE_EXPORTS std::vector<std::size_t>
greedyCover(const std::vector<std::vector<std::uint32_t>>& sets,
            std::size_t points,
            const std::vector<std::uint8_t>& need = {});

/** \brief Greedy set cover weighing each point by the inverse of how many candidates see it:
 * the candidate chosen is the one whose still uncovered points are the rarest in sum, so the
 * few candidates that see a pocket are taken before those that see only what many others see.
 * Ties go to the lower candidate index. Parameters and result as greedyCover(). */
PCL_ASTAR_CORE_EXPORTS std::vector<std::size_t>
rarityGreedyCover(const std::vector<std::vector<std::uint32_t>>& sets,
                  std::size_t points,
                  const std::vector<std::uint8_t>& need = {});

/** \brief The smaller of two covers, each from its greedy rule (greedyCover(), then
 * rarityGreedyCover()), improved by swapPairs() and pruneRedundant(); the plain one on a tie.
 * \return the chosen candidates, ascending */
PCL_ASTAR_CORE_EXPORTS std::vector<std::size_t>
smallestCover(const std::vector<std::vector<std::uint32_t>>& sets,
              std::size_t points,
              const std::vector<std::uint8_t>& need = {});

/** \brief Drops redundant candidates from \a chosen: one at a time, smallest set first (ties: the
 * higher candidate index first), a candidate goes when every point it sees that \a need marks
 * (empty: every point) is still seen by another kept one. No kept candidate is then redundant,
 * and the kept ones cover what \a chosen covered.
 * \param first per candidate (empty: none), 1 for those to try before all the others (in the
 *        same order among themselves): the ones to lose first when there is a choice
 * \return the kept candidates, ascending */
PCL_ASTAR_CORE_EXPORTS std::vector<std::size_t>
pruneRedundant(const std::vector<std::vector<std::uint32_t>>& sets,
               std::vector<std::size_t> chosen,
               std::size_t points,
               const std::vector<std::uint8_t>& need = {},
               const std::vector<std::uint8_t>& first = {});

/** \brief Local search on a cover: while some candidate sees every point that only a pair of the
 * chosen ones sees (among the points \a need marks; empty: all), that pair is replaced by it,
 * one guard fewer each time (pairs in ascending order, the lowest such candidate). The result
 * covers what \a chosen covered; prune it afterwards.
 * \return the candidates kept, ascending */
PCL_ASTAR_CORE_EXPORTS std::vector<std::size_t>
swapPairs(const std::vector<std::vector<std::uint32_t>>& sets,
          std::vector<std::size_t> chosen,
          std::size_t points,
          const std::vector<std::uint8_t>& need = {});

/** \brief A lower bound on any cover drawn from \a sets: points, taken in \a order, no two of
 * which one candidate sees (each taken point's candidates are used up). Every cover from these
 * candidates needs one candidate per such point, so their number bounds the smallest cover of
 * this pool from below: a bound relative to the pool and its visibility model, not to every
 * location in the shape.
 * \param order the points to try, in order (the least seen first gives the larger bound);
 *        points no candidate sees, or \a need does not mark, are skipped
 * \return the witnesses taken */
PCL_ASTAR_CORE_EXPORTS std::vector<std::uint32_t>
packingBound(const std::vector<std::vector<std::uint32_t>>& sets,
             std::size_t points,
             const std::vector<std::uint32_t>& order,
             const std::vector<std::uint8_t>& need = {});

} // namespace core
} // namespace pcl_astar
