/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_astar/pcl_adaptor.h>
#include <pcl_astar/core/disc_visibility.h>
#include <pcl_astar/core/neighbours.h>
#include <pcl_astar/core/visibility.h>
#include <pcl_astar/visibility_filter.h>

#include <pcl/console/print.h>
#include <pcl/exceptions.h>

#include <cmath>
#include <exception>
#include <string>
#include <type_traits>
#include <vector>

template <typename PointT, typename NormalT>
void
pcl::VisibilityFilter<PointT, NormalT>::setViewPoint(float vpx, float vpy, float vpz)
{
  if (!std::isfinite(vpx) || !std::isfinite(vpy) || !std::isfinite(vpz))
    PCL_THROW_EXCEPTION(pcl::PCLException,
                        "[pcl::" << filter_name_ << "::setViewPoint] the viewpoint must be finite");
  viewpoint_[0] = vpx;
  viewpoint_[1] = vpy;
  viewpoint_[2] = vpz;
}

template <typename PointT, typename NormalT>
void
pcl::VisibilityFilter<PointT, NormalT>::setEpsilon(double epsilon)
{
  if (!std::isfinite(epsilon) || !(epsilon > 0.0) || !(epsilon <= M_PI / 2.0 + 1e-12))
    PCL_THROW_EXCEPTION(pcl::PCLException,
                        "[pcl::" << filter_name_ << "::setEpsilon] epsilon must be in (0, pi/2] "
                        "radians, got " << epsilon);
  epsilon_ = epsilon;
}

template <typename PointT, typename NormalT>
void
pcl::VisibilityFilter<PointT, NormalT>::setLeafSize(std::size_t leaf_size)
{
  if (leaf_size == 0)
    PCL_THROW_EXCEPTION(pcl::PCLException,
                        "[pcl::" << filter_name_ << "::setLeafSize] the leaf size must be at least 1");
  leaf_size_ = leaf_size;
}

template <typename PointT, typename NormalT>
void
pcl::VisibilityFilter<PointT, NormalT>::setDiscScale(double scale)
{
  if (!std::isfinite(scale) || scale < 0.0)
    PCL_THROW_EXCEPTION(pcl::PCLException,
                        "[pcl::" << filter_name_ << "::setDiscScale] the disc radius scale must "
                        "be finite and >= 0 (0: from the sampling), got " << scale);
  disc_scale_ = scale;
}

template <typename PointT, typename NormalT>
void
pcl::VisibilityFilter<PointT, NormalT>::setDiscNearFront(double median_radii)
{
  if (!std::isfinite(median_radii) || median_radii < 0.0)
    PCL_THROW_EXCEPTION(pcl::PCLException,
                        "[pcl::" << filter_name_ << "::setDiscNearFront] the near front reach must "
                        "be finite and >= 0, got " << median_radii);
  disc_near_front_ = median_radii;
}

template <typename PointT, typename NormalT>
void
pcl::VisibilityFilter<PointT, NormalT>::visibleMask(const std::vector<float>& positions,
                                                     const std::vector<float>& normals,
                                                     std::size_t n,
                                                     std::vector<std::uint8_t>& mask) const
{
  const double x[3] = {viewpoint_[0], viewpoint_[1], viewpoint_[2]};
  if (model_ == pcl_astar::core::VisibilityModel::Disc) {
    pcl_astar::core::PointData<3> data(positions.data(), normals.data(), n, true, leaf_size_);
    pcl_astar::core::DiscModel<3> discs(data, pcl_astar::core::nearestNeighbours(data, 8), disc_scale_);
    discs.setNearFront(disc_near_front_);
    discs.setSubpixel(disc_subpixel_);
    pcl_astar::core::DiscVisibilityQuery<3> query(discs);
    query.compute(x);
    mask = query.visibleMask();
    return;
  }
  pcl_astar::core::PointData<3> data(positions.data(), normals.data(), n, use_box_tree_,
                                     leaf_size_);
  pcl_astar::core::EpsilonVisibilityQuery<3> query(data, epsilon_);
  query.compute(x, use_box_tree_ ? pcl_astar::core::QueryMethod::BoxTree
                                 : pcl_astar::core::QueryMethod::FlatScan);
  mask = query.visibleMask();
}

template <typename PointT, typename NormalT>
void
pcl::VisibilityFilter<PointT, NormalT>::applyFilter(Indices& indices)
{
  indices.clear();
  removed_indices_->clear();
  num_invalid_ = 0;
  num_renormalised_ = 0;
  last_error_.clear();

  const NormalsConstPtr normals = pcl_astar::resolveNormals<PointT, NormalT>(
      input_, normals_, "pcl::" + filter_name_ + "::applyFilter");
  if (!normals) {
    last_error_ = "no normals for the input cloud (see the message above)";
    return;
  }
  if (!pcl_astar::checkIndices(indices_.get(), input_->size(),
                               "pcl::" + filter_name_ + "::applyFilter")) {
    last_error_ = "indices outside the input cloud (see the message above)";
    return;
  }

  const pcl_astar::CloudArrays arrays =
      pcl_astar::toCloudArrays(*input_, *normals, indices_.get(), 3);
  num_invalid_ = arrays.check.dropped();
  num_renormalised_ = arrays.check.renormalised;
  // Like PCL's filters, silent about NaN points (getNumInvalidPoints() counts them).
  if (num_invalid_ > 0)
    PCL_DEBUG("[pcl::%s::applyFilter] %zu of %zu points skipped as never visible: %zu with a "
             "non-finite position, %zu with a zero or non-finite normal.\n",
             filter_name_.c_str(), num_invalid_, arrays.check.considered,
             arrays.check.invalid_position, arrays.check.invalid_normal);

  std::vector<std::uint8_t> visible(input_->size(), 0);
  try {
    std::vector<std::uint8_t> mask;
    visibleMask(arrays.positions, arrays.normals, arrays.size(), mask);
    for (std::size_t j = 0; j < mask.size(); ++j)
      if (mask[j])
        visible[static_cast<std::size_t>(arrays.cloud_index[j])] = 1;
  }
  catch (const std::exception& e) {
    PCL_ERROR("[pcl::%s::applyFilter] %s\n", filter_name_.c_str(), e.what());
    last_error_ = e.what();
    return;
  }

  // Which cloud indices are valid, so invalid ones are removed in both modes.
  std::vector<std::uint8_t> valid(input_->size(), 0);
  for (const auto idx : arrays.cloud_index)
    valid[static_cast<std::size_t>(idx)] = 1;

  indices.reserve(indices_->size());
  for (const auto idx : *indices_) {
    const auto k = static_cast<std::size_t>(idx);
    const bool keep = valid[k] && (static_cast<bool>(visible[k]) != negative_);
    if (keep)
      indices.push_back(idx);
    else if (extract_removed_indices_)
      removed_indices_->push_back(idx);
  }
}

#define PCL_INSTANTIATE_VisibilityFilter(T, NT)                                                \
  template class PCL_ASTAR_EXPORTS pcl::VisibilityFilter<T, NT>;
