/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_astar/core/decomposition.h>
#include <pcl_astar/core/exact_cover.h>
#include <pcl_astar/epsilon_estimation.h>
#include <pcl_astar/pcl_adaptor.h>
#include <pcl_astar/pcl_astar_export.h>

#include <pcl/PointIndices.h>
#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/search.h>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

namespace pcl_astar {

/** \brief Counters and timings of one pcl::StarDecomposition::extract(): the decomposition's
 * own (core::DecompositionCounters, as it found them), and what extract() adds in cloud
 * indices. */
struct StarDecompositionStatistics : core::DecompositionCounters {
  std::size_t valid_points = 0;     ///< points decomposed (finite position, non-zero normal)
  std::size_t invalid_points = 0;   ///< points left out (label 0)
  std::size_t covered = 0;          ///< valid points seen by some guard
  double coverage = 0.0;            ///< covered / valid_points
  double orientation_score = 0.0;   ///< pcl_astar::orientationScore of the input
  double seconds_epsilon = 0.0;     ///< estimating epsilon (0 when fixed or not used)
  /** The inside test (the winding number) placed the guards: it runs on closed surfaces only
   * (setInsideTest). When it did not, no guard is known to be inside or outside. */
  bool inside_test_ran = false;
  /** Guards the winding number puts inside the shape. */
  std::size_t guards_inside = 0;
};

} // namespace pcl_astar

namespace pcl {

/** \brief Approximate star-shaped (A*) decomposition of a cloud with outward normals.
 *
 * J.-M. Lien, "Approximate Star-Shaped Decomposition of Point Set Data", Eurographics
 * Symposium on Point-Based Graphics 2007: the points are split into components, each
 * visible from one guard point (Algorithm 6.1; by default under disc visibility, the paper's
 * epsilon-visibility with setVisibilityModel(Epsilon)), with guards improved by kernel-based
 * expansion (A*-EXPAND2 by default), epsilon estimated from the data when it is used (Lemma
 * 6.1, robust variant by default) and a greedy lower bound on the number of guards (Section 7).
 *
 * Normals come from the cloud when PointT == NormalT (pcl::PointNormal), or from
 * setInputNormals. Points with a non-finite position or a zero/non-finite normal are left out
 * (label 0, in no component) and counted. In 2D mode (setDimension(2)) x, y and normal_x,
 * normal_y are used and z is ignored.
 *
 * \code
 * pcl::StarDecomposition<pcl::PointNormal> astar;
 * astar.setInputCloud(cloud);
 * std::vector<pcl::PointIndices> components;
 * astar.extract(components);              // component i is seen from getGuards()->points[i]
 * auto labelled = astar.getLabeledCloud(); // PointXYZL, labels 1..K, 0 = not covered
 * \endcode
 */
template <typename PointT, typename NormalT = PointT>
class StarDecomposition : public PCLBase<PointT>, public pcl_astar::InputNormals<NormalT> {
public:
  /** Shared pointer. */
  using Ptr = shared_ptr<StarDecomposition<PointT, NormalT>>;
  /** Shared pointer to const. */
  using ConstPtr = shared_ptr<const StarDecomposition<PointT, NormalT>>;
  /** The input cloud type. */
  using PointCloud = pcl::PointCloud<PointT>;
  /** The normals' cloud type. */
  using Normals = pcl::PointCloud<NormalT>;
  /** Shared pointer to const normals. */
  using NormalsConstPtr = typename Normals::ConstPtr;
  /** Neighbour search type. */
  using Search = pcl::search::Search<PointT>;
  /** Shared pointer to a search. */
  using SearchPtr = typename Search::Ptr;
  /** Guard expansion (none, limited, full). */
  using Expansion = pcl_astar::core::Expansion;
  /** Progress callback: (guards so far, coverage so far). */
  using ProgressCallback = std::function<void(std::size_t guards, double coverage)>;

  StarDecomposition() = default;

  /** Search method used to estimate epsilon (a pcl::search::KdTree is made when none is set). */
  void
  setSearchMethod(const SearchPtr& search)
  {
    search_ = search;
  }
  /** The search method (null: a kd-tree is made). */
  SearchPtr
  getSearchMethod() const
  {
    return search_;
  }

  /** \brief Every option at once, each in its valid range (pcl_astar::core::DecompositionOptions
   * holds them with their defaults and ranges: the setters below are shortcuts for the ones
   * most runs change, the rest, experiments included, are set here).
   * \throws pcl::PCLException naming the first option out of range; the options are then
   * unchanged */
  void
  setOptions(const pcl_astar::core::DecompositionOptions& options);
  /** Every option, as the next extract() uses them. */
  const pcl_astar::core::DecompositionOptions&
  getOptions() const
  {
    return options_;
  }

  /** \brief A fixed epsilon in radians (epsilon-visibility). \throws pcl::PCLException outside
   * (0, pi/2] */
  void
  setEpsilon(double epsilon)
  {
    update("setEpsilon", [&](Options& o) {
      o.epsilon = epsilon;
      o.auto_epsilon = false;
    });
  }
  /** \brief Estimate epsilon from the data (the default) with the given rule and quantile.
   * \throws pcl::PCLException on a quantile outside (0, 1] */
  void
  setAutomaticEpsilon(pcl_astar::EpsilonRule rule = pcl_astar::EpsilonRule::Robust,
                      double quantile = 0.5)
  {
    update("setAutomaticEpsilon", [&](Options& o) {
      o.epsilon_rule = rule;
      o.epsilon_quantile = quantile;
      o.auto_epsilon = true;
    });
  }
  /** \brief The epsilon of the last successful extract() (radians), else the one set (2
   * degrees before any, with automatic epsilon). When usesEpsilon() is false nothing is
   * estimated and this is the value set (2 degrees by default), which no query uses. */
  double
  getEpsilon() const
  {
    return used_epsilon_ > 0.0 ? used_epsilon_ : options_.epsilon;
  }
  /** \brief Whether the options use epsilon at all: epsilon-visibility, or disc visibility with
   * expansion candidates scored by epsilon (DecompositionOptions::epsilon_candidates). Disc
   * visibility alone (the default) does not: extract() then skips the estimate. */
  bool
  usesEpsilon() const
  {
    return options_.visibility == pcl_astar::core::VisibilityModel::Epsilon ||
           options_.epsilon_candidates;
  }
  /** Whether epsilon is estimated from the data. */
  bool
  getAutomaticEpsilon() const
  {
    return options_.auto_epsilon;
  }
  /** \brief The estimate of the last extract() when epsilon was automatic and used (reset by
   * every extract()). */
  const pcl_astar::EpsilonEstimate&
  getEpsilonEstimate() const
  {
    return estimate_;
  }

  /** \brief Guard expansion (default Limited, A*-EXPAND2). */
  void
  setExpansion(Expansion e)
  {
    update("setExpansion", [&](Options& o) { o.expansion = e; });
  }
  /** The guard expansion. */
  Expansion
  getExpansion() const
  {
    return options_.expansion;
  }
  /** \brief A*-EXPAND2 stops when a round gains at most |P|/c points (default 1000).
   * \throws pcl::PCLException when c <= 0 or not finite */
  void
  setExpansionConstant(double c)
  {
    update("setExpansionConstant", [&](Options& o) { o.c = c; });
  }
  /** The A*-EXPAND2 constant c. */
  double
  getExpansionConstant() const
  {
    return options_.c;
  }
  /** \brief Fraction of the points to cover, in (0, 1] (default 1).
   * \throws pcl::PCLException outside (0, 1] */
  void
  setCoverage(double coverage)
  {
    update("setCoverage", [&](Options& o) { o.coverage = coverage; });
  }
  /** The fraction of the points to cover. */
  double
  getCoverage() const
  {
    return options_.coverage;
  }
  /** \brief Seed of the random choices (seed points and expansion candidates with
   * SeedOrder::Random, the lower bound's witnesses among equals); the same seed gives the same
   * result on any thread count. */
  void
  setSeed(std::uint64_t seed)
  {
    update("setSeed", [&](Options& o) { o.seed = seed; });
  }
  /** The seed. */
  std::uint64_t
  getSeed() const
  {
    return options_.seed;
  }
  /** \brief Threads (0: all hardware threads). Results do not depend on it.
   * \throws pcl::PCLException outside [0, 1024] */
  void
  setNumberOfThreads(int threads)
  {
    update("setNumberOfThreads", [&](Options& o) { o.threads = threads; });
  }
  /** The thread count (0: all hardware threads). */
  int
  getNumberOfThreads() const
  {
    return options_.threads;
  }
  /** \brief Decompose in 2 or 3 dimensions (default 3). \throws pcl::PCLException otherwise */
  void
  setDimension(int dim)
  {
    update("setDimension", [&](Options& o) { o.dim = dim; });
  }
  /** The dimension, 2 or 3. */
  int
  getDimension() const
  {
    return options_.dim;
  }
  /** \brief The visibility of the whole decomposition (default Disc: disc visibility, measured
   * closer to exact visibility on every shared model; Epsilon: the paper's). */
  void
  setVisibilityModel(pcl_astar::core::VisibilityModel m)
  {
    update("setVisibilityModel", [&](Options& o) { o.visibility = m; });
  }
  /** The visibility model. */
  pcl_astar::core::VisibilityModel
  getVisibilityModel() const
  {
    return options_.visibility;
  }
  /** \brief Refuse guards the winding number puts outside the shape (default on). */
  void
  setInsideTest(bool on)
  {
    update("setInsideTest", [&](Options& o) { o.inside_test = on; });
  }
  /** Whether guards outside the shape are refused. */
  bool
  getInsideTest() const
  {
    return options_.inside_test;
  }
  /** \brief Coherent components, with at most this many sweeps moving stray pieces to a
   * neighbouring component (default 8; 0: the paper's closest guard that sees each point; how,
   * in pcl_astar::core::DecompositionOptions::coherence_sweeps).
   * \throws pcl::PCLException above 1000 */
  void
  setCoherenceSweeps(std::size_t sweeps)
  {
    update("setCoherenceSweeps", [&](Options& o) { o.coherence_sweeps = sweeps; });
  }
  /** The coherence sweeps. */
  std::size_t
  getCoherenceSweeps() const
  {
    return options_.coherence_sweeps;
  }
  /** \brief Stray pieces of at least this fraction of the points that no neighbouring
   * component's guard sees get a guard of their own (default 0.01; 0: none; with coherent
   * components only; pcl_astar::core::DecompositionOptions::piece_guards).
   * \throws pcl::PCLException outside [0, 1] */
  void
  setPieceGuards(double fraction)
  {
    update("setPieceGuards", [&](Options& o) { o.piece_guards = fraction; });
  }
  /** The smallest stray piece given a guard of its own, as a fraction of the points. */
  double
  getPieceGuards() const
  {
    return options_.piece_guards;
  }
  /** \brief How the loop picks seed points and expansion candidates (default
   * SeedOrder::Farthest: farthest-point order, the same guards for every seed; Random: the
   * paper's; see pcl_astar::core::SeedOrder). */
  void
  setSeedOrder(pcl_astar::core::SeedOrder order)
  {
    update("setSeedOrder", [&](Options& o) { o.seed_order = order; });
  }
  /** How the loop picks seed points and expansion candidates. */
  pcl_astar::core::SeedOrder
  getSeedOrder() const
  {
    return options_.seed_order;
  }
  /** \brief Where new guards start (default Start::Medial: the inner medial point below the
   * seed, where the winding number puts it inside; see pcl_astar::core::Start). */
  void
  setStart(pcl_astar::core::Start start)
  {
    update("setStart", [&](Options& o) { o.start = start; });
  }
  /** Where new guards start. */
  pcl_astar::core::Start
  getStart() const
  {
    return options_.start;
  }
  /** \brief What follows the loop, one of pcl_astar::core::Refinement (default
   * pcl_astar::core::defaultRefinement(): Exact, or Cover in a build without COIN-OR CBC).
   * \throws pcl::PCLException for Exact in a build without CBC */
  void
  setRefinement(pcl_astar::core::Refinement refinement)
  {
    update("setRefinement", [&](Options& o) { o.refinement = refinement; });
  }
  /** What follows the loop. */
  pcl_astar::core::Refinement
  getRefinement() const
  {
    return options_.refinement;
  }
  /** \brief Called after every guard with (guards so far, coverage so far). */
  void
  setProgressCallback(ProgressCallback cb)
  {
    options_.progress = std::move(cb);
  }

  /** \brief Decompose. On failure (no normals, too few points, ...) logs a PCL_ERROR naming the
   * problem and leaves every output empty. */
  void
  extract(std::vector<pcl::PointIndices>& components);

  /** \brief The guards as points: guard i sees component i. In 2D mode z is the plane of the
   * cloud (the mean z of its valid points). */
  pcl::PointCloud<pcl::PointXYZ>::Ptr
  getGuards() const;
  /** \brief The guards in double precision, the positions the decomposition and labelCloud()
   * use (getGuards() rounds them to float). */
  const std::vector<Eigen::Vector3d>&
  getGuardPositions() const
  {
    return guards_;
  }
  /** \brief Per guard, the cloud indices (ascending) visible from it under the visibility
   * model (setVisibilityModel): a superset of its component. */
  const std::vector<pcl::Indices>&
  getGuardVisibleSets() const
  {
    return visible_sets_;
  }
  /** \brief Per cloud point: component + 1, 0 when not covered or invalid. */
  const std::vector<std::uint32_t>&
  getLabels() const
  {
    return labels_;
  }
  /** \brief The witnesses of the lower bound: cloud indices of points no two of which one
   * guard sees (Section 7), so at least this many guards are needed. */
  const pcl::Indices&
  getLowerBoundWitnesses() const
  {
    return witnesses_;
  }
  /** \brief The input with labels 1..K (0: not covered or invalid), as pcl_viewer colours it. */
  pcl::PointCloud<pcl::PointXYZL>::Ptr
  getLabeledCloud() const;
  /** \brief The input coloured by component (deterministic colours; grey: not covered). */
  pcl::PointCloud<pcl::PointXYZRGB>::Ptr
  getColoredCloud() const;

  /** \brief What labelCloud did. */
  struct LabelReport {
    std::size_t by_guard = 0; ///< points labelled by the closest guard that sees them
    std::size_t by_added_guard = 0; ///< points labelled by one of added_guards
    std::size_t fallback = 0; ///< points no guard sees: label of the nearest labelled input point
    /** Disc visibility: guards added for points no guard of the decomposition sees, labels
     * K + 1, K + 2, ... (K: getGuardPositions().size()), in the cloud's frame. */
    std::vector<Eigen::Vector3d> added_guards;
    std::size_t invalid = 0;  ///< non-finite position or zero normal: label 0
    double seconds = 0.0;     ///< time taken
  };
  /** \brief Label every point of another cloud of the same object (typically the dense
   * original of a subsampled input) by the closest guard that sees it, else the label of the
   * nearest labelled input point. Labels are component + 1; 0 for invalid points.
   *
   * Under disc visibility and full coverage (setCoverage(1), the default), the points no guard
   * sees, tested against every guard, get guards of their own first
   * (LabelReport::added_guards, labels after the decomposition's): one disc radius below such a
   * point, labelling every such point it sees (pcl_astar::core::assignThroughSubsample). At most
   * max(16, K) are added; the points still unseen then take their nearest labelled input point's
   * label (LabelReport::fallback).
   *
   * Under disc visibility (the default) a point takes the guard of its nearest input point's
   * component whenever that guard sees it, so that the components stay the coherent patches of
   * extract(); else the closest guard that sees it. It is tested only against the guards that
   * see its nearest input point, under the input's discs (pcl_astar::core::assignThroughSubsample:
   * one query per guard over the input, not over the cloud; 10M points from 1M in about 20 s).
   * Under epsilon-visibility, one query per guard over the whole cloud at the epsilon of the
   * last extract(). The input must be the one extract() decomposed (same normals).
   * \param normals the cloud's normals; may be null when PointT == NormalT
   * \param progress optional, called after each guard with (guards done, guards)
   * \param nearest_input optional, under disc visibility: per point of \a cloud, the index in
   * the input cloud of its nearest input point (pcl_astar::kNoPoint: not known), as
   * pcl_astar::transferNormals gives it when it carried the input's normals to \a cloud; saves
   * the search for them (10M points: about 3 s). Points it does not answer are searched.
   * \return false, with a PCL_ERROR, when extract() has not succeeded, the normals are
   * missing or of another size, or \a nearest_input is of another size */
  bool
  labelCloud(const typename PointCloud::ConstPtr& cloud,
             const NormalsConstPtr& normals,
             std::vector<std::uint32_t>& labels,
             LabelReport* report = nullptr,
             const std::function<void(std::size_t, std::size_t)>& progress = {},
             const std::vector<std::uint32_t>* nearest_input = nullptr) const;

  /** \brief Counters and timings of the last extract() (all zero before, or after a failure). */
  const pcl_astar::StarDecompositionStatistics&
  getStatistics() const
  {
    return stats_;
  }
  /** \brief Fraction of the valid points covered by the last extract(). */
  double
  getCoverageReached() const
  {
    return stats_.coverage;
  }
  /** \brief The lower bound on the number of guards of the last extract() (0: not computed). */
  std::size_t
  getLowerBound() const
  {
    return stats_.lower_bound;
  }
  /** \brief Points left out by the last extract(): non-finite position, zero normal. */
  std::size_t
  getNumInvalidPoints() const
  {
    return stats_.invalid_points;
  }
  /** \brief Points decomposed by the last extract(). */
  std::size_t
  getNumValidPoints() const
  {
    return stats_.valid_points;
  }
  /** \brief The orientation score of the last input (pcl_astar::orientationScore): below -0.2
   * the normals most likely point inward, and extract() warns. */
  double
  getOrientationScore() const
  {
    return stats_.orientation_score;
  }
  /** \brief Seconds the last extract() spent estimating epsilon. */
  double
  getEpsilonSeconds() const
  {
    return stats_.seconds_epsilon;
  }

protected:
  using PCLBase<PointT>::input_;
  using PCLBase<PointT>::indices_;
  using PCLBase<PointT>::initCompute;
  using PCLBase<PointT>::deinitCompute;
  using pcl_astar::InputNormals<NormalT>::normals_;

private:
  using Options = pcl_astar::core::DecompositionOptions;
  /** \a set applied to a copy of the options, which replaces them when it validates; else
   * PCLException from \a setter (its name) with the option's range. */
  template <typename Set>
  void
  update(const char* setter, Set&& set)
  {
    Options o = options_;
    set(o);
    commit(setter, std::move(o));
  }
  void
  commit(const char* setter, Options&& o);
  /** The options with \a epsilon, the one chosen for this run. */
  Options
  atEpsilon(double epsilon) const
  {
    Options o = options_;
    o.epsilon = epsilon;
    return o;
  }
  /** Epsilon for \a arrays: the fixed one, or the estimate (also kept in estimate_). */
  double
  chooseEpsilon(const pcl_astar::CloudArrays& arrays);
  /** The k-NN callback of the epsilon estimate through the caller's search method. */
  pcl_astar::KnnSearch
  searchCallback(const pcl_astar::CloudArrays& arrays) const;
  /** Run the core in dimension D and keep its results as cloud indices. The arrays' positions
   * and normals are moved into the core (not copied). */
  template <int D>
  void
  run(pcl_astar::CloudArrays& arrays, double epsilon);
  /** run(): the guards, as PCL points (in 2D in the cloud's mean z plane). */
  template <int D>
  void
  keepGuards(const pcl_astar::core::DecompositionResult<D>& r, const pcl_astar::CloudArrays& arrays);
  /** run(): the labels per cloud index (\a unique_of: per array point, its unique position);
   * returns the points labelled. */
  template <int D>
  std::size_t
  keepLabels(const pcl_astar::core::DecompositionResult<D>& r,
             const pcl_astar::CloudArrays& arrays,
             const std::vector<std::uint32_t>& unique_of);
  /** run(): the visible sets as cloud indices, every repeat of a position included. */
  template <int D>
  void
  keepVisibleSets(const pcl_astar::core::DecompositionResult<D>& r,
                  const pcl_astar::CloudArrays& arrays,
                  const std::vector<std::uint32_t>& unique_of,
                  std::size_t unique);
  /** run(): the core's counters and timings. */
  template <int D>
  void
  keepStatistics(const pcl_astar::core::DecompositionResult<D>& r);
  /** labelCloud adds at most max(this, K) guards for the points no guard sees. */
  static constexpr std::size_t kMinAddedGuards = 16;
  /** labelCloud's per-point guard of a point that is not valid. */
  static constexpr std::int32_t kInvalid = -2;
  /** labelCloud's disc path: per point of \a cloud, the closest guard that sees it among those
   * that see its nearest decomposed point, or one of the guards for the points none of them
   * sees, appended to \a added (-1: none; kInvalid: not valid, counted in \a check). */
  std::vector<std::int32_t>
  throughSubsample(const PointCloud& cloud,
                   const pcl::PointCloud<NormalT>& cloud_normals,
                   const std::function<void(std::size_t, std::size_t)>& progress,
                   const std::vector<std::uint32_t>* nearest_input,
                   pcl_astar::CloudCheck& check,
                   std::vector<Eigen::Vector3d>& added) const;
  /** labelCloud's fallback: the points of \a cloud no guard sees (guard -1) take the label of
   * their nearest labelled input point. Returns how many did. */
  std::size_t
  labelByNearest(const PointCloud& cloud,
                 const std::vector<std::int32_t>& guard,
                 std::vector<std::uint32_t>& labels) const;
  /** The components (cloud indices per guard, ascending) from labels_. */
  void
  makeComponents(std::vector<pcl::PointIndices>& components) const;
  void
  clearOutputs();

  SearchPtr search_;
  Options options_;

  // Outputs of the last extract(), all reset by the next one.
  pcl_astar::EpsilonEstimate estimate_;
  pcl_astar::StarDecompositionStatistics stats_;
  double used_epsilon_ = 0.0;
  std::vector<Eigen::Vector3d> guards_;
  std::vector<pcl::Indices> visible_sets_;
  std::vector<std::uint32_t> labels_;
  pcl::Indices witnesses_;
};

} // namespace pcl

#ifdef PCL_NO_PRECOMPILE
#include <pcl_astar/impl/star_decomposition.hpp>
#endif
