/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_astar/core/decomposition.h>
#include <pcl_astar/epsilon_estimation.h>
#include <pcl_astar/pcl_astar_export.h>

#include <pcl/PointIndices.h>
#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/search.h>

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

namespace pcl {

/** \brief Approximate star-shaped (A*) decomposition of a cloud with outward normals.
 *
 * J.-M. Lien, "Approximate Star-Shaped Decomposition of Point Set Data", Eurographics
 * Symposium on Point-Based Graphics 2007: the points are split into components, each
 * epsilon-visible from one guard point (Algorithm 6.1), with guards improved by kernel-based
 * expansion (A*-EXPAND2 by default), epsilon estimated from the data (Lemma 6.1, robust variant
 * by default) and a greedy lower bound on the number of guards (Section 7).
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
class StarDecomposition : public PCLBase<PointT> {
public:
  using Ptr = shared_ptr<StarDecomposition<PointT, NormalT>>;
  using ConstPtr = shared_ptr<const StarDecomposition<PointT, NormalT>>;
  using PointCloud = pcl::PointCloud<PointT>;
  using Normals = pcl::PointCloud<NormalT>;
  using NormalsConstPtr = typename Normals::ConstPtr;
  using Search = pcl::search::Search<PointT>;
  using SearchPtr = typename Search::Ptr;
  using Expansion = pcl_astar::core::Expansion;
  using ProgressCallback = std::function<void(std::size_t guards, double coverage)>;

  StarDecomposition() = default;

  void
  setInputNormals(const NormalsConstPtr& normals)
  {
    normals_ = normals;
  }
  NormalsConstPtr
  getInputNormals() const
  {
    return normals_;
  }

  /** Search method used to estimate epsilon (a pcl::search::KdTree is made when none is set). */
  void
  setSearchMethod(const SearchPtr& search)
  {
    search_ = search;
  }
  SearchPtr
  getSearchMethod() const
  {
    return search_;
  }

  /** \brief A fixed epsilon in radians. \throws pcl::PCLException outside (0, pi/2] */
  void
  setEpsilon(double epsilon);
  /** \brief Estimate epsilon from the data (the default) with the given rule and quantile.
   * \throws pcl::PCLException on a quantile outside (0, 1] */
  void
  setAutomaticEpsilon(pcl_astar::EpsilonRule rule = pcl_astar::EpsilonRule::Robust,
                      double quantile = 0.5);
  /** The epsilon set, or after extract() the one used (radians). */
  double
  getEpsilon() const
  {
    return epsilon_;
  }
  bool
  getAutomaticEpsilon() const
  {
    return auto_epsilon_;
  }
  /** The estimate of the last extract(), when epsilon was automatic. */
  const pcl_astar::EpsilonEstimate&
  getEpsilonEstimate() const
  {
    return estimate_;
  }

  void
  setExpansion(Expansion e)
  {
    options_.expansion = e;
  }
  Expansion
  getExpansion() const
  {
    return options_.expansion;
  }
  /** \brief A*-EXPAND2 stops when a round gains at most |P|/c points (default 1000).
   * \throws pcl::PCLException when c <= 0 or not finite */
  void
  setExpansionConstant(double c);
  double
  getExpansionConstant() const
  {
    return options_.c;
  }
  /** \brief Fraction of the points to cover, in (0, 1] (default 1).
   * \throws pcl::PCLException outside (0, 1] */
  void
  setCoverage(double coverage);
  double
  getCoverage() const
  {
    return options_.coverage;
  }
  void
  setSeed(std::uint64_t seed)
  {
    options_.seed = seed;
  }
  std::uint64_t
  getSeed() const
  {
    return options_.seed;
  }
  /** \brief Threads (0: all hardware threads). Results do not depend on it.
   * \throws pcl::PCLException when negative */
  void
  setNumberOfThreads(int threads);
  int
  getNumberOfThreads() const
  {
    return options_.threads;
  }
  /** Box-tree queries (paper Section 5.2) instead of the flat scan; same results. */
  void
  setUseBoxTree(bool use)
  {
    use_box_tree_ = use;
  }
  bool
  getUseBoxTree() const
  {
    return use_box_tree_;
  }
  /** \throws pcl::PCLException when 0 */
  void
  setLeafSize(std::size_t leaf_size);
  std::size_t
  getLeafSize() const
  {
    return leaf_size_;
  }
  /** \brief Decompose in 2 or 3 dimensions (default 3). \throws pcl::PCLException otherwise */
  void
  setDimension(int dim);
  int
  getDimension() const
  {
    return dim_;
  }
  /** Random points tried for the lower bound besides the guards' seeds (default 200; 0 skips
   * the lower bound). */
  void
  setLowerBoundSamples(std::size_t n)
  {
    options_.lower_bound_samples = n;
  }
  /** \brief Fraction of the way from a kernel vertex to the kernel's interior point where
   * candidates are placed, in [0, 1) (default 0.2). \throws pcl::PCLException otherwise */
  void
  setCandidatePull(double pull);
  void
  setProgressCallback(ProgressCallback cb)
  {
    options_.progress = std::move(cb);
  }

  /** \brief Decompose. On failure (no normals, too few points, ...) logs a PCL_ERROR naming the
   * problem and leaves every output empty. */
  void
  extract(std::vector<pcl::PointIndices>& components);

  /** Guard i sees component i; z = 0 in 2D mode. */
  pcl::PointCloud<pcl::PointXYZ>::Ptr
  getGuards() const;
  /** Per guard, the cloud indices epsilon-visible from it (a superset of its component). */
  const std::vector<pcl::Indices>&
  getGuardVisibleSets() const
  {
    return visible_sets_;
  }
  /** Per cloud point: component + 1, 0 when not covered or invalid. */
  const std::vector<std::uint32_t>&
  getLabels() const
  {
    return labels_;
  }
  /** The input with labels 1..K (0: not covered or invalid), as pcl_viewer colours it. */
  pcl::PointCloud<pcl::PointXYZL>::Ptr
  getLabeledCloud() const;
  /** The input coloured by component (deterministic colours; grey: not covered). */
  pcl::PointCloud<pcl::PointXYZRGB>::Ptr
  getColoredCloud() const;

  /** What labelCloud did. */
  struct LabelReport {
    std::size_t by_guard = 0; ///< points labelled by the closest guard that epsilon-sees them
    std::size_t fallback = 0; ///< points no guard sees: label of the nearest labelled input point
    std::size_t invalid = 0;  ///< non-finite position or zero normal: label 0
    double seconds = 0.0;
  };
  /** \brief Label every point of another cloud of the same object (typically the dense
   * original of a subsampled input) as the last extract() would have: the closest guard that
   * epsilon-sees the point (at the epsilon of the last extract()), else the label of the
   * nearest labelled input point. Labels are component + 1; 0 for invalid points.
   * \param normals the cloud's normals; may be null when PointT == NormalT
   * \param progress optional, called after each guard with (guards done, guards)
   * \return false, with a PCL_ERROR, when extract() has not succeeded or the normals are
   * missing or of another size */
  bool
  labelCloud(const typename PointCloud::ConstPtr& cloud,
             const NormalsConstPtr& normals,
             std::vector<std::uint32_t>& labels,
             LabelReport* report = nullptr,
             const std::function<void(std::size_t, std::size_t)>& progress = {}) const;

  /** Fraction of the valid points covered by the last extract(). */
  double
  getCoverageReached() const
  {
    return result_.coverage;
  }
  std::size_t
  getLowerBound() const
  {
    return result_.lower_bound;
  }
  std::size_t
  getNumInvalidPoints() const
  {
    return num_invalid_;
  }
  std::size_t
  getNumValidPoints() const
  {
    return num_valid_;
  }
  /** The orientation score of the last input (pcl_astar::orientationScore): below -0.2 the
   * normals most likely point inward, and extract() warns. */
  double
  getOrientationScore() const
  {
    return orientation_score_;
  }
  /** Counters and timings of the last run (queries, kernels, seconds per phase). */
  const pcl_astar::core::DecompositionResult<3>&
  getStatistics() const
  {
    return result_;
  }
  double
  getEpsilonSeconds() const
  {
    return seconds_epsilon_;
  }

protected:
  using PCLBase<PointT>::input_;
  using PCLBase<PointT>::indices_;
  using PCLBase<PointT>::initCompute;
  using PCLBase<PointT>::deinitCompute;

private:
  template <int D>
  void
  run(const pcl_astar::CloudArrays& arrays);
  void
  clearOutputs();

  NormalsConstPtr normals_;
  SearchPtr search_;
  pcl_astar::core::DecompositionOptions options_;
  double epsilon_ = 2.0 * M_PI / 180.0;
  bool auto_epsilon_ = true;
  pcl_astar::EpsilonRule rule_ = pcl_astar::EpsilonRule::Robust;
  double quantile_ = 0.5;
  bool use_box_tree_ = false;
  std::size_t leaf_size_ = 16;
  int dim_ = 3;

  pcl_astar::EpsilonEstimate estimate_;
  pcl_astar::core::DecompositionResult<3> result_; ///< guards padded to 3D in 2D mode
  std::vector<pcl::Indices> visible_sets_;
  std::vector<std::uint32_t> labels_;
  std::size_t num_invalid_ = 0, num_valid_ = 0;
  double seconds_epsilon_ = 0.0;
  double orientation_score_ = 0.0;
};

} // namespace pcl

#ifdef PCL_NO_PRECOMPILE
#include <pcl_astar/impl/star_decomposition.hpp>
#endif
