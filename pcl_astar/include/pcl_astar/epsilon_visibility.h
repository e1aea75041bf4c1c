/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The former names of pcl::VisibilityFilter, kept for one release so that existing code still
 * compiles (with a deprecation warning) and behaves as before. New code includes
 * <pcl_astar/visibility_filter.h>.
 */
#pragma once

#include <pcl_astar/visibility_filter.h>

namespace pcl {

/** \brief Deprecated: a pcl::VisibilityFilter that starts on epsilon-visibility, as this name
 * always did (pcl::VisibilityFilter starts on disc visibility); its messages and
 * getClassName() say "EpsilonVisibility". */
template <typename PointT, typename NormalT = PointT>
class [[deprecated("use pcl::VisibilityFilter with setVisibilityModel("
                   "pcl_astar::core::VisibilityModel::Epsilon)")]] EpsilonVisibility
: public VisibilityFilter<PointT, NormalT> {
public:
  /** \param[in] extract_removed_indices keep the removed indices (getRemovedIndices) */
  explicit EpsilonVisibility(bool extract_removed_indices = false)
  : VisibilityFilter<PointT, NormalT>(extract_removed_indices)
  {
    this->filter_name_ = "EpsilonVisibility";
    this->setVisibilityModel(pcl_astar::core::VisibilityModel::Epsilon);
  }
};

/** \brief Deprecated: a pcl::VisibilityFilter that starts on disc visibility; the same as
 * pcl::VisibilityFilter with setVisibilityModel(pcl_astar::core::VisibilityModel::Disc), except
 * that its messages and getClassName() say "DiscVisibility". */
template <typename PointT, typename NormalT = PointT>
class [[deprecated("use pcl::VisibilityFilter with setVisibilityModel("
                   "pcl_astar::core::VisibilityModel::Disc)")]] DiscVisibility
: public VisibilityFilter<PointT, NormalT> {
public:
  /** \param[in] extract_removed_indices keep the removed indices (getRemovedIndices) */
  explicit DiscVisibility(bool extract_removed_indices = false)
  : VisibilityFilter<PointT, NormalT>(extract_removed_indices)
  {
    this->filter_name_ = "DiscVisibility";
    this->setVisibilityModel(pcl_astar::core::VisibilityModel::Disc);
  }
};

} // namespace pcl
