/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Step 4, after the loop: a pooled cover replaces the loop's guards by fewer ones
 * (the loop's guards and medial candidates, greedy then exact by CBC), and guards the
 * inside test cannot trust keep only what nothing else sees, moved inside where they can be.
 */
#include "internal.h"

namespace pcl_astar {
namespace core {

namespace {

/** The pool candidates (numbered from 0, after the \a placed guards of \a cs) that six covers
 * of the \a m coarse points \a cneed pick (greedy, then the pair swaps), ascending. Each cover
 * is drawn without the candidates the ones before picked (their sets in \a cs are emptied), so
 * that the full cover still has a choice (seed 1: one cover's picks alone cost horse 4 and skull
 * 9 more guards, three covers' david 3 and horse 2; six covers' 0 to 1). */
std::vector<std::size_t>
coarsePicks(std::vector<std::vector<std::uint32_t>>& cs, std::size_t placed, std::size_t m,
            const std::vector<std::uint8_t>& cneed)
{
  // The candidates of each coarse point are listed once for the six (those picked are excluded
  // as their sets are emptied): rebuilt per round they took a tenth of a run on venus. The
  // greedy covers by popcounts over rows of bits when the sets are dense (coarse points seen
  // from inside a fat shape: most of it).
  constexpr int kRounds = 6;
  std::vector<std::size_t> picked;
  std::vector<std::uint8_t> excluded(cs.size(), 0);
  const detail::CoverLists lists(cs, m);
  for (int round = 0; round < kRounds; ++round) {
    const std::size_t before = picked.size();
    for (const std::size_t c : lists.swaps(cs, excluded, lists.greedy(cs, excluded, m, cneed), m, cneed))
      if (c >= placed)
        picked.push_back(c - placed);
    for (std::size_t k = before; k < picked.size(); ++k) {
      cs[placed + picked[k]].clear();
      excluded[placed + picked[k]] = 1;
    }
    if (picked.size() == before)
      break;
  }
  std::sort(picked.begin(), picked.end());
  return picked;
}

/** The pool's sample points: \a m of \a data's points spread evenly along its storage order (the
 * box tree's, which keeps near points together), the middle of each of m stretches, as input
 * indices. */
template <int D>
std::vector<std::uint32_t>
spreadSamples(const PointData<D>& data, std::size_t m)
{
  const std::size_t n = data.size();
  std::vector<std::uint32_t> pts(m);
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t at = (2 * k + 1) * n / (2 * m); // the middle of the k-th stretch
    pts[k] = static_cast<std::uint32_t>(data.hasTree() ? data.originalIndex(at) : at);
  }
  return pts;
}

} // namespace

template <int D>
std::size_t
StarDecomposer<D>::poolCandidates(std::vector<std::array<double, D>>& where,
                                  std::vector<std::vector<std::uint32_t>>& sets,
                                  const std::vector<std::uint8_t>& need,
                                  Clock::time_point t0)
{
  // poolSizeFor(n) sample points spread evenly along the box tree's order (which keeps near points
  // together), the same for every seed: the pool, and so the cover, depends on the seed only
  // through the loop's guards. In batches of a few per thread, so that a time budget can stop
  // between them. With coarse discs the pool is scored on them first (pickFromCoarse).
  const std::size_t n = data_.size(), m = std::min(n, opt_.poolSizeFor(n));
  const bool coarse = queries_pool_[0]->scoresCoarse();
  const std::vector<std::uint32_t> pts = spreadSamples(data_, m);
  std::vector<std::array<double, D>> px;
  std::vector<std::vector<std::uint32_t>> pv;
  std::vector<std::uint32_t> pp; // each candidate's sample point
  const std::size_t batch = 8 * static_cast<std::size_t>(threads_);
  for (std::size_t b0 = 0; b0 < m; b0 += batch) {
    if (opt_.refine_seconds > 0.0 && since(t0) > opt_.refine_seconds)
      break;
    const std::size_t b1 = std::min(m, b0 + batch);
    std::vector<std::array<double, D>> x(b1 - b0);
    std::vector<std::vector<std::uint32_t>> v(b1 - b0);
    std::vector<std::uint8_t> ok(b1 - b0, 0);
    (coarse ? coarse_queries_ : queries_) += queryPoolBatch(pts, b0, coarse, x, v, ok);
    for (std::size_t c = 0; c < b1 - b0; ++c)
      if (ok[c]) {
        px.push_back(x[c]);
        pv.push_back(std::move(v[c]));
        pp.push_back(pts[b0 + c]);
      }
  }
  const std::size_t scored = px.size();
  if (coarse)
    pickFromCoarse(sets, need, px, pv, pp);
  for (std::size_t c = 0; c < px.size(); ++c) {
    where.push_back(px[c]);
    sets.push_back(std::move(pv[c]));
  }
  return scored;
}

template <int D>
std::size_t
StarDecomposer<D>::queryPoolBatch(const std::vector<std::uint32_t>& pts,
                                  std::size_t b0,
                                  bool coarse,
                                  std::vector<std::array<double, D>>& x,
                                  std::vector<std::vector<std::uint32_t>>& v,
                                  std::vector<std::uint8_t>& ok)
{
  std::size_t ran = 0;
#pragma omp parallel num_threads(threads_) if (threads_ > 1) reduction(+ : ran)
  {
    std::vector<std::pair<float, std::uint32_t>> scratch;
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t cs = 0; cs < static_cast<std::int64_t>(x.size()); ++cs) {
      const auto c = static_cast<std::size_t>(cs);
      const std::uint32_t p = pts[b0 + c];
      if (!medialPoint(p, x[c], scratch) || outside(x[c].data(), true))
        continue; // (medialPoint needs a closed surface: outside() then asks the winding number)
      Viewer& q = *queries_pool_[static_cast<std::size_t>(threadIndex())];
      ++ran;
      if (coarse) {
        q.disc->coarseCompute(x[c].data());
        v[c] = q.disc->coarseIndices();
        ok[c] = q.disc->coarseSees(pos_ + std::size_t(p) * D, nrm_ + std::size_t(p) * D, requiredRadius(p));
      }
      else {
        q.compute(x[c].data());
        v[c] = q.visibleIndices();
        ok[c] = seesSeed(q, p, v[c]);
      }
    }
  }
  return ran;
}

template <int D>
void
StarDecomposer<D>::pickFromCoarse(const std::vector<std::vector<std::uint32_t>>& guard_sets,
                                  const std::vector<std::uint8_t>& need,
                                  std::vector<std::array<double, D>>& px,
                                  std::vector<std::vector<std::uint32_t>>& pv,
                                  std::vector<std::uint32_t>& pp)
{
  // The cover (greedy, then the swaps) on the coarse points, from the loop's guards (their full
  // sets restricted to the coarse points) and the pool's coarse sets; the pool candidates it
  // chooses are then queried on the full model, and only those stay in the pool.
  const std::size_t step = models_->geo.coarse_step, n = data_.size(), m = n / step, placed = guard_sets.size();
  std::vector<std::int32_t> coarse_of(n, -1);
  for (std::size_t k = 0; k < m; ++k)
    coarse_of[data_.originalIndex(k * step)] = static_cast<std::int32_t>(k);
  std::vector<std::vector<std::uint32_t>> cs(placed);
  for (std::size_t g = 0; g < placed; ++g) {
    for (const std::uint32_t i : guard_sets[g])
      if (coarse_of[i] >= 0)
        cs[g].push_back(static_cast<std::uint32_t>(coarse_of[i]));
    std::sort(cs[g].begin(), cs[g].end());
  }
  for (auto& v : pv)
    cs.push_back(std::move(v));
  std::vector<std::uint8_t> cneed(m, 0);
  for (std::size_t k = 0; k < m; ++k)
    cneed[k] = need[data_.originalIndex(k * step)];
  const std::vector<std::size_t> picked = coarsePicks(cs, placed, m, cneed);
  // The picked candidates on the full model, in parallel; kept when they see their sample.
  const auto count = static_cast<std::int64_t>(picked.size());
  std::vector<std::vector<std::uint32_t>> full(picked.size());
  std::vector<std::uint8_t> ok(picked.size(), 0);
#pragma omp parallel for num_threads(threads_) schedule(dynamic, 1) if (threads_ > 1 && count > 1)
  for (std::int64_t k = 0; k < count; ++k) {
    const std::size_t c = picked[static_cast<std::size_t>(k)];
    Viewer& q = *queries_pool_[static_cast<std::size_t>(threadIndex())];
    q.compute(px[c].data());
    full[static_cast<std::size_t>(k)] = q.visibleIndices();
    ok[static_cast<std::size_t>(k)] = seesSeed(q, pp[c], full[static_cast<std::size_t>(k)]);
  }
  queries_ += picked.size();
  std::vector<std::array<double, D>> kx;
  std::vector<std::vector<std::uint32_t>> kv;
  std::vector<std::uint32_t> kp;
  for (std::size_t k = 0; k < picked.size(); ++k)
    if (ok[k]) {
      kx.push_back(px[picked[k]]);
      kv.push_back(std::move(full[k]));
      kp.push_back(pp[picked[k]]);
    }
  px.swap(kx);
  pv.swap(kv);
  pp.swap(kp);
}

template <int D>
void
StarDecomposer<D>::refine(DecompositionResult<D>& r)
{
  // The points to keep covered: those the loop covered. Candidates: the loop's guards first
  // (ties in the cover go to them), then the pool.
  if (opt_.refinement == Refinement::None || r.guards.empty())
    return;
  const auto t0 = Clock::now();
  const std::size_t n = data_.size(), placed = r.guards.size();
  std::vector<std::uint8_t> need(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    need[i] = r.label[i] >= 0;
  std::vector<std::array<double, D>> where = std::move(r.guards);
  std::vector<std::vector<std::uint32_t>> sets = std::move(r.visible);
  std::vector<std::size_t> chosen(placed);
  for (std::size_t g = 0; g < placed; ++g)
    chosen[g] = g;
  const bool pooled =
    (opt_.refinement == Refinement::Cover || opt_.refinement == Refinement::Exact) && models_->closed;
  if (pooled)
    r.pool_scored = poolCandidates(where, sets, need, t0);
  r.pool = where.size() - placed;
  const std::vector<std::uint8_t> untrusted = untrustedOf(where);
  if (pooled)
    chosen = coverBesideBounds(sets, untrusted, need, r, t0);
  else
    r.pool_bound = poolBound(sets, need);
  if (r.cover_bound > 0) // both bound the same pool's covers
    r.cover_bound = std::max(r.cover_bound, r.pool_bound);
  chosen = pruneRedundant(sets, std::move(chosen), n, need, untrusted);
  r.guards.clear();
  r.visible.clear();
  for (const std::size_t c : chosen) {
    r.guards.push_back(where[c]);
    r.visible.push_back(std::move(sets[c]));
  }
  closestLabels(r);
}

template <int D>
std::size_t
StarDecomposer<D>::poolBound(const std::vector<std::vector<std::uint32_t>>& sets,
                             const std::vector<std::uint8_t>& need)
{
  const std::size_t n = data_.size();
  witnessOrder(seerCounts(sets, n), witness_order_);
  return packingBound(sets, n, witness_order_, need).size();
}

template <int D>
std::vector<std::size_t>
StarDecomposer<D>::coverBesideBounds(std::vector<std::vector<std::uint32_t>>& sets,
                                     const std::vector<std::uint8_t>& untrusted,
                                     const std::vector<std::uint8_t>& need,
                                     DecompositionResult<D>& r,
                                     Clock::time_point t0)
{
  // The cover (its exact part is serial, in CBC) and, on another thread meanwhile, the order in
  // which both bounds take the points (the fewest candidates see first) and the pool's bound,
  // which do not depend on the cover. (The cover sets the untrusted candidates aside in place
  // for a while: then the bounds read a copy.)
  const bool copied = threads_ > 1 && std::any_of(untrusted.begin(), untrusted.end(), [](std::uint8_t u) { return u != 0; });
  std::vector<std::vector<std::uint32_t>> copy;
  if (copied)
    copy = sets;
  // Then, until the cover is done, the lower bound's first queries (witnessesAhead).
  std::atomic<bool> covered{false};
  struct Done {
    std::atomic<bool>& flag;
    ~Done() { flag = true; }
  };
  std::vector<std::size_t> chosen;
  sideBySide(threads_ > 1,
             [&] {
               const Done done{covered};
               chosen = coverTrustedFirst(sets, untrusted, need, r, t0);
             },
             [&] {
               r.pool_bound = poolBound(copied ? copy : sets, need);
               if (opt_.lower_bound_samples > 0)
                 witnessesAhead(covered);
             });
  return chosen;
}

template <int D>
std::vector<std::uint8_t>
StarDecomposer<D>::untrustedOf(const std::vector<std::array<double, D>>& where) const
{
  std::vector<std::uint8_t> untrusted(where.size(), 0);
  if constexpr (Geometry<D>::kSupported) {
    if (models_->closed && models_->geo.winding)
      for (std::size_t c = 0; c < where.size(); ++c)
        untrusted[c] = inside(where[c].data()) != Inside::Yes;
  }
  return untrusted;
}

template <int D>
void
StarDecomposer<D>::trimUntrusted(DecompositionResult<D>& r)
{
  if constexpr (Geometry<D>::kSupported) {
    if (!models_->closed || !models_->geo.winding)
      return;
    const std::size_t guards = r.guards.size();
    std::vector<std::uint8_t> untrusted(guards, 0);
    for (std::size_t g = 0; g < guards; ++g)
      untrusted[g] = inside(r.guards[g].data()) != Inside::Yes;
    if (std::none_of(untrusted.begin(), untrusted.end(), [](std::uint8_t u) { return u != 0; }))
      return;
    std::vector<std::uint8_t> trusted_sees(data_.size(), 0);
    for (std::size_t g = 0; g < guards; ++g)
      if (!untrusted[g])
        for (const std::uint32_t i : r.visible[g])
          trusted_sees[i] = 1;
    for (std::size_t g = 0; g < guards; ++g)
      if (untrusted[g]) {
        auto& v = r.visible[g];
        v.erase(std::remove_if(v.begin(), v.end(), [&](std::uint32_t i) { return trusted_sees[i] != 0; }), v.end());
      }
    // Moved inside where possible; one left with nothing (without the cover, a later guard saw
    // its seed) is dropped.
    moveInside(r, untrusted);
    // One that stays undecided for samples whose normals point against their neighbours' has
    // no inside to be in: it sits under a normal that says the shape is where the surface
    // around says it is not (on the shared models each such guard was outside the mesh).
    // Dropped, and those points are left uncovered, unless asked to keep it. Any other stays:
    // near a sharp corner it is inside, only too close to the walls to be decided.
    if (!opt_.keep_undecided_guards)
      for (std::size_t g = 0; g < guards; ++g)
        if (untrusted[g] && std::all_of(r.visible[g].begin(), r.visible[g].end(),
                                        [&](std::uint32_t i) { return againstNeighbours(i); })) {
          r.uncovered_undecided += r.visible[g].size();
          r.visible[g].clear();
        }
    std::size_t kept = 0;
    for (std::size_t g = 0; g < r.guards.size(); ++g)
      if (!r.visible[g].empty()) {
        if (kept != g) {
          r.guards[kept] = r.guards[g];
          r.visible[kept] = std::move(r.visible[g]);
        }
        ++kept;
      }
    r.guards.resize(kept);
    r.visible.resize(kept);
    closestLabels(r);
  }
  else
    (void)r;
}

template <int D>
bool
StarDecomposer<D>::againstNeighbours(std::uint32_t i) const
{
  const Neighbours& nb = models_->nb;
  const std::size_t k = std::min<std::size_t>(8, nb.count);
  std::size_t against = 0;
  for (std::size_t j = 0; j < k; ++j) {
    const std::uint32_t q = nb.index[i * nb.count + j];
    double dot = 0.0;
    for (int c = 0; c < D; ++c)
      dot += static_cast<double>(nrm_[i * D + c]) * nrm_[q * D + c];
    against += dot < 0.0;
  }
  return k > 0 && 2 * against > k;
}

template <int D>
void
StarDecomposer<D>::moveInside(DecompositionResult<D>& r, std::vector<std::uint8_t>& untrusted)
{
  // Each undecided guard with points of its own, to one location decidedly inside that sees
  // them (relocate), or else to two: the one that saw the most and one for the rest.
  const std::size_t guards = untrusted.size();
  std::array<double, D> x;
  std::vector<std::uint32_t> v;
  for (std::size_t g = 0; g < guards; ++g) {
    if (!untrusted[g] || r.visible[g].empty())
      continue;
    Relocation part;
    if (relocate(r.visible[g], x, v, &part)) {
      r.guards[g] = x;
      r.visible[g] = std::move(v);
      ++r.relocated;
      untrusted[g] = 0;
      continue;
    }
    // No one location: the best one found and a second for what it misses (on the skull a
    // bone plate too thin to decide, 61 points, of which a start where it meets thicker
    // bone saw 59), when that second one is found.
    if (part.seen == 0)
      continue;
    std::vector<std::uint32_t> rest;
    std::set_difference(r.visible[g].begin(), r.visible[g].end(), part.v.begin(), part.v.end(),
                        std::back_inserter(rest));
    if (!relocate(rest, x, v, nullptr))
      continue;
    r.guards[g] = part.x;
    r.visible[g] = std::move(part.v);
    r.guards.push_back(x);
    r.visible.push_back(std::move(v));
    untrusted[g] = 0;
    untrusted.push_back(0);
    r.relocated += 2;
  }
}

template <int D>
bool
StarDecomposer<D>::relocate(const std::vector<std::uint32_t>& keep,
                            std::array<double, D>& x,
                            std::vector<std::uint32_t>& v,
                            Relocation* partial)
{
  if constexpr (Geometry<D>::kSupported) {
    const Neighbours& nb = models_->nb;
    if (nb.count == 0 || keep.empty())
      return false;
    const std::size_t k8 = std::min<std::size_t>(8, nb.count);
    // First the kept points, then their neighbours, each once, in that order.
    constexpr std::size_t kNear = 16;
    std::vector<std::uint32_t> from;
    auto add = [&](std::uint32_t p) {
      if (std::find(from.begin(), from.end(), p) == from.end())
        from.push_back(p);
    };
    for (std::size_t k = 0; k < keep.size() && from.size() < kNear; ++k)
      add(keep[k]);
    for (std::size_t k = 0; k < keep.size() && from.size() < kNear; ++k)
      for (std::size_t j = 0; j < k8 && from.size() < kNear; ++j)
        add(nb.index[keep[k] * nb.count + j]);
    if (relocateFrom(from, keep, kNear, x, v, partial))
      return true;
    // Then farther: in a part too thin for the winding number to decide (a skull's bone plate
    // thinner than two spacings) no start near the points is decidedly inside, but one where
    // the part meets a thicker one may see them. Sources spread over the first rings of the
    // 8-NN graph about the kept points (breadth first).
    constexpr std::size_t kRing = 4096, kFar = 32;
    std::vector<std::uint32_t> ring(keep.begin(), keep.end());
    std::vector<std::uint8_t> met(data_.size(), 0);
    for (const std::uint32_t p : keep)
      met[p] = 1;
    for (std::size_t h = 0; h < ring.size() && ring.size() < kRing; ++h)
      for (std::size_t j = 0; j < k8 && ring.size() < kRing; ++j) {
        const std::uint32_t q = nb.index[ring[h] * nb.count + j];
        if (!met[q]) {
          met[q] = 1;
          ring.push_back(q);
        }
      }
    if (ring.size() <= keep.size())
      return false;
    from.clear();
    const std::size_t span = ring.size() - keep.size();
    for (std::size_t s = 1; s <= kFar; ++s)
      add(ring[keep.size() + std::min(span - 1, s * span / kFar)]);
    return relocateFrom(from, keep, kFar, x, v, partial);
  }
  else {
    (void)keep, (void)x, (void)v, (void)partial;
    return false;
  }
}

template <int D>
bool
StarDecomposer<D>::relocateFrom(const std::vector<std::uint32_t>& from,
                                const std::vector<std::uint32_t>& keep,
                                std::size_t max_queries,
                                std::array<double, D>& x,
                                std::vector<std::uint32_t>& v,
                                Relocation* partial)
{
  // The medial points below the sources first, then their deep starts: the first decidedly
  // inside that sees every kept point, with no back point nearest.
  const Neighbours& nb = models_->nb;
  std::size_t queries = 0;
  for (int attempt = 0; attempt < 2; ++attempt)
    for (const std::uint32_t p : from) {
      if (queries == max_queries)
        return false;
      if (attempt == 0 && !medialPoint(p, x, ball_scratch_))
        continue;
      if (attempt == 1) {
        const double depth = 2.0 * nb.kth(p, std::min<std::size_t>(8, nb.count));
        for (int j = 0; j < D; ++j)
          x[j] = pos_[p * D + j] - depth * nrm_[p * D + j];
      }
      if (inside(x.data()) != Inside::Yes)
        continue;
      ++queries;
      visibleSet(x.data(), v);
      if (queries_pool_[0]->nearestIsBackPoint())
        continue;
      if (std::includes(v.begin(), v.end(), keep.begin(), keep.end()))
        return true;
      if (partial != nullptr) {
        std::size_t seen = 0;
        for (const std::uint32_t q : keep)
          seen += std::binary_search(v.begin(), v.end(), q);
        if (seen > partial->seen) {
          partial->seen = seen;
          partial->x = x;
          partial->v = v;
        }
      }
    }
  return false;
}

template <int D>
std::vector<std::size_t>
StarDecomposer<D>::coverOf(const std::vector<std::vector<std::uint32_t>>& sets,
                           const std::vector<std::uint8_t>& need,
                           bool whole_pool,
                           DecompositionResult<D>& r,
                           Clock::time_point t0) const
{
  std::vector<std::size_t> chosen = smallestCover(sets, data_.size(), need);
  if (opt_.refinement != Refinement::Exact)
    return chosen;
  ExactCoverLimits limits;
  limits.nodes = opt_.exact_nodes;
  if (opt_.refine_seconds > 0.0)
    limits.seconds = std::max(1e-3, opt_.refine_seconds - since(t0));
  ExactCoverResult exact = exactCover(sets, data_.size(), need, chosen, limits);
  // With candidates set aside (untrusted), the program saw only part of the pool: its bound is
  // not one on the pool's covers.
  r.cover_bound = whole_pool ? exact.lower_bound : 0;
  r.cover_optimal = whole_pool && exact.optimal;
  return std::move(exact.chosen);
}

template <int D>
std::vector<std::size_t>
StarDecomposer<D>::coverTrustedFirst(std::vector<std::vector<std::uint32_t>>& sets,
                                     const std::vector<std::uint8_t>& untrusted,
                                     const std::vector<std::uint8_t>& need,
                                     DecompositionResult<D>& r,
                                     Clock::time_point t0) const
{
  const std::size_t n = data_.size();
  if (std::none_of(untrusted.begin(), untrusted.end(), [](std::uint8_t u) { return u != 0; }))
    return coverOf(sets, need, true, r, t0);
  // The sets of one kind are moved aside while the other is covered from, then moved back.
  std::vector<std::vector<std::uint32_t>> aside(sets.size());
  auto setAside = [&](bool kind) {
    for (std::size_t c = 0; c < sets.size(); ++c)
      if ((untrusted[c] != 0) == kind)
        std::swap(aside[c], sets[c]);
  };
  setAside(true);
  std::vector<std::size_t> chosen = coverOf(sets, need, false, r, t0);
  std::vector<std::uint8_t> rest = need;
  for (const std::size_t c : chosen)
    for (const std::uint32_t i : sets[c])
      rest[i] = 0;
  setAside(true);
  setAside(false);
  for (const std::size_t c : greedyCover(sets, n, rest))
    chosen.push_back(c);
  setAside(false);
  return chosen;
}

#define PCL_ASTAR_INSTANTIATE_HERE(D) \
  template std::size_t StarDecomposer<D>::poolCandidates(std::vector<std::array<double, D>>& where, std::vector<std::vector<std::uint32_t>>& sets, const std::vector<std::uint8_t>& need, Clock::time_point t0); \
  template std::size_t StarDecomposer<D>::queryPoolBatch(const std::vector<std::uint32_t>& pts, std::size_t b0, bool coarse, std::vector<std::array<double, D>>& x, std::vector<std::vector<std::uint32_t>>& v, std::vector<std::uint8_t>& ok); \
  template void StarDecomposer<D>::pickFromCoarse(const std::vector<std::vector<std::uint32_t>>& guard_sets, const std::vector<std::uint8_t>& need, std::vector<std::array<double, D>>& px, std::vector<std::vector<std::uint32_t>>& pv, std::vector<std::uint32_t>& pp); \
  template void StarDecomposer<D>::refine(DecompositionResult<D>& r); \
  template std::size_t StarDecomposer<D>::poolBound(const std::vector<std::vector<std::uint32_t>>& sets, const std::vector<std::uint8_t>& need); \
  template std::vector<std::size_t> StarDecomposer<D>::coverBesideBounds(std::vector<std::vector<std::uint32_t>>& sets, const std::vector<std::uint8_t>& untrusted, const std::vector<std::uint8_t>& need, DecompositionResult<D>& r, Clock::time_point t0); \
  template std::vector<std::uint8_t> StarDecomposer<D>::untrustedOf(const std::vector<std::array<double, D>>& where) const; \
  template void StarDecomposer<D>::trimUntrusted(DecompositionResult<D>& r); \
  template bool StarDecomposer<D>::againstNeighbours(std::uint32_t i) const; \
  template void StarDecomposer<D>::moveInside(DecompositionResult<D>& r, std::vector<std::uint8_t>& untrusted); \
  template bool StarDecomposer<D>::relocate(const std::vector<std::uint32_t>& keep, std::array<double, D>& x, std::vector<std::uint32_t>& v, Relocation* partial); \
  template bool StarDecomposer<D>::relocateFrom(const std::vector<std::uint32_t>& from, const std::vector<std::uint32_t>& keep, std::size_t max_queries, std::array<double, D>& x, std::vector<std::uint32_t>& v, Relocation* partial); \
  template std::vector<std::size_t> StarDecomposer<D>::coverOf(const std::vector<std::vector<std::uint32_t>>& sets, const std::vector<std::uint8_t>& need, bool whole_pool, DecompositionResult<D>& r, Clock::time_point t0) const; \
  template std::vector<std::size_t> StarDecomposer<D>::coverTrustedFirst(std::vector<std::vector<std::uint32_t>>& sets, const std::vector<std::uint8_t>& untrusted, const std::vector<std::uint8_t>& need, DecompositionResult<D>& r, Clock::time_point t0) const;
PCL_ASTAR_FOR_EACH_DIMENSION(PCL_ASTAR_INSTANTIATE_HERE)
#undef PCL_ASTAR_INSTANTIATE_HERE

} // namespace core
} // namespace pcl_astar
