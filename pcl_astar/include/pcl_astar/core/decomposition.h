/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The A* decomposition (StarDecomposer: Lien 2007, Algorithm 6.1 with its expansion, refinement,
 * coherent labels and lower bound) and the labelling of points by guards outside the loop. Its
 * options are in decomposition_options.h; the bodies in src/decomposition/, a file per stage.
 */
#pragma once

#include <pcl_astar/core/decomposition_options.h>
#include <pcl_astar/core/disc_visibility.h>
#include <pcl_astar/core/kernel.h>
#include <pcl_astar/core/visibility.h>
#include <pcl_astar/core/winding_number.h>
#include <pcl_astar/pcl_astar_core_export.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <iterator>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace pcl_astar {
namespace core {

/** \brief The counters and timings of a decomposition: what the loop, the refinement, the
 * coherent labels and the lower bound did. Part of what StarDecomposer::run() finds
 * (DecompositionResult), and passed on as they are by pcl::StarDecomposition
 * (pcl_astar::StarDecompositionStatistics). */
struct DecompositionCounters {
  /** Seed points not seen from their usual start just inside them, for which a closer start
   * or the point itself was used. */
  std::size_t unguardable = 0;
  /** Guards the loop placed, before the refinement removed any. */
  std::size_t guards_placed = 0;
  /** Pool candidates whose visible sets the cover refinement computed on the full model (besides
   * the loop's guards): with coarse discs, those the coarse covers picked. */
  std::size_t pool = 0;
  /** Pool candidates evaluated at all (with coarse discs, scored on them), at most the pool
   * size. */
  std::size_t pool_scored = 0;
  /** With a refinement: a lower bound on any cover drawn from the refinement's candidates (the
   * loop's guards, and the cover's pool), under the visibility model (packingBound). A bound
   * relative to that pool, not to every location in the shape; 0 without a refinement. */
  std::size_t pool_bound = 0;
  /** With Refinement::Exact: the integer program's lower bound on any cover drawn from the same
   * candidates (its linear relaxation and branching; equal to the guards when proven optimal),
   * relative to that pool like pool_bound and never below it; 0 otherwise, and when candidates
   * not decidedly inside were set aside (then the program saw only part of the pool). */
  std::size_t cover_bound = 0;
  /** With Refinement::Exact: the cover was proven the smallest the pool allows. */
  bool cover_optimal = false;
  /** Greedy lower bound on the number of guards: sample points with pairwise disjoint visible
   * sets (Section 7). 0 when not computed. */
  std::size_t lower_bound = 0;
  std::size_t queries = 0;          ///< visibility queries run (on the full model)
  std::size_t coarse_queries = 0;   ///< expansion scores on the coarse discs (coarse_candidates)
  std::size_t kernels = 0;          ///< kernels computed
  std::size_t kernel_failures = 0;  ///< kernels Qhull could not compute (expansion stopped)
  std::size_t expansion_rounds = 0; ///< rounds that moved a guard
  /** Guards the winding number puts outside the shape (counted on closed surfaces only, see
   * DecompositionOptions::inside_test). */
  std::size_t guards_outside = 0;
  /** Guards the inside test cannot place inside or outside (within half a spacing of the
   * surface, or where the winding number is near 1/2): each labels only points no other guard
   * sees. */
  std::size_t guards_undecided = 0;
  /** Undecided guards moved to a location decidedly inside that sees the points they kept. */
  std::size_t relocated = 0;
  /** Guards added for stray pieces of components (DecompositionOptions::piece_guards), not
   * needed for coverage. */
  std::size_t piece_guards = 0;
  /** Points left uncovered because only an undecided guard saw them, and it was dropped: samples
   * whose normals point against their neighbours' (DecompositionOptions::keep_undecided_guards
   * false, the default); they lower the coverage. */
  std::size_t uncovered_undecided = 0;
  /** Candidate guards (starts or expansion moves) refused as outside the shape. */
  std::size_t refused_outside = 0;
  /** Labels changed by the coherence sweeps. */
  std::size_t relabelled = 0;
  /** Fraction of the labelled points that lie in the largest connected piece of their
   * component (pieces: the k-nearest-neighbour graph restricted to one label); 1 is perfectly
   * coherent. -1 when not measured (no box tree). */
  double coherence = -1.0;
  double seconds_guards = 0.0; ///< placing and expanding the guards
  double seconds_refine = 0.0; ///< the refinement (pool, cover, prune)
  /** The coherent labels: the coherence sweeps and the stray pieces' guards (the closest-guard
   * assignment itself is kept up to date while the guards are placed). */
  double seconds_assign = 0.0;
  double seconds_lower_bound = 0.0; ///< the lower bound
};

/** \brief What StarDecomposer::run() found, in the indices of its PointData input: the
 * components and their guards, and the counters and timings (DecompositionCounters). */
template <int D>
struct DecompositionResult : DecompositionCounters {
  /** The guards, one per component. */
  std::vector<std::array<double, D>> guards;
  /** Per guard, the input indices (ascending) of the points visible from it under the
   * visibility model. On closed surfaces, a guard the inside test cannot place decidedly inside
   * (within half a spacing of the surface) keeps only the points no decidedly inside guard
   * sees: it labels only what nothing else can. */
  std::vector<std::vector<std::uint32_t>> visible;
  /** Per input point, its component (the closest guard that sees it), -1 when none does. */
  std::vector<std::int32_t> label;
  /** Points seen by some guard. */
  std::size_t covered = 0;
  /** covered / points. */
  double coverage = 0.0;
  /** The lower bound's witnesses: points no two of which one guard sees. */
  std::vector<std::uint32_t> lower_bound_points;
  /** Per guard, where the inside test places it (empty when it did not run: inside_test off,
   * or not a closed surface). */
  std::vector<Inside> guard_inside;
};

/** \brief The A* decomposition (Lien 2007, Algorithm 6.1) on PCL-free arrays, in dimension D.
 *
 * Repeat: a random point p not yet seen; a guard just inside p; its epsilon-visible set; its
 * expansion through the kernel; until the requested coverage. Then every point goes to the
 * closest guard that sees it. Deterministic for a seed, whatever the thread count: random
 * choices are made on one thread, candidate queries run in parallel and are reduced in
 * candidate order.
 */
template <int D>
class PCL_ASTAR_CORE_EXPORTS StarDecomposer
{
public:
  /** \throws std::invalid_argument on invalid options */
  StarDecomposer(const PointData<D>& data, const DecompositionOptions& options);
  ~StarDecomposer();
  StarDecomposer(const StarDecomposer&) = delete; ///< holds pointers into itself
  StarDecomposer&
  operator=(const StarDecomposer&) = delete; ///< holds pointers into itself

  /** \brief Run the decomposition (Algorithm 6.1, then the lower bound). */
  DecompositionResult<D>
  run();

  /** No point. */
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);

  /** Expand a guard x with visible set (input indices) v; returns the final guard and set.
   * The set's size never decreases, and a move is taken only if the new set still holds the
   * point \a required (the guard's seed, so that every guard covers its seed; kNone: none).
   * By Lemma 5.3 a kernel point sees all of v; with epsilon-visibility a back point near the
   * new guard can still hide some of it, which is why this is checked. Exposed for tests. */
  void
  expand(std::array<double, D>& x,
         std::vector<std::uint32_t>& v,
         std::uint64_t& rng_state,
         std::size_t required = kNone);

  /** Visibility queries run so far. */
  std::size_t
  queries() const
  {
    return queries_;
  }

private:
  /** A visibility query of the chosen model (one per thread, queries_pool_). */
  struct Viewer;
  /** What one run() carries from step to step. */
  struct RunState {
    std::uint64_t rng = 1;
    std::vector<std::uint8_t> seen;     ///< covered, or given up as a seed
    std::vector<double> best_d2;        ///< squared distance to the closest guard that sees it
    std::vector<std::uint32_t> pool;    ///< seed candidates (seen ones removed lazily)
    /** SeedOrder::Farthest: squared distance to the nearest guard placed (before the first:
     * to the centroid). */
    std::vector<double> guard_d2;
  };
  /** The state at the loop's start: nothing seen, every point a seed candidate. */
  void
  startRun(RunState& state) const;
  /** Steps 1 to 3, until the requested coverage: the loop's guards, sets and labels in r. */
  void
  placeGuards(DecompositionResult<D>& r);
  /** Step 3's expansion of a new guard (with hybrid_, scored by epsilon and confirmed). */
  void
  expandGuard(std::array<double, D>& x, std::vector<std::uint32_t>& v, RunState& state, std::uint32_t seed_point);
  /** r.guard_inside, guards_outside and guards_undecided by the winding number. */
  void
  classifyGuards(DecompositionResult<D>& r) const;
  /** Step 1: a point not yet seen (random, or farthest from the guards); false when none is
   * left. */
  bool
  pickSeed(RunState& state, std::uint32_t& seed_point) const;
  /** SeedOrder::Farthest: state.guard_d2 at its start (the centroid's), or after guard x. */
  void
  farthestFrom(RunState& state, const double* x) const;
  /** Step 2: a start just inside the seed that sees it, and its visible set. */
  bool
  startGuard(std::uint32_t seed_point,
             std::array<double, D>& x,
             std::vector<std::uint32_t>& v,
             std::size_t& unguardable);
  /** Step 2, first try: two neighbour distances inside the seed, where the winding number
   * decides (closed surfaces only); true when that start is inside and sees the seed. */
  bool
  deepStart(std::uint32_t seed_point, std::array<double, D>& x, std::vector<std::uint32_t>& v);
  /** Step 2, medial try: the centre of the inward shrinking ball below the seed; true when the
   * winding number puts it inside and it sees the seed. */
  bool
  medialStart(std::uint32_t seed_point, std::array<double, D>& x, std::vector<std::uint32_t>& v);
  /** Whether a start whose set the query \a q just computed into \a v may be taken: it sees its
   * seed, and its nearest sample is not a back point (a wall was crossed). */
  bool
  seesSeed(const Viewer& q, std::uint32_t seed, const std::vector<std::uint32_t>& v) const;
  /** The inner medial point below input point \a i into \a x; false when there is none. */
  bool
  medialPoint(std::uint32_t i, std::array<double, D>& x, std::vector<std::pair<float, std::uint32_t>>& scratch) const;
  /** Step 4b (refinement): prune the guards, or pool and cover, then prune; the labels are
   * recomputed as the closest guard that sees each point. */
  void
  refine(DecompositionResult<D>& r);
  /** Per candidate location of the refinement, whether the inside test cannot place it
   * decidedly inside (closed surfaces with the winding number only; else none is). */
  std::vector<std::uint8_t>
  untrustedOf(const std::vector<std::array<double, D>>& where) const;
  /** Step 4c: a guard not decidedly inside (inside() not Yes) keeps, of its visible set, only
   * the points no guard decidedly inside sees, so that it labels only what nothing else can;
   * the labels are then recomputed (closed surfaces with the winding number only). Such a
   * guard sits within half a spacing of the surface, where the discs beside it are shrunk and
   * the winding number cannot tell inside from outside: on david one such guard, in a
   * crumpled fold, lay outside the mesh and took 599 points, 0.5% of them truly seen. Such a
   * guard is then moved, when it can be, to a location decidedly inside that sees what it
   * kept (relocate), or else replaced by two such locations: the one found that sees the most
   * of it, and one that sees the rest. */
  void
  trimUntrusted(DecompositionResult<D>& r);
  /** Whether sample \a i's normal points against (negative dot product) those of most of its 8
   * nearest neighbours. */
  bool
  againstNeighbours(std::uint32_t i) const;
  /** For trimUntrusted: a location decidedly inside that sees all of \a keep (a guard's trimmed
   * set), from the medial and deep starts of keep's points and of their nearest neighbours (at
   * most 16 queries), else from 32 sample points spread over the first 4,096 points of the
   * 8-NN graph's rings about them (at most 32 more); its visible set in \a v. False when none
   * was found. */
  /** trimUntrusted's moves: each guard flagged in \a untrusted that kept points is moved inside
   * (relocate), or replaced by two guards (the second appended); moved ones are unflagged. */
  void
  moveInside(DecompositionResult<D>& r, std::vector<std::uint8_t>& untrusted);
  struct Relocation;
  bool
  relocate(const std::vector<std::uint32_t>& keep,
           std::array<double, D>& x,
           std::vector<std::uint32_t>& v,
           Relocation* partial);
  /** The location tried by relocate that saw the most of the kept points (when none saw all). */
  struct Relocation {
    std::size_t seen = 0;
    std::array<double, D> x{};
    std::vector<std::uint32_t> v;
  };
  /** relocate's tries from the sample points \a from, at most \a max_queries queries; the best
   * partial one in \a partial (when not null). */
  bool
  relocateFrom(const std::vector<std::uint32_t>& from,
               const std::vector<std::uint32_t>& keep,
               std::size_t max_queries,
               std::array<double, D>& x,
               std::vector<std::uint32_t>& v,
               Relocation* partial);
  /** The pool of the cover: medial points of samples spread along the tree and their visible
   * sets, appended to \a where and \a sets (the loop's guards, \a need the points to cover);
   * returns how many candidates were evaluated (with coarse discs, scored before the pick). */
  std::size_t
  poolCandidates(std::vector<std::array<double, D>>& where,
                 std::vector<std::vector<std::uint32_t>>& sets,
                 const std::vector<std::uint8_t>& need,
                 std::chrono::steady_clock::time_point t0);
  /** poolCandidates' batch pts[b0 + c], in parallel: medial points, sets, oks; the queries run. */
  std::size_t
  queryPoolBatch(const std::vector<std::uint32_t>& pts,
                 std::size_t b0,
                 bool coarse,
                 std::vector<std::array<double, D>>& x,
                 std::vector<std::vector<std::uint32_t>>& v,
                 std::vector<std::uint8_t>& ok);
  /** With coarse discs: of the pool candidates \a px (coarse sets \a pv, sample points \a pp),
   * keeps only those a cover of the coarse points chooses beside the loop's guards
   * (\a guard_sets), with their sets recomputed on the full model (and seeing their sample). */
  void
  pickFromCoarse(const std::vector<std::vector<std::uint32_t>>& guard_sets,
                 const std::vector<std::uint8_t>& need,
                 std::vector<std::array<double, D>>& px,
                 std::vector<std::vector<std::uint32_t>>& pv,
                 std::vector<std::uint32_t>& pp);
  /** Every point's label: the closest guard of \a r that sees it (ties: the lower guard). */
  void
  closestLabels(DecompositionResult<D>& r) const;
  /** Step 4: the guard and its set join the result; its points are covered and assigned. */
  void
  accept(const std::array<double, D>& x,
         std::vector<std::uint32_t>&& v,
         RunState& state,
         DecompositionResult<D>& r) const;
  /** Step 5a: components grown from their guards over the k-NN graph, through seen points,
   * and pockets of unreached points bridged to a guard that sees them. */
  void
  growFromGuards(DecompositionResult<D>& r,
                 const std::vector<std::uint32_t>& start,
                 const std::vector<std::int32_t>& seers) const;
  /** Step 5: among the guards that see each point, the label of most of its neighbours. */
  void
  coherentLabels(DecompositionResult<D>& r) const;
  /** After coherentLabels: a stray piece of at least piece_guards of the points gets a guard
   * of its own, decidedly inside, that sees all of it (relocate), when one is found. */
  void
  guardStrayPieces(DecompositionResult<D>& r);
  /** Step 5b: points outside their label's main piece join a neighbouring main piece whose
   * guard sees them; sets the coherence. */
  void
  strayPieceSweeps(DecompositionResult<D>& r,
                   const std::vector<std::uint32_t>& start,
                   const std::vector<std::int32_t>& seers) const;
  /** Steps 5 and 6: coherentLabels() beside lowerBound(), then guardStrayPieces() (and the
   * bound again when that added a guard). */
  void
  labelsAndBound(DecompositionResult<D>& r);
  /** Step 6: the greedy lower bound (Section 7). */
  void
  lowerBound(DecompositionResult<D>& r);
  /** lowerBound()'s queries of the candidate witnesses \a pts, in parallel, into \a sets (an
   * empty set for one refused unqueried), counted. */
  void
  witnessBatch(const std::vector<std::uint32_t>& pts,
               const std::vector<std::uint8_t>& taken,
               std::vector<std::vector<std::uint32_t>>& sets);
  /** Whether \a q, from \a y, sees on its coarse discs a point that \a taken marks. */
  bool
  coarseSeesTaken(Viewer& q, const double* y, const std::vector<std::uint8_t>& taken) const;
  /** Whether coarse points \a seen (coarse indices) hold a point that \a taken marks. */
  bool
  anyTaken(const std::vector<std::uint32_t>& seen, const std::vector<std::uint8_t>& taken) const;
  /** lowerBound()'s query of candidate witness \a p on \a q: false when refused unqueried,
   * else its visible set in \a set (made ahead by witnessesAhead(), when it was). */
  bool
  witnessQuery(Viewer& q, std::uint32_t p, const std::vector<std::uint8_t>& taken,
               std::vector<std::uint32_t>& set) const;
  /** lowerBound()'s viewpoint for candidate witness \a p: just inside it. */
  void
  witnessViewpoint(std::uint32_t p, double* y) const;
  /** The lower bound's candidate witnesses queried ahead of it, while the refinement's cover is
   * solved on another thread, until \a stop; kept in ahead_ for lowerBound(). */
  struct WitnessesAhead;
  void
  witnessesAhead(const std::atomic<bool>& stop);
  /** Every point, the least seen first (\a seers: per point, how many candidates see it). */
  void
  witnessOrder(const std::vector<std::uint32_t>& seers, std::vector<std::uint32_t>& order) const;
  /** Candidate guards of one expansion round: kernel vertices pulled toward its interior. */
  void
  kernelCandidates(const Kernel<D>& k,
                   std::uint64_t& rng,
                   std::vector<std::array<double, D>>& candidates) const;
  /** The visible set of \a x from the main thread's query. */
  std::size_t
  visibleSet(const double* x, std::vector<std::uint32_t>& out);
  /** Without coarse scores: after evaluate() sized \a candidates, the move of (x, v) to the
   * one that sees the most (its set taken from the thread that computed it); false, and no
   * move, when none sees more than v. */
  bool
  moveToBest(const std::vector<std::array<double, D>>& candidates,
             const std::vector<std::size_t>& sizes,
             std::array<double, D>& x,
             std::vector<std::uint32_t>& v);
  /** Sizes of the visible sets of the candidates, computed in parallel. */
  void
  evaluate(const std::vector<std::array<double, D>>& candidates,
           std::size_t required,
           std::vector<std::size_t>& sizes);

  /** The constructor's queries: one per thread of the chosen model (fewer with a tiny epsilon,
   * so that their bucket minima stay within budget). */
  void
  makeQueries();
  /** The constructor's bounding box, kernel clipping box and diagonal, and the positions and
   * normals in input order. */
  void
  measureBox();

  const PointData<D>& data_;
  DecompositionOptions opt_;
  int threads_ = 1;
  /** What the disc model and the inside test are built from: neighbours, discs, winding number. */
  struct Models;
  std::unique_ptr<Models> models_;
  std::vector<std::unique_ptr<Viewer>> queries_pool_; ///< one per thread
  std::size_t refused_outside_ = 0;
  std::vector<std::pair<float, std::uint32_t>> ball_scratch_; ///< the main thread's inwardBall
  /** The bounds' candidate witnesses, the least seen first (witnessOrder), set by the
   * refinement or by lowerBound. */
  std::vector<std::uint32_t> witness_order_;
  std::unique_ptr<WitnessesAhead> ahead_; ///< witnessesAhead()'s queries (null: none)
  bool hybrid_ = false;            ///< disc visibility with epsilon candidates
  std::size_t hybrid_reverts_ = 0; ///< moves undone because discs saw less
  /** Whether the inside test refuses \a x: outside the shape, or (\a strict, for expansion
   * moves, which should go deeper than a start) too near the surface to tell. */
  bool
  outside(const double* x, bool strict) const;
  /** Where \a x is (closed surfaces with the winding number only): the winding number's
   * classification, except that a location nearer its nearest sample than half that sample's
   * 8th-neighbour distance (the spacing) is Undecided when a sample within a spacing of it has
   * it in front of its tangent plane. The winding number alone is not to be trusted there: on
   * david a guard 0.17 spacings from a crumpled fold had w >= 3/4 and lay outside the mesh,
   * seeing 0.4% of its component; a sample of the fold's other wall faced it. (Undecided for
   * every location so near the surface cost armadillo 6 guards.) */
  Inside
  inside(const double* x) const;
  /** The refinement's cover of \a need (greedy, then swapPairs) from the candidates decidedly
   * inside first; those \a untrusted marks (inside() not Yes: starts left near the surface,
   * where neither the winding number nor the discs next to the guard can be trusted) only
   * cover what the others cannot. \a sets is restored before returning. */
  std::vector<std::size_t>
  coverTrustedFirst(std::vector<std::vector<std::uint32_t>>& sets,
                    const std::vector<std::uint8_t>& untrusted,
                    const std::vector<std::uint8_t>& need,
                    DecompositionResult<D>& r,
                    std::chrono::steady_clock::time_point t0) const;
  /** refine(): the bounds' witness_order_ and the packing bound of \a sets over \a need. */
  std::size_t
  poolBound(const std::vector<std::vector<std::uint32_t>>& sets,
            const std::vector<std::uint8_t>& need);
  /** refine(): coverTrustedFirst() beside poolBound() and witnessesAhead(); returns the cover. */
  std::vector<std::size_t>
  coverBesideBounds(std::vector<std::vector<std::uint32_t>>& sets,
                    const std::vector<std::uint8_t>& untrusted,
                    const std::vector<std::uint8_t>& need,
                    DecompositionResult<D>& r,
                    std::chrono::steady_clock::time_point t0);
  /** The smallest greedy cover of \a need (smallestCover); with Refinement::Exact, improved by
   * exactCover within the budget left since \a t0, its bound and optimality in \a r when
   * \a whole_pool (no candidate set aside). */
  std::vector<std::size_t>
  coverOf(const std::vector<std::vector<std::uint32_t>>& sets,
          const std::vector<std::uint8_t>& need,
          bool whole_pool,
          DecompositionResult<D>& r,
          std::chrono::steady_clock::time_point t0) const;
  struct ThreadBest {
    std::size_t size = 0;
    std::size_t candidate = static_cast<std::size_t>(-1);
    std::vector<std::uint32_t> set;
  };
  std::vector<ThreadBest> thread_best_;
  std::array<double, D> lo_{}, hi_{}, clip_lo_{}, clip_hi_{};
  double diagonal_ = 0.0;
  std::size_t queries_ = 0, kernels_ = 0, kernel_failures_ = 0, rounds_ = 0, coarse_queries_ = 0;
  /** The full model's disc radius of input point \a i (0 without discs). */
  double
  requiredRadius(std::size_t i) const;
  /** One coarse query of the main thread at \a x: the coarse points it sees. */
  std::size_t
  coarseSize(const double* x);
  /** After evaluate() scored \a candidates on the coarse discs: the best one (the second best
   * too, when the best fails) queried on the full model; moves (x, v) there, and sets
   * \a coarse_now to its score, when it sees more than v, keeps \a required and has no back
   * point nearest. False when no move was made. */
  bool
  coarseMove(const std::vector<std::array<double, D>>& candidates,
             const std::vector<std::size_t>& sizes,
             std::size_t required,
             std::array<double, D>& x,
             std::vector<std::uint32_t>& v,
             std::size_t& coarse_now);
  // Positions and normals in input order: PointData's own arrays without a tree, else a copy
  // (the tree stores them in its order).
  const float* pos_ = nullptr;
  const float* nrm_ = nullptr;
  std::vector<float> input_order_pos_, input_order_nrm_;
};

extern template class StarDecomposer<2>;
extern template class StarDecomposer<3>;
extern template class StarDecomposer<4>;

/** \brief Label the points of \a data (input order) by the closest of \a guards that
 * epsilon-sees each, the assignment rule of the decomposition; -1 when no guard sees a point.
 * Used to label a dense cloud from a decomposition of a subsample of it.
 * \param threads threads of each flat-scan query (at least 1)
 * \param progress optional, called after each guard with (guards done, guards)
 * \throws std::invalid_argument for an epsilon outside (0, pi/2] or a non-finite guard */
template <int D>
PCL_ASTAR_CORE_EXPORTS std::vector<std::int32_t>
assignToGuards(const PointData<D>& data,
               double epsilon,
               const std::vector<std::array<double, D>>& guards,
               int threads = 1,
               const std::function<void(std::size_t, std::size_t)>& progress = {});

/** \brief Label the points of \a data (input order) by the closest of \a guards that sees each
 * under the visibility model of \a options (its visibility, epsilon, disc_scale, disc_touch
 * and threads): the assignment rule of the decomposition, without its coherence sweeps. -1
 * when no guard sees a point. The same labels for any thread count.
 * \throws std::invalid_argument on invalid options, a non-finite guard, or disc visibility on
 * data without its box tree or in dimension 4 */
template <int D>
PCL_ASTAR_CORE_EXPORTS std::vector<std::int32_t>
assignToGuards(const PointData<D>& data,
               const DecompositionOptions& options,
               const std::vector<std::array<double, D>>& guards,
               const std::function<void(std::size_t, std::size_t)>& progress = {});

/** \brief Indices grouped by a key: for each key s below \a ns, the indices j with
 * nearest[j] == s, ascending, as compressed rows members[row[s] .. row[s + 1]); indices whose
 * key is ns or more are left out. */
PCL_ASTAR_CORE_EXPORTS void
pointsNear(const std::vector<std::uint32_t>& nearest, std::size_t ns,
           std::vector<std::uint32_t>& row, std::vector<std::uint32_t>& members);

/** \brief Points read where they lie, in the records of a point cloud: point j's D coordinates
 * start at positions + j * position_stride and its normal's at normals + j * normal_stride
 * (strides in floats: D for plain arrays, sizeof(PointT) / sizeof(float) for a
 * pcl::PointCloud's points). No copy of a large cloud is needed to label it. */
struct StridedPoints {
  const float* positions = nullptr; ///< point 0's first coordinate
  std::size_t position_stride = 0;  ///< floats from one point's coordinates to the next's
  const float* normals = nullptr;   ///< point 0's normal's first component
  std::size_t normal_stride = 0;    ///< floats from one normal to the next
  std::size_t size = 0;             ///< number of points

  /** Point j's D coordinates. */
  const float*
  position(std::size_t j) const
  {
    return positions + j * position_stride;
  }
  /** Point j's normal (D components). */
  const float*
  normal(std::size_t j) const
  {
    return normals + j * normal_stride;
  }
};

/** assignThroughSubsample's nearest index of a point not to be labelled (an invalid point). */
constexpr std::uint32_t kNotLabelled = 0xffffffffu;

/** \brief Label a denser sampling of the same surface through a decomposition of \a sub (its
 * subsample): each of \a points (its normal of any length above 0) is tested, under the disc
 * model of \a sub (options' disc_scale and disc_touch), only against the guards that see its
 * nearest point of sub, \a nearest[j] (an input index of sub; kNotLabelled: leave the point
 * out; moved in, it is freed once grouped); the label is the closest of those that sees it,
 * -1 when none does.
 *
 * \a seen_by lists per guard the input indices of sub it sees. One query per guard over sub's
 * points (not over all the points), and a depth test per point and candidate guard nearer than
 * the closest that sees it so far: 10M points labelled from a 1M-point subsample in a few
 * seconds, where a query per guard over all of them took 39 s and 2.7 GB. The touch slack of a
 * point is that of its nearest sub point's disc. The same labels for any thread count.
 *
 * With \a added (not null), the points no guard sees are tested against every guard (a guard
 * may see a point and not its nearest sub point: one more query per guard), then those still
 * unseen get guards of their own, appended to \a added and labelled guards.size() + k: each
 * such point in index order, unless one added
 * before sees it, gets a guard one disc radius below it along its normal (a quarter of the
 * touch slack below it when that one does not see it, where the point is seen by the rule);
 * every added guard labels the points no guard of \a guards sees that it sees and is the
 * closest of the added ones to. At most \a max_added are added (the rest stay -1).
 *
 * With \a sub_label (per input index of sub, the guard whose component holds it, -1: none),
 * a point takes the guard of its nearest sub point whenever that guard sees it, so that the
 * dense labels keep the subsample's coherent components; the closest rule decides only for
 * the others.
 * \throws std::invalid_argument without disc visibility, in dimension 4, or for lists of
 * another size */
template <int D>
PCL_ASTAR_CORE_EXPORTS std::vector<std::int32_t>
assignThroughSubsample(const PointData<D>& sub,
                       const DecompositionOptions& options,
                       const std::vector<std::array<double, D>>& guards,
                       const std::vector<std::vector<std::uint32_t>>& seen_by,
                       const StridedPoints& points,
                       std::vector<std::uint32_t> nearest,
                       const std::function<void(std::size_t, std::size_t)>& progress = {},
                       std::vector<std::array<double, D>>* added = nullptr,
                       std::size_t max_added = 0,
                       const std::vector<std::int32_t>* sub_label = nullptr);

/** splitmix64: the one random generator of the decomposition (portable, seedable). */
inline std::uint64_t
nextRandom(std::uint64_t& state)
{
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/** Uniform integer in [0, n). */
inline std::uint64_t
randomBelow(std::uint64_t& state, std::uint64_t n)
{
  return n == 0 ? 0 : nextRandom(state) % n;
}

} // namespace core
} // namespace pcl_astar
