/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The options of a decomposition: DecompositionOptions holds every one with its default and
 * (validate()) its range, once; the enums' names (OptionNames, toString, fromString, choices)
 * are those of the tools and the JSON summary.
 */
#pragma once

#include <pcl_astar/core/disc_visibility.h>
#include <pcl_astar/core/visibility.h>
#include <pcl_astar/pcl_astar_core_export.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <iterator>
#include <stdexcept>
#include <string>
#include <utility>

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
  /** Disc visibility's depth tolerance for noise, in noise levels (core::surfaceNoise of the
   * points, estimated from their neighbours), >= 0: discs within that much more in front of a
   * point do not hide it (DiscModel::setDepthSlack), when the estimate is at least 3% of the
   * median neighbour distance (below, it is a clean surface's curvature). 0: none. */
  double noise_slack = 3.0;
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

} // namespace core
} // namespace pcl_astar
