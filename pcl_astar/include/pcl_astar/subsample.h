/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_astar/pcl_astar_export.h>

#include <pcl/filters/filter_indices.h>
#include <pcl/point_types.h>

#include <cstdint>
#include <string>

namespace pcl {

/** How StarSubsample draws a subset of setMaxPoints() points. */
enum class StarSubsampleRule {
  /** Evenly spaced along a Morton (Z-order) curve of the points' bounding cube: the finite
   * points sorted by their 21-bit-per-axis Morton code (equal codes by index), and the
   * ((k + 1/2) n / m)-th of them kept, k = 0 .. m-1. Every run of n/m consecutive points along
   * the curve gives one, so the subset is spread over the surface in proportion to its density,
   * without a random sample's clumps and holes. It depends on neither the seed nor the order the
   * points are stored in (except among points closer than 2^-21 of the extent). The default. */
  Spread,
  /** A uniform random subset, drawn from setSeed(). */
  Random
};

/** \brief The subsample a large cloud is decomposed on: one point per voxel, or a subset of a
 * given size, spread along a space-filling curve (the default) or seeded uniform random.
 *
 * - setVoxelSize(s) > 0: the first point (in index order) of each occupied voxel of a grid of
 *   cubes of side s anchored at the minimum corner of the finite points. At most 2^21 voxels
 *   per axis: a finer grid is refused (PCL_ERROR, empty output, getError() says why).
 * - otherwise setMaxPoints(n) with setRule(StarSubsampleRule::Spread): n of the finite points
 *   spread evenly along a Morton curve (see StarSubsampleRule::Spread); the same points for
 *   every seed. All finite points when there are fewer.
 * - setMaxPoints(n) with setRule(StarSubsampleRule::Random): a uniform random subset of n of the
 *   finite points, drawn with pcl_astar's portable generator (splitmix64) from setSeed(), so the
 *   same seed gives the same subset on every platform and standard library.
 *
 * The kept indices come back in ascending order. Points with a non-finite x, y or z are never
 * kept. setIndices(), setNegative() and getRemovedIndices() (with extract_removed_indices) work
 * as for every pcl::FilterIndices; filtering into a cloud (filter(PointCloud&)) copies the kept
 * points, keeping the cloud organized with setKeepOrganized(true).
 *
 * \code
 * pcl::StarSubsample<pcl::PointXYZ> sub;
 * sub.setInputCloud(cloud);
 * sub.setMaxPoints(200000);
 * pcl::Indices keep;
 * sub.filter(keep);
 * \endcode
 */
template <typename PointT>
class StarSubsample : public FilterIndices<PointT> {
public:
  /** Shared pointer. */
  using Ptr = shared_ptr<StarSubsample<PointT>>;
  /** Shared pointer to const. */
  using ConstPtr = shared_ptr<const StarSubsample<PointT>>;

  /** \param extract_removed_indices keep the indices that were not kept (getRemovedIndices) */
  explicit StarSubsample(bool extract_removed_indices = false)
  : FilterIndices<PointT>(extract_removed_indices)
  {
    this->filter_name_ = "StarSubsample";
  }

  /** \brief Side of the voxels, > 0; 0 turns voxel mode off. Throws pcl::PCLException on a
   * negative or non-finite size. */
  void
  setVoxelSize(double size);
  /** \brief The voxel side (0: random mode). */
  double
  getVoxelSize() const
  {
    return voxel_;
  }
  /** \brief Number of points of the subset (used when the voxel size is 0); 0 keeps every
   * finite point. */
  void
  setMaxPoints(std::size_t n)
  {
    max_points_ = n;
  }
  /** \brief The size of the subset. */
  std::size_t
  getMaxPoints() const
  {
    return max_points_;
  }
  /** \brief How the subset of setMaxPoints() points is drawn (default: Spread). */
  void
  setRule(StarSubsampleRule rule)
  {
    rule_ = rule;
  }
  /** \brief The rule of the subset. */
  StarSubsampleRule
  getRule() const
  {
    return rule_;
  }
  /** \brief Seed of the random subset (StarSubsampleRule::Random only). */
  void
  setSeed(std::uint64_t seed)
  {
    seed_ = seed;
  }
  /** \brief The seed of the random subset. */
  std::uint64_t
  getSeed() const
  {
    return seed_;
  }
  /** \brief Why the last filter() returned nothing, or empty when it succeeded. */
  const std::string&
  getError() const
  {
    return error_;
  }

protected:
  using FilterIndices<PointT>::input_;
  using FilterIndices<PointT>::indices_;
  using FilterIndices<PointT>::negative_;
  using FilterIndices<PointT>::removed_indices_;
  using FilterIndices<PointT>::extract_removed_indices_;

  /** \brief The kept indices (or, with setNegative(true), the others). */
  void
  applyFilter(Indices& indices) override;

private:
  /** The kept indices in voxel mode; false (with error_) when the grid is too fine. */
  bool
  voxelSubsample(const Indices& finite, const double lo[3], const double hi[3], Indices& keep);
  /** The kept indices in random mode. */
  void
  randomSubsample(Indices& finite, Indices& keep) const;
  /** The kept indices in spread mode. */
  void
  spreadSubsample(const Indices& finite, Indices& keep) const;

  double voxel_ = 0.0;
  std::size_t max_points_ = 0;
  std::uint64_t seed_ = 1;
  StarSubsampleRule rule_ = StarSubsampleRule::Spread;
  std::string error_;
};

} // namespace pcl

#ifdef PCL_NO_PRECOMPILE
#include <pcl_astar/impl/subsample.hpp>
#endif
