/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Greedy set cover, redundancy pruning and the packing bound on small sets with known answers,
 * and the decomposition's refinement on shapes with known guard numbers.
 */
#include "shapes.h"

#include <pcl_astar/core/decomposition.h>
#include <pcl_astar/core/exact_cover.h>
#include <pcl_astar/core/guard_cover.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>
#include <stdexcept>

using namespace pcl_astar::core;
using pcl_astar::test::Box;
using pcl_astar::test::Samples;
using pcl_astar::test::makeData;

namespace {

using Sets = std::vector<std::vector<std::uint32_t>>;

std::vector<std::uint32_t>
seersCount(const Sets& sets, const std::vector<std::size_t>& chosen, std::size_t points)
{
  std::vector<std::uint32_t> c(points, 0);
  for (const std::size_t k : chosen)
    for (const std::uint32_t i : sets[k])
      ++c[i];
  return c;
}

/** Random sets over \a points points, each point in one of \a one_in sets on average, and in at
 * least one. */
Sets
randomSets(std::size_t candidates, std::size_t points, unsigned seed, unsigned one_in = 7)
{
  std::mt19937 rng(seed);
  Sets sets(candidates);
  for (std::size_t c = 0; c < candidates; ++c)
    for (std::uint32_t i = 0; i < points; ++i)
      if (rng() % one_in == 0)
        sets[c].push_back(i);
  for (std::uint32_t i = 0; i < points; ++i) {
    auto& s = sets[rng() % candidates];
    if (!std::binary_search(s.begin(), s.end(), i))
      s.insert(std::upper_bound(s.begin(), s.end(), i), i);
  }
  return sets;
}

DecompositionResult<3>
decompose(const Samples& s, const DecompositionOptions& opt)
{
  const PointData<3> data = makeData<3>(s);
  StarDecomposer<3> dec(data, opt);
  return dec.run();
}

/** The points some guard of \a r sees. */
std::vector<std::uint8_t>
coveredBy(const DecompositionResult<3>& r, std::size_t n)
{
  std::vector<std::uint8_t> c(n, 0);
  for (const auto& set : r.visible)
    for (const std::uint32_t i : set)
      c[i] = 1;
  return c;
}

/** k teeth of 1 x 3 x 1 on a 1-high bar: every tooth's top is seen only from its own column, and
 * a guard at a tooth's foot sees its tooth and the bar: exactly k guards. */
std::vector<Box>
comb(int k)
{
  std::vector<Box> boxes = {Box{{0, 0, 0}, {2.0 * k - 1, 1, 1}}};
  for (int t = 0; t < k; ++t)
    boxes.push_back(Box{{2.0 * t, 1, 0}, {2.0 * t + 1, 4, 1}});
  return boxes;
}

} // namespace

TEST(GreedyCover, PicksTheLargestGainAndCoversTheUnion)
{
  // The classic case where greedy is not optimal: two halves {0..5}, {6..11} cover all, but the
  // greedy rule first takes the 7-point set, then needs both halves' rest.
  const Sets sets = {{0, 1, 2, 3, 4, 5}, {6, 7, 8, 9, 10, 11}, {0, 1, 2, 6, 7, 8, 9}};
  const auto chosen = greedyCover(sets, 12);
  EXPECT_EQ(chosen, (std::vector<std::size_t>{2, 0, 1}));
  // Pruning then drops the middle one: both halves are needed, it is not.
  EXPECT_EQ(pruneRedundant(sets, chosen, 12), (std::vector<std::size_t>{0, 1}));
  // Ties go to the lower index.
  EXPECT_EQ(greedyCover({{0, 1}, {0, 1}, {2}}, 3), (std::vector<std::size_t>{0, 2}));
  // Points outside every set, or not needed, are not asked for.
  EXPECT_EQ(greedyCover({{0}, {1}, {2}}, 5, {1, 0, 1, 1, 1}), (std::vector<std::size_t>{0, 2}));
  EXPECT_TRUE(greedyCover({}, 4).empty());
}

TEST(GreedyCover, PruningTriesTheFlaggedCandidatesFirst)
{
  // {0, 1} and {1, 2} are each redundant beside {0, 1, 2}... but only one of them is, given the
  // other: without flags the smaller sets go first (here the flagged 2 before 1, by index);
  // flagged, the large set 0 goes first and both small ones stay.
  const Sets sets = {{0, 1, 2}, {0, 1}, {1, 2}};
  EXPECT_EQ(pruneRedundant(sets, {0, 1, 2}, 3), (std::vector<std::size_t>{0}));
  EXPECT_EQ(pruneRedundant(sets, {0, 1, 2}, 3, {}, {1, 0, 0}), (std::vector<std::size_t>{1, 2}));
  // Flagging one of two equal sets decides which goes.
  EXPECT_EQ(pruneRedundant({{0, 1}, {0, 1}}, {0, 1}, 2, {}, {1, 0}), (std::vector<std::size_t>{1}));
  EXPECT_EQ(pruneRedundant({{0, 1}, {0, 1}}, {0, 1}, 2, {}, {0, 1}), (std::vector<std::size_t>{0}));
  EXPECT_THROW(pruneRedundant(sets, {0}, 3, {}, {1}), std::invalid_argument);
}

TEST(GreedyCover, RandomSetsAreCoveredAndNoKeptSetIsRedundant)
{
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const std::size_t points = 300;
    const Sets sets = randomSets(40, points, seed);
    const auto chosen = greedyCover(sets, points);
    const auto count = seersCount(sets, chosen, points);
    for (std::size_t i = 0; i < points; ++i)
      ASSERT_GE(count[i], 1u) << "point " << i << " uncovered, seed " << seed;
    const auto kept = pruneRedundant(sets, chosen, points);
    EXPECT_LE(kept.size(), chosen.size());
    EXPECT_TRUE(std::is_sorted(kept.begin(), kept.end()));
    const auto kc = seersCount(sets, kept, points);
    for (std::size_t i = 0; i < points; ++i)
      ASSERT_GE(kc[i], 1u) << "pruning uncovered point " << i;
    for (const std::size_t k : kept) {
      const bool needed = std::any_of(sets[k].begin(), sets[k].end(),
                                      [&](std::uint32_t i) { return kc[i] == 1; });
      EXPECT_TRUE(needed) << "set " << k << " is redundant after pruning, seed " << seed;
    }
    // The packing bound never exceeds any cover from these sets, and its witnesses share no set.
    std::vector<std::uint32_t> order(points);
    for (std::uint32_t i = 0; i < points; ++i)
      order[i] = i;
    const auto w = packingBound(sets, points, order);
    EXPECT_LE(w.size(), kept.size());
    EXPECT_GE(w.size(), 1u);
    for (const auto& s : sets) {
      std::size_t in = 0;
      for (const std::uint32_t p : w)
        in += std::binary_search(s.begin(), s.end(), p);
      EXPECT_LE(in, 1u) << "one set holds two witnesses";
    }
  }
}

/** The greedy cover by its definition: the most points still open, then the lower index. */
std::vector<std::size_t>
greedyByDefinition(const Sets& sets, std::size_t points, const std::vector<std::uint8_t>& need)
{
  std::vector<std::uint8_t> open(points, 1);
  for (std::size_t i = 0; i < points; ++i)
    open[i] = need.empty() || need[i];
  std::vector<std::size_t> chosen;
  for (;;) {
    std::size_t best = sets.size(), best_gain = 0;
    for (std::size_t c = 0; c < sets.size(); ++c) {
      std::size_t g = 0;
      for (const std::uint32_t i : sets[c])
        g += open[i];
      if (g > best_gain) {
        best_gain = g;
        best = c;
      }
    }
    if (best == sets.size())
      return chosen;
    chosen.push_back(best);
    for (const std::uint32_t i : sets[best])
      open[i] = 0;
  }
}

/** swapPairs by its definition: in the sorted cover, the first pair (a, b) whose points seen by
 * no other chosen candidate (needed ones, not none) are all seen by one other candidate c,
 * the lowest, is replaced by c; again until no pair is. */
std::vector<std::size_t>
swapsByDefinition(const Sets& sets, std::vector<std::size_t> chosen, std::size_t points,
                  const std::vector<std::uint8_t>& need)
{
  auto sees = [&](std::size_t c, std::uint32_t i) { return std::binary_search(sets[c].begin(), sets[c].end(), i); };
  for (bool improved = true; improved;) {
    improved = false;
    std::sort(chosen.begin(), chosen.end());
    for (std::size_t ia = 0; ia < chosen.size() && !improved; ++ia)
      for (std::size_t ib = ia + 1; ib < chosen.size() && !improved; ++ib) {
        const std::size_t a = chosen[ia], b = chosen[ib];
        std::vector<std::uint32_t> only;
        for (std::uint32_t i = 0; i < points; ++i) {
          if (!need.empty() && !need[i])
            continue;
          std::size_t others = 0;
          for (const std::size_t g : chosen)
            others += g != a && g != b && sees(g, i);
          if (others == 0 && (sees(a, i) || sees(b, i)))
            only.push_back(i);
        }
        if (only.empty())
          continue;
        for (std::size_t c = 0; c < sets.size(); ++c)
          if (c != a && c != b && std::all_of(only.begin(), only.end(), [&](std::uint32_t i) { return sees(c, i); })) {
            chosen.erase(chosen.begin() + static_cast<std::ptrdiff_t>(ib));
            chosen.erase(chosen.begin() + static_cast<std::ptrdiff_t>(ia));
            chosen.push_back(c);
            improved = true;
            break;
          }
      }
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

TEST(GreedyCover, DenseAndSparseSetsGiveTheCoversOfTheDefinition)
{
  // Dense sets (at least one entry per 64 points) are covered through rows of bits, sparse ones
  // through their lists: both must give the definition's covers, with and without a need mask.
  for (const unsigned one_in : {2u, 7u, 400u}) {
    for (unsigned seed = 1; seed <= 4; ++seed) {
      const std::size_t points = one_in == 400 ? 4000 : 300;
      const Sets sets = randomSets(50, points, seed, one_in);
      std::vector<std::uint8_t> need(points, 1);
      std::mt19937 rng(seed);
      for (auto& f : need)
        f = rng() % 5 != 0;
      for (const auto& mask : {std::vector<std::uint8_t>{}, need}) {
        const auto greedy = greedyCover(sets, points, mask);
        ASSERT_EQ(greedy, greedyByDefinition(sets, points, mask)) << "1 in " << one_in << ", seed " << seed;
        EXPECT_EQ(swapPairs(sets, greedy, points, mask), swapsByDefinition(sets, greedy, points, mask))
          << "1 in " << one_in << ", seed " << seed;
      }
    }
  }
}

TEST(GreedyCover, SwapPairsReplacesTwoByOne)
{
  // a and b see 0..3 between them, d sees 4, 5; c alone sees all that a and b see.
  const Sets sets = {{0, 1}, {2, 3}, {4, 5}, {0, 1, 2, 3}};
  EXPECT_EQ(swapPairs(sets, {0, 1, 2}, 6), (std::vector<std::size_t>{2, 3}));
  // Nothing to swap: the cover stays.
  EXPECT_EQ(swapPairs({{0, 1}, {2, 3}, {1, 2}}, {0, 1}, 4), (std::vector<std::size_t>{0, 1}));
  // On random sets the swapped cover still covers everything, and is never larger.
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const std::size_t points = 300;
    const Sets rs = randomSets(60, points, seed);
    const auto greedy = pruneRedundant(rs, greedyCover(rs, points), points);
    const auto swapped = pruneRedundant(rs, swapPairs(rs, greedy, points), points);
    EXPECT_LE(swapped.size(), greedy.size());
    const auto count = seersCount(rs, swapped, points);
    for (std::size_t i = 0; i < points; ++i)
      ASSERT_GE(count[i], 1u) << "point " << i << " uncovered after the swaps, seed " << seed;
  }
  EXPECT_THROW(swapPairs({{0}}, {4}, 1), std::invalid_argument);
}

TEST(GreedyCover, RarityRuleTakesTheFewSeersOfAPocketFirst)
{
  // Points 4 and 5 are each seen by one candidate only. The plain rule takes the largest set
  // (1) first and then needs both others; weighing points by 1 / seers takes 0 and 2, and
  // covers with two.
  const Sets sets = {{2, 3, 5, 6}, {0, 1, 2, 3, 6}, {0, 1, 4}};
  EXPECT_EQ(greedyCover(sets, 7).size(), 3u);
  auto rare = rarityGreedyCover(sets, 7);
  std::sort(rare.begin(), rare.end());
  EXPECT_EQ(rare, (std::vector<std::size_t>{0, 2}));
  EXPECT_EQ(smallestCover(sets, 7), (std::vector<std::size_t>{0, 2}));
  // On random sets: the smallest cover covers everything, has no redundant member, and is no
  // larger than either rule's own (swapped and pruned) cover.
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const std::size_t points = 300;
    const Sets rs = randomSets(60, points, seed);
    const auto best = smallestCover(rs, points);
    EXPECT_TRUE(std::is_sorted(best.begin(), best.end()));
    EXPECT_EQ(pruneRedundant(rs, best, points), best) << "seed " << seed;
    for (const bool rarity : {false, true}) {
      const auto one = rarity ? rarityGreedyCover(rs, points) : greedyCover(rs, points);
      EXPECT_LE(best.size(), pruneRedundant(rs, swapPairs(rs, one, points), points).size());
    }
    const auto count = seersCount(rs, best, points);
    for (std::size_t i = 0; i < points; ++i)
      ASSERT_GE(count[i], 1u) << "point " << i << " uncovered, seed " << seed;
  }
  // Only the needed points are covered.
  EXPECT_EQ(smallestCover({{0}, {1}}, 2, {1, 0}), (std::vector<std::size_t>{0}));
  EXPECT_THROW(rarityGreedyCover({{3}}, 2), std::invalid_argument);
}

TEST(GreedyCover, PackingBoundIsTightOnDisjointSetsAndRejectsBadInput)
{
  // k disjoint sets: every cover needs all k, and the bound says so.
  const Sets sets = {{0, 1}, {2, 3, 4}, {5}};
  EXPECT_EQ(packingBound(sets, 6, {0, 1, 2, 3, 4, 5}).size(), 3u);
  EXPECT_THROW(greedyCover({{7}}, 5), std::invalid_argument);
  EXPECT_THROW(greedyCover({{0}}, 2, {1}), std::invalid_argument);
  EXPECT_THROW(pruneRedundant({{0}}, {3}, 2), std::invalid_argument);
  EXPECT_THROW(packingBound({{0}}, 2, {5}), std::invalid_argument);
}

namespace {

/** The size of the smallest cover of the needed points some set holds, by trying every subset
 * (a handful of candidates only). */
std::size_t
bruteForceCover(const Sets& sets, std::size_t points, const std::vector<std::uint8_t>& need)
{
  std::vector<std::uint8_t> wanted(points, 0);
  for (const auto& set : sets)
    for (const std::uint32_t i : set)
      wanted[i] = need.empty() || need[i];
  std::size_t best = sets.size();
  for (std::uint32_t mask = 0; mask < (1u << sets.size()); ++mask) {
    std::vector<std::uint8_t> seen(points, 0);
    std::size_t size = 0;
    for (std::size_t c = 0; c < sets.size(); ++c)
      if (mask >> c & 1u) {
        ++size;
        for (const std::uint32_t i : sets[c])
          seen[i] = 1;
      }
    bool covers = true;
    for (std::size_t i = 0; i < points && covers; ++i)
      covers = !wanted[i] || seen[i];
    if (covers)
      best = std::min(best, size);
  }
  return best;
}

} // namespace

TEST(ExactCover, FindsTheSmallestCoverWhereGreedyDoesNot)
{
  if (!exactCoverAvailable())
    GTEST_SKIP() << "this build has no COIN-OR CBC (PCL_ASTAR_WITH_CBC=OFF)";
  // Random instances with a handful of candidates: the exact cover is as small as any subset
  // that covers, never larger than its start, and covers what the sets cover.
  std::size_t greedy_larger = 0;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    const std::size_t candidates = 6 + seed % 9, points = 30 + 3 * (seed % 11);
    const Sets sets = randomSets(candidates, points, seed);
    std::vector<std::uint8_t> need(points, 1);
    if (seed % 3 == 0)
      for (std::size_t i = 0; i < points; i += 4)
        need[i] = 0;
    const std::vector<std::size_t> greedy = greedyCover(sets, points, need);
    const ExactCoverResult exact = exactCover(sets, points, need, greedy);
    const std::size_t best = bruteForceCover(sets, points, need);
    EXPECT_EQ(exact.chosen.size(), best) << "seed " << seed;
    EXPECT_TRUE(exact.optimal) << "seed " << seed;
    EXPECT_EQ(exact.lower_bound, best) << "seed " << seed;
    EXPECT_LE(exact.chosen.size(), greedy.size());
    EXPECT_TRUE(std::is_sorted(exact.chosen.begin(), exact.chosen.end()));
    const auto count = seersCount(sets, exact.chosen, points);
    for (const auto& set : sets)
      for (const std::uint32_t i : set)
        ASSERT_TRUE(!need[i] || count[i] > 0) << "seed " << seed << ": point " << i << " uncovered";
    greedy_larger += greedy.size() > best;
  }
  std::printf("[ info ] greedy larger than the smallest cover on %zu of 40 instances\n", greedy_larger);
  // The classic case where the greedy rule takes the big set first: 3 against 2.
  const Sets tricky = {{0, 1, 2, 6, 7, 8, 9}, {3, 4, 5, 10, 11, 12, 13}, {0, 1, 3, 4, 6, 7, 10, 11}};
  const auto start = greedyCover(tricky, 14);
  EXPECT_EQ(start.size(), 3u);
  const ExactCoverResult two = exactCover(tricky, 14, {}, start);
  EXPECT_EQ(two.chosen, (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(two.lower_bound, 2u);
}

TEST(ExactCover, KeepsOnlyTheMinimalConstraints)
{
  if (!exactCoverAvailable())
    GTEST_SKIP() << "this build has no COIN-OR CBC (PCL_ASTAR_WITH_CBC=OFF)";
  // Seers per point: 0 {0}, 1 {0, 1}, 2 {1}, 3 {1}, 4 {0, 1, 2}, 5 {2, 3}, 6 {3}: the minimal
  // lists are {0}, {1} and {3} (point 5's {2, 3} holds {3}).
  const Sets sets = {{0, 1, 4}, {1, 2, 3, 4}, {4, 5}, {5, 6}};
  const ExactCoverResult r = exactCover(sets, 7, {}, {0, 1, 2, 3});
  EXPECT_EQ(r.rows, 3u);
  EXPECT_EQ(r.chosen, (std::vector<std::size_t>{0, 1, 3}));
  EXPECT_TRUE(r.optimal);
  // Without point 6 the constraint {3} goes, and {2, 3} is minimal again.
  std::vector<std::uint8_t> need(7, 1);
  need[6] = 0;
  const ExactCoverResult r2 = exactCover(sets, 7, need, {0, 1, 2});
  EXPECT_EQ(r2.rows, 3u);
  EXPECT_EQ(r2.chosen.size(), 3u);
}

TEST(ExactCover, RejectsWhatDoesNotFit)
{
  if (!exactCoverAvailable()) {
    EXPECT_THROW(exactCover({{0}}, 1, {}, {0}), std::runtime_error);
    return;
  }
  const Sets sets = {{0, 1}, {1, 2}, {2, 3}};
  EXPECT_THROW(exactCover(sets, 4, {}, {0}), std::invalid_argument);       // leaves 2 and 3 open
  EXPECT_THROW(exactCover(sets, 4, {}, {0, 7}), std::invalid_argument);    // no candidate 7
  EXPECT_THROW(exactCover(sets, 3, {}, {0, 2}), std::invalid_argument);    // point 3 of 3
  EXPECT_THROW(exactCover(sets, 4, {1, 1}, {0, 2}), std::invalid_argument); // need too short
  ExactCoverLimits none;
  none.nodes = 0;
  EXPECT_THROW(exactCover(sets, 4, {}, {0, 2}, none), std::invalid_argument);
  ExactCoverLimits nan;
  nan.seconds = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(exactCover(sets, 4, {}, {0, 2}, nan), std::invalid_argument);
  // Nothing needed: nothing chosen.
  const ExactCoverResult empty = exactCover(sets, 4, {0, 0, 0, 0}, {});
  EXPECT_TRUE(empty.chosen.empty());
  EXPECT_TRUE(empty.optimal);
}

TEST(Refinement, ConvexShapeGetsOneGuardAndCombOfKTeethGetsK)
{
  DecompositionOptions opt;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    opt.seed = seed;
    const Samples box = pcl_astar::test::sampleBoxUnion({Box{{0, 0, 0}, {3, 1, 2}}}, 6000, seed);
    const auto rb = decompose(box, opt);
    EXPECT_EQ(rb.guards.size(), 1u) << "box, seed " << seed;
    EXPECT_EQ(rb.covered, box.size());
    for (const int k : {3, 5}) {
      const auto teeth = comb(k);
      const Samples s = pcl_astar::test::sampleBoxUnion(teeth, 6000 * static_cast<std::size_t>(k), seed);
      const auto r = decompose(s, opt);
      std::printf("[ info ] comb of %d teeth, seed %u: %zu guards placed, %zu after the cover "
                  "(pool %zu, no cover from it below %zu)\n",
                  k, seed, r.guards_placed, r.guards.size(), r.pool, r.pool_bound);
      EXPECT_EQ(r.guards.size(), static_cast<std::size_t>(k)) << k << " teeth, seed " << seed;
      EXPECT_EQ(r.covered, s.size());
      EXPECT_LE(r.pool_bound, r.guards.size());
      EXPECT_LE(r.lower_bound, r.guards.size());
    }
  }
}

TEST(Refinement, NoGuardIsRedundantAndTheUnrefinedCoverIsKept)
{
  const Samples s = pcl_astar::test::sampleTorus(15000, 1.0, 0.3, 4);
  for (unsigned seed = 1; seed <= 2; ++seed) {
    DecompositionOptions opt;
    opt.seed = seed;
    opt.refinement = Refinement::None;
    const auto plain = decompose(s, opt);
    for (const Refinement how : {Refinement::Prune, Refinement::Cover, Refinement::Exact}) {
      if (how == Refinement::Exact && !exactCoverAvailable())
        continue;
      opt.refinement = how;
      const auto r = decompose(s, opt);
      EXPECT_EQ(r.guards_placed, plain.guards.size());
      EXPECT_LE(r.guards.size(), plain.guards.size()) << toString(how);
      const auto before = coveredBy(plain, s.size()), after = coveredBy(r, s.size());
      for (std::size_t i = 0; i < s.size(); ++i)
        ASSERT_TRUE(!before[i] || after[i]) << toString(how) << " lost point " << i;
      std::vector<std::uint32_t> count(s.size(), 0);
      for (const auto& set : r.visible)
        for (const std::uint32_t i : set)
          ++count[i];
      for (std::size_t g = 0; g < r.visible.size(); ++g)
        EXPECT_TRUE(std::any_of(r.visible[g].begin(), r.visible[g].end(),
                                [&](std::uint32_t i) { return count[i] == 1; }))
            << toString(how) << ": guard " << g << " is redundant";
      for (std::size_t i = 0; i < s.size(); ++i)
        if (r.label[i] >= 0)
          ASSERT_TRUE(std::binary_search(r.visible[r.label[i]].begin(), r.visible[r.label[i]].end(),
                                         static_cast<std::uint32_t>(i)))
              << "point " << i << " labelled with a guard that does not see it";
      std::printf("[ info ] torus, seed %u, %s: %zu guards of %zu, pool %zu, pool bound %zu\n", seed,
                  toString(how), r.guards.size(), plain.guards.size(), r.pool, r.pool_bound);
    }
  }
}

namespace {

/** \a b is the run \a a was, guards, labels, bounds and query counts alike. */
void
expectSameRun(const DecompositionResult<3>& a, const DecompositionResult<3>& b, const std::string& what)
{
  EXPECT_EQ(a.guards, b.guards) << what;
  EXPECT_EQ(a.label, b.label) << what;
  EXPECT_EQ(a.pool, b.pool) << what;
  EXPECT_EQ(a.pool_bound, b.pool_bound) << what;
  EXPECT_EQ(a.cover_bound, b.cover_bound) << what;
  EXPECT_EQ(a.lower_bound, b.lower_bound) << what;
  // (with two threads and more the bound's first queries are made while the cover is solved,
  // as far as it takes: the same witnesses, and only what the bound uses counts)
  EXPECT_EQ(a.lower_bound_points, b.lower_bound_points) << what;
  EXPECT_EQ(a.queries, b.queries) << what;
  EXPECT_EQ(a.coarse_queries, b.coarse_queries) << what;
}

} // namespace

TEST(Refinement, SameSeedSameResultForAnyThreadCount)
{
  const Samples s = pcl_astar::test::sampleBoxUnion(comb(4), 20000, 9);
  std::size_t greedy_guards = 0;
  for (const Refinement how : {Refinement::Cover, Refinement::Exact}) {
    if (how == Refinement::Exact && !exactCoverAvailable())
      continue;
    DecompositionOptions opt;
    opt.seed = 7;
    opt.refinement = how;
    opt.threads = 1;
    const auto a = decompose(s, opt);
    for (const int threads : {2, 3}) {
      opt.threads = threads;
      expectSameRun(a, decompose(s, opt), std::string(toString(how)) + ", " + std::to_string(threads) + " threads");
    }
    if (how == Refinement::Cover)
      greedy_guards = a.guards.size();
    else
      EXPECT_LE(a.guards.size(), greedy_guards);
  }
}

TEST(Refinement, ExactCoverOnTheCombAndTheBox)
{
  if (!exactCoverAvailable())
    GTEST_SKIP() << "this build has no COIN-OR CBC (PCL_ASTAR_WITH_CBC=OFF)";
  DecompositionOptions opt;
  opt.refinement = Refinement::Exact;
  const Samples box = pcl_astar::test::sampleBoxUnion({Box{{0, 0, 0}, {3, 1, 2}}}, 6000, 2);
  const auto rb = decompose(box, opt);
  EXPECT_EQ(rb.guards.size(), 1u);
  EXPECT_EQ(rb.covered, box.size());
  const Samples s = pcl_astar::test::sampleBoxUnion(comb(4), 24000, 3);
  const auto r = decompose(s, opt);
  EXPECT_EQ(r.guards.size(), 4u);
  EXPECT_EQ(r.covered, s.size());
  // Proven optimal here: the pool's smallest cover, and no cover of the pool below it.
  EXPECT_TRUE(r.cover_optimal);
  EXPECT_EQ(r.cover_bound, r.guards.size());
  EXPECT_LE(r.pool_bound, r.cover_bound);
  opt.exact_nodes = 0;
  EXPECT_THROW(opt.validate(), std::invalid_argument);
}

TEST(Refinement, TimeBudgetAndPoolSizeBoundThePool)
{
  const Samples s = pcl_astar::test::sampleBoxUnion(comb(3), 12000, 4);
  DecompositionOptions opt;
  opt.pool_size = 40;
  const auto sized = decompose(s, opt);
  EXPECT_LE(sized.pool_scored, 40u);
  EXPECT_GT(sized.pool_scored, 0u);
  EXPECT_LE(sized.pool, sized.pool_scored); // (only the coarse covers' picks get full sets)
  opt.coarse_candidates = false;
  const auto full = decompose(s, opt);
  EXPECT_LE(full.pool, 40u);
  EXPECT_GT(full.pool, 0u);
  EXPECT_EQ(full.pool, full.pool_scored);
  opt.coarse_candidates = true;
  // A budget already spent when pooling starts: no pool, the loop's guards covered and pruned.
  opt.refine_seconds = 1e-12;
  const auto hurried = decompose(s, opt);
  EXPECT_EQ(hurried.pool, 0u);
  EXPECT_EQ(hurried.pool_scored, 0u);
  EXPECT_EQ(hurried.covered, s.size());
  EXPECT_LE(hurried.guards.size(), hurried.guards_placed);
  // The automatic size: 512 up to 50,000 points, fewer above (256 at 100,000), at least 16.
  DecompositionOptions a;
  EXPECT_EQ(a.poolSizeFor(50000), 512u);
  EXPECT_EQ(a.poolSizeFor(100000), 256u);
  EXPECT_EQ(a.poolSizeFor(1000000), 25u);
  EXPECT_EQ(a.poolSizeFor(100000000), 16u);
  a.pool_size = 7;
  EXPECT_EQ(a.poolSizeFor(1000000), 7u);
  a.refine_seconds = -1.0;
  EXPECT_THROW(a.validate(), std::invalid_argument);
}

TEST(Refinement, GuardsNotDecidedlyInsideLabelOnlyWhatNoOtherGuardSees)
{
  // A cube with an L-shaped fin about a sample spacing thick, its upright part hidden from the
  // cube; guards start just under the surface and are neither expanded nor refined, so some are
  // too near the surface for the inside test to decide (and are moved inside, or kept). Such a
  // guard keeps only the points no guard decidedly inside sees, and every point stays covered:
  // none is dropped, as no sample's normal points against its neighbours'.
  const std::vector<Box> shape = {Box{{0, 0, 0}, {1, 1, 1}}, Box{{1, 0, 0.49}, {2.5, 1, 0.51}},
                                  Box{{2.48, 0, 0.51}, {2.5, 1, 1.5}}};
  const Samples s = pcl_astar::test::sampleBoxUnion(shape, 30000, 7);
  std::size_t undecided = 0;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    DecompositionOptions opt;
    opt.seed = seed;
    opt.start = Start::Surface;
    opt.expansion = Expansion::None;
    opt.refinement = Refinement::None;
    const auto r = decompose(s, opt);
    ASSERT_EQ(r.guard_inside.size(), r.guards.size());
    EXPECT_EQ(r.covered, s.size());
    EXPECT_EQ(r.uncovered_undecided, 0u);
    std::vector<std::uint8_t> decided_sees(s.size(), 0);
    std::size_t u = 0;
    for (std::size_t g = 0; g < r.guards.size(); ++g) {
      EXPECT_NE(r.guard_inside[g], Inside::No) << "seed " << seed << ", guard " << g;
      u += r.guard_inside[g] != Inside::Yes;
      if (r.guard_inside[g] == Inside::Yes)
        for (const std::uint32_t i : r.visible[g])
          decided_sees[i] = 1;
    }
    EXPECT_EQ(u, r.guards_undecided);
    undecided += u + r.relocated;
    for (std::size_t g = 0; g < r.guards.size(); ++g) {
      EXPECT_FALSE(r.visible[g].empty());
      if (r.guard_inside[g] != Inside::Yes)
        for (const std::uint32_t i : r.visible[g])
          ASSERT_FALSE(decided_sees[i]) << "seed " << seed << ": undecided guard " << g
                                        << " keeps point " << i << ", which a decided guard sees";
    }
    for (std::size_t i = 0; i < s.size(); ++i)
      if (r.label[i] >= 0 && r.guard_inside[static_cast<std::size_t>(r.label[i])] != Inside::Yes)
        ASSERT_FALSE(decided_sees[i]);
    std::printf("[ info ] cube with a fin, seed %u: %zu guards, %zu undecided, %zu relocated inside\n",
                seed, r.guards.size(), r.guards_undecided, r.relocated);
  }
  EXPECT_GT(undecided, 0u) << "the fin should need guards near its surface";
}

TEST(Refinement, ASampleWhoseNormalFacesInwardIsLeftUncoveredNotGuardedFromOutside)
{
  // One sample of a sphere with its normal reversed: no guard inside sees it (it faces them),
  // and a guard just under it sits outside the sphere. By default that guard is dropped, the
  // point left uncovered and counted, and every guard is inside; kept, its guard is the one
  // undecided.
  Samples s = pcl_astar::test::sampleSphere(3, 4000, 1.0, 5);
  for (int j = 0; j < 3; ++j)
    s.nrm[j] = -s.nrm[j];
  const auto dropped = decompose(s, DecompositionOptions{});
  EXPECT_EQ(dropped.guards.size(), 1u);
  EXPECT_EQ(dropped.guards_undecided + dropped.guards_outside, 0u);
  EXPECT_EQ(dropped.label[0], -1);
  EXPECT_EQ(dropped.uncovered_undecided, 1u);
  EXPECT_EQ(dropped.covered, s.size() - 1);
  for (std::size_t i = 1; i < s.size(); ++i)
    ASSERT_EQ(dropped.label[i], 0) << "point " << i;
  DecompositionOptions keep;
  keep.keep_undecided_guards = true;
  const auto kept = decompose(s, keep);
  EXPECT_EQ(kept.covered, s.size());
  EXPECT_EQ(kept.uncovered_undecided, 0u);
  EXPECT_EQ(kept.guards.size(), 2u);
  EXPECT_EQ(kept.guards_undecided, 1u);
}

TEST(Refinement, EveryStartRuleKeepsGuardsInside)
{
  // Every start rule keeps the guards inside the comb; medial starts need no more guards than
  // surface ones once covered and pruned.
  const auto teeth = comb(3);
  const Samples s = pcl_astar::test::sampleBoxUnion(teeth, 18000, 3);
  std::size_t guards[3] = {0, 0, 0};
  for (const Start st : {Start::Surface, Start::Deep, Start::Medial}) {
    DecompositionOptions opt;
    opt.start = st;
    const auto r = decompose(s, opt);
    for (const auto& g : r.guards) {
      bool in = false;
      for (const auto& b : teeth)
        in = in || b.containsClosed(g.data(), 1e-9);
      EXPECT_TRUE(in) << toString(st) << ": a guard outside the comb";
    }
    EXPECT_EQ(r.covered, s.size());
    guards[static_cast<int>(st)] = r.guards_placed;
  }
  std::printf("[ info ] comb of 3: guards placed with surface / deep / medial starts: %zu / %zu / %zu\n",
              guards[0], guards[1], guards[2]);
  EXPECT_LE(guards[2], guards[0]);
}
