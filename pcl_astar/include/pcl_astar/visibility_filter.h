/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_astar/core/decomposition.h>
#include <pcl_astar/pcl_adaptor.h>
#include <pcl_astar/pcl_astar_export.h>

#include <pcl/filters/filter_indices.h>
#include <pcl/pcl_macros.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>

namespace pcl {

/** \brief Keeps the points of a cloud that are visible from a viewpoint, under one of two
 * visibility models (setVisibilityModel):
 *
 * - pcl_astar::core::VisibilityModel::Disc (the default): disc visibility. Each sample is an
 *   oriented disc of a radius that follows its local spacing, a point visible when no back disc
 *   (nor, by default, a front disc near the viewpoint) lies between it and the viewpoint
 *   (pcl_astar::core::DiscVisibilityQuery). Measured closer to exact visibility than
 *   epsilon-visibility on every shared model (docs/visibility.md); also the default of
 *   pcl_astar_visible and of pcl::StarDecomposition.
 * - pcl_astar::core::VisibilityModel::Epsilon: the paper's epsilon-visibility. A point p with outward normal n is epsilon-visible from the viewpoint x
 *   when it is not a back point (n . (p - x) >= 0: x is on the inner side of p's tangent plane)
 *   and no back point in p's epsilon-view bucket is closer to x (Lien, "Approximate Star-Shaped
 *   Decomposition of Point Set Data", PBG 2007, Section 3 and Algorithm 5.1; the box tree of
 *   Section 5.2 makes it output-sensitive).
 *
 * Two refinements of the disc model are on by default here and off in pcl::StarDecomposition
 * (pcl_astar::core::DecompositionOptions::disc_near_front and disc_subpixel): the near front
 * discs (setDiscNearFront, 60 median radii) and the bilinear depth test (setDiscSubpixel). For
 * one viewpoint's visible set, what this filter returns, both bring it closer to exact
 * visibility: on the shared models the near front discs raised precision with recall
 * unchanged, at 1.6 to 6 times the time of a query, and the bilinear test raised precision and
 * recall for at most 15% more time (docs/visibility.md). In the decomposition they cost guards
 * and time instead: with the near front discs it took 5 to 35% longer and placed more guards
 * on the cubes and venus, with the bilinear test the cubes got a fifth guard.
 *
 * The viewpoint is meant to be inside the shape: from outside a closed surface, nothing is
 * visible.
 *
 * Normals come from the cloud itself when PointT == NormalT (e.g. pcl::PointNormal), or from
 * setInputNormals. Points with a non-finite position or a zero or non-finite normal are never
 * kept, in either negative mode (like pcl::PassThrough does with NaN points); they are counted
 * (getNumInvalidPoints) and, like PCL's filters, not warned about (PCL_DEBUG only). Non-unit
 * normals are normalised.
 *
 * With setIndices, only the indexed points are considered: they alone are returned, and they
 * alone occlude (a back point outside the indices hides nothing). To test a subset against the
 * whole cloud's occluders, filter the whole cloud and intersect. Indices outside the cloud are
 * refused with a PCL_ERROR and an empty result.
 *
 * \code
 * pcl::VisibilityFilter<pcl::PointNormal> vis;
 * vis.setInputCloud(cloud);
 * vis.setViewPoint(0.f, 0.f, 0.f);
 * vis.setVisibilityModel(pcl_astar::core::VisibilityModel::Disc); // or Epsilon, with setEpsilon
 * pcl::Indices visible;
 * vis.filter(visible);
 * \endcode
 */
template <typename PointT, typename NormalT = PointT>
class VisibilityFilter : public FilterIndices<PointT>, public pcl_astar::InputNormals<NormalT> {
public:
  /** Shared pointer. */
  using Ptr = shared_ptr<VisibilityFilter<PointT, NormalT>>;
  /** Shared pointer to const. */
  using ConstPtr = shared_ptr<const VisibilityFilter<PointT, NormalT>>;
  /** The input cloud type. */
  using PointCloud = pcl::PointCloud<PointT>;
  /** The normals' cloud type. */
  using Normals = pcl::PointCloud<NormalT>;
  /** Shared pointer to const normals. */
  using NormalsConstPtr = typename Normals::ConstPtr;

  /** \param[in] extract_removed_indices keep the removed indices (getRemovedIndices) */
  explicit VisibilityFilter(bool extract_removed_indices = false)
  : FilterIndices<PointT>(extract_removed_indices)
  {
    this->filter_name_ = "VisibilityFilter";
  }

  /** \brief The viewpoint (the guard). \throws pcl::PCLException on a non-finite coordinate */
  void
  setViewPoint(float vpx, float vpy, float vpz);
  /** The viewpoint. */
  void
  getViewPoint(float& vpx, float& vpy, float& vpz) const
  {
    vpx = viewpoint_[0];
    vpy = viewpoint_[1];
    vpz = viewpoint_[2];
  }

  /** \brief Angular size of an epsilon-view bucket, in radians (default 2 degrees).
   * \throws pcl::PCLException when outside (0, pi/2] */
  void
  setEpsilon(double epsilon);
  /** Epsilon in radians. */
  double
  getEpsilon() const
  {
    return epsilon_;
  }

  /** \brief Use the box tree of Lien 2007, Section 5.2, or the flat scan (default); both give
   * exactly the same result. The flat scan is the default because it measured faster on every
   * shape benchmarked so far (bench/bench_visibility: 1.5 to 2.5 times at 100k and 1M points,
   * guards seeing 25 to 45% of the cloud); see docs/visibility.md. */
  void
  setUseBoxTree(bool use)
  {
    use_box_tree_ = use;
  }
  /** Whether box-tree queries are used. */
  bool
  getUseBoxTree() const
  {
    return use_box_tree_;
  }

  /** \brief Largest number of points in a box-tree leaf (default 16, the paper's).
   * \throws pcl::PCLException when 0 */
  void
  setLeafSize(std::size_t leaf_size);
  /** The box-tree leaf size. */
  std::size_t
  getLeafSize() const
  {
    return leaf_size_;
  }

  /** \brief The visibility model: disc visibility (the default, measured closer to exact
   * visibility, docs/visibility.md) or the paper's epsilon-visibility. With discs, epsilon
   * and the box-tree switch do not apply; with epsilon, the disc settings do not. */
  void
  setVisibilityModel(pcl_astar::core::VisibilityModel m)
  {
    model_ = m;
  }
  /** The visibility model. */
  pcl_astar::core::VisibilityModel
  getVisibilityModel() const
  {
    return model_;
  }
  /** \brief Disc radius scale, times the distance to the 6th neighbour (default 0: chosen from
   * the sampling, pcl_astar::core::DiscModel::scaleFromSampling).
   * \throws pcl::PCLException when negative or not finite */
  void
  setDiscScale(double scale);
  /** The disc radius scale (0: from the sampling). */
  double
  getDiscScale() const
  {
    return disc_scale_;
  }
  /** \brief With disc visibility, front discs within this many median radii of the viewpoint
   * hide the points behind them too (default pcl_astar::core::DiscModel::kDefaultNearFront, 60;
   * 0: the back discs only, pcl::StarDecomposition's default, for the reasons in the class
   * documentation; pcl_astar::core::DiscModel::setNearFront).
   * \throws pcl::PCLException when negative or not finite */
  void
  setDiscNearFront(double median_radii);
  /** The reach of the near front discs, in median radii. */
  double
  getDiscNearFront() const
  {
    return disc_near_front_;
  }
  /** \brief The bilinear depth test of disc visibility (default on, closer to exact
   * visibility; off in pcl::StarDecomposition, for the reasons in the class documentation;
   * pcl_astar::core::DiscModel::setSubpixel). */
  void
  setDiscSubpixel(bool on)
  {
    disc_subpixel_ = on;
  }
  /** Whether the bilinear depth test is on. */
  bool
  getDiscSubpixel() const
  {
    return disc_subpixel_;
  }

  /** Points of the last call skipped for a non-finite position or a bad normal. */
  std::size_t
  getNumInvalidPoints() const
  {
    return num_invalid_;
  }
  /** Non-unit normals normalised in the last call. */
  std::size_t
  getNumRenormalised() const
  {
    return num_renormalised_;
  }
  /** \brief Why the last filter() gave no result, empty when it ran: normals missing or of the
   * wrong size, indices outside the cloud, or points the query refuses (say, beyond the scales
   * of single precision, core::scaleProblem). The same text went to PCL_ERROR. (PCL's own
   * check before filtering, a missing input cloud, leaves it as it was.) An empty result with
   * an empty message means that nothing is visible. */
  const std::string&
  getLastError() const
  {
    return last_error_;
  }

protected:
  using PCLBase<PointT>::input_;
  using PCLBase<PointT>::indices_;
  using Filter<PointT>::filter_name_;
  using Filter<PointT>::removed_indices_;
  using Filter<PointT>::extract_removed_indices_;
  using FilterIndices<PointT>::negative_;
  using pcl_astar::InputNormals<NormalT>::normals_;

  /** \brief The indices of the visible points (or, with setNegative(true), the others). */
  void
  applyFilter(Indices& indices) override;

private:
  /** The visible mask (input order of the arrays) from the chosen model. */
  void
  visibleMask(const std::vector<float>& positions,
              const std::vector<float>& normals,
              std::size_t n,
              std::vector<std::uint8_t>& mask) const;

  float viewpoint_[3] = {0.f, 0.f, 0.f};
  pcl_astar::core::VisibilityModel model_ = pcl_astar::core::VisibilityModel::Disc;
  double disc_scale_ = 0.0;
  double disc_near_front_ = pcl_astar::core::DiscModel<3>::kDefaultNearFront;
  bool disc_subpixel_ = pcl_astar::core::DiscModel<3>::kDefaultSubpixel;
  double epsilon_ = 2.0 * M_PI / 180.0;
  bool use_box_tree_ = false;
  std::size_t leaf_size_ = 16;
  std::size_t num_invalid_ = 0;
  std::size_t num_renormalised_ = 0;
  std::string last_error_;
};

} // namespace pcl

#ifdef PCL_NO_PRECOMPILE
#include <pcl_astar/impl/visibility_filter.hpp>
#endif
