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

/** \brief Budget of exactCover(). */
struct ExactCoverLimits {
  /** Branch-and-bound nodes at most (> 0). The deterministic budget: a run that stops on it
   * returns the same cover on any machine. */
  std::size_t nodes = 2000;
  /** Seconds at most (0: no limit). A budget that is hit makes the result depend on the
   * machine's speed. */
  double seconds = 0.0;
};

/** \brief What exactCover() found. */
struct ExactCoverResult {
  /** The chosen candidates, ascending: the best cover found (never larger than the start). */
  std::vector<std::size_t> chosen;
  /** A lower bound on the smallest cover drawn from these candidates (the solver's best bound,
   * from the linear relaxation and its branching, rounded up): relative to this pool, not to
   * every location in the shape. Equals chosen.size() when optimal. */
  std::size_t lower_bound = 0;
  /** The solver proved chosen the smallest cover of the pool. */
  bool optimal = false;
  /** Distinct covering constraints after merging points that the same candidates see. */
  std::size_t rows = 0;
};

/** \brief True when this build links COIN-OR CBC, so exactCover() can run. */
PCL_ASTAR_CORE_EXPORTS bool
exactCoverAvailable();

/** \brief The set cover as a 0-1 integer program, solved by COIN-OR CBC (branch and cut):
 * minimise the number of chosen candidates such that every point that \a need marks (empty:
 * every point) and some candidate sees is seen by a chosen one. Points seen by the same
 * candidates give one constraint. The search starts from \a start (a cover, for example the
 * greedy one) and stops when the cover is proven smallest or a limit is hit; the best cover
 * found is returned, so never one larger than \a start. Single-threaded and deterministic under
 * the node limit.
 * \param sets per candidate, the point indices it sees (ascending, each below \a points)
 * \param start a cover of the needed points drawn from \a sets
 * \throws std::invalid_argument for sets, need or start that do not fit, or a start that does
 *         not cover; std::runtime_error when the build has no CBC (exactCoverAvailable()) */
PCL_ASTAR_CORE_EXPORTS ExactCoverResult
exactCover(const std::vector<std::vector<std::uint32_t>>& sets,
           std::size_t points,
           const std::vector<std::uint8_t>& need,
           const std::vector<std::size_t>& start,
           const ExactCoverLimits& limits = {});

} // namespace core
} // namespace pcl_astar
