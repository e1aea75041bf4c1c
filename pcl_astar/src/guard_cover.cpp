/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Greedy set cover and redundancy pruning over candidate guards' visible sets.
 */
#include <pcl_astar/core/guard_cover.h>

#include "cover_sets.h"

#include <algorithm>
#include <memory>
#include <queue>
#include <stdexcept>
#include <string>
#include <utility>

namespace pcl_astar {
namespace core {
namespace {

using detail::checkSets;
using detail::Seers;

/** Among the needed points seen by at most two chosen guards: per guard (its position in
 * chosen), the points only it sees, and per pair of positions, the points only those two see. */
struct OnlySeen {
  std::vector<std::vector<std::uint32_t>> alone;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> pairs; ///< (ia * k + ib, point), sorted
  std::size_t k = 0;

  OnlySeen(const std::vector<std::vector<std::uint32_t>>& sets,
           const std::vector<std::size_t>& chosen,
           const std::vector<std::uint32_t>& count,
           const std::vector<std::uint8_t>& need)
  : alone(chosen.size()), k(chosen.size())
  {
    const std::size_t points = count.size();
    std::vector<std::uint32_t> first(points, 0), second(points, 0);
    std::vector<std::uint8_t> seen_by(points, 0);
    for (std::size_t g = 0; g < k; ++g)
      for (const std::uint32_t i : sets[chosen[g]])
        if ((need.empty() || need[i]) && count[i] <= 2)
          (seen_by[i]++ == 0 ? first : second)[i] = static_cast<std::uint32_t>(g);
    for (std::uint32_t i = 0; i < points; ++i) {
      if (seen_by[i] == 1)
        alone[first[i]].push_back(i);
      else if (seen_by[i] == 2)
        pairs.emplace_back(std::uint64_t(first[i]) * k + second[i], i);
    }
    std::sort(pairs.begin(), pairs.end());
  }
  /** The points only the guards at positions ia < ib see. */
  void
  of(std::size_t ia, std::size_t ib, std::vector<std::uint32_t>& out) const
  {
    out = alone[ia];
    out.insert(out.end(), alone[ib].begin(), alone[ib].end());
    const std::uint64_t key = std::uint64_t(ia) * k + ib;
    auto it = std::lower_bound(pairs.begin(), pairs.end(), std::make_pair(key, std::uint32_t(0)));
    for (; it != pairs.end() && it->first == key; ++it)
      out.push_back(it->second);
  }
};

/** The lowest candidate other than \a a and \a b, and not \a excluded (when not empty), that
 * sees every point of \a only (not empty); \a none when there is none. From the candidate
 * lists \a all (those of the least-seen point, filtered by the others), or with \a rows (not
 * null) every candidate's bits. */
std::size_t
coveringCandidate(const Seers* all,
                  const detail::BitRows* rows,
                  const std::vector<std::uint8_t>& excluded,
                  const std::vector<std::uint32_t>& only,
                  std::size_t a,
                  std::size_t b,
                  std::size_t none,
                  std::vector<std::uint32_t>& cand)
{
  auto skip = [&](std::size_t c) { return c == a || c == b || (!excluded.empty() && excluded[c]); };
  if (rows != nullptr) {
    for (std::size_t c = 0; c < none; ++c)
      if (!skip(c) && std::all_of(only.begin(), only.end(), [&](std::uint32_t i) { return rows->has(c, i); }))
        return c;
    return none;
  }
  const auto least = *std::min_element(only.begin(), only.end(), [&](std::uint32_t x, std::uint32_t y) {
    return all->count(x) < all->count(y);
  });
  cand.assign(all->first(least), all->last(least));
  cand.erase(std::remove_if(cand.begin(), cand.end(), [&](std::uint32_t c) { return skip(c); }), cand.end());
  for (std::size_t j = 0; j < only.size() && !cand.empty(); ++j)
    cand.erase(std::remove_if(cand.begin(), cand.end(), [&](std::uint32_t c) { return !all->sees(c, only[j]); }),
               cand.end());
  return cand.empty() ? none : cand.front();
}

} // namespace

std::vector<std::size_t>
swapPairs(const std::vector<std::vector<std::uint32_t>>& sets,
          std::vector<std::size_t> chosen,
          std::size_t points,
          const std::vector<std::uint8_t>& need)
{
  checkSets(sets, points, need);
  for (const std::size_t c : chosen)
    if (c >= sets.size())
      throw std::invalid_argument("swapPairs: no candidate " + std::to_string(c));
  if (detail::BitRows::worthIt(sets, points)) {
    const detail::BitRows rows(sets, points);
    return detail::swapPairsOver(nullptr, &rows, {}, sets, std::move(chosen), points, need);
  }
  const Seers all(sets, points);
  return detail::swapPairsOver(&all, nullptr, {}, sets, std::move(chosen), points, need);
}

std::vector<std::size_t>
detail::swapPairsOver(const Seers* all,
                      const BitRows* rows,
                      const std::vector<std::uint8_t>& excluded,
                      const std::vector<std::vector<std::uint32_t>>& sets,
                      std::vector<std::size_t> chosen,
                      std::size_t points,
                      const std::vector<std::uint8_t>& need)
{
  std::sort(chosen.begin(), chosen.end());
  chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
  std::vector<std::uint32_t> count(points, 0); // chosen candidates seeing each point
  for (const std::size_t c : chosen)
    for (const std::uint32_t i : sets[c])
      ++count[i];
  std::vector<std::uint32_t> only, cand;
  // One swap per pass; the tables of points only one or two guards see are rebuilt after it.
  for (bool improved = true; improved;) {
    improved = false;
    const OnlySeen seen(sets, chosen, count, need);
    for (std::size_t ia = 0; ia < chosen.size() && !improved; ++ia)
      for (std::size_t ib = ia + 1; ib < chosen.size() && !improved; ++ib) {
        seen.of(ia, ib, only);
        if (only.empty())
          continue; // together redundant: pruning removes one of them
        const std::size_t a = chosen[ia], b = chosen[ib];
        const std::size_t c = coveringCandidate(all, rows, excluded, only, a, b, sets.size(), cand);
        if (c == sets.size())
          continue; // (c is never chosen already: it would see the "only" points itself)
        for (const std::uint32_t i : sets[a])
          --count[i];
        for (const std::uint32_t i : sets[b])
          --count[i];
        for (const std::uint32_t i : sets[c])
          ++count[i];
        chosen.erase(chosen.begin() + static_cast<std::ptrdiff_t>(ib));
        chosen.erase(chosen.begin() + static_cast<std::ptrdiff_t>(ia));
        chosen.insert(std::upper_bound(chosen.begin(), chosen.end(), c), c);
        improved = true;
      }
  }
  return chosen;
}

namespace {

/** The lazy greedy loop over candidates [0, count) (the \a excluded ones left out, when not
 * empty): gain(c) is what candidate c would still cover, take(c) covers it. Gains only fall as
 * points get covered, so a candidate whose recomputed gain still tops the heap is the best one.
 * Heap order: larger gain, then lower index. */
template <typename GainFn, typename TakeFn>
std::vector<std::size_t>
lazyHeap(std::size_t count, const std::vector<std::uint8_t>& excluded, GainFn gain, TakeFn take)
{
  using Gain = decltype(gain(std::size_t(0)));
  using Item = std::pair<Gain, std::size_t>; // gain, candidate
  auto worse = [](const Item& a, const Item& b) {
    return a.first != b.first ? a.first < b.first : a.second > b.second;
  };
  std::priority_queue<Item, std::vector<Item>, decltype(worse)> heap(worse);
  for (std::size_t c = 0; c < count; ++c)
    if (excluded.empty() || !excluded[c])
      if (const Gain g = gain(c); g > 0)
        heap.emplace(g, c);
  std::vector<std::size_t> chosen;
  while (!heap.empty()) {
    const auto [stale, c] = heap.top();
    heap.pop();
    const Gain g = gain(c);
    if (g <= 0)
      continue;
    if (g < stale && !heap.empty() && worse(Item(g, c), heap.top())) {
      heap.emplace(g, c); // another may be better now
      continue;
    }
    chosen.push_back(c);
    take(c);
  }
  return chosen;
}

/** Lazy greedy cover, the gain of a candidate being the summed \a weight of its points still
 * open. */
template <typename Weight>
std::vector<std::size_t>
lazyGreedy(const std::vector<std::vector<std::uint32_t>>& sets,
           std::size_t points,
           const std::vector<std::uint8_t>& need,
           Weight weight)
{
  // Points still to cover: needed and seen by some candidate.
  std::vector<std::uint8_t> open(points, 0);
  for (const auto& s : sets)
    for (const std::uint32_t i : s)
      open[i] = need.empty() || need[i];
  using Gain = decltype(weight(std::uint32_t(0)));
  auto gain = [&](std::size_t c) {
    Gain g = 0;
    for (const std::uint32_t i : sets[c])
      if (open[i])
        g += weight(i);
    return g;
  };
  auto take = [&](std::size_t c) {
    for (const std::uint32_t i : sets[c])
      open[i] = 0;
  };
  return lazyHeap(sets.size(), {}, gain, take);
}

} // namespace

std::vector<std::size_t>
greedyCover(const std::vector<std::vector<std::uint32_t>>& sets,
            std::size_t points,
            const std::vector<std::uint8_t>& need)
{
  checkSets(sets, points, need);
  if (detail::BitRows::worthIt(sets, points))
    return detail::greedyCoverBits(detail::BitRows(sets, points), {}, points, need);
  return detail::greedyCoverUnchecked(sets, points, need);
}

detail::BitRows::BitRows(const std::vector<std::vector<std::uint32_t>>& sets, std::size_t points)
: words((points + 63) / 64), bits(sets.size() * ((points + 63) / 64), 0)
{
  for (std::size_t c = 0; c < sets.size(); ++c) {
    std::uint64_t* row = bits.data() + c * words;
    for (const std::uint32_t i : sets[c])
      row[i >> 6] |= std::uint64_t{1} << (i & 63);
  }
}

bool
detail::BitRows::worthIt(const std::vector<std::vector<std::uint32_t>>& sets, std::size_t points)
{
  // Dense enough that a row's words are fewer than its points, and small enough to hold.
  const std::size_t words = (points + 63) / 64;
  std::size_t entries = 0;
  for (const auto& s : sets)
    entries += s.size();
  return entries >= sets.size() * words && sets.size() * words * sizeof(std::uint64_t) <= kMaxBytes;
}

std::vector<std::size_t>
detail::greedyCoverBits(const BitRows& rows,
                        const std::vector<std::uint8_t>& excluded,
                        std::size_t points,
                        const std::vector<std::uint8_t>& need)
{
  // lazyGreedy's loop, the gains as popcounts of a row and the open points: the same cover.
  const std::size_t words = rows.words, count = words > 0 ? rows.bits.size() / words : 0;
  std::vector<std::uint64_t> open(words, 0);
  for (std::size_t i = 0; i < points; ++i)
    if (need.empty() || need[i])
      open[i >> 6] |= std::uint64_t{1} << (i & 63);
  auto gain = [&](std::size_t c) {
    const std::uint64_t* row = rows.bits.data() + c * words;
    std::size_t g = 0;
    for (std::size_t w = 0; w < words; ++w)
      g += static_cast<std::size_t>(__builtin_popcountll(row[w] & open[w]));
    return g;
  };
  auto take = [&](std::size_t c) {
    const std::uint64_t* row = rows.bits.data() + c * words;
    for (std::size_t w = 0; w < words; ++w)
      open[w] &= ~row[w];
  };
  return lazyHeap(count, excluded, gain, take);
}

detail::CoverLists::CoverLists(const std::vector<std::vector<std::uint32_t>>& sets, std::size_t points)
{
  if (BitRows::worthIt(sets, points))
    rows = std::make_unique<BitRows>(sets, points);
  else
    all = std::make_unique<Seers>(sets, points);
}

std::vector<std::size_t>
detail::CoverLists::greedy(const std::vector<std::vector<std::uint32_t>>& sets,
                           const std::vector<std::uint8_t>& excluded,
                           std::size_t points,
                           const std::vector<std::uint8_t>& need) const
{
  return rows ? greedyCoverBits(*rows, excluded, points, need) : greedyCoverUnchecked(sets, points, need);
}

std::vector<std::size_t>
detail::CoverLists::swaps(const std::vector<std::vector<std::uint32_t>>& sets,
                          const std::vector<std::uint8_t>& excluded,
                          std::vector<std::size_t> chosen,
                          std::size_t points,
                          const std::vector<std::uint8_t>& need) const
{
  return swapPairsOver(all.get(), rows.get(), excluded, sets, std::move(chosen), points, need);
}

std::vector<std::size_t>
detail::greedyCoverUnchecked(const std::vector<std::vector<std::uint32_t>>& sets,
                             std::size_t points,
                             const std::vector<std::uint8_t>& need)
{
  return lazyGreedy(sets, points, need, [](std::uint32_t) { return std::size_t(1); });
}

std::vector<std::size_t>
rarityGreedyCover(const std::vector<std::vector<std::uint32_t>>& sets,
                  std::size_t points,
                  const std::vector<std::uint8_t>& need)
{
  checkSets(sets, points, need);
  std::vector<double> weight(points, 0.0);
  for (const auto& s : sets)
    for (const std::uint32_t i : s)
      weight[i] += 1.0;
  for (double& w : weight)
    w = w > 0.0 ? 1.0 / w : 0.0;
  return lazyGreedy(sets, points, need, [&](std::uint32_t i) { return weight[i]; });
}

std::vector<std::size_t>
smallestCover(const std::vector<std::vector<std::uint32_t>>& sets,
              std::size_t points,
              const std::vector<std::uint8_t>& need)
{
  checkSets(sets, points, need);
  const detail::CoverLists lists(sets, points); // once for both rules
  std::vector<std::size_t> best;
  for (const bool rarity : {false, true}) {
    std::vector<std::size_t> c =
        rarity ? rarityGreedyCover(sets, points, need) : lists.greedy(sets, {}, points, need);
    c = pruneRedundant(sets, lists.swaps(sets, {}, std::move(c), points, need), points, need);
    if (!rarity || c.size() < best.size())
      best = std::move(c);
  }
  return best;
}

std::vector<std::size_t>
pruneRedundant(const std::vector<std::vector<std::uint32_t>>& sets,
               std::vector<std::size_t> chosen,
               std::size_t points,
               const std::vector<std::uint8_t>& need,
               const std::vector<std::uint8_t>& first)
{
  checkSets(sets, points, need);
  if (!first.empty() && first.size() != sets.size())
    throw std::invalid_argument("pruneRedundant: " + std::to_string(first.size()) + " 'first' flags for " +
                                std::to_string(sets.size()) + " candidates");
  std::vector<std::uint32_t> seers(points, 0);
  for (const std::size_t c : chosen) {
    if (c >= sets.size())
      throw std::invalid_argument("pruneRedundant: no candidate " + std::to_string(c));
    for (const std::uint32_t i : sets[c])
      ++seers[i];
  }
  auto early = [&](std::size_t c) { return !first.empty() && first[c]; };
  std::stable_sort(chosen.begin(), chosen.end(), [&](std::size_t a, std::size_t b) {
    if (early(a) != early(b))
      return early(a);
    return sets[a].size() != sets[b].size() ? sets[a].size() < sets[b].size() : a > b;
  });
  std::vector<std::size_t> kept;
  for (const std::size_t c : chosen) {
    const bool redundant = std::all_of(sets[c].begin(), sets[c].end(), [&](std::uint32_t i) {
      return seers[i] > 1 || (!need.empty() && !need[i]);
    });
    if (redundant)
      for (const std::uint32_t i : sets[c])
        --seers[i];
    else
      kept.push_back(c);
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

std::vector<std::uint32_t>
packingBound(const std::vector<std::vector<std::uint32_t>>& sets,
             std::size_t points,
             const std::vector<std::uint32_t>& order,
             const std::vector<std::uint8_t>& need)
{
  checkSets(sets, points, need);
  const Seers all(sets, points);
  std::vector<std::uint8_t> used(sets.size(), 0);
  std::vector<std::uint32_t> witnesses;
  for (const std::uint32_t p : order) {
    if (p >= points)
      throw std::invalid_argument("packingBound: no point " + std::to_string(p));
    if (all.count(p) == 0 || (!need.empty() && !need[p]))
      continue;
    if (std::any_of(all.first(p), all.last(p), [&](std::uint32_t c) { return used[c] != 0; }))
      continue;
    for (auto it = all.first(p); it != all.last(p); ++it)
      used[*it] = 1;
    witnesses.push_back(p);
  }
  return witnesses;
}

} // namespace core
} // namespace pcl_astar
