/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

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

/** Guard expansion (Lien 2007, Section 5.3). */
enum class Expansion {
  None,    ///< keep the random guard (the paper's "no expansion")
  Limited, ///< A*-EXPAND2 (Algorithm 5.3): log2|K| random kernel vertices, stop below |P|/c gain
  Full     ///< A*-EXPAND (Algorithm 5.2): every kernel vertex, while the visible set grows
};

/** Which visibility a decomposition (and its assignment) uses. */
enum class VisibilityModel {
  /** Disc (splat) visibility (DiscVisibilityQuery): each sample an oriented disc sized from
   * its local spacing. Measured closer to exact visibility than epsilon-visibility on every
   * shared model (docs/benchmarks.md); 2D and 3D. */
  Disc,
  /** The paper's epsilon-visibility (EpsilonVisibilityQuery, Lien 2007, Definition 3.7). */
  Epsilon
};

/** Where a new guard starts, below its random seed point p (the paper: "inside", no more). */
enum class Start {
  /** guard_offset of the diagonal inside p, along -n_p (closer, down to p itself, when that
   * does not see p). */
  Surface,
  /** Two neighbour distances inside p, where the winding number decides inside or outside;
   * taken when it says inside and the start sees p, else Surface. */
  Deep,
  /** At the centre of the inward shrinking ball below p (inwardBall: its inner medial point),
   * taken when the winding number says inside and it sees p; else Deep. The reference
   * experiment of docs/decomposition.md: starts at half the inward depth need about half the
   * guards of shallow ones. */
  Medial
};

/** How the loop picks its seed points and the limited expansion its kernel vertices. */
enum class SeedOrder {
  /** The paper: a random point not yet seen, log2 |K| random kernel vertices; the count of
   * guards then depends on the seed (docs/benchmarks.md: up to 30% apart over 10 seeds). */
  Random,
  /** Farthest-point order: the point not yet seen farthest from the guards placed so far (the
   * first: the point farthest from the centroid), and the kernel vertices each farthest from
   * the interior point and those already taken. Ties go to the lower input index. The loop,
   * and so the guards, no longer depend on the seed (only the lower bound's witnesses do). */
  Farthest
};

/** What is done with the guards once the loop has covered the points. */
enum class Refinement {
  None,  ///< keep them all (the paper)
  /** Drop guards, smallest visible set first, whose every point another guard sees. */
  Prune,
  /** Pool them with the medial points of sample points (pool_size), choose a cover of the
   * points they covered greedily, then prune it. */
  Cover,
  /** As Cover, then the cover solved as a 0-1 integer program (exactCover: COIN-OR CBC, from
   * the greedy cover, within exact_nodes branch-and-bound nodes and refine_seconds): the
   * smallest cover of the pool when proven, never a larger one than Cover's. Needs a build
   * with CBC (exactCoverAvailable()). */
  Exact
};

/** \brief The default refinement: Exact in a build with COIN-OR CBC (exactCoverAvailable()),
 * else Cover. */
PCL_ASTAR_CORE_EXPORTS Refinement
defaultRefinement();

/** How epsilon is estimated from the data (Lien 2007, Section 6.1, Lemma 6.1:
 * epsilon = max_i 2 atan(delta / (4 gamma_i))). */
enum class EpsilonRule {
  /** The paper, literally: delta = the largest distance from a point to its 4th nearest
   * neighbour, gamma_i = half the distance from p_i to its closest back point (among its 64
   * nearest neighbours), the max over all points. Measured unusable on real scans (see
   * docs/decomposition.md): in concave regions a point's own neighbours are back points. */
  Paper,
  /** delta_i = distance from p_i to its 4th nearest neighbour, gamma_i = the radius of the
   * largest ball touching p_i from outside that holds no sample farther than 4 delta_i from p_i
   * (the distance to the external medial axis of the Lemma's proof, by the shrinking-ball
   * method of Ma et al. 2012, with p_i's own neighbourhood ignored so that sampling noise does
   * not shrink the ball), epsilon = a quantile (default: the median) of
   * 2 atan(delta_i / (4 gamma_i)) over the points with a finite ball, clamped to [0.5, 10]
   * degrees. Near a concave crease the external medial axis touches the surface, so gamma_i
   * goes to 0 there and a max (or a high quantile) only measures the creases. */
  Robust
};

/** \brief The names of an option enum's values, in the order messages list them: what toString() gives,
 * fromString() reads, and the tools and the JSON summary write. */
template <typename E>
struct OptionNames;
/** The names of Expansion's values. */
template <>
struct OptionNames<Expansion> {
  /** (value, name), in the order messages list them. */
  static constexpr std::pair<Expansion, const char*> values[] = {
      {Expansion::None, "none"}, {Expansion::Limited, "limited"}, {Expansion::Full, "full"}};
};
/** The names of VisibilityModel's values. */
template <>
struct OptionNames<VisibilityModel> {
  /** (value, name), in the order messages list them. */
  static constexpr std::pair<VisibilityModel, const char*> values[] = {
      {VisibilityModel::Disc, "disc"}, {VisibilityModel::Epsilon, "epsilon"}};
};
/** The names of Start's values. */
template <>
struct OptionNames<Start> {
  /** (value, name), in the order messages list them. */
  static constexpr std::pair<Start, const char*> values[] = {
      {Start::Surface, "surface"}, {Start::Deep, "deep"}, {Start::Medial, "medial"}};
};
/** The names of SeedOrder's values. */
template <>
struct OptionNames<SeedOrder> {
  /** (value, name), in the order messages list them. */
  static constexpr std::pair<SeedOrder, const char*> values[] = {
      {SeedOrder::Farthest, "farthest"}, {SeedOrder::Random, "random"}};
};
/** The names of Refinement's values. */
template <>
struct OptionNames<Refinement> {
  /** (value, name), in the order messages list them. */
  static constexpr std::pair<Refinement, const char*> values[] = {{Refinement::None, "none"},
                                                                  {Refinement::Prune, "prune"},
                                                                  {Refinement::Cover, "cover"},
                                                                  {Refinement::Exact, "exact"}};
};
/** The names of EpsilonRule's values. */
template <>
struct OptionNames<EpsilonRule> {
  /** (value, name), in the order messages list them. */
  static constexpr std::pair<EpsilonRule, const char*> values[] = {
      {EpsilonRule::Robust, "robust"}, {EpsilonRule::Paper, "paper"}};
};

/** \brief The name of option enum value \a e ("limited", "disc", ...; "?" for a value outside
 * the enum). */
template <typename E, typename = decltype(OptionNames<E>::values)>
const char*
toString(E e)
{
  for (const auto& [v, n] : OptionNames<E>::values)
    if (v == e)
      return n;
  return "?";
}

/** \brief The value of option enum E named \a name into \a value; false (value unchanged) when
 * no value has that name. */
template <typename E>
bool
fromString(const std::string& name, E& value)
{
  for (const auto& [v, n] : OptionNames<E>::values)
    if (name == n) {
      value = v;
      return true;
    }
  return false;
}

/** \brief The names of E's values for a message: "none, limited or full". */
template <typename E>
std::string
choices()
{
  std::string s;
  const std::size_t n = std::size(OptionNames<E>::values);
  for (std::size_t k = 0; k < n; ++k)
    s += std::string(k == 0 ? "" : k + 1 == n ? " or " : ", ") + OptionNames<E>::values[k].second;
  return s;
}

/** \brief What DecompositionOptions::validate() throws: the message names the option (its field
 * name, first) and the range it must be in; \a option is that field's name. */
struct OptionError : std::invalid_argument {
  /** The error of option \a field: "<field> <message>". */
  OptionError(std::string field, const std::string& message)
  : std::invalid_argument(field + " " + message), option(std::move(field))
  {}
  std::string option; ///< the field out of range, e.g. "coverage"
};

/** \brief Every option of a decomposition, its default and (in validate()) its valid range, once:
 * StarDecomposer reads them, pcl::StarDecomposition stores one (its setters write into it,
 * setOptions() takes a whole one), and pcl_astar_decomp parses its flags straight into one.
 * The last group (auto_epsilon to dim) is read by pcl::StarDecomposition, which prepares the
 * core's input; the fields marked "Tuning" are experiments kept for measurement, not defaults
 * that a user needs. */
struct DecompositionOptions {
  double epsilon = 0.0349065850398866; ///< radians, (0, pi/2]; 2 degrees
  /** The visibility of the whole loop: expansion candidates, coverage and assignment. Disc
   * needs D = 2 or 3 and PointData with its box tree. */
  VisibilityModel visibility = VisibilityModel::Disc;
  /** Disc radius: this times the distance to the 6th nearest neighbour; 0 (the default): from
   * the sampling (DiscModel::scaleFromSampling). */
  double disc_scale = 0.0;
  /** A disc within this many radii in front of a point does not hide it, >= 0. */
  double disc_touch = DiscModel<3>::kDefaultTouch;
  /** Tuning. Front discs within this many median radii of a viewpoint hide too
   * (DiscModel::setNearFront), >= 0; 0 (the default here): the back discs only. At
   * DiscModel::kDefaultNearFront (the visibility filter's default) the decomposition takes 5 to
   * 35% longer, places more guards on the cubes and venus (4.0 against 3.3, 2.7 against 2.0
   * over 3 seeds) and fewer on the armadillo (27.7 against 29.7), and leaves one skull guard too
   * near the surface for the inside test to decide (docs/benchmarks.md); so it is not the
   * decomposition's default. The expansion candidates' coarse scores never use it. */
  double disc_near_front = 0.0;
  /** Tuning. The bilinear depth test of DiscModel::setSubpixel; off (the default here) keeps
   * the decomposition's pixel-centre test. On, the cubes get 5 guards instead of 4 and a worst
   * component truly seen 0.825 (below the 0.90 the components aim at), while the horse's worst
   * rises from 0.941 to 0.987 (docs/benchmarks.md); so it is the visibility filter's default
   * only, where one viewpoint's visible set gains precision and recall alike. */
  bool disc_subpixel = false;
  /** Tuning. With disc visibility: score expansion candidates by epsilon-visibility (several times
   * cheaper), then keep a move only if, under discs, the guard still sees its seed and at least
   * as much as from its start. Coverage and assignment stay on discs. Off by default: on the
   * shared models it halved the time and made components more coherent, but their worst
   * components were less truly seen (horse 0.07 against 0.97, one guard outside the mesh);
   * docs/benchmarks.md. */
  bool epsilon_candidates = false;
  /** With disc visibility and expansion, from 8192 points on: score expansion candidates on a
   * coarse disc model (every 4th point in the box tree's order, discs of the same scale sized
   * from their own spacing, so about twice as wide, and a cube map about half as fine: about a
   * quarter of a query's cost), then query the best-scored one (the second best too, when the
   * best fails) on the full model and move there only if it sees more than the guard does now,
   * still sees the seed and has no back point nearest. Sets, coverage and assignment stay on
   * the full model. */
  bool coarse_candidates = true;
  /** Refuse starts that the winding number (WindingNumber) puts outside the shape, and
   * expansion moves it does not put inside (outside, or too near the surface to tell). Needs
   * D = 2 or 3 and PointData with its box tree; ignored otherwise, and for points that do not
   * enclose a volume (a single view, an open sheet, a very sparse cloud: most points pushed
   * two neighbour distances inward are not decidedly inside). */
  bool inside_test = true;
  /** With the inside test on a closed surface: a guard it cannot place decidedly inside (within
   * half a spacing of the surface, a sample facing it), which no nearby medial or deep location
   * can replace, labels only the points no other guard sees. When all of those are samples whose
   * normals point against most of their 8 nearest neighbours' (then the guard, just under such
   * a normal, is on the wrong side of the surface around it), false (the default) drops the
   * guard and leaves those points uncovered (label -1, counted in
   * DecompositionResult::uncovered_undecided); true keeps it. Other undecided guards are kept
   * either way (guards_undecided counts them): near a sharp corner they are inside, only too
   * close to the walls for the test to decide. */
  bool keep_undecided_guards = false;
  /** Coherent components: when above 0, each component is grown from its guard over the k-NN
   * graph through the points its guard sees, pockets no component reaches are bridged to a
   * guard that sees them, and then at most this many sweeps move the points of stray pieces
   * to a neighbouring main piece whose guard sees them. 0: every point goes to the closest
   * guard that sees it, as the paper. Needs the box tree; ignored without. */
  std::size_t coherence_sweeps = 8;
  /** Coherent components (coherence_sweeps above 0): a piece of a component outside its main
   * piece that the sweeps cannot give to a neighbour (no neighbouring component's guard sees
   * it), of at least this fraction of the points, gets a guard of its own, decidedly inside
   * (the winding number) and seeing all of it, when one is found among the medial and deep
   * starts near it. Such guards are not needed for coverage. 0: none. In [0, 1]. */
  double piece_guards = 0.01;
  /** Where new guards start. Deep and Medial need the winding number (inside_test, a closed
   * surface, D = 2 or 3): without it, guards start at the Surface. */
  Start start = Start::Medial;
  /** After the loop: none, prune, or a pooled cover (then pruned), greedy or exact (the
   * default: defaultRefinement()). */
  Refinement refinement = defaultRefinement();
  /** Cover: extra candidates in the pool, the medial points of this many sample points (those
   * outside the shape, or not seeing their sample, are dropped). 0 (the default): kAutoPool up
   * to 50,000 points, fewer above, so that candidates times points stay within kAutoPoolWork
   * (each candidate is one query over every point: 256 at 100,000 points, 25 at 1M; at
   * least 16). */
  std::size_t pool_size = 0;
  /** The automatic pool size, up to 50,000 points. */
  static constexpr std::size_t kAutoPool = 512;
  /** The automatic pool's candidates times points, above 50,000 points. */
  static constexpr std::size_t kAutoPoolWork = 25600000;
  /** The pool size used for \a points points. */
  std::size_t
  poolSizeFor(std::size_t points) const
  {
    if (pool_size > 0)
      return pool_size;
    const std::size_t scaled = points > 0 ? kAutoPoolWork / points : kAutoPool;
    return std::max<std::size_t>(16, std::min(kAutoPool, scaled));
  }
  /** Tuning. Cover: stop adding pool candidates once the refinement has run this long, in
   * seconds (0: no limit). A budget that is hit makes the result depend on the machine's speed;
   * the statistics say how many candidates were pooled. */
  double refine_seconds = 0.0;
  /** Exact: branch-and-bound nodes at most, in [1, 2^30] (the deterministic budget). */
  std::size_t exact_nodes = 2000;
  /** Guard expansion: none, A*-EXPAND2 (limited) or A*-EXPAND (full). */
  Expansion expansion = Expansion::Limited;
  double c = 1000.0;     ///< A*-EXPAND2 stops when a round gains at most |P| / c points
  double coverage = 1.0; ///< stop when this fraction (0, 1] of the points is seen
  /** Seed of the one random generator (splitmix64): the seed points and expansion candidates
   * with SeedOrder::Random, and the order of the lower bound's witnesses among equals. */
  std::uint64_t seed = 1;
  /** How the loop picks its seed points and expansion candidates (default: farthest-point
   * order, which does not depend on the seed; Random: the paper's). */
  SeedOrder seed_order = SeedOrder::Farthest;
  int threads = 0; ///< 0: all hardware threads; results do not depend on it
  /** Flat scan or box tree for the visibility queries (same results). */
  QueryMethod method = QueryMethod::FlatScan;
  /** Candidates are kernel vertices pulled this fraction of the way to the kernel's interior
   * point: a vertex itself lies on some visible point's tangent line and sees along walls,
   * where epsilon-visibility is least accurate. In [0, 1). 0.2 measured best on the 2D
   * polygons against exact visibility (docs/decomposition.md). */
  double candidate_pull = 0.2;
  /** A new guard starts at its random point p moved inward by this fraction of the bounding
   * box diagonal along -n_p, off the surface (a guard exactly on a sample sits on its plane). */
  double guard_offset = 1e-4;
  std::size_t max_rounds = 64; ///< expansion rounds per guard, at most
  /** Candidate witnesses of the lower bound, at most (each one visibility query): the points
   * the guards (and the cover's pool) see least, first (0: no lower bound). */
  std::size_t lower_bound_samples = 64;
  /** Called after every guard with (guards so far, coverage so far). */
  std::function<void(std::size_t, double)> progress;

  // Read by pcl::StarDecomposition (the PCL layer), not by StarDecomposer:
  /** Epsilon-visibility: estimate epsilon from the cloud (epsilon_rule, epsilon_quantile)
   * instead of taking \a epsilon. Disc visibility needs no epsilon. */
  bool auto_epsilon = true;
  EpsilonRule epsilon_rule = EpsilonRule::Robust; ///< how epsilon is estimated
  double epsilon_quantile = 0.5;                  ///< the robust rule's quantile, (0, 1]
  std::size_t leaf_size = 16;                     ///< box-tree leaves hold at most this, >= 1
  int dim = 3;                                    ///< decompose in 2D (x, y) or 3D

  static constexpr int kMaxThreads = 1024;                    ///< threads at most
  static constexpr std::size_t kMaxSweeps = 1000;             ///< coherence_sweeps at most
  static constexpr std::size_t kMaxExactNodes = std::size_t(1) << 30; ///< exact_nodes at most
  static constexpr std::size_t kMaxPool = std::size_t(1) << 24;       ///< pool_size at most

  /** \throws OptionError (a std::invalid_argument) naming the first option out of range */
  PCL_ASTAR_CORE_EXPORTS void
  validate() const;
};

/** \brief What StarDecomposer::run() found, in the indices of its PointData input. */
template <int D>
struct DecompositionResult {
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
  /** Seed points not seen from their usual start just inside them, for which a closer start
   * or the point itself was used. */
  std::size_t unguardable = 0;
  /** Guards the loop placed, before the refinement. */
  std::size_t guards_placed = 0;
  /** Pool candidates whose visible sets the cover refinement computed on the full model (besides
   * the guards): with coarse discs, those the coarse covers picked. */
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
  /** The lower bound's witnesses: points no two of which one guard sees. */
  std::vector<std::uint32_t> lower_bound_points;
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
  /** Guards added for stray pieces of components (DecompositionOptions::piece_guards). */
  std::size_t piece_guards = 0;
  /** Points left uncovered because only an undecided guard saw them, and it was dropped: samples
   * whose normals point against their neighbours' (DecompositionOptions::keep_undecided_guards
   * false); they lower the coverage. */
  std::size_t uncovered_undecided = 0;
  /** Per guard, where the inside test places it (empty when it did not run: inside_test off,
   * or not a closed surface). */
  std::vector<Inside> guard_inside;
  /** Candidate guards (starts or expansion moves) refused as outside the shape. */
  std::size_t refused_outside = 0;
  /** Labels changed by the coherence sweeps. */
  std::size_t relabelled = 0;
  /** Fraction of the labelled points that lie in the largest connected piece of their
   * component (pieces: the k-nearest-neighbour graph restricted to one label); 1 is perfectly
   * coherent. -1 when not measured (no box tree). */
  double coherence = -1.0;
  double seconds_guards = 0.0;      ///< placing and expanding the guards
  double seconds_refine = 0.0;      ///< the refinement (pool, cover, prune)
  double seconds_assign = 0.0;      ///< the assignment (kept up to date while placing: 0)
  double seconds_lower_bound = 0.0; ///< the lower bound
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
  /** Sizes of the visible sets of the candidates, computed in parallel. */
  void
  evaluate(const std::vector<std::array<double, D>>& candidates,
           std::size_t required,
           std::vector<std::size_t>& sizes);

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
