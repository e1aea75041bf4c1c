/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The A* decomposition loop (Lien 2007, Algorithm 6.1) as a table of contents: run()
 * builds the models, places guards until the requested coverage (seed, start, expand,
 * accept), refines them, grows coherent labels beside the lower bound, and classifies
 * the guards by the inside test. The stages are in the files beside this one.
 */
#include "internal.h"

namespace pcl_astar {
namespace core {

namespace {
/** \brief Whether the winding number sees a closed surface: two neighbour distances inside
 * 64 samples spread over the cloud (every n/64-th), most must be decidedly inside. A single
 * view, an open sheet or a cloud too sparse for the winding number is not: its winding number
 * fades from 1/2 to 0 behind the surface, and the inside test would refuse every move there. */
template <int D>
bool
closedSurface(const PointData<D>& data, const Neighbours& nb, const Geometry<D>& geo)
{
  if constexpr (Geometry<D>::kSupported) {
    if (!geo.winding || nb.count == 0)
      return false;
    const std::size_t n = data.size(), step = std::max<std::size_t>(1, n / 64);
    std::size_t tried = 0, inside = 0;
    for (std::size_t k = 0; k < n; k += step) {
      const float* p = data.position(data.storageIndex(k));
      const float* nr = data.normal(data.storageIndex(k));
      const double depth = 2.0 * nb.kth(k, std::min<std::size_t>(8, nb.count));
      double x[D];
      for (int j = 0; j < D; ++j)
        x[j] = p[j] - depth * nr[j];
      inside += geo.winding->classify(x) == Inside::Yes;
      ++tried;
    }
    return 2 * inside >= tried;
  }
  else
    return false;
}
} // namespace

template <int D>
StarDecomposer<D>::StarDecomposer(const PointData<D>& data, const DecompositionOptions& options)
: data_(data), opt_(options)
{
  opt_.validate();
  threads_ = resolveThreads(opt_.threads);
  if (opt_.method == QueryMethod::BoxTree && !data.hasTree() && data.size() > 0)
    throw std::invalid_argument("box-tree queries need PointData built with a tree");
  models_ = std::make_unique<Models>();
  buildGeometry(data_, opt_, threads_, models_->nb, models_->geo);
  models_->closed = closedSurface(data_, models_->nb, models_->geo);
  makeQueries();
  measureBox();
}

template <int D>
void
StarDecomposer<D>::makeQueries()
{
  const bool disc = opt_.visibility == VisibilityModel::Disc;
  hybrid_ = disc && opt_.epsilon_candidates && data_.size() > 0;
  if (!disc || hybrid_) {
    // Each concurrent query holds the per-bucket minima of the whole grid: with a tiny
    // epsilon, fewer queries run at once so that their sum stays within the budget (the
    // result does not depend on the thread count).
    const std::int64_t per_query = BucketGrid<D>(opt_.epsilon).bytesPerQuery();
    threads_ = static_cast<int>(std::max<std::int64_t>(
        1, std::min<std::int64_t>(threads_, BucketGrid<D>::kBucketMemoryBudget / per_query)));
  }
  queries_pool_.reserve(static_cast<std::size_t>(threads_));
  thread_best_.resize(static_cast<std::size_t>(threads_));
  for (int t = 0; t < threads_; ++t) {
    auto v = std::make_unique<Viewer>();
    if (disc && data_.size() > 0)
      v->disc = std::make_unique<DiscQueryHolder<D>>(models_->geo);
    if (!v->disc || hybrid_) {
      v->eps = std::make_unique<EpsilonVisibilityQuery<D>>(data_, opt_.epsilon);
      v->method = opt_.method;
    }
    queries_pool_.push_back(std::move(v));
  }
  // The main thread's query (the sequential ones: starts, lower-bound sets) may use them all.
  if (queries_pool_[0]->eps)
    queries_pool_[0]->eps->setThreads(threads_);
  if (queries_pool_[0]->disc)
    queries_pool_[0]->disc->setThreads(threads_);
}

template <int D>
void
StarDecomposer<D>::measureBox()
{
  const std::size_t n = data_.size();
  lo_.fill(std::numeric_limits<double>::infinity());
  hi_.fill(-std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < n; ++i)
    for (int j = 0; j < D; ++j) {
      lo_[j] = std::min(lo_[j], static_cast<double>(data_.position(i)[j]));
      hi_[j] = std::max(hi_[j], static_cast<double>(data_.position(i)[j]));
    }
  // The kernel and the starts index points in input order. Without a tree that is PointData's
  // own storage order: its arrays are used as they are, not copied.
  if (n > 0 && data_.hasTree()) {
    input_order_pos_.resize(n * D);
    input_order_nrm_.resize(n * D);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t k = data_.originalIndex(i);
      std::copy_n(data_.position(i), D, input_order_pos_.data() + k * D);
      std::copy_n(data_.normal(i), D, input_order_nrm_.data() + k * D);
    }
    pos_ = input_order_pos_.data();
    nrm_ = input_order_nrm_.data();
  }
  else if (n > 0) {
    pos_ = data_.position(0);
    nrm_ = data_.normal(0);
  }
  double d2 = 0.0;
  for (int j = 0; j < D; ++j)
    d2 += n ? (hi_[j] - lo_[j]) * (hi_[j] - lo_[j]) : 0.0;
  diagonal_ = std::sqrt(d2);
  const double margin = std::max(0.1 * diagonal_, 1e-6);
  for (int j = 0; j < D; ++j) {
    clip_lo_[j] = (n ? lo_[j] : 0.0) - margin;
    clip_hi_[j] = (n ? hi_[j] : 0.0) + margin;
  }
}

template <int D>
StarDecomposer<D>::~StarDecomposer() = default;

template <int D>
bool
StarDecomposer<D>::outside(const double* x, bool strict) const
{
  if constexpr (Geometry<D>::kSupported) {
    if (!models_->geo.winding || !models_->closed)
      return false;
    const Inside w = inside(x);
    return w == Inside::No || (strict && w == Inside::Undecided);
  }
  else
    return false;
}

template <int D>
Inside
StarDecomposer<D>::inside(const double* x) const
{
  if constexpr (Geometry<D>::kSupported) {
    const Inside w = models_->geo.winding->classify(x);
    const Neighbours& nb = models_->nb;
    if (w != Inside::Yes || nb.count == 0)
      return w;
    float c[D];
    for (int j = 0; j < D; ++j)
      c[j] = static_cast<float>(x[j]);
    std::vector<std::pair<float, std::uint32_t>> nearest;
    nearestTo(data_, c, 8, nearest);
    if (nearest.empty())
      return w;
    const double spacing = nb.kth(nearest[0].second, std::min<std::size_t>(8, nb.count));
    if (nearest[0].first >= 0.5 * spacing)
      return w;
    for (const auto& [d, i] : nearest) {
      if (d > spacing)
        break;
      double side = 0.0;
      for (int j = 0; j < D; ++j)
        side += (x[j] - pos_[i * D + j]) * nrm_[i * D + j];
      if (side > 0.0)
        return Inside::Undecided;
    }
    return w;
  }
  else
    return Inside::Undecided;
}

template <int D>
std::size_t
StarDecomposer<D>::visibleSet(const double* x, std::vector<std::uint32_t>& out)
{
  Viewer& q = *queries_pool_[0];
  q.compute(x);
  ++queries_;
  out = q.visibleIndices();
  return out.size();
}

template <int D>
DecompositionResult<D>
StarDecomposer<D>::run()
{
  // Algorithm 6.1: seed, start, expand, accept, until the requested coverage; then the
  // refinement, the labels and the bound.
  DecompositionResult<D> r;
  r.label.assign(data_.size(), -1);
  if (data_.size() == 0)
    return r;
  auto t0 = Clock::now();
  witness_order_.clear();
  ahead_.reset();
  placeGuards(r);
  r.seconds_guards = since(t0);
  r.guards_placed = r.guards.size();
  t0 = Clock::now();
  refine(r);
  trimUntrusted(r);
  r.seconds_refine = since(t0);
  labelsAndBound(r);
  classifyGuards(r);
  r.refused_outside = refused_outside_;
  r.queries = queries_;
  r.coarse_queries = coarse_queries_;
  r.kernels = kernels_;
  r.kernel_failures = kernel_failures_;
  r.expansion_rounds = rounds_;
  return r;
}

template <int D>
void
StarDecomposer<D>::labelsAndBound(DecompositionResult<D>& r)
{
  // The coherent labels (serial, mostly) and the lower bound (queries) side by side: the bound
  // reads the guards and their sets, which the labels leave alone. A guard for a stray piece
  // (after the labels) changes the sets: the bound is then taken again, as it would have been
  // after it, and only that one's queries count.
  const bool bound = opt_.lower_bound_samples > 0;
  const bool ordered = witness_order_.size() == data_.size(); // by the refinement
  const std::size_t queries_before = queries_, coarse_before = coarse_queries_;
  sideBySide(threads_ > 1 && bound,
             [&] {
               const auto t0 = Clock::now();
               coherentLabels(r);
               r.seconds_assign = since(t0);
             },
             [&] {
               const auto t0 = Clock::now();
               if (bound)
                 lowerBound(r);
               r.seconds_lower_bound = since(t0);
             });
  const std::size_t queries_bound = queries_ - queries_before, coarse_bound = coarse_queries_ - coarse_before;
  const auto t0 = Clock::now();
  guardStrayPieces(r);
  r.seconds_assign += since(t0); // the closest-guard assignment is kept up to date by accept()
  if (bound && r.piece_guards > 0) {
    const auto t1 = Clock::now();
    r.lower_bound_points.clear();
    if (!ordered)
      witness_order_.clear();
    queries_ -= queries_bound; // (the first bound's queries do not count; the pieces' do)
    coarse_queries_ -= coarse_bound;
    lowerBound(r);
    r.seconds_lower_bound += since(t1);
  }
  ahead_.reset();
}

template <int D>
void
StarDecomposer<D>::startRun(RunState& state) const
{
  const std::size_t n = data_.size();
  state.rng = opt_.seed;
  state.seen.assign(n, 0);
  state.best_d2.assign(n, std::numeric_limits<double>::infinity());
  state.pool.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    state.pool[i] = static_cast<std::uint32_t>(i);
  if (opt_.seed_order != SeedOrder::Farthest)
    return;
  std::array<double, D> centroid{};
  for (std::size_t i = 0; i < n; ++i)
    for (int j = 0; j < D; ++j)
      centroid[j] += pos_[i * D + j];
  for (int j = 0; j < D; ++j)
    centroid[j] /= static_cast<double>(n);
  state.guard_d2.assign(n, std::numeric_limits<double>::infinity());
  farthestFrom(state, centroid.data());
}

template <int D>
void
StarDecomposer<D>::placeGuards(DecompositionResult<D>& r)
{
  const std::size_t n = data_.size();
  RunState state;
  startRun(state);
  const auto target =
      static_cast<std::size_t>(std::ceil(opt_.coverage * static_cast<double>(n) - 1e-9));
  std::vector<std::uint32_t> v;
  std::uint32_t seed_point = 0;
  while (r.covered < target && pickSeed(state, seed_point)) {
    std::array<double, D> x;
    if (!startGuard(seed_point, x, v, r.unguardable)) {
      state.seen[seed_point] = 1; // cannot happen (a guard at a point sees it); no loop
      continue;
    }
    expandGuard(x, v, state, seed_point);
    accept(x, std::move(v), state, r);
    v.clear();
    if (opt_.seed_order == SeedOrder::Farthest)
      farthestFrom(state, r.guards.back().data());
    if (opt_.progress)
      opt_.progress(r.guards.size(), static_cast<double>(r.covered) / static_cast<double>(n));
  }
  r.coverage = static_cast<double>(r.covered) / static_cast<double>(n);
}


template <int D>
void
StarDecomposer<D>::classifyGuards(DecompositionResult<D>& r) const
{
  // Each guard's place by the winding number (closed surfaces only).
  if constexpr (Geometry<D>::kSupported) {
    if (const auto& wn = models_->geo.winding; wn && models_->closed)
      for (const auto& g : r.guards) {
        const Inside w = inside(g.data());
        r.guards_outside += w == Inside::No;
        r.guards_undecided += w == Inside::Undecided;
        r.guard_inside.push_back(w);
      }
  }
  else
    (void)r;
}

template <int D>
bool
StarDecomposer<D>::pickSeed(RunState& state, std::uint32_t& seed_point) const
{
  if (opt_.seed_order == SeedOrder::Farthest) {
    // The point not yet seen farthest from the guards; ties to the lower input index, so that
    // the storage order (flat scan or box tree) does not matter.
    bool found = false;
    double best = -1.0;
    for (std::size_t i = 0; i < state.seen.size(); ++i) {
      if (state.seen[i] || state.guard_d2[i] < best)
        continue;
      const auto p = static_cast<std::uint32_t>(i);
      if (state.guard_d2[i] > best || data_.originalIndex(p) < data_.originalIndex(seed_point)) {
        best = state.guard_d2[i];
        seed_point = p;
        found = true;
      }
    }
    return found;
  }
  // A random point not yet seen (lazy removal of seen points from the pool).
  while (!state.pool.empty()) {
    const std::size_t j = randomBelow(state.rng, state.pool.size());
    seed_point = state.pool[j];
    state.pool[j] = state.pool.back();
    state.pool.pop_back();
    if (!state.seen[seed_point])
      return true;
  }
  return false;
}

template <int D>
void
StarDecomposer<D>::farthestFrom(RunState& state, const double* x) const
{
  for (std::size_t i = 0; i < state.guard_d2.size(); ++i) {
    double d2 = 0.0;
    for (int j = 0; j < D; ++j) {
      const double e = pos_[i * D + j] - x[j];
      d2 += e * e;
    }
    state.guard_d2[i] = std::min(state.guard_d2[i], d2);
  }
}

template <int D>
void
StarDecomposer<D>::accept(const std::array<double, D>& x,
                          std::vector<std::uint32_t>&& v,
                          RunState& state,
                          DecompositionResult<D>& r) const
{
  // Every point the guard sees is covered, and goes to the closest guard that sees it (ties
  // go to the earlier guard).
  const auto g = static_cast<std::int32_t>(r.guards.size());
  for (const std::uint32_t i : v) {
    if (r.label[i] < 0)
      ++r.covered;
    state.seen[i] = 1;
    double d2 = 0.0;
    for (int j = 0; j < D; ++j) {
      const double d = pos_[i * D + j] - x[j];
      d2 += d * d;
    }
    if (d2 < state.best_d2[i]) {
      state.best_d2[i] = d2;
      r.label[i] = g;
    }
  }
  r.guards.push_back(x);
  r.visible.push_back(std::move(v));
}

template <int D>
void
StarDecomposer<D>::closestLabels(DecompositionResult<D>& r) const
{
  const std::size_t n = r.label.size();
  std::vector<double> best_d2(n, std::numeric_limits<double>::infinity());
  r.label.assign(n, -1);
  r.covered = 0;
  for (std::size_t g = 0; g < r.guards.size(); ++g)
    for (const std::uint32_t i : r.visible[g]) {
      double d2 = 0.0;
      for (int j = 0; j < D; ++j) {
        const double d = pos_[i * D + j] - r.guards[g][j];
        d2 += d * d;
      }
      r.covered += r.label[i] < 0;
      if (d2 < best_d2[i]) {
        best_d2[i] = d2;
        r.label[i] = static_cast<std::int32_t>(g);
      }
    }
  r.coverage = n ? static_cast<double>(r.covered) / static_cast<double>(n) : 0.0;
}

#define PCL_ASTAR_INSTANTIATE_HERE(D) \
  template StarDecomposer<D>::StarDecomposer(const PointData<D>& data, const DecompositionOptions& options); \
  template StarDecomposer<D>::~StarDecomposer(); \
  template void StarDecomposer<D>::makeQueries(); \
  template void StarDecomposer<D>::measureBox(); \
  template bool StarDecomposer<D>::outside(const double* x, bool strict) const; \
  template Inside StarDecomposer<D>::inside(const double* x) const; \
  template std::size_t StarDecomposer<D>::visibleSet(const double* x, std::vector<std::uint32_t>& out); \
  template DecompositionResult<D> StarDecomposer<D>::run(); \
  template void StarDecomposer<D>::labelsAndBound(DecompositionResult<D>& r); \
  template void StarDecomposer<D>::startRun(RunState& state) const; \
  template void StarDecomposer<D>::placeGuards(DecompositionResult<D>& r); \
  template void StarDecomposer<D>::classifyGuards(DecompositionResult<D>& r) const; \
  template bool StarDecomposer<D>::pickSeed(RunState& state, std::uint32_t& seed_point) const; \
  template void StarDecomposer<D>::farthestFrom(RunState& state, const double* x) const; \
  template void StarDecomposer<D>::accept(const std::array<double, D>& x, std::vector<std::uint32_t>&& v, RunState& state, DecompositionResult<D>& r) const; \
  template void StarDecomposer<D>::closestLabels(DecompositionResult<D>& r) const;
PCL_ASTAR_FOR_EACH_DIMENSION(PCL_ASTAR_INSTANTIATE_HERE)
#undef PCL_ASTAR_INSTANTIATE_HERE

} // namespace core
} // namespace pcl_astar
