/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Step 5: components as connected patches. Labels grow from the guards over the k-NN
 * graph through the points each guard sees (Dijkstra, many fronts), pockets are bridged,
 * and points off their label's main piece join a neighbouring one whose guard sees them;
 * a large stray piece gets a guard of its own.
 */
#include "internal.h"

namespace pcl_astar {
namespace core {

namespace {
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

} // namespace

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

#define PCL_ASTAR_INSTANTIATE_HERE(D) \
  template void StarDecomposer<D>::growFromGuards(DecompositionResult<D>& r, const std::vector<std::uint32_t>& start, const std::vector<std::int32_t>& seers) const; \
  template void StarDecomposer<D>::coherentLabels(DecompositionResult<D>& r) const; \
  template void StarDecomposer<D>::guardStrayPieces(DecompositionResult<D>& r); \
  template void StarDecomposer<D>::strayPieceSweeps(DecompositionResult<D>& r, const std::vector<std::uint32_t>& start, const std::vector<std::int32_t>& seers) const;
PCL_ASTAR_FOR_EACH_DIMENSION(PCL_ASTAR_INSTANTIATE_HERE)
#undef PCL_ASTAR_INSTANTIATE_HERE

} // namespace core
} // namespace pcl_astar
