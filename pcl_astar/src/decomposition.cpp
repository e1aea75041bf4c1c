/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The A* decomposition loop (Lien 2007, Algorithms 5.2, 5.3, 6.1, Section 7 lower bound).
 */
#include <pcl_astar/core/decomposition.h>
#include <pcl_astar/core/disc_visibility.h>
#include <pcl_astar/core/exact_cover.h>
#include <pcl_astar/core/guard_cover.h>
#include <pcl_astar/core/neighbours.h>
#include <pcl_astar/core/threads.h>
#include <pcl_astar/core/winding_number.h>

#include "cover_sets.h"

#include <algorithm>
#include <chrono>
#include <functional>
#include <cmath>
#include <limits>
#include <cstring>
#include <exception>
#include <set>
#include <tuple>
#include <unordered_map>
#include <stdexcept>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pcl_astar {
namespace core {

const char*
toString(Expansion e)
{
  switch (e) {
  case Expansion::None:
    return "none";
  case Expansion::Limited:
    return "limited";
  case Expansion::Full:
    return "full";
  }
  return "?";
}

const char*
toString(Start s)
{
  switch (s) {
  case Start::Surface:
    return "surface";
  case Start::Deep:
    return "deep";
  case Start::Medial:
    return "medial";
  }
  return "?";
}

const char*
toString(SeedOrder s)
{
  switch (s) {
  case SeedOrder::Random:
    return "random";
  case SeedOrder::Farthest:
    return "farthest";
  }
  return "?";
}

const char*
toString(Refinement r)
{
  switch (r) {
  case Refinement::None:
    return "none";
  case Refinement::Prune:
    return "prune";
  case Refinement::Cover:
    return "cover";
  case Refinement::Exact:
    return "exact";
  }
  return "?";
}

Refinement
defaultRefinement()
{
  return exactCoverAvailable() ? Refinement::Exact : Refinement::Cover;
}

const char*
toString(VisibilityModel m)
{
  return m == VisibilityModel::Disc ? "disc" : "epsilon";
}

void
DecompositionOptions::validate() const
{
  auto fail = [](const std::string& what) { throw std::invalid_argument(what); };
  if (!std::isfinite(epsilon) || !(epsilon > 0.0) || !(epsilon <= M_PI / 2.0 + 1e-12))
    fail("epsilon must be in (0, pi/2] radians, got " + std::to_string(epsilon));
  if (!std::isfinite(c) || !(c > 0.0))
    fail("c must be a positive number, got " + std::to_string(c));
  if (!std::isfinite(coverage) || !(coverage > 0.0) || !(coverage <= 1.0))
    fail("coverage must be in (0, 1], got " + std::to_string(coverage));
  if (threads < 0)
    fail("threads must be 0 (all) or positive, got " + std::to_string(threads));
  if (!std::isfinite(candidate_pull) || candidate_pull < 0.0 || candidate_pull >= 1.0)
    fail("candidate_pull must be in [0, 1), got " + std::to_string(candidate_pull));
  if (!std::isfinite(guard_offset) || guard_offset < 0.0 || guard_offset > 0.1)
    fail("guard_offset must be in [0, 0.1], got " + std::to_string(guard_offset));
  if (max_rounds == 0)
    fail("max_rounds must be at least 1");
  if (!std::isfinite(disc_scale) || !(disc_scale >= 0.0))
    fail("disc_scale must be finite and >= 0 (0: from the sampling), got " +
         std::to_string(disc_scale));
  if (!std::isfinite(disc_touch) || disc_touch < 0.0)
    fail("disc_touch must be finite and >= 0, got " + std::to_string(disc_touch));
  if (!(piece_guards >= 0.0 && piece_guards <= 1.0))
    fail("piece_guards must be in [0, 1], got " + std::to_string(piece_guards));
  if (!std::isfinite(disc_near_front) || disc_near_front < 0.0)
    fail("disc_near_front must be finite and >= 0, got " + std::to_string(disc_near_front));
  if (!std::isfinite(refine_seconds) || refine_seconds < 0.0)
    fail("refine_seconds must be finite and >= 0 (0: no limit), got " +
         std::to_string(refine_seconds));
  if (exact_nodes == 0 || exact_nodes > (std::size_t(1) << 30))
    fail("exact_nodes must be in [1, 1073741824], got " + std::to_string(exact_nodes));
  if (refinement == Refinement::Exact && !exactCoverAvailable())
    fail("refinement exact needs COIN-OR CBC, and this build of pcl_astar has none (configure "
         "with coinor-libcbc-dev installed)");
  if (pool_size > (std::size_t(1) << 24))
    fail("pool_size must be at most 16777216, got " + std::to_string(pool_size));
}

namespace {
using Clock = std::chrono::steady_clock;
/** The coarse discs of the expansion scores: every kCoarseStep-th point, from kCoarseMinPoints
 * points on (below, a query is cheap enough as it is). Above 4 * kCoarseMaxPoints points the
 * step grows so that the coarse discs stay about that many (1M points: every 8th; a coarse
 * query then costs about an eighth of a full one). */
constexpr std::size_t kCoarseStep = 4;
constexpr std::size_t kCoarseMaxPoints = 131072;
constexpr std::size_t kCoarseMinPoints = 8192;
/** Coherence: a point its guard sees under a cosine below this (beyond 75.5 degrees, where the
 * disc model errs most) moves to a neighbouring component whose guard sees it more squarely;
 * at most this many sweeps. */
constexpr double kGrazingCos = 0.25;
constexpr std::size_t kSquareSweeps = 8;
/** Coherence, growth: a front's step onto a point its guard sees under cosine c costs the
 * neighbour distance over max(c, kStepCosFloor)^2, so that a front seeing a point squarely wins
 * it over one seeing it nearly edge-on (docs/decomposition.md). */
constexpr double kStepCosFloor = 0.05;
/** Coherence, pocket bridging: rounds; the search budget (Fronts::searchBudget); the steps
 * within which a taken point's neighbours must still reach each other (Fronts::removable);
 * the searches per pocket and guard when chain points are blocked. */
constexpr std::size_t kBridgeRounds = 4;
constexpr std::size_t kBridgeVisits = 64;
constexpr std::size_t kBridgeWide = 1024;
constexpr std::size_t kBridgeHops = 3;
constexpr std::size_t kBridgeRetries = 8;

/** Runs a() and b(), on two threads at once when \a parallel (OpenMP sections), else one after
 * the other. An exception from either is rethrown once both have ended: one that escaped a
 * section would end the program. */
template <typename A, typename B>
void
sideBySide(bool parallel, A&& a, B&& b)
{
  std::exception_ptr failed[2];
#pragma omp parallel sections num_threads(2) if (parallel)
  {
#pragma omp section
    try {
      a();
    }
    catch (...) {
      failed[0] = std::current_exception();
    }
#pragma omp section
    try {
      b();
    }
    catch (...) {
      failed[1] = std::current_exception();
    }
  }
  for (const auto& e : failed)
    if (e)
      std::rethrow_exception(e);
}

/** This thread's index in the current parallel region (0 outside one, or without OpenMP). */
int
threadIndex()
{
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}
double
since(Clock::time_point t)
{
  return std::chrono::duration<double>(Clock::now() - t).count();
}

/** Per point, how many of \a sets hold it. */
std::vector<std::uint32_t>
seerCounts(const std::vector<std::vector<std::uint32_t>>& sets, std::size_t points)
{
  std::vector<std::uint32_t> count(points, 0);
  for (const auto& set : sets)
    for (const std::uint32_t i : set)
      ++count[i];
  return count;
}

/** Union-find root of i, halving the path. */
std::uint32_t
findRoot(std::vector<std::uint32_t>& parent, std::uint32_t i)
{
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

/** Per point, whether it lies in the largest k-NN-connected piece of its label (pieces: the
 * k-NN graph with the edges between equal labels); returns the fraction of labelled points
 * that do. */
/** The pieces of the labels: union-find roots over the k-NN graph's edges between equal labels
 * (each root the lowest index of its piece). */
std::vector<std::uint32_t>
pieceRoots(const std::vector<std::int32_t>& label, const Neighbours& nb)
{
  const std::size_t n = label.size();
  std::vector<std::uint32_t> parent(n);
  for (std::size_t i = 0; i < n; ++i)
    parent[i] = static_cast<std::uint32_t>(i);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < nb.count; ++j) {
      const std::uint32_t o = nb.index[i * nb.count + j];
      if (label[i] >= 0 && label[o] == label[i]) {
        const std::uint32_t a = findRoot(parent, static_cast<std::uint32_t>(i)), b = findRoot(parent, o);
        if (a != b)
          parent[std::max(a, b)] = std::min(a, b);
      }
    }
  for (std::size_t i = 0; i < n; ++i)
    parent[i] = findRoot(parent, static_cast<std::uint32_t>(i));
  return parent;
}

double
mainPieces(const std::vector<std::int32_t>& label, const Neighbours& nb, std::vector<std::uint8_t>& in_main)
{
  const std::size_t n = label.size();
  std::vector<std::uint32_t> parent = pieceRoots(label, nb);
  std::vector<std::uint32_t> size(n, 0);
  std::int32_t labels = 0;
  std::size_t labelled = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (label[i] >= 0) {
      ++size[findRoot(parent, static_cast<std::uint32_t>(i))];
      labels = std::max(labels, label[i] + 1);
      ++labelled;
    }
  // The main piece of a label: its largest, the lowest root on a tie.
  std::vector<std::uint32_t> best(static_cast<std::size_t>(labels), 0);
  std::vector<std::uint32_t> root_of(static_cast<std::size_t>(labels), static_cast<std::uint32_t>(-1));
  for (std::size_t i = 0; i < n; ++i)
    if (label[i] >= 0 && parent[i] == i && size[i] > best[static_cast<std::size_t>(label[i])]) {
      best[static_cast<std::size_t>(label[i])] = size[i];
      root_of[static_cast<std::size_t>(label[i])] = static_cast<std::uint32_t>(i);
    }
  in_main.assign(n, 0);
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (label[i] >= 0 && findRoot(parent, static_cast<std::uint32_t>(i)) == root_of[static_cast<std::size_t>(label[i])]) {
      in_main[i] = 1;
      ++count;
    }
  return labelled ? static_cast<double>(count) / static_cast<double>(labelled) : 1.0;
}

/** The points of each piece of at least \a min_size points outside its label's main piece
 * (in_main from mainPieces), each ascending, the largest piece first (the lower root on a tie). */
std::vector<std::vector<std::uint32_t>>
strayPieces(const std::vector<std::int32_t>& label, const Neighbours& nb, const std::vector<std::uint8_t>& in_main,
            std::size_t min_size)
{
  const std::vector<std::uint32_t> root = pieceRoots(label, nb);
  std::vector<std::uint32_t> size(label.size(), 0);
  for (std::size_t i = 0; i < label.size(); ++i)
    size[root[i]] += label[i] >= 0 && !in_main[i];
  std::vector<std::uint32_t> roots;
  for (std::size_t i = 0; i < label.size(); ++i)
    if (root[i] == i && size[i] >= min_size && size[i] > 0)
      roots.push_back(static_cast<std::uint32_t>(i));
  std::stable_sort(roots.begin(), roots.end(), [&](std::uint32_t a, std::uint32_t b) { return size[a] > size[b]; });
  std::vector<std::uint32_t> slot(label.size(), static_cast<std::uint32_t>(-1));
  std::vector<std::vector<std::uint32_t>> pieces(roots.size());
  for (std::size_t k = 0; k < roots.size(); ++k)
    slot[roots[k]] = static_cast<std::uint32_t>(k);
  for (std::size_t i = 0; i < label.size(); ++i)
    if (label[i] >= 0 && !in_main[i] && slot[root[i]] != static_cast<std::uint32_t>(-1))
      pieces[slot[root[i]]].push_back(static_cast<std::uint32_t>(i));
  return pieces;
}

/** A monotone priority queue of (distance, guard, point), the smallest distance first and the
 * lower guard on a tie (a radix heap: each item moves down at most 64 buckets, no comparisons
 * of items): every item pushed is no smaller than the last popped, as in Dijkstra's growth.
 * Among items of the same distance and guard the order is unspecified; Fronts does not depend on
 * it (each claims a different point, and an item whose point is taken is skipped). */
class FrontQueue {
public:
  bool
  empty() const
  {
    return size_ == 0;
  }

  void
  push(float d, std::int32_t g, std::uint32_t i)
  {
    if (size_ == 0)
      last_ = 0; // a new growth (after the bridging) starts again from 0
    std::uint32_t bits;
    std::memcpy(&bits, &d, sizeof bits); // d >= 0: its bits order as it does
    const std::uint64_t key = (std::uint64_t(bits) << 32) | static_cast<std::uint32_t>(g);
    buckets_[bucketOf(key)].emplace_back(key, i);
    ++size_;
  }

  /** The smallest item, removed. */
  std::tuple<float, std::int32_t, std::uint32_t>
  pop()
  {
    if (buckets_[0].empty()) {
      std::size_t b = 1;
      while (buckets_[b].empty())
        ++b;
      std::uint64_t least = buckets_[b].front().first;
      for (const auto& item : buckets_[b])
        least = std::min(least, item.first);
      last_ = least;
      for (const auto& item : buckets_[b])
        buckets_[bucketOf(item.first)].push_back(item);
      buckets_[b].clear();
    }
    const auto [key, i] = buckets_[0].back();
    buckets_[0].pop_back();
    --size_;
    const auto bits = static_cast<std::uint32_t>(key >> 32);
    float d;
    std::memcpy(&d, &bits, sizeof d);
    return {d, static_cast<std::int32_t>(key & 0xffffffffu), i};
  }

private:
  std::size_t
  bucketOf(std::uint64_t key) const
  {
    return key == last_ ? 0 : 64 - static_cast<std::size_t>(__builtin_clzll(key ^ last_));
  }

  std::vector<std::pair<std::uint64_t, std::uint32_t>> buckets_[65];
  std::uint64_t last_ = 0;
  std::size_t size_ = 0;
};

/** Labels grown over the k-NN graph from many fronts at once, nearest first, each front only
 * through the points its guard sees (Dijkstra; ties to the lower guard). \a start and \a seers:
 * per point, the guards that see it (ascending), as compressed rows. */
class Fronts {
public:
  /** \a step(g, i): the factor on the neighbour distance of guard g's front stepping onto i. */
  Fronts(const Neighbours& nb,
         const std::vector<std::uint32_t>& start,
         const std::vector<std::int32_t>& seers,
         std::function<float(std::int32_t, std::uint32_t)> step)
  : grown(start.size() - 1, -1)
  , step_(std::move(step))
  , nb_(nb)
  , start_(start)
  , seers_(seers)
  , prev_(start.size() - 1, {0u, 0u})
  , reached_(start.size() - 1, 0)
  , blocked_(start.size() - 1, 0)
  {}

  /** A front of guard \a g at point \a i. */
  void
  seed(std::int32_t g, std::uint32_t i)
  {
    heap_.push(0.f, g, i);
  }

  /** Every front grown until none can take another point. */
  void
  grow()
  {
    while (!heap_.empty()) {
      const auto [d, g, i] = heap_.pop();
      if (grown[i] < 0)
        claim(g, i, d);
    }
  }

  /** Each pocket of unreached points (a k-NN-connected piece of them) is joined to the points
   * of a guard that sees some of it (those that see most of it tried first), by the shortest
   * chain of neighbours that guard sees (breadth first, at most searchBudget() points per
   * pocket and guard; see chainTo); the chain takes the guard's label and its front. A pocket no chain joined is not searched again
   * while it stays the same. Returns how many pockets were bridged. */
  std::size_t
  bridge(std::size_t guards)
  {
    std::vector<std::uint32_t> votes(guards, 0);
    std::size_t bridged = 0;
    for (const auto& pocket : unreachedPieces()) {
      const std::pair<std::uint32_t, std::size_t> key(pocket.front(), pocket.size());
      if (failed_.count(key) != 0)
        continue;
      bool joined = false;
      for (const std::int32_t h : seersByVotes(pocket, votes))
        if (std::size_t budget = searchBudget(pocket.size()); chainTo(h, pocket, budget)) {
          joined = true;
          break;
        }
      if (joined)
        ++bridged;
      else
        failed_.insert(key);
    }
    return bridged;
  }

  /** Sweeps over the points, in order: a point whose guard sees it under a cosine below
   * \a grazing moves to a neighbouring label whose guard sees it more squarely (the most
   * squarely of those), when taking it leaves its own label connected nearby. \a cosine(g, i):
   * of the angle guard g sees point i under. Returns the points moved. */
  std::size_t
  squareUp(const std::function<double(std::int32_t, std::uint32_t)>& cosine, double grazing, std::size_t sweeps)
  {
    const std::size_t n = grown.size(), k = nb_.count;
    std::size_t moved = 0;
    for (std::size_t sweep = 0; sweep < sweeps; ++sweep) {
      std::size_t now = 0;
      for (std::size_t is = 0; is < n; ++is) {
        const auto i = static_cast<std::uint32_t>(is);
        const std::int32_t g = grown[i];
        if (g < 0)
          continue;
        const double own = cosine(g, i);
        if (own >= grazing)
          continue;
        std::int32_t best = g;
        double best_cos = own;
        for (std::size_t j = 0; j < k; ++j) {
          const std::int32_t h = grown[nb_.index[i * k + j]];
          if (h >= 0 && h != best && sees(h, i))
            if (const double c = cosine(h, i); c > best_cos || (c == best_cos && h < best)) {
              best = h;
              best_cos = c;
            }
        }
        if (best != g && removable(i)) {
          grown[i] = best;
          ++now;
        }
      }
      moved += now;
      if (now == 0)
        break;
    }
    return moved;
  }

  std::vector<std::int32_t> grown; ///< per point, the guard whose front took it, or -1

private:
  bool
  sees(std::int32_t g, std::uint32_t i) const
  {
    return std::binary_search(seers_.begin() + start_[i], seers_.begin() + start_[i + 1], g);
  }

  void
  claim(std::int32_t g, std::uint32_t i, float d)
  {
    grown[i] = g;
    const std::size_t k = nb_.count;
    for (std::size_t j = 0; j < k; ++j) {
      const std::uint32_t o = nb_.index[i * k + j];
      if (grown[o] < 0 && sees(g, o))
        heap_.push(d + nb_.distance[i * k + j] * step_(g, o), g, o);
    }
  }

  /** Points searched per pocket of \a size and guard: the pocket itself, then kBridgeVisits per
   * point up to kBridgeWide points (beyond, a pocket's rim grows more slowly than its area). */
  static std::size_t
  searchBudget(std::size_t size)
  {
    return size + kBridgeVisits * std::min(size, kBridgeWide);
  }

  /** The guards that see any of \a points, the one that sees most first (the lower on a tie);
   * \a votes: zeros per guard, left so. */
  std::vector<std::int32_t>
  seersByVotes(const std::vector<std::uint32_t>& points, std::vector<std::uint32_t>& votes) const
  {
    std::vector<std::int32_t> guards;
    for (const std::uint32_t i : points)
      for (std::uint32_t s = start_[i]; s < start_[i + 1]; ++s)
        if (votes[static_cast<std::size_t>(seers_[s])]++ == 0)
          guards.push_back(seers_[s]);
    std::sort(guards.begin(), guards.end(), [&](std::int32_t a, std::int32_t b) {
      const std::uint32_t va = votes[static_cast<std::size_t>(a)], vb = votes[static_cast<std::size_t>(b)];
      return va != vb ? va > vb : a < b;
    });
    for (const std::int32_t g : guards)
      votes[static_cast<std::size_t>(g)] = 0;
    return guards;
  }

  /** Whether taking point \a c from its label leaves its neighbours of that label connected
   * nearby (through at most kBridgeHops neighbour steps among points of that label, out of \a c). */
  bool
  removable(std::uint32_t c)
  {
    const std::size_t k = nb_.count;
    const std::int32_t g = grown[c];
    std::vector<std::uint32_t>& near = near_;
    near.clear();
    for (std::size_t j = 0; j < k; ++j) {
      const std::uint32_t o = nb_.index[c * k + j];
      if (grown[o] == g && o != c)
        near.push_back(o);
    }
    if (near.size() < 2)
      return true;
    // Breadth first from one of them; the stamp marks the points reached in this call.
    ++stamp_;
    std::vector<std::pair<std::uint32_t, std::size_t>>& reach = reach_; // point, steps
    reach.assign(1, {near[0], 0});
    reached_[near[0]] = stamp_;
    for (std::size_t q = 0; q < reach.size(); ++q) {
      const auto [i, steps] = reach[q];
      for (std::size_t j = 0; steps < kBridgeHops && j < k; ++j) {
        const std::uint32_t o = nb_.index[i * k + j];
        if (o != c && grown[o] == g && reached_[o] != stamp_) {
          reached_[o] = stamp_;
          reach.emplace_back(o, steps + 1);
        }
      }
    }
    return std::all_of(near.begin(), near.end(), [&](std::uint32_t o) { return reached_[o] == stamp_; });
  }

  /** The k-NN-connected pieces of the unreached points, each ascending, by lowest point. */
  std::vector<std::vector<std::uint32_t>>
  unreachedPieces() const
  {
    const std::size_t n = grown.size(), k = nb_.count;
    std::vector<std::uint32_t> parent(n);
    for (std::size_t i = 0; i < n; ++i)
      parent[i] = static_cast<std::uint32_t>(i);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; grown[i] < 0 && j < k; ++j) {
        const std::uint32_t o = nb_.index[i * k + j];
        if (grown[o] < 0) {
          const std::uint32_t a = findRoot(parent, static_cast<std::uint32_t>(i)), b = findRoot(parent, o);
          if (a != b)
            parent[std::max(a, b)] = std::min(a, b);
        }
      }
    std::vector<std::vector<std::uint32_t>> pieces;
    std::vector<std::int64_t> piece_of(n, -1);
    for (std::size_t i = 0; i < n; ++i)
      if (grown[i] < 0 && start_[i + 1] > start_[i]) {
        const std::uint32_t root = findRoot(parent, static_cast<std::uint32_t>(i));
        if (piece_of[root] < 0) {
          piece_of[root] = static_cast<std::int64_t>(pieces.size());
          pieces.emplace_back();
        }
        pieces[static_cast<std::size_t>(piece_of[root])].push_back(static_cast<std::uint32_t>(i));
      }
    return pieces;
  }

  /** The shortest chain from \a pocket to a point labelled \a h through points \a h sees,
   * claimed for \a h; false when there is none within the search limit. */
  bool
  chainTo(std::int32_t h, const std::vector<std::uint32_t>& pocket, std::size_t& budget)
  {
    // A chain through a point whose taking would split its label there is searched again
    // with that point blocked.
    const std::uint32_t attempt = ++stamp_;
    for (std::size_t retry = 0; retry < kBridgeRetries; ++retry) {
      const std::int64_t found = shortestChain(h, pocket, attempt, budget);
      if (found < 0)
        return false;
      bool whole = true;
      for (std::uint32_t c = prev_[static_cast<std::size_t>(found)].second;; c = prev_[c].second) {
        if (grown[c] >= 0 && !removable(c)) {
          blocked_[c] = attempt;
          whole = false;
        }
        if (prev_[c].second == c)
          break;
      }
      if (!whole)
        continue;
      for (std::uint32_t c = prev_[static_cast<std::size_t>(found)].second;; c = prev_[c].second) {
        claim(h, c, 0.f);
        if (prev_[c].second == c)
          break;
      }
      return true;
    }
    return false;
  }

  /** Breadth first from the points of \a pocket that \a h sees, through points \a h sees and
   * not blocked in \a attempt, to the first point labelled \a h (returned; -1: none within
   * the limit). prev_ then leads back from it to the pocket. */
  std::int64_t
  shortestChain(std::int32_t h, const std::vector<std::uint32_t>& pocket, std::uint32_t attempt, std::size_t& budget)
  {
    const std::size_t k = nb_.count;
    const std::uint32_t search = ++stamp_;
    std::vector<std::uint32_t>& queue = queue_;
    queue.clear();
    for (const std::uint32_t i : pocket)
      if (sees(h, i)) {
        prev_[i] = {search, i};
        queue.push_back(i);
      }
    for (std::size_t q = 0; q < queue.size() && budget > 0; ++q, --budget)
      for (std::size_t j = 0; j < k; ++j) {
        const std::uint32_t o = nb_.index[queue[q] * k + j];
        if (prev_[o].first == search || blocked_[o] == attempt || !sees(h, o))
          continue;
        prev_[o] = {search, queue[q]};
        if (grown[o] == h)
          return o;
        queue.push_back(o);
      }
    return -1;
  }

  std::function<float(std::int32_t, std::uint32_t)> step_;
  const Neighbours& nb_;
  const std::vector<std::uint32_t>& start_;
  const std::vector<std::int32_t>& seers_;
  FrontQueue heap_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> prev_; // chainTo(): per point, search and predecessor
  std::vector<std::uint32_t> near_;                      // removable(): scratch
  std::vector<std::pair<std::uint32_t, std::size_t>> reach_;
  std::vector<std::uint32_t> reached_; // removable(): per point, the call that reached it
  std::vector<std::uint32_t> blocked_; // chainTo(): per point, the attempt that blocked it
  std::vector<std::uint32_t> queue_;   // shortestChain(): scratch
  std::set<std::pair<std::uint32_t, std::size_t>> failed_; // bridge(): pockets (lowest point, size) no chain joined
  std::uint32_t stamp_ = 0;
};

/** The disc model and the winding number, where they exist (D = 2, 3). */
template <int D, bool = (D == 2 || D == 3)>
struct Geometry {
  static constexpr bool kSupported = false;
  static constexpr std::size_t coarse_step = kCoarseStep;
};
template <int D>
struct Geometry<D, true> {
  static constexpr bool kSupported = true;
  std::unique_ptr<DiscModel<D>> disc;
  std::unique_ptr<WindingNumber<D>> winding;
  /** Every coarse_step-th point in storage order (the box tree's, which keeps near points
   * together) as discs of the same scale, so about twice as wide: the expansion candidates'
   * scores (see StarDecomposer::evaluate). */
  std::unique_ptr<PointData<D>> coarse_data;
  std::unique_ptr<DiscModel<D>> coarse;
  std::size_t coarse_step = kCoarseStep; ///< coarse point k is point k * coarse_step
};

/** One disc query, where discs exist. */
template <int D, bool = (D == 2 || D == 3)>
struct DiscQueryHolder {
  explicit DiscQueryHolder(const Geometry<D>&) {}
  void
  setThreads(int)
  {}
  std::size_t
  compute(const double*)
  {
    throw std::logic_error("disc visibility is implemented in 2D and 3D");
  }
  const std::vector<std::uint8_t>&
  mask() const
  {
    throw std::logic_error("disc visibility is implemented in 2D and 3D");
  }
  std::vector<std::uint32_t>
  indices() const
  {
    return {};
  }
  bool
  nearestIsBackPoint() const
  {
    return false;
  }
  bool
  hasCoarse() const
  {
    return false;
  }
  std::size_t
  coarseCompute(const double*)
  {
    return 0;
  }
  std::size_t
  coarseComputeSplit(const double*, int)
  {
    return 0;
  }
  bool
  coarseSees(const float*, const float*, double) const
  {
    return false;
  }
  std::vector<std::uint32_t>
  coarseIndices() const
  {
    return {};
  }
};
template <int D>
struct DiscQueryHolder<D, true> {
  /** Points from which coarseComputeSplit splits: one 2,048-point chunk of a query per thread. */
  static constexpr std::size_t kSplitPoints = 4096;
  explicit DiscQueryHolder(const Geometry<D>& g) : q(*g.disc)
  {
    if (g.coarse)
      coarse = std::make_unique<DiscVisibilityQuery<D>>(*g.coarse);
  }
  DiscVisibilityQuery<D> q;
  std::unique_ptr<DiscVisibilityQuery<D>> coarse; ///< on Geometry::coarse, when there is one
  bool
  hasCoarse() const
  {
    return coarse != nullptr;
  }
  std::size_t
  coarseCompute(const double* x)
  {
    return coarse->compute(x);
  }
  /** The same, split over \a threads threads (the coarse model is small enough that a query
   * otherwise stays on one). */
  std::size_t
  coarseComputeSplit(const double* x, int threads)
  {
    coarse->setThreads(threads, kSplitPoints);
    const std::size_t size = coarse->compute(x);
    coarse->setThreads(1);
    return size;
  }
  bool
  coarseSees(const float* p, const float* n, double radius) const
  {
    return coarse->seesPoint(p, n, radius);
  }
  std::vector<std::uint32_t>
  coarseIndices() const
  {
    return coarse->visibleIndices();
  }
  void
  setThreads(int t)
  {
    q.setThreads(t);
  }
  std::size_t
  compute(const double* x)
  {
    return q.compute(x);
  }
  const std::vector<std::uint8_t>&
  mask() const
  {
    return q.visibleMask();
  }
  std::vector<std::uint32_t>
  indices() const
  {
    return q.visibleIndices();
  }
  bool
  nearestIsBackPoint() const
  {
    return q.nearestIsBackPoint();
  }
};

/** Geometry::coarse: every coarse_step-th point of \a data in storage order, as discs of
 * \a full's scale sized from their own spacing, with its resolution chosen as usual (so
 * about half \a full's). */
template <int D>
void
buildCoarse(const PointData<D>& data, const DiscModel<D>& full, const DecompositionOptions& opt, int threads, Geometry<D>& geo)
{
  if constexpr (Geometry<D>::kSupported) {
    const std::size_t step = std::max(kCoarseStep, (data.size() + kCoarseMaxPoints - 1) / kCoarseMaxPoints);
    const std::size_t m = data.size() / step;
    geo.coarse_step = step;
    std::vector<float> pos(m * D), nrm(m * D);
    for (std::size_t k = 0; k < m; ++k) {
      std::copy_n(data.position(k * step), D, pos.data() + k * D);
      std::copy_n(data.normal(k * step), D, nrm.data() + k * D);
    }
    geo.coarse_data = std::make_unique<PointData<D>>(std::move(pos), std::move(nrm), true);
    const Neighbours cnb = nearestNeighbours(*geo.coarse_data, 8, threads);
    geo.coarse = std::make_unique<DiscModel<D>>(*geo.coarse_data, cnb, full.scale(),
                                                DiscModel<D>::kDefaultNeighbour);
    geo.coarse->setTouch(opt.disc_touch);
    geo.coarse->setNearFront(0.0); // scores only: the full model checks every move
    geo.coarse->setSubpixel(opt.disc_subpixel);
  }
  else
    (void)data, (void)full, (void)opt, (void)threads, (void)geo;
}

/** Neighbours, discs and winding number of \a data for \a opt (what each needs and exists). */
template <int D>
void
buildGeometry(const PointData<D>& data,
              const DecompositionOptions& opt,
              int threads,
              Neighbours& nb,
              Geometry<D>& geo)
{
  const bool disc = opt.visibility == VisibilityModel::Disc;
  if (disc && !Geometry<D>::kSupported)
    throw std::invalid_argument("disc visibility is implemented in 2D and 3D: use the epsilon "
                                "visibility model in dimension " + std::to_string(D));
  if (disc && data.size() > 0 && !data.hasTree())
    throw std::invalid_argument("disc visibility needs PointData built with its box tree");
  if (!data.hasTree() || data.size() == 0)
    return;
  if (disc || (opt.inside_test && Geometry<D>::kSupported) || opt.coherence_sweeps > 0)
    nb = nearestNeighbours(data, 8, threads); // none for a single point: radius 0, area 0
  if constexpr (Geometry<D>::kSupported) {
    if (disc) {
      geo.disc = std::make_unique<DiscModel<D>>(data, nb, opt.disc_scale,
                                                DiscModel<D>::kDefaultNeighbour);
      geo.disc->setTouch(opt.disc_touch);
      geo.disc->setNearFront(opt.disc_near_front);
      geo.disc->setSubpixel(opt.disc_subpixel);
      if (opt.coarse_candidates && opt.expansion != Expansion::None && !opt.epsilon_candidates &&
          data.size() >= kCoarseMinPoints)
        buildCoarse(data, *geo.disc, opt, threads, geo);
    }
    if (opt.inside_test)
      geo.winding = std::make_unique<WindingNumber<D>>(data, pointAreas<D>(nb, data.size()));
  }
}
} // namespace

template <int D>
struct StarDecomposer<D>::Models {
  Neighbours nb;
  Geometry<D> geo;
  /** Whether the points enclose a volume the winding number sees (see closedSurface). */
  bool closed = false;
};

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

/** A query of the chosen model: epsilon-visibility (with its method) or discs; with discs and
 * epsilon candidates, both, the epsilon one for expansion candidates (candidate = true). */
template <int D>
struct StarDecomposer<D>::Viewer {
  std::unique_ptr<EpsilonVisibilityQuery<D>> eps;
  std::unique_ptr<DiscQueryHolder<D>> disc;
  QueryMethod method = QueryMethod::FlatScan;
  bool candidate = false; ///< the next calls are about an expansion candidate
  bool
  useEps() const
  {
    return eps && (!disc || candidate);
  }
  std::size_t
  compute(const double* x)
  {
    return useEps() ? eps->compute(x, method) : disc->compute(x);
  }
  const std::vector<std::uint8_t>&
  visibleMask() const
  {
    return useEps() ? eps->visibleMask() : disc->mask();
  }
  std::vector<std::uint32_t>
  visibleIndices() const
  {
    return useEps() ? eps->visibleIndices() : disc->indices();
  }
  bool
  nearestIsBackPoint() const
  {
    return useEps() ? eps->nearestIsBackPoint() : disc->nearestIsBackPoint();
  }
  /** Whether expansion candidates are scored on the coarse discs. */
  bool
  scoresCoarse() const
  {
    return !eps && disc && disc->hasCoarse();
  }
};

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
    std::size_t best = 0;
    for (std::size_t c = 1; c < candidates.size(); ++c)
      if (sizes[c] > sizes[best])
        best = c;
    const std::size_t current = v.size();
    if (sizes[best] <= current)
      return; // no candidate sees more: keep (x, v)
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
    ++rounds_;
    const double gain = static_cast<double>(v.size()) - static_cast<double>(current);
    if (opt_.expansion == Expansion::Limited && !(gain > min_gain))
      return;
  }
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
bool
StarDecomposer<D>::seesSeed(const Viewer& q, std::uint32_t seed, const std::vector<std::uint32_t>& v) const
{
  return std::binary_search(v.begin(), v.end(), seed) && !q.nearestIsBackPoint();
}

template <int D>
bool
StarDecomposer<D>::deepStart(std::uint32_t seed_point,
                             std::array<double, D>& x,
                             std::vector<std::uint32_t>& v)
{
  if constexpr (Geometry<D>::kSupported) {
    const Neighbours& nb = models_->nb;
    if (!models_->closed || !models_->geo.winding || nb.count == 0)
      return false;
    const double depth = 2.0 * nb.kth(seed_point, std::min<std::size_t>(8, nb.count));
    for (int j = 0; j < D; ++j)
      x[j] = pos_[seed_point * D + j] - depth * nrm_[seed_point * D + j];
    if (inside(x.data()) != Inside::Yes)
      return false;
    visibleSet(x.data(), v);
    return seesSeed(*queries_pool_[0], seed_point, v);
  }
  else
    return false;
}

template <int D>
bool
StarDecomposer<D>::medialPoint(std::uint32_t i,
                               std::array<double, D>& x,
                               std::vector<std::pair<float, std::uint32_t>>& scratch) const
{
  // The inward ball, its wall the samples within two neighbour distances (as deepStart's depth):
  // a centre nearer the surface than that is left to deepStart.
  const Neighbours& nb = models_->nb;
  if (!models_->closed || nb.count == 0)
    return false;
  const double wall = 2.0 * nb.kth(i, std::min<std::size_t>(8, nb.count));
  const double r = inwardBall(data_, pos_ + std::size_t(i) * D, nrm_ + std::size_t(i) * D, wall,
                              0.5 * diagonal_, scratch);
  if (!(r > wall))
    return false;
  for (int j = 0; j < D; ++j)
    x[j] = pos_[i * D + j] - r * nrm_[i * D + j];
  // The ball ignored p's own wall; near a reflex edge that wall can come close to the centre,
  // and a guard there sees along it at grazing angles. Taken only with half the radius clear
  // (on the shared models this dropped only pool candidates the cover did not choose).
  float c[D];
  for (int j = 0; j < D; ++j)
    c[j] = static_cast<float>(x[j]);
  nearestTo(data_, c, 1, scratch);
  return !scratch.empty() && scratch[0].first >= 0.5 * r;
}

template <int D>
bool
StarDecomposer<D>::medialStart(std::uint32_t seed_point,
                               std::array<double, D>& x,
                               std::vector<std::uint32_t>& v)
{
  if constexpr (Geometry<D>::kSupported) {
    if (!models_->geo.winding || !medialPoint(seed_point, x, ball_scratch_))
      return false;
    if (inside(x.data()) != Inside::Yes)
      return false;
    visibleSet(x.data(), v);
    return seesSeed(*queries_pool_[0], seed_point, v);
  }
  else
    return false;
}

template <int D>
bool
StarDecomposer<D>::startGuard(std::uint32_t seed_point,
                              std::array<double, D>& x,
                              std::vector<std::uint32_t>& v,
                              std::size_t& unguardable)
{
  // Start just inside the seed point. Should that start not see it (a sliver thinner than the
  // offset, a reflex corner), come closer, and finally start at the point itself, which always
  // sees itself: so every guard covers at least its seed and the loop ends. (Going deeper
  // instead could cross a thin wall and put the guard outside the shape.)
  //
  // On a closed surface the winding number can look deeper: first try two neighbour distances
  // inside, where it decides; taken only when it says inside and the start sees its seed (a
  // start that deep is not at the mercy of the sample's own tangent plane).
  if (opt_.start == Start::Medial && medialStart(seed_point, x, v))
    return true;
  if (opt_.start != Start::Surface && deepStart(seed_point, x, v))
    return true;
  const double offset = opt_.guard_offset * diagonal_;
  for (const double depth : {1.0, 0.1, 0.01, 0.0}) {
    for (int j = 0; j < D; ++j)
      x[j] = pos_[seed_point * D + j] - depth * offset * nrm_[seed_point * D + j];
    // (Outside the shape when the winding number says so, or when the nearest sample faces
    // the start: a sliver thinner than the offset was crossed.)
    const bool refused = depth > 0.0 && outside(x.data(), false);
    refused_outside_ += refused;
    if (!refused) {
      visibleSet(x.data(), v);
      if (std::binary_search(v.begin(), v.end(), seed_point) &&
          !queries_pool_[0]->nearestIsBackPoint())
        return true;
    }
    if (depth == 1.0)
      ++unguardable;
  }
  return false;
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
  std::vector<std::uint32_t> pts(m);
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t at = (2 * k + 1) * n / (2 * m); // the middle of the k-th stretch
    pts[k] = static_cast<std::uint32_t>(data_.hasTree() ? data_.originalIndex(at) : at);
  }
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
    std::size_t ran = 0;
#pragma omp parallel num_threads(threads_) if (threads_ > 1) reduction(+ : ran)
    {
      std::vector<std::pair<float, std::uint32_t>> scratch;
#pragma omp for schedule(dynamic, 1)
      for (std::int64_t cs = 0; cs < static_cast<std::int64_t>(b1 - b0); ++cs) {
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
    (coarse ? coarse_queries_ : queries_) += ran;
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

} // namespace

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
  std::vector<std::uint8_t> untrusted(where.size(), 0);
  if constexpr (Geometry<D>::kSupported) {
    if (models_->closed && models_->geo.winding)
      for (std::size_t c = 0; c < where.size(); ++c)
        untrusted[c] = inside(where[c].data()) != Inside::Yes;
  }
  // The cover (its exact part is serial, in CBC) and, on another thread meanwhile, the order in
  // which both bounds take the points (the fewest candidates see first) and the pool's bound,
  // which do not depend on the cover.
  auto bounds = [&](const std::vector<std::vector<std::uint32_t>>& all) {
    witnessOrder(seerCounts(all, n), witness_order_);
    return packingBound(all, n, witness_order_, need).size();
  };
  if (pooled) {
    // (The cover sets the untrusted candidates aside in place for a while: then the bounds read
    // a copy.)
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
    sideBySide(threads_ > 1,
               [&] {
                 const Done done{covered};
                 chosen = coverTrustedFirst(sets, untrusted, need, r, t0);
               },
               [&] {
                 r.pool_bound = bounds(copied ? copy : sets);
                 if (opt_.lower_bound_samples > 0)
                   witnessesAhead(covered);
               });
  }
  else
    r.pool_bound = bounds(sets);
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

template <int D>
void
StarDecomposer<D>::growFromGuards(DecompositionResult<D>& r,
                                  const std::vector<std::uint32_t>& start,
                                  const std::vector<std::int32_t>& seers) const
{
  // Every component grown from its guard's nearest visible point over the k-NN graph, through
  // points the guard sees, nearest first: each is then one connected patch. Points seen nearly
  // edge-on move to a neighbouring component whose guard sees them more squarely. Pockets no
  // front reaches are bridged to a guard that sees them, and the fronts grow on from the
  // bridges. Points still unreached keep the closest guard that sees them.
  // The cosine of the angle guard g sees point i under (outward normals face away from it).
  auto cosine = [&](std::int32_t g, std::uint32_t i) {
    double dot = 0.0, l2 = 0.0;
    for (int j = 0; j < D; ++j) {
      const double e = pos_[i * D + j] - r.guards[static_cast<std::size_t>(g)][j];
      dot += e * nrm_[i * D + j];
      l2 += e * e;
    }
    return l2 > 0.0 ? dot / std::sqrt(l2) : 1.0;
  };
  Fronts fronts(models_->nb, start, seers, [&](std::int32_t g, std::uint32_t i) {
    const double c = std::max(cosine(g, i), kStepCosFloor);
    return static_cast<float>(1.0 / (c * c));
  });
  for (std::size_t g = 0; g < r.guards.size(); ++g) {
    double best = std::numeric_limits<double>::infinity();
    std::uint32_t at = 0;
    for (const std::uint32_t i : r.visible[g]) {
      double d2 = 0.0;
      for (int j = 0; j < D; ++j) {
        const double d = pos_[i * D + j] - r.guards[g][j];
        d2 += d * d;
      }
      if (d2 < best) {
        best = d2;
        at = i;
      }
    }
    if (!r.visible[g].empty())
      fronts.seed(static_cast<std::int32_t>(g), at);
  }
  fronts.grow();
  fronts.squareUp(cosine, kGrazingCos, kSquareSweeps);
  for (std::size_t round = 0; round < kBridgeRounds && fronts.bridge(r.guards.size()) > 0; ++round)
    fronts.grow();
  for (std::size_t i = 0; i < r.label.size(); ++i)
    if (fronts.grown[i] >= 0 && fronts.grown[i] != r.label[i]) {
      r.label[i] = fronts.grown[i];
      ++r.relabelled;
    }
}

template <int D>
void
StarDecomposer<D>::coherentLabels(DecompositionResult<D>& r) const
{
  // Which guards see each point (ascending), as a compressed row per point; then the
  // components grown from their guards with their pockets bridged, and the stray pieces.
  const std::size_t n = r.label.size();
  if (models_->nb.count == 0 || n == 0)
    return;
  std::vector<std::uint32_t> start(n + 1, 0);
  for (const auto& set : r.visible)
    for (const std::uint32_t i : set)
      ++start[i + 1];
  for (std::size_t i = 0; i < n; ++i)
    start[i + 1] += start[i];
  std::vector<std::int32_t> seers(start[n]);
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t g = 0; g < r.visible.size(); ++g)
      for (const std::uint32_t i : r.visible[g])
        seers[fill[i]++] = static_cast<std::int32_t>(g);
  }
  if (opt_.coherence_sweeps > 0)
    growFromGuards(r, start, seers);
  strayPieceSweeps(r, start, seers);
}

template <int D>
void
StarDecomposer<D>::guardStrayPieces(DecompositionResult<D>& r)
{
  // A stray piece that no neighbouring main piece's guard sees (the sweeps left it) is a
  // component's second patch: large ones get a guard of their own where one decidedly inside
  // sees the whole piece (relocate's search), and are labelled with it.
  if (opt_.coherence_sweeps == 0 || !(opt_.piece_guards > 0.0) || models_->nb.count == 0)
    return;
  const auto min_size = static_cast<std::size_t>(std::max(
      1.0, std::ceil(opt_.piece_guards * static_cast<double>(r.label.size()))));
  std::vector<std::uint8_t> in_main;
  mainPieces(r.label, models_->nb, in_main);
  // Only a piece in the same connected part of the k-NN graph as its component's main piece:
  // one on a part of the cloud of its own is no stray.
  std::vector<std::int32_t> labelled(r.label.size());
  for (std::size_t i = 0; i < r.label.size(); ++i)
    labelled[i] = r.label[i] >= 0 ? 0 : -1;
  const std::vector<std::uint32_t> part = pieceRoots(labelled, models_->nb);
  std::vector<std::uint32_t> main_part(r.guards.size(), static_cast<std::uint32_t>(-1));
  for (std::size_t i = 0; i < r.label.size(); ++i)
    if (r.label[i] >= 0 && in_main[i])
      main_part[static_cast<std::size_t>(r.label[i])] = part[i];
  std::array<double, D> x;
  std::vector<std::uint32_t> v;
  for (const auto& piece : strayPieces(r.label, models_->nb, in_main, min_size)) {
    if (part[piece[0]] != main_part[static_cast<std::size_t>(r.label[piece[0]])] ||
        !relocate(piece, x, v, nullptr))
      continue;
    const auto g = static_cast<std::int32_t>(r.guards.size());
    r.guards.push_back(x);
    r.visible.push_back(std::move(v));
    for (const std::uint32_t i : piece)
      r.label[i] = g;
    ++r.piece_guards;
  }
  if (r.piece_guards > 0)
    r.coherence = mainPieces(r.label, models_->nb, in_main);
}

template <int D>
void
StarDecomposer<D>::strayPieceSweeps(DecompositionResult<D>& r,
                                    const std::vector<std::uint32_t>& start,
                                    const std::vector<std::int32_t>& seers) const
{
  // A point outside its label's main piece takes, among the guards that see it, the label most
  // of its neighbours in their own main piece carry; the coherence is measured on the way.
  const Neighbours& nb = models_->nb;
  const std::size_t n = r.label.size(), k = nb.count;
  std::vector<std::int32_t> next(r.label);
  std::vector<std::uint8_t> in_main;
  r.coherence = mainPieces(r.label, nb, in_main);
  for (std::size_t round = 0; round < opt_.coherence_sweeps && r.coherence < 1.0; ++round) {
    std::size_t changed = 0;
#pragma omp parallel for num_threads(threads_) schedule(static) reduction(+ : changed) if (threads_ > 1)
    for (std::int64_t is = 0; is < static_cast<std::int64_t>(n); ++is) {
      const auto i = static_cast<std::size_t>(is);
      next[i] = r.label[i];
      if (r.label[i] < 0 || in_main[i])
        continue;
      std::size_t best_votes = 0;
      std::int32_t best = r.label[i];
      for (std::uint32_t s = start[i]; s < start[i + 1]; ++s) {
        const std::int32_t g = seers[s];
        std::size_t c = 0;
        for (std::size_t j = 0; j < k; ++j) {
          const std::uint32_t o = nb.index[i * k + j];
          c += r.label[o] == g && in_main[o];
        }
        if (c > best_votes) {
          best_votes = c;
          best = g;
        }
      }
      next[i] = best;
      changed += best != r.label[i];
    }
    r.label.swap(next);
    r.relabelled += changed;
    if (changed == 0)
      break;
    r.coherence = mainPieces(r.label, nb, in_main);
  }
}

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

/** Queries of candidate witnesses made ahead of lowerBound(), per sample point: its coarse
 * visible set (coarse indices) and its full one, each when it was made. A query depends on its
 * point alone, so the bound takes them as they are, and the result is the same whether they
 * were made ahead or not. */
template <int D>
struct StarDecomposer<D>::WitnessesAhead {
  struct Sets {
    bool coarse_made = false, full_made = false;
    std::vector<std::uint32_t> coarse, full;
  };
  std::unordered_map<std::uint32_t, Sets> by_point;
  const Sets*
  find(std::uint32_t p) const
  {
    const auto it = by_point.find(p);
    return it == by_point.end() ? nullptr : &it->second;
  }
};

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
    sets.assign(pts.size(), {});
    std::size_t full = 0;
#pragma omp parallel for num_threads(threads_) schedule(dynamic, 1) reduction(+ : full) if (threads_ > 1)
    for (std::int64_t cs = 0; cs < static_cast<std::int64_t>(pts.size()); ++cs) {
      const auto c = static_cast<std::size_t>(cs);
      // (one refused without a full query keeps an empty set, which is refused below)
      full += witnessQuery(*queries_pool_[static_cast<std::size_t>(threadIndex())], pts[c], taken, sets[c]);
    }
    queries_ += full;
    if (queries_pool_[0]->scoresCoarse())
      coarse_queries_ += pts.size();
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

template class StarDecomposer<2>;
template class StarDecomposer<3>;
template class StarDecomposer<4>;

void
pointsNear(const std::vector<std::uint32_t>& nearest, std::size_t ns,
           std::vector<std::uint32_t>& row, std::vector<std::uint32_t>& members)
{
  row.assign(ns + 1, 0);
  for (const auto s : nearest)
    if (s < ns)
      ++row[s + 1];
  for (std::size_t s = 0; s < ns; ++s)
    row[s + 1] += row[s];
  members.resize(row[ns]);
  std::vector<std::uint32_t> fill(row.begin(), row.end() - 1);
  for (std::size_t j = 0; j < nearest.size(); ++j)
    if (nearest[j] < ns)
      members[fill[nearest[j]]++] = static_cast<std::uint32_t>(j);
}

template <int D>
std::vector<std::int32_t>
assignToGuards(const PointData<D>& data,
               double epsilon,
               const std::vector<std::array<double, D>>& guards,
               int threads,
               const std::function<void(std::size_t, std::size_t)>& progress)
{
  const std::size_t n = data.size();
  std::vector<std::int32_t> label(n, -1);
  if (n == 0)
    return label;
  std::vector<double> best(n, std::numeric_limits<double>::infinity());
  EpsilonVisibilityQuery<D> query(data, epsilon);
  threads = std::max(1, threads);
  query.setThreads(threads);
  for (std::size_t g = 0; g < guards.size(); ++g) {
    query.compute(guards[g].data(), QueryMethod::FlatScan);
    const auto& mask = query.visibleMask();
    const std::array<double, D>& x = guards[g];
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(threads)
#endif
    for (std::int64_t ks = 0; ks < static_cast<std::int64_t>(n); ++ks) {
      const std::size_t k = static_cast<std::size_t>(ks);
      if (!mask[k])
        continue;
      const float* p = data.position(data.storageIndex(k));
      double d2 = 0.0;
      for (int j = 0; j < D; ++j) {
        const double d = p[j] - x[j];
        d2 += d * d;
      }
      if (d2 < best[k]) { // ties go to the earlier guard, as in the decomposition
        best[k] = d2;
        label[k] = static_cast<std::int32_t>(g);
      }
    }
    if (progress)
      progress(g + 1, guards.size());
  }
  return label;
}

namespace {

/** The closest guard that sees each of n points, gathered by several threads (guards in
 * parallel, each thread its own best per point) and merged by (distance, guard): the labels do
 * not depend on the threads. */
class ClosestSeers
{
public:
  ClosestSeers(std::size_t n, int threads) : n_(n), best_(static_cast<std::size_t>(threads)), who_(best_.size()) {}
  /** Called once by thread t before its offers. */
  void
  start(std::size_t t)
  {
    best_[t].assign(n_, std::numeric_limits<double>::infinity());
    who_[t].assign(n_, -1);
  }
  /** Thread t found guard g seeing point k at squared distance d2. */
  void
  offer(std::size_t t, std::size_t k, double d2, std::int32_t g)
  {
    if (d2 < best_[t][k] || (d2 == best_[t][k] && g < who_[t][k])) {
      best_[t][k] = d2;
      who_[t][k] = g;
    }
  }
  /** The closest seer per point (-1: none). */
  std::vector<std::int32_t>
  merge() const
  {
    std::vector<std::int32_t> label(n_, -1);
    for (std::size_t k = 0; k < n_; ++k) {
      double d2 = std::numeric_limits<double>::infinity();
      for (std::size_t t = 0; t < best_.size(); ++t)
        if (who_[t][k] >= 0 && (best_[t][k] < d2 || (best_[t][k] == d2 && who_[t][k] < label[k]))) {
          d2 = best_[t][k];
          label[k] = who_[t][k];
        }
    }
    return label;
  }

private:
  std::size_t n_;
  std::vector<std::vector<double>> best_;
  std::vector<std::vector<std::int32_t>> who_;
};

/** The discs of a labelling pass: no inside test, no coherence, no coarse discs; the neighbour
 * lists go once the radii are taken (at 1M points they are 64 MB). */
template <int D>
void
labellingGeometry(const PointData<D>& data, const DecompositionOptions& options, int threads, Geometry<D>& geo)
{
  DecompositionOptions opt = options;
  opt.inside_test = false;
  opt.coherence_sweeps = 0;
  opt.coarse_candidates = false;
  Neighbours nb;
  buildGeometry(data, opt, threads, nb, geo);
}

/** Squared distance from a float point to a guard. */
template <int D>
double
squaredDistance(const float* p, const std::array<double, D>& g)
{
  double d2 = 0.0;
  for (int j = 0; j < D; ++j) {
    const double d = p[j] - g[j];
    d2 += d * d;
  }
  return d2;
}

} // namespace

template <int D>
std::vector<std::int32_t>
assignToGuards(const PointData<D>& data,
               const DecompositionOptions& options,
               const std::vector<std::array<double, D>>& guards,
               const std::function<void(std::size_t, std::size_t)>& progress)
{
  options.validate();
  for (const auto& g : guards)
    for (int j = 0; j < D; ++j)
      if (!std::isfinite(g[j]))
        throw std::invalid_argument("assignToGuards: a guard is not finite");
  const int threads = resolveThreads(options.threads);
  if (options.visibility == VisibilityModel::Epsilon)
    return assignToGuards<D>(data, options.epsilon, guards, threads, progress);
  const std::size_t n = data.size();
  std::vector<std::int32_t> label(n, -1);
  if (n == 0)
    return label;
  Geometry<D> geo;
  labellingGeometry(data, options, threads, geo);
  const int t_count = std::max(1, std::min<int>(threads, static_cast<int>(guards.size())));
  ClosestSeers seers(n, t_count);
  std::size_t done = 0;
#pragma omp parallel num_threads(t_count)
  {
    const auto t = static_cast<std::size_t>(threadIndex());
    seers.start(t);
    DiscQueryHolder<D> q(geo);
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t gs = 0; gs < static_cast<std::int64_t>(guards.size()); ++gs) {
      const auto g = static_cast<std::size_t>(gs);
      q.compute(guards[g].data());
      const auto& mask = q.mask();
      for (std::size_t k = 0; k < n; ++k)
        if (mask[k])
          seers.offer(t, k, squaredDistance<D>(data.position(data.storageIndex(k)), guards[g]),
                      static_cast<std::int32_t>(g));
#pragma omp critical(pcl_astar_assign_progress)
      {
        ++done;
        if (progress)
          progress(done, guards.size());
      }
    }
  }
  return seers.merge();
}

/** assignThroughSubsample's guards for the points no guard sees (label -1): see its
 * documentation. \a row and \a members: the points grouped by their nearest sub point. */
template <int D>
void
addGuardsForUnseen(const DiscModel<D>& discs,
                   DiscVisibilityQuery<D>& q,
                   const std::vector<std::array<double, D>>& guards,
                   const std::vector<std::uint32_t>& row,
                   const std::vector<std::uint32_t>& members,
                   const StridedPoints& points,
                   std::vector<std::int32_t>& label,
                   std::vector<std::array<double, D>>& added,
                   std::size_t max_added)
{
  // The unseen points in index order, each with its touch radius (its nearest sub point's).
  std::vector<std::pair<std::uint32_t, float>> unseen;
  for (std::size_t s = 0; s + 1 < row.size(); ++s)
    for (std::uint32_t k = row[s]; k < row[s + 1]; ++k)
      if (label[members[k]] < 0)
        unseen.emplace_back(members[k], discs.radius(discs.data().storageIndex(s)));
  std::sort(unseen.begin(), unseen.end());
  if (unseen.empty())
    return;
  const std::size_t first = guards.size();
  auto at = [&](std::int32_t l) -> const std::array<double, D>& {
    const auto k = static_cast<std::size_t>(l);
    return k < first ? guards[k] : added[k - first];
  };
  // Guard l, just queried, labels the unseen points it sees and is the closest of to those
  // labelled so far; a label below \a keep (a guard of the decomposition) is never displaced.
  auto offer = [&](std::int32_t l, std::int32_t keep) {
    for (const auto& [i, r] : unseen) {
      const float* pi = points.position(i);
      const std::int32_t now = label[i];
      if (now >= 0 && (now < keep || !(squaredDistance<D>(pi, at(l)) < squaredDistance<D>(pi, at(now)))))
        continue;
      if (q.seesPoint(pi, points.normal(i), r))
        label[i] = l;
    }
  };
  // Each guard again, for these points against all of them: a guard may see a point although it
  // does not see the point's nearest sub point.
  for (std::size_t g = 0; g < first; ++g) {
    q.compute(guards[g].data());
    offer(static_cast<std::int32_t>(g), 0);
  }
  for (const auto& [j, radius] : unseen) {
    if (label[j] >= 0)
      continue;
    if (added.size() >= max_added)
      break;
    const float* p = points.position(j);
    const float* n = points.normal(j);
    double len2 = 0.0;
    for (int c = 0; c < D; ++c)
      len2 += static_cast<double>(n[c]) * n[c];
    const double inv = 1.0 / std::sqrt(len2); // normals are of any length above 0
    std::array<double, D> x;
    for (const double depth : {static_cast<double>(radius), 0.25 * discs.touch() * radius}) {
      for (int c = 0; c < D; ++c)
        x[static_cast<std::size_t>(c)] = p[c] - depth * n[c] * inv;
      q.compute(x.data());
      if (q.seesPoint(p, n, radius))
        break;
    }
    added.push_back(x);
    offer(static_cast<std::int32_t>(first + added.size() - 1), static_cast<std::int32_t>(first));
  }
}

/** assignThroughSubsample's arguments, checked (std::invalid_argument). */
template <int D>
void
checkSubsampleArguments(std::size_t ns,
                        const DecompositionOptions& options,
                        const std::vector<std::array<double, D>>& guards,
                        const std::vector<std::vector<std::uint32_t>>& seen_by,
                        std::size_t m,
                        const std::vector<std::uint32_t>& nearest,
                        const std::vector<std::int32_t>* sub_label)
{
  options.validate();
  if (options.visibility != VisibilityModel::Disc || !Geometry<D>::kSupported)
    throw std::invalid_argument("assignThroughSubsample: disc visibility in 2D or 3D only");
  if (seen_by.size() != guards.size() || nearest.size() != m)
    throw std::invalid_argument("assignThroughSubsample: one visible set per guard and one "
                                "nearest sub point per point are needed");
  for (const auto& g : guards)
    for (int j = 0; j < D; ++j)
      if (!std::isfinite(g[j]))
        throw std::invalid_argument("assignThroughSubsample: a guard is not finite");
  for (const auto s : nearest)
    if (s >= ns && s != kNotLabelled)
      throw std::invalid_argument("assignThroughSubsample: a nearest index is not of sub");
  if (sub_label && (sub_label->size() != ns ||
                    std::any_of(sub_label->begin(), sub_label->end(), [&](std::int32_t l) {
                      return l < -1 || l >= static_cast<std::int32_t>(guards.size());
                    })))
    throw std::invalid_argument("assignThroughSubsample: one label in [-1, guards) per sub "
                                "point is needed");
}

template <int D>
std::vector<std::int32_t>
assignThroughSubsample(const PointData<D>& sub,
                       const DecompositionOptions& options,
                       const std::vector<std::array<double, D>>& guards,
                       const std::vector<std::vector<std::uint32_t>>& seen_by,
                       const StridedPoints& points,
                       std::vector<std::uint32_t> nearest,
                       const std::function<void(std::size_t, std::size_t)>& progress,
                       std::vector<std::array<double, D>>* added,
                       std::size_t max_added,
                       const std::vector<std::int32_t>* sub_label)
{
  const std::size_t m = points.size;
  checkSubsampleArguments<D>(sub.size(), options, guards, seen_by, m, nearest, sub_label);
  std::vector<std::int32_t> label(m, -1);
  if constexpr (Geometry<D>::kSupported) {
    const std::size_t ns = sub.size();
    if (m == 0 || ns == 0 || guards.empty())
      return label;
    const int threads = resolveThreads(options.threads);
    Geometry<D> geo;
    labellingGeometry(sub, options, threads, geo);
    std::vector<std::uint32_t> row, members;
    pointsNear(nearest, ns, row, members);
    nearest.clear(); // the rows hold it now (40 MB at 10M points)
    nearest.shrink_to_fit();
    // Guard by guard, in order, each query on all threads and its tests split over them: a point
    // is tested once per guard (it has one nearest sub point), so its label so far gives the
    // distance to beat, and taking the guards in order keeps ties with the lower guard, as the
    // closest-guard rule. With sub labels, the guard of the point's nearest sub point wins
    // whenever it sees the point, and is never displaced.
    DiscVisibilityQuery<D> q(*geo.disc);
    q.setThreads(threads);
    for (std::size_t g = 0; g < guards.size(); ++g) {
      q.compute(guards[g].data());
      const auto& seen = seen_by[g];
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads) if (threads > 1)
      for (std::int64_t ks = 0; ks < static_cast<std::int64_t>(seen.size()); ++ks) {
        const std::uint32_t s = seen[static_cast<std::size_t>(ks)];
        if (s >= ns)
          continue;
        const double radius = geo.disc->radius(sub.storageIndex(s));
        const std::int32_t own = sub_label ? (*sub_label)[s] : -1;
        const bool preferred = own == static_cast<std::int32_t>(g);
        for (std::uint32_t k = row[s]; k < row[s + 1]; ++k) {
          const std::uint32_t j = members[k];
          const float* p = points.position(j);
          if (own >= 0 && label[j] == own)
            continue; // its sub point's guard sees it
          // The distance first: a guard no closer than one that sees the point already needs
          // no visibility test.
          if (!preferred && label[j] >= 0 &&
              !(squaredDistance<D>(p, guards[g]) <
                squaredDistance<D>(p, guards[static_cast<std::size_t>(label[j])])))
            continue;
          if (q.seesPoint(p, points.normal(j), radius))
            label[j] = static_cast<std::int32_t>(g);
        }
      }
      if (progress)
        progress(g + 1, guards.size());
    }
    if (added)
      addGuardsForUnseen<D>(*geo.disc, q, guards, row, members, points, label, *added, max_added);
  }
  return label;
}

template std::vector<std::int32_t>
assignThroughSubsample<2>(const PointData<2>&, const DecompositionOptions&,
                          const std::vector<std::array<double, 2>>&,
                          const std::vector<std::vector<std::uint32_t>>&, const StridedPoints&,
                          std::vector<std::uint32_t>,
                          const std::function<void(std::size_t, std::size_t)>&,
                          std::vector<std::array<double, 2>>*, std::size_t,
                          const std::vector<std::int32_t>*);
template std::vector<std::int32_t>
assignThroughSubsample<3>(const PointData<3>&, const DecompositionOptions&,
                          const std::vector<std::array<double, 3>>&,
                          const std::vector<std::vector<std::uint32_t>>&, const StridedPoints&,
                          std::vector<std::uint32_t>,
                          const std::function<void(std::size_t, std::size_t)>&,
                          std::vector<std::array<double, 3>>*, std::size_t,
                          const std::vector<std::int32_t>*);
template std::vector<std::int32_t>
assignThroughSubsample<4>(const PointData<4>&, const DecompositionOptions&,
                          const std::vector<std::array<double, 4>>&,
                          const std::vector<std::vector<std::uint32_t>>&, const StridedPoints&,
                          std::vector<std::uint32_t>,
                          const std::function<void(std::size_t, std::size_t)>&,
                          std::vector<std::array<double, 4>>*, std::size_t,
                          const std::vector<std::int32_t>*);

template std::vector<std::int32_t>
assignToGuards<2>(const PointData<2>&, const DecompositionOptions&,
                  const std::vector<std::array<double, 2>>&,
                  const std::function<void(std::size_t, std::size_t)>&);
template std::vector<std::int32_t>
assignToGuards<3>(const PointData<3>&, const DecompositionOptions&,
                  const std::vector<std::array<double, 3>>&,
                  const std::function<void(std::size_t, std::size_t)>&);
template std::vector<std::int32_t>
assignToGuards<4>(const PointData<4>&, const DecompositionOptions&,
                  const std::vector<std::array<double, 4>>&,
                  const std::function<void(std::size_t, std::size_t)>&);

template std::vector<std::int32_t>
assignToGuards<2>(const PointData<2>&, double, const std::vector<std::array<double, 2>>&, int,
                  const std::function<void(std::size_t, std::size_t)>&);
template std::vector<std::int32_t>
assignToGuards<3>(const PointData<3>&, double, const std::vector<std::array<double, 3>>&, int,
                  const std::function<void(std::size_t, std::size_t)>&);
template std::vector<std::int32_t>
assignToGuards<4>(const PointData<4>&, double, const std::vector<std::array<double, 4>>&, int,
                  const std::function<void(std::size_t, std::size_t)>&);

} // namespace core
} // namespace pcl_astar
