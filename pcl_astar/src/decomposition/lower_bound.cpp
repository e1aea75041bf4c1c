/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Step 6, the greedy lower bound of Lien 2007, Section 7: witnesses whose visible sets
 * are pairwise disjoint, the least seen first; their first queries may be made ahead,
 * while the refinement's cover is solved.
 */
#include "internal.h"

namespace pcl_astar {
namespace core {

namespace {
/** Whether the visible set \a s of candidate witness \a p holds p and no point \a taken marks
 * (no taken witness's set meets it). */
bool
disjointWitness(const std::vector<std::uint32_t>& s, std::uint32_t p, const std::vector<std::uint8_t>& taken)
{
  return std::binary_search(s.begin(), s.end(), p) &&
         std::none_of(s.begin(), s.end(), [&](std::uint32_t i) { return taken[i] != 0; });
}
} // namespace

template <int D>
void
StarDecomposer<D>::witnessOrder(const std::vector<std::uint32_t>& seers,
                                std::vector<std::uint32_t>& order) const
{
  // Fewest seers first: the points the guards (and the cover's pool) see least lie in
  // pockets and crevices, where visible sets are small. Ties in a random order of the seed.
  const std::size_t n = seers.size();
  std::vector<std::uint64_t> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t h = opt_.seed ^ (0x5DEECE66Dull + i);
    key[i] = nextRandom(h);
  }
  order.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    order[i] = static_cast<std::uint32_t>(i);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return seers[a] != seers[b] ? seers[a] < seers[b] : key[a] != key[b] ? key[a] < key[b] : a < b;
  });
}

template <int D>
bool
StarDecomposer<D>::coarseSeesTaken(Viewer& q, const double* y, const std::vector<std::uint8_t>& taken) const
{
  q.disc->coarseCompute(y);
  return anyTaken(q.disc->coarseIndices(), taken);
}

template <int D>
bool
StarDecomposer<D>::anyTaken(const std::vector<std::uint32_t>& seen, const std::vector<std::uint8_t>& taken) const
{
  // A coarse point is every coarse_step-th point in the tree's order.
  return std::any_of(seen.begin(), seen.end(), [&](std::uint32_t k) {
    return taken[data_.originalIndex(std::size_t(k) * models_->geo.coarse_step)] != 0;
  });
}

template <int D>
void
StarDecomposer<D>::witnessViewpoint(std::uint32_t p, double* y) const
{
  const double offset = opt_.guard_offset * diagonal_;
  for (int j = 0; j < D; ++j)
    y[j] = pos_[std::size_t(p) * D + j] - offset * nrm_[std::size_t(p) * D + j];
}

template <int D>
bool
StarDecomposer<D>::witnessQuery(Viewer& q, std::uint32_t p, const std::vector<std::uint8_t>& taken,
                                std::vector<std::uint32_t>& set) const
{
  // With coarse discs, refused (false, no full query) when they already see a taken point. The
  // sets made ahead while the cover was solved, where there are: the same sets.
  double y[D];
  witnessViewpoint(p, y);
  const auto* a = ahead_ ? ahead_->find(p) : nullptr;
  if (q.scoresCoarse() && (a && a->coarse_made ? anyTaken(a->coarse, taken) : coarseSeesTaken(q, y, taken)))
    return false;
  if (a && a->full_made)
    set = a->full;
  else {
    q.compute(y);
    set = q.visibleIndices();
  }
  return true;
}

template <int D>
void
StarDecomposer<D>::witnessesAhead(const std::atomic<bool>& stop)
{
  // lowerBound()'s rule without its guards: candidates in witness order, in batches of the
  // same size, skipping the points of a taken witness's set; a candidate is refused when its
  // coarse discs see a taken point, else queried in full and taken when its set holds it and
  // no taken point. The bound also refuses a candidate seen by a guard that sees a taken
  // witness: which guards those are waits for the cover, so its candidates may part from these
  // (it then makes the queries it misses itself). One query at a time on this thread, until
  // \a stop; counted nowhere (the bound counts what it uses).
  ahead_ = std::make_unique<WitnessesAhead>();
  const std::size_t n = data_.size();
  if (witness_order_.size() != n)
    return;
  Viewer& q = *queries_pool_[0];
  const bool coarse = q.scoresCoarse();
  std::vector<std::uint8_t> taken(n, 0);
  std::size_t next = 0, budget = opt_.lower_bound_samples;
  constexpr std::size_t batch = 8; // as lowerBound's
  std::vector<std::uint32_t> pts;
  while (budget > 0 && next < n) {
    pts.clear();
    while (pts.size() < std::min(batch, budget) && next < n) {
      const std::uint32_t p = witness_order_[next++];
      if (!taken[p])
        pts.push_back(p);
    }
    budget -= pts.size();
    std::vector<const std::vector<std::uint32_t>*> sets(pts.size(), nullptr);
    for (std::size_t c = 0; c < pts.size(); ++c) {
      if (stop.load(std::memory_order_relaxed))
        return;
      double y[D];
      witnessViewpoint(pts[c], y);
      auto& a = ahead_->by_point[pts[c]];
      if (coarse) {
        q.disc->coarseCompute(y);
        a.coarse = q.disc->coarseIndices();
        a.coarse_made = true;
        if (anyTaken(a.coarse, taken))
          continue;
        if (stop.load(std::memory_order_relaxed))
          return;
      }
      q.compute(y);
      a.full = q.visibleIndices();
      a.full_made = true;
      sets[c] = &a.full;
    }
    for (std::size_t c = 0; c < pts.size(); ++c)
      if (sets[c] != nullptr && disjointWitness(*sets[c], pts[c], taken))
        for (const std::uint32_t i : *sets[c])
          taken[i] = 1;
  }
}

template <int D>
void
StarDecomposer<D>::witnessBatch(const std::vector<std::uint32_t>& pts,
                                const std::vector<std::uint8_t>& taken,
                                std::vector<std::vector<std::uint32_t>>& sets)
{
  sets.assign(pts.size(), {});
  std::size_t full = 0;
#pragma omp parallel for num_threads(threads_) schedule(dynamic, 1) reduction(+ : full) if (threads_ > 1)
  for (std::int64_t cs = 0; cs < static_cast<std::int64_t>(pts.size()); ++cs) {
    const auto c = static_cast<std::size_t>(cs);
    // (one refused without a full query keeps an empty set, which lowerBound() refuses)
    full += witnessQuery(*queries_pool_[static_cast<std::size_t>(threadIndex())], pts[c], taken, sets[c]);
  }
  queries_ += full;
  if (queries_pool_[0]->scoresCoarse())
    coarse_queries_ += pts.size();
}

template <int D>
void
StarDecomposer<D>::lowerBound(DecompositionResult<D>& r)
{
  // Section 7: witness points whose visible sets (seen from just inside each) are pairwise
  // disjoint, as no guard sees two of them; candidates in witnessOrder(), at most
  // lower_bound_samples queries. A point inside a taken witness's set cannot be one (it sees
  // itself): it costs no query.
  //
  // Disjoint sets alone do not prove that no location sees two witnesses (on a line of points
  // whose normals turn, every set is a single point, yet one guard sees many): the guards placed
  // are such locations, so a witness is also refused when a guard that sees it already sees a
  // taken witness. At full coverage every witness is seen by some guard and each guard by at
  // most one witness, so the bound never exceeds the guards.
  const std::size_t n = data_.size();
  if (witness_order_.size() != n) // no refinement ordered them
    witnessOrder(seerCounts(r.visible, n), witness_order_);
  const std::vector<std::uint32_t>& order = witness_order_;
  std::vector<std::uint8_t> taken(n, 0), guard_used(r.guards.size(), 0);
  auto seersOf = [&](std::uint32_t p, std::vector<std::size_t>& out) {
    out.clear();
    for (std::size_t g = 0; g < r.visible.size(); ++g)
      if (std::binary_search(r.visible[g].begin(), r.visible[g].end(), p))
        out.push_back(g);
  };
  auto allFree = [&](const std::vector<std::size_t>& gs) {
    return std::none_of(gs.begin(), gs.end(), [&](std::size_t g) { return guard_used[g] != 0; });
  };
  std::size_t next = 0, budget = opt_.lower_bound_samples;
  // Batches of a fixed size: the same candidates queried, the same budget, at any thread count.
  constexpr std::size_t batch = 8;
  std::vector<std::uint32_t> pts;
  std::vector<std::vector<std::uint32_t>> sets;
  std::vector<std::size_t> gs;
  while (budget > 0 && next < n) {
    pts.clear();
    while (pts.size() < std::min(batch, budget) && next < n) {
      const std::uint32_t p = order[next++];
      if (taken[p])
        continue;
      seersOf(p, gs);
      if (allFree(gs))
        pts.push_back(p);
    }
    budget -= pts.size();
    witnessBatch(pts, taken, sets);
    for (std::size_t c = 0; c < pts.size(); ++c) {
      if (!disjointWitness(sets[c], pts[c], taken))
        continue;
      seersOf(pts[c], gs);
      if (!allFree(gs))
        continue;
      for (const std::size_t g : gs)
        guard_used[g] = 1;
      for (const std::uint32_t i : sets[c])
        taken[i] = 1;
      r.lower_bound_points.push_back(pts[c]);
    }
  }
  r.lower_bound = r.lower_bound_points.size();
}

#define PCL_ASTAR_INSTANTIATE_HERE(D) \
  template void StarDecomposer<D>::witnessOrder(const std::vector<std::uint32_t>& seers, std::vector<std::uint32_t>& order) const; \
  template bool StarDecomposer<D>::coarseSeesTaken(Viewer& q, const double* y, const std::vector<std::uint8_t>& taken) const; \
  template bool StarDecomposer<D>::anyTaken(const std::vector<std::uint32_t>& seen, const std::vector<std::uint8_t>& taken) const; \
  template void StarDecomposer<D>::witnessViewpoint(std::uint32_t p, double* y) const; \
  template bool StarDecomposer<D>::witnessQuery(Viewer& q, std::uint32_t p, const std::vector<std::uint8_t>& taken, std::vector<std::uint32_t>& set) const; \
  template void StarDecomposer<D>::witnessesAhead(const std::atomic<bool>& stop); \
  template void StarDecomposer<D>::witnessBatch(const std::vector<std::uint32_t>& pts, const std::vector<std::uint8_t>& taken, std::vector<std::vector<std::uint32_t>>& sets); \
  template void StarDecomposer<D>::lowerBound(DecompositionResult<D>& r);
PCL_ASTAR_FOR_EACH_DIMENSION(PCL_ASTAR_INSTANTIATE_HERE)
#undef PCL_ASTAR_INSTANTIATE_HERE

} // namespace core
} // namespace pcl_astar
