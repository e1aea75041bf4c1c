/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Internal: the checks and the per-point candidate lists shared by the greedy and the exact
 * set covers (guard_cover.cpp, exact_cover.cpp).
 */
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace pcl_astar {
namespace core {
namespace detail {

inline void
checkSets(const std::vector<std::vector<std::uint32_t>>& sets,
          std::size_t points,
          const std::vector<std::uint8_t>& need)
{
  if (!need.empty() && need.size() != points)
    throw std::invalid_argument("set cover: need has " + std::to_string(need.size()) +
                                " entries for " + std::to_string(points) + " points");
  for (std::size_t c = 0; c < sets.size(); ++c)
    for (const std::uint32_t i : sets[c])
      if (i >= points)
        throw std::invalid_argument("set cover: candidate " + std::to_string(c) + " sees point " +
                                    std::to_string(i) + " of " + std::to_string(points));
}

/** The candidates of each point, as compressed rows (ascending candidate per row). */
struct Seers {
  std::vector<std::size_t> start;
  std::vector<std::uint32_t> seer;
  Seers(const std::vector<std::vector<std::uint32_t>>& sets, std::size_t points)
  : start(points + 1, 0)
  {
    for (const auto& s : sets)
      for (const std::uint32_t i : s)
        ++start[i + 1];
    for (std::size_t i = 0; i < points; ++i)
      start[i + 1] += start[i];
    seer.resize(start[points]);
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t c = 0; c < sets.size(); ++c)
      for (const std::uint32_t i : sets[c])
        seer[fill[i]++] = static_cast<std::uint32_t>(c);
  }
  std::size_t
  count(std::uint32_t p) const
  {
    return start[p + 1] - start[p];
  }
  /** The row of point p: the candidates that see it, ascending. */
  std::vector<std::uint32_t>::const_iterator
  first(std::uint32_t p) const
  {
    return seer.begin() + static_cast<std::ptrdiff_t>(start[p]);
  }
  std::vector<std::uint32_t>::const_iterator
  last(std::uint32_t p) const
  {
    return seer.begin() + static_cast<std::ptrdiff_t>(start[p + 1]);
  }
  bool
  sees(std::uint32_t c, std::uint32_t p) const
  {
    return std::binary_search(first(p), last(p), c);
  }
};

struct BitRows;

/** swapPairs() without its checks, over the candidate lists \a all of \a sets, or (\a all null)
 * their \a rows of bits (built once for several calls; a candidate whose set was emptied since
 * must be \a excluded, 1 per candidate, or \a excluded empty: none). */
std::vector<std::size_t>
swapPairsOver(const Seers* all,
              const BitRows* rows,
              const std::vector<std::uint8_t>& excluded,
              const std::vector<std::vector<std::uint32_t>>& sets,
              std::vector<std::size_t> chosen,
              std::size_t points,
              const std::vector<std::uint8_t>& need);

/** The candidates' sets as rows of bits over the points, for greedy covers over dense sets: a
 * gain is then a row's popcount against the open points instead of a walk through its
 * entries. */
struct BitRows {
  static constexpr std::size_t kMaxBytes = std::size_t{64} << 20;
  std::size_t words = 0;           ///< per row
  std::vector<std::uint64_t> bits; ///< candidate c: words [c * words, (c + 1) * words)
  BitRows(const std::vector<std::vector<std::uint32_t>>& sets, std::size_t points);
  bool
  has(std::size_t c, std::uint32_t i) const
  {
    return (bits[c * words + (i >> 6)] >> (i & 63)) & 1u;
  }
  /** Whether rows pay for \a sets: their entries at least one per word of a row, and the rows
   * within kMaxBytes. */
  static bool
  worthIt(const std::vector<std::vector<std::uint32_t>>& sets, std::size_t points);
};

/** greedyCover() over \a rows (without the candidates \a excluded, 1 per candidate, when not
 * empty): the same cover as greedyCover() of the sets the rows hold. */
std::vector<std::size_t>
greedyCoverBits(const BitRows& rows,
                const std::vector<std::uint8_t>& excluded,
                std::size_t points,
                const std::vector<std::uint8_t>& need);

/** greedyCover() without its checks. */
std::vector<std::size_t>
greedyCoverUnchecked(const std::vector<std::vector<std::uint32_t>>& sets,
                     std::size_t points,
                     const std::vector<std::uint8_t>& need);

/** The lists the greedy covers and pair swaps of several calls over the same sets share: the
 * rows of bits of dense sets (BitRows::worthIt), else each point's candidates. Between calls a
 * candidate's set may be emptied; it must then be \a excluded (1 per candidate; empty: none). */
struct CoverLists {
  std::unique_ptr<BitRows> rows;
  std::unique_ptr<Seers> all;
  CoverLists(const std::vector<std::vector<std::uint32_t>>& sets, std::size_t points);
  /** greedyCover() of \a sets, without its checks. */
  std::vector<std::size_t>
  greedy(const std::vector<std::vector<std::uint32_t>>& sets,
         const std::vector<std::uint8_t>& excluded,
         std::size_t points,
         const std::vector<std::uint8_t>& need) const;
  /** swapPairs() of \a sets from \a chosen, without its checks. */
  std::vector<std::size_t>
  swaps(const std::vector<std::vector<std::uint32_t>>& sets,
        const std::vector<std::uint8_t>& excluded,
        std::vector<std::size_t> chosen,
        std::size_t points,
        const std::vector<std::uint8_t>& need) const;
};

} // namespace detail
} // namespace core
} // namespace pcl_astar
