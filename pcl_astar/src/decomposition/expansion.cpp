/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Step 3, A*-EXPAND2 (Lien 2007, Algorithm 5.3): the kernel of a guard's visible set
 * (Qhull), candidates pulled inside it, scored on the coarse discs or in full, and the
 * move to the best while it gains more than |P|/c points.
 */
#include "internal.h"

namespace pcl_astar {
namespace core {

template <int D>
void
StarDecomposer<D>::evaluate(const std::vector<std::array<double, D>>& candidates,
                            std::size_t required,
                            std::vector<std::size_t>& sizes)
{
  sizes.assign(candidates.size(), 0);
  const auto count = static_cast<long>(candidates.size());
  // Each thread keeps the visible set of its best candidate (largest, then lowest index), so
  // the winner need not be queried again; the reduction below is in candidate order.
  for (auto& b : thread_best_)
    b = ThreadBest{};
  // Scores candidate c on thread t's query; false when it was refused unqueried. \a split:
  // thread 0's query on all threads (no other candidate runs meanwhile).
  auto score = [&](long c, int t, bool split) {
    const double* x = candidates[static_cast<std::size_t>(c)].data();
    // A move the winding number puts outside the shape is refused before it is queried.
    if (outside(x, true))
      return false;
    Viewer& q = *queries_pool_[static_cast<std::size_t>(t)];
    if (q.scoresCoarse()) {
      // The coarse score: how many coarse points it sees, 0 when it loses the required point
      // (tested as an outside point under the coarse discs, with its own radius).
      const std::size_t size = split ? q.disc->coarseComputeSplit(x, threads_) : q.disc->coarseCompute(x);
      const bool keeps = required == kNone || q.disc->coarseSees(pos_ + required * D, nrm_ + required * D, requiredRadius(required));
      sizes[static_cast<std::size_t>(c)] = keeps ? size : 0;
      return true;
    }
    q.candidate = true;
    const std::size_t size = q.compute(x);
    // A candidate that lost the point the guard must keep, or that is outside the shape (its
    // nearest sample faces it: the kernel of a partial visible set can reach through parts of
    // the surface that are not in the set), counts as no candidate.
    const bool keeps = required == kNone || q.visibleMask()[required];
    const std::size_t value = keeps && !q.nearestIsBackPoint() ? size : 0;
    sizes[static_cast<std::size_t>(c)] = value;
    ThreadBest& b = thread_best_[static_cast<std::size_t>(t)];
    if (value > 0 && (value > b.size || (value == b.size && static_cast<std::size_t>(c) < b.candidate))) {
      b.size = value;
      b.candidate = static_cast<std::size_t>(c);
      b.set = q.visibleIndices();
    }
    q.candidate = false;
    return true;
  };
  // One candidate per thread while there is one for every thread; the last few (fewer than the
  // threads: most rounds have 3 or 4 candidates) one at a time, each split over all threads, so
  // that no thread waits while another runs a whole query alone. Any split gives the same sizes.
  const long alone = threads_ > 1 ? count % threads_ : 0, together = count - alone;
  std::size_t refused = 0, ran = 0;
#pragma omp parallel for num_threads(threads_) schedule(dynamic, 1) if (together > 1 && threads_ > 1) reduction(+ : refused, ran)
  for (long c = 0; c < together; ++c)
    (score(c, threadIndex(), false) ? ran : refused) += 1;
  for (long c = together; c < count; ++c)
    (score(c, 0, true) ? ran : refused) += 1;
  (queries_pool_[0]->scoresCoarse() ? coarse_queries_ : queries_) += ran;
  refused_outside_ += refused;
}

template <int D>
bool
StarDecomposer<D>::coarseMove(const std::vector<std::array<double, D>>& candidates,
                              const std::vector<std::size_t>& sizes,
                              std::size_t required,
                              std::array<double, D>& x,
                              std::vector<std::uint32_t>& v,
                              std::size_t& coarse_now)
{
  // The candidates scored above the guard's own coarse score, best first (ties: lower index);
  // the first two are queried on the full model, the first that sees more, keeps the required
  // point and has no back point nearest is taken.
  std::vector<std::size_t> order;
  for (std::size_t c = 0; c < candidates.size(); ++c)
    if (sizes[c] > coarse_now)
      order.push_back(c);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return sizes[a] > sizes[b]; });
  std::vector<std::uint32_t> w;
  for (std::size_t k = 0; k < std::min<std::size_t>(2, order.size()); ++k) {
    const std::size_t c = order[k];
    visibleSet(candidates[c].data(), w);
    const bool keeps = required == kNone || std::binary_search(w.begin(), w.end(), static_cast<std::uint32_t>(required));
    if (keeps && !queries_pool_[0]->nearestIsBackPoint() && w.size() > v.size()) {
      x = candidates[c];
      v.swap(w);
      coarse_now = sizes[c];
      return true;
    }
  }
  return false;
}

template <int D>
double
StarDecomposer<D>::requiredRadius(std::size_t i) const
{
  if constexpr (Geometry<D>::kSupported) {
    const Neighbours& nb = models_->nb;
    const auto& disc = models_->geo.disc;
    if (!disc || nb.count == 0)
      return 0.0;
    return disc->scale() * nb.kth(i, std::min<std::size_t>(DiscModel<D>::kDefaultNeighbour, nb.count));
  }
  else {
    (void)i;
    return 0.0;
  }
}

template <int D>
std::size_t
StarDecomposer<D>::coarseSize(const double* x)
{
  ++coarse_queries_;
  return queries_pool_[0]->disc->coarseCompute(x);
}

template <int D>
void
StarDecomposer<D>::kernelCandidates(const Kernel<D>& k,
                                    std::uint64_t& rng,
                                    std::vector<std::array<double, D>>& candidates) const
{
  // Full: every kernel vertex; Limited: log2|K| distinct ones, random (a partial Fisher-Yates
  // on an index list) or in farthest-point order from the interior point. Each is pulled
  // toward the interior point.
  candidates.clear();
  auto candidate = [&](const std::array<double, D>& vert) {
    std::array<double, D> c;
    for (int j = 0; j < D; ++j)
      c[j] = vert[j] + opt_.candidate_pull * (k.interior[j] - vert[j]);
    return c;
  };
  if (opt_.expansion == Expansion::Full) {
    for (const auto& vert : k.vertices)
      candidates.push_back(candidate(vert));
    return;
  }
  const std::size_t nk = k.vertices.size();
  const auto want =
      static_cast<std::size_t>(std::max(1.0, std::floor(std::log2(static_cast<double>(nk)))));
  if (opt_.seed_order == SeedOrder::Farthest) {
    std::vector<double> d2(nk, std::numeric_limits<double>::infinity());
    const double* last = k.interior.data();
    for (std::size_t i = 0; i < std::min(want, nk); ++i) {
      std::size_t best = 0;
      for (std::size_t c = 0; c < nk; ++c) {
        double e2 = 0.0;
        for (int j = 0; j < D; ++j) {
          const double e = k.vertices[c][j] - last[j];
          e2 += e * e;
        }
        d2[c] = std::min(d2[c], e2);
        if (d2[c] > d2[best])
          best = c;
      }
      candidates.push_back(candidate(k.vertices[best]));
      last = k.vertices[best].data();
      d2[best] = -1.0; // taken
    }
    return;
  }
  std::vector<std::size_t> idx(nk);
  for (std::size_t i = 0; i < nk; ++i)
    idx[i] = i;
  for (std::size_t i = 0; i < std::min(want, nk); ++i) {
    const std::size_t j = i + randomBelow(rng, nk - i);
    std::swap(idx[i], idx[j]);
    candidates.push_back(candidate(k.vertices[idx[i]]));
  }
}

template <int D>
bool
StarDecomposer<D>::moveToBest(const std::vector<std::array<double, D>>& candidates,
                              const std::vector<std::size_t>& sizes,
                              std::array<double, D>& x,
                              std::vector<std::uint32_t>& v)
{
  std::size_t best = 0;
  for (std::size_t c = 1; c < candidates.size(); ++c)
    if (sizes[c] > sizes[best])
      best = c;
  if (sizes[best] <= v.size())
    return false;
  // Move to the best candidate (its set is larger, so the set never shrinks). Its set was
  // kept by the thread that computed it.
  x = candidates[best];
  bool taken = false;
  for (auto& b : thread_best_)
    if (b.candidate == best && b.size == sizes[best]) {
      v.swap(b.set);
      taken = true;
      break;
    }
  if (!taken) {
    queries_pool_[0]->candidate = true;
    visibleSet(x.data(), v);
    queries_pool_[0]->candidate = false;
  }
  return true;
}

template <int D>
void
StarDecomposer<D>::expand(std::array<double, D>& x,
                          std::vector<std::uint32_t>& v,
                          std::uint64_t& rng,
                          std::size_t required)
{
  if (opt_.expansion == Expansion::None || v.empty())
    return;
  const double min_gain = static_cast<double>(data_.size()) / opt_.c;
  std::vector<std::array<double, D>> candidates;
  std::vector<std::size_t> sizes;
  // With coarse scores: the guard's own coarse score (on another thread while the first kernel
  // is computed: Qhull runs on one), and its set's size.
  const bool coarse = queries_pool_[0]->scoresCoarse();
  std::size_t coarse_now = 0;
  std::size_t current_size = v.size();
  for (std::size_t round = 0; round < opt_.max_rounds; ++round) {
    Kernel<D> k;
    auto kernel = [&] { k = computeKernel<D>(pos_, nrm_, v, x.data(), clip_lo_.data(), clip_hi_.data()); };
    // (a coarse query of more points runs on the threads itself)
    if (round == 0 && coarse && threads_ > 1 &&
        data_.size() / models_->geo.coarse_step < DiscVisibilityQuery<3>::kParallelPoints)
      sideBySide(true, kernel, [&] { coarse_now = coarseSize(x.data()); });
    else {
      if (round == 0 && coarse)
        coarse_now = coarseSize(x.data());
      kernel();
    }
    ++kernels_;
    if (!k.ok) {
      ++kernel_failures_;
      return;
    }
    kernelCandidates(k, rng, candidates);
    evaluate(candidates, required, sizes);
    if (queries_pool_[0]->scoresCoarse()) {
      if (!coarseMove(candidates, sizes, required, x, v, coarse_now))
        return;
      ++rounds_;
      const double gain = static_cast<double>(v.size()) - static_cast<double>(current_size);
      current_size = v.size();
      if (opt_.expansion == Expansion::Limited && !(gain > min_gain))
        return;
      continue;
    }
    const std::size_t current = v.size();
    if (!moveToBest(candidates, sizes, x, v))
      return; // no candidate sees more: keep (x, v)
    ++rounds_;
    const double gain = static_cast<double>(v.size()) - static_cast<double>(current);
    if (opt_.expansion == Expansion::Limited && !(gain > min_gain))
      return;
  }
}

template <int D>
void
StarDecomposer<D>::expandGuard(std::array<double, D>& x, std::vector<std::uint32_t>& v, RunState& state, std::uint32_t seed_point)
{
  if (!hybrid_) {
    expand(x, v, state.rng, seed_point);
    return;
  }
  // Expansion scored by epsilon-visibility; the guard keeps its move only if, under discs, it
  // still sees its seed and sees at least what its start saw.
  const std::array<double, D> x0 = x;
  std::vector<std::uint32_t> v0 = v;
  expand(x, v, state.rng, seed_point);
  if (x == x0)
    return;
  visibleSet(x.data(), v);
  if (v.size() < v0.size() || !std::binary_search(v.begin(), v.end(), seed_point)) {
    x = x0;
    v.swap(v0);
    ++hybrid_reverts_;
  }
}

#define PCL_ASTAR_INSTANTIATE_HERE(D) \
  template void StarDecomposer<D>::evaluate(const std::vector<std::array<double, D>>& candidates, std::size_t required, std::vector<std::size_t>& sizes); \
  template bool StarDecomposer<D>::coarseMove(const std::vector<std::array<double, D>>& candidates, const std::vector<std::size_t>& sizes, std::size_t required, std::array<double, D>& x, std::vector<std::uint32_t>& v, std::size_t& coarse_now); \
  template double StarDecomposer<D>::requiredRadius(std::size_t i) const; \
  template std::size_t StarDecomposer<D>::coarseSize(const double* x); \
  template void StarDecomposer<D>::kernelCandidates(const Kernel<D>& k, std::uint64_t& rng, std::vector<std::array<double, D>>& candidates) const; \
  template bool StarDecomposer<D>::moveToBest(const std::vector<std::array<double, D>>& candidates, const std::vector<std::size_t>& sizes, std::array<double, D>& x, std::vector<std::uint32_t>& v); \
  template void StarDecomposer<D>::expand(std::array<double, D>& x, std::vector<std::uint32_t>& v, std::uint64_t& rng, std::size_t required); \
  template void StarDecomposer<D>::expandGuard(std::array<double, D>& x, std::vector<std::uint32_t>& v, RunState& state, std::uint32_t seed_point);
PCL_ASTAR_FOR_EACH_DIMENSION(PCL_ASTAR_INSTANTIATE_HERE)
#undef PCL_ASTAR_INSTANTIATE_HERE

} // namespace core
} // namespace pcl_astar
