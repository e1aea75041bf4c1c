/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_astar/normal_orientation.h>

#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <functional>

namespace pcl {

/** \brief Normals that point out of the object: estimated by PCL's NormalEstimationOMP (or
 * given), then made consistent over a minimum spanning tree of a k-nearest-neighbour graph
 * and given the outward sign per connected part (pcl_astar::orientNormals).
 *
 * PCL's NormalEstimation only flips normals toward a viewpoint, which is wrong for an object
 * scanned from all sides; this class is what pcl::StarDecomposition needs for raw scans.
 *
 * \code
 * pcl::OutwardNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
 * ne.setInputCloud(cloud);
 * ne.setKSearch(16);
 * pcl::PointCloud<pcl::Normal> normals;
 * ne.compute(normals);                      // one normal per input point (or index)
 * if (!ne.getReport().trustworthy()) ...    // e.g. thin parts, see docs/normals.md
 * \endcode
 *
 * The output has one point per index (per point of the input without indices). When PointOutT
 * has coordinates (pcl::PointNormal) they are copied from the input. Points whose normal
 * cannot be estimated (non-finite position, too few neighbours) get NaN normals. */
template <typename PointInT, typename PointOutT = pcl::Normal>
class OutwardNormalEstimation : public PCLBase<PointInT> {
public:
  /** The input cloud type. */
  using PointCloudIn = pcl::PointCloud<PointInT>;
  /** The output cloud type. */
  using PointCloudOut = pcl::PointCloud<PointOutT>;
  /** Normals, as given or estimated. */
  using Normals = pcl::PointCloud<pcl::Normal>;
  /** Progress callback, called with a phase name. */
  using Progress = std::function<void(const char*)>;

  /** \brief Neighbours for the PCA normal estimate, 3..1000 (default 16); clears the radius.
   * \throws pcl::PCLException otherwise */
  void
  setKSearch(int k);
  /** Neighbours of the PCA estimate (0 when a radius is used). */
  int
  getKSearch() const
  {
    return k_;
  }
  /** \brief Radius for the PCA normal estimate instead of k (> 0); 0 goes back to k.
   * \throws pcl::PCLException on a negative or non-finite radius */
  void
  setRadiusSearch(double radius);
  /** Radius of the PCA estimate (0: k is used). */
  double
  getRadiusSearch() const
  {
    return radius_;
  }
  /** \brief Neighbours per point of the orientation graph, 1..100 (default 10).
   * \throws pcl::PCLException otherwise */
  void
  setOrientationNeighbours(int k);
  /** Neighbours per point of the orientation graph. */
  int
  getOrientationNeighbours() const
  {
    return options_.neighbours;
  }
  /** \brief Threads (0 = all hardware threads, the default); results do not depend on it.
   * \throws pcl::PCLException outside 0..1024 */
  void
  setNumberOfThreads(int threads);
  /** Orient these normals (one per input point) instead of estimating new ones. */
  void
  setInputNormals(const Normals::ConstPtr& normals)
  {
    given_ = normals;
  }
  /** Called at the start of each phase ("estimating", "neighbours", "tree", "signs"). */
  void
  setProgressCallback(Progress cb)
  {
    progress_ = std::move(cb);
  }

  /** Estimate (or take) and orient the normals. Returns false, with a PCL_ERROR naming the
   * problem, on a missing or empty input, or given normals of the wrong size. */
  bool
  compute(PointCloudOut& output);

  /** What the last compute() found; warns through PCL_WARN when not trustworthy(). */
  const pcl_astar::OrientationReport&
  getReport() const
  {
    return report_;
  }

protected:
  using PCLBase<PointInT>::input_;
  using PCLBase<PointInT>::indices_;
  using PCLBase<PointInT>::initCompute;
  using PCLBase<PointInT>::deinitCompute;

private:
  /** Indices, and given normals, fit the input; else PCL_ERROR and false. */
  bool
  checkInput() const;
  /** PCA normals (PCL's NormalEstimationOMP, with its search) of the points \a idx, in that
   * order: the radius search. */
  void
  estimate(const pcl::Indices& idx, Normals& normals) const;
  /** PCA normals of the points \a pos (3 floats each) over each one and its k - 1 nearest in
   * \a nb: the k search, shared with the orientation. */
  void
  estimate(const std::vector<float>& pos, const pcl_astar::core::Neighbours& nb, Normals& normals) const;
  /** x y z of the input points \a idx, in that order. */
  std::vector<float>
  positionsOf(const pcl::Indices& idx) const;
  /** \a idx in Morton order, \a first_of (slots into idx) following it. */
  void
  mortonSort(pcl::Indices& idx, std::vector<std::size_t>& first_of) const;
  /** One output point per index: its coordinates (when PointOutT has them) and the oriented
   * normal of its distinct position (NaN where none could be computed). */
  void
  writeOutput(const std::vector<std::size_t>& first_of,
              const std::vector<float>& pos,
              const std::vector<float>& nrm,
              const Normals& normals,
              PointCloudOut& output) const;

  int k_ = 16;
  double radius_ = 0.0;
  int threads_ = 0;
  pcl_astar::OrientationOptions options_;
  Normals::ConstPtr given_;
  Progress progress_;
  pcl_astar::OrientationReport report_;
};

} // namespace pcl

#ifdef PCL_NO_PRECOMPILE
#include <pcl_astar/impl/outward_normal_estimation.hpp>
#endif
