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

/** \brief The subsample a large cloud is decomposed on: one point per voxel, or a seeded
 * uniform random subset of a given size.
 *
 * - setVoxelSize(s) > 0: the first point (in index order) of each occupied voxel of a grid of
 *   cubes of side s anchored at the minimum corner of the finite points. At most 2^21 voxels
 *   per axis: a finer grid is refused (PCL_ERROR, empty output, getError() says why).
 * - otherwise setMaxPoints(n): a uniform random subset of n of the finite points, drawn with
 *   pcl_astar's portable generator (splitmix64) from setSeed(), so the same seed gives the same
 *   subset on every platform and standard library; all finite points when there are fewer.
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
  /** \brief Number of points of the random subset (used when the voxel size is 0); 0 keeps
   * every finite point. */
  void
  setMaxPoints(std::size_t n)
  {
    max_points_ = n;
  }
  /** \brief The size of the random subset. */
  std::size_t
  getMaxPoints() const
  {
    return max_points_;
  }
  /** \brief Seed of the random subset. */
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

  double voxel_ = 0.0;
  std::size_t max_points_ = 0;
  std::uint64_t seed_ = 1;
  std::string error_;
};

} // namespace pcl

#ifdef PCL_NO_PRECOMPILE
#include <pcl_astar/impl/subsample.hpp>
#endif
