/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_astar/outward_normal_estimation.h>

#include <pcl/common/copy_point.h>
#include <pcl/console/print.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/search/kdtree.h>

#include <cmath>
#include <limits>
#include <type_traits>

namespace pcl {

template <typename PointInT, typename PointOutT>
bool
OutwardNormalEstimation<PointInT, PointOutT>::setKSearch(int k)
{
  if (k < 3 || k > 1000) {
    PCL_ERROR("[pcl::OutwardNormalEstimation::setKSearch] k = %d: a plane needs 3 to 1000 "
              "neighbours.\n",
              k);
    return false;
  }
  k_ = k;
  radius_ = 0.0;
  return true;
}

template <typename PointInT, typename PointOutT>
bool
OutwardNormalEstimation<PointInT, PointOutT>::setRadiusSearch(double radius)
{
  if (!(radius >= 0.0) || !std::isfinite(radius)) {
    PCL_ERROR("[pcl::OutwardNormalEstimation::setRadiusSearch] radius %g must be finite and "
              ">= 0 (0 = use k).\n",
              radius);
    return false;
  }
  radius_ = radius;
  return true;
}

template <typename PointInT, typename PointOutT>
bool
OutwardNormalEstimation<PointInT, PointOutT>::setOrientationNeighbours(int k)
{
  if (k < 1 || k > 100) {
    PCL_ERROR("[pcl::OutwardNormalEstimation::setOrientationNeighbours] %d is outside 1..100.\n",
              k);
    return false;
  }
  options_.neighbours = k;
  return true;
}

template <typename PointInT, typename PointOutT>
bool
OutwardNormalEstimation<PointInT, PointOutT>::setNumberOfThreads(int threads)
{
  if (threads < 0 || threads > 1024) {
    PCL_ERROR("[pcl::OutwardNormalEstimation::setNumberOfThreads] %d is outside 0..1024.\n",
              threads);
    return false;
  }
  threads_ = threads;
  options_.threads = threads;
  return true;
}

template <typename PointInT, typename PointOutT>
bool
OutwardNormalEstimation<PointInT, PointOutT>::compute(PointCloudOut& output)
{
  report_ = {};
  if (!input_ || input_->empty()) {
    PCL_ERROR("[pcl::OutwardNormalEstimation::compute] The input cloud is missing or empty.\n");
    return false;
  }
  if (!initCompute())
    return false;
  const pcl::Indices& idx = *indices_;
  if (idx.empty()) {
    PCL_ERROR("[pcl::OutwardNormalEstimation::compute] The indices are empty.\n");
    deinitCompute();
    return false;
  }
  if (given_ && given_->size() != input_->size()) {
    PCL_ERROR("[pcl::OutwardNormalEstimation::compute] %zu given normals for %zu points; they "
              "must match one to one.\n",
              static_cast<std::size_t>(given_->size()), static_cast<std::size_t>(input_->size()));
    deinitCompute();
    return false;
  }

  // Normals, one per index.
  Normals normals;
  if (given_) {
    normals.resize(idx.size());
    for (std::size_t k = 0; k < idx.size(); ++k)
      normals[k] = (*given_)[idx[k]];
  } else {
    if (progress_)
      progress_("estimating");
    // PCA over a copy in Morton order: neighbours near in memory make the search several
    // times faster on clouds stored in random or scan order.
    std::vector<float> xyz(idx.size() * 3);
    for (std::size_t k = 0; k < idx.size(); ++k) {
      const PointInT& p = (*input_)[idx[k]];
      xyz[3 * k] = p.x;
      xyz[3 * k + 1] = p.y;
      xyz[3 * k + 2] = p.z;
    }
    const std::vector<std::uint32_t> order = pcl_astar::mortonOrder(xyz.data(), idx.size(), 3);
    typename PointCloudIn::Ptr sorted(new PointCloudIn);
    sorted->resize(idx.size());
    for (std::size_t k = 0; k < idx.size(); ++k)
      (*sorted)[k] = (*input_)[idx[order[k]]];
    sorted->is_dense = false;
    pcl::NormalEstimationOMP<PointInT, pcl::Normal> ne(threads_);
    ne.setInputCloud(sorted);
    ne.setSearchMethod(typename pcl::search::KdTree<PointInT>::Ptr(new pcl::search::KdTree<PointInT>(false)));
    if (radius_ > 0.0)
      ne.setRadiusSearch(radius_);
    else
      ne.setKSearch(k_);
    Normals sorted_normals;
    ne.compute(sorted_normals);
    normals.resize(idx.size());
    for (std::size_t k = 0; k < idx.size(); ++k)
      normals[order[k]] = sorted_normals[k];
  }

  std::vector<float> pos(idx.size() * 3), nrm(idx.size() * 3);
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const PointInT& p = (*input_)[idx[k]];
    pos[3 * k] = p.x;
    pos[3 * k + 1] = p.y;
    pos[3 * k + 2] = p.z;
    nrm[3 * k] = normals[k].normal_x;
    nrm[3 * k + 1] = normals[k].normal_y;
    nrm[3 * k + 2] = normals[k].normal_z;
  }
  report_ = pcl_astar::orientNormals(pos, nrm, 3, options_, progress_);

  const float nan = std::numeric_limits<float>::quiet_NaN();
  output.resize(idx.size());
  output.header = input_->header;
  output.width = static_cast<std::uint32_t>(idx.size());
  output.height = 1;
  output.is_dense = true;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    PointOutT& o = output[k];
    if constexpr (!std::is_same<PointOutT, pcl::Normal>::value)
      pcl::copyPoint((*input_)[idx[k]], o);
    const bool ok = std::isfinite(nrm[3 * k]) && std::isfinite(nrm[3 * k + 1]) &&
                    std::isfinite(nrm[3 * k + 2]) &&
                    (nrm[3 * k] != 0.f || nrm[3 * k + 1] != 0.f || nrm[3 * k + 2] != 0.f) &&
                    std::isfinite(pos[3 * k]) && std::isfinite(pos[3 * k + 1]) &&
                    std::isfinite(pos[3 * k + 2]);
    o.normal_x = ok ? nrm[3 * k] : nan;
    o.normal_y = ok ? nrm[3 * k + 1] : nan;
    o.normal_z = ok ? nrm[3 * k + 2] : nan;
    o.curvature = ok ? normals[k].curvature : nan;
    output.is_dense = output.is_dense && ok;
  }
  if (!report_.trustworthy())
    PCL_WARN("[pcl::OutwardNormalEstimation] The orientation is doubtful: %s. Thin parts or "
             "sparse sampling are the usual causes; try more neighbours (setKSearch) or check "
             "the result.\n",
             report_.summary().c_str());
  deinitCompute();
  return true;
}

} // namespace pcl

#define PCL_INSTANTIATE_OutwardNormalEstimation(T, OutT)                                       \
  template class PCL_ASTAR_EXPORTS pcl::OutwardNormalEstimation<T, OutT>;
