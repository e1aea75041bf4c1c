/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_astar/core/decomposition.h>
#include <pcl_astar/core/sort_keys.h>
#include <pcl_astar/normal_orientation.h>
#include <pcl_astar/subsample.h>

#include <pcl/console/print.h>
#include <pcl/exceptions.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_set>

template <typename PointT>
void
pcl::StarSubsample<PointT>::setVoxelSize(double size)
{
  if (!std::isfinite(size) || size < 0.0)
    PCL_THROW_EXCEPTION(pcl::PCLException, "[pcl::StarSubsample::setVoxelSize] the voxel size "
                                           "must be finite and >= 0 (0 = off), got " << size);
  voxel_ = size;
}

template <typename PointT>
void
pcl::StarSubsample<PointT>::applyFilter(Indices& indices)
{
  error_.clear();
  indices.clear();
  Indices finite;
  finite.reserve(indices_->size());
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (const auto i : *indices_) {
    const auto& p = (*input_)[static_cast<std::size_t>(i)];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      continue;
    finite.push_back(i);
    const double v[3] = {p.x, p.y, p.z};
    for (int j = 0; j < 3; ++j) {
      lo[j] = std::min(lo[j], v[j]);
      hi[j] = std::max(hi[j], v[j]);
    }
  }
  Indices keep;
  if (voxel_ > 0.0) {
    if (!voxelSubsample(finite, lo, hi, keep)) {
      PCL_ERROR("[pcl::%s::applyFilter] %s\n", this->getClassName().c_str(), error_.c_str());
      if (extract_removed_indices_)
        removed_indices_->clear();
      return;
    }
  }
  else if (rule_ == StarSubsampleRule::Random)
    randomSubsample(finite, keep);
  else
    spreadSubsample(finite, keep);
  // keep is ascending among the input indices; the complement in the order of indices_.
  Indices sorted_keep = keep;
  std::sort(sorted_keep.begin(), sorted_keep.end());
  Indices rest;
  if (negative_ || extract_removed_indices_)
    for (const auto i : *indices_)
      if (!std::binary_search(sorted_keep.begin(), sorted_keep.end(), i))
        rest.push_back(i);
  if (extract_removed_indices_)
    *removed_indices_ = negative_ ? keep : rest;
  indices = negative_ ? std::move(rest) : std::move(keep);
}

template <typename PointT>
bool
pcl::StarSubsample<PointT>::voxelSubsample(const Indices& finite,
                                           const double lo[3],
                                           const double hi[3],
                                           Indices& keep)
{
  constexpr double kCells = 2097152.0; // 2^21 cells per axis fit a 64-bit key
  for (int j = 0; j < 3; ++j)
    if (!finite.empty() && (hi[j] - lo[j]) / voxel_ >= kCells - 1.0) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "voxel %g is too small for the cloud's extent (%g along one axis): at most "
                    "2^21 voxels per axis.",
                    voxel_, hi[j] - lo[j]);
      error_ = buf;
      return false;
    }
  std::unordered_set<std::uint64_t> seen;
  seen.reserve(finite.size() / 4 + 16);
  for (const auto i : finite) {
    const auto& p = (*input_)[static_cast<std::size_t>(i)];
    const double v[3] = {p.x, p.y, p.z};
    std::uint64_t key = 0;
    for (int j = 0; j < 3; ++j)
      key = (key << 21) | static_cast<std::uint64_t>(std::floor((v[j] - lo[j]) / voxel_));
    if (seen.insert(key).second)
      keep.push_back(i);
  }
  return true;
}

template <typename PointT>
void
pcl::StarSubsample<PointT>::randomSubsample(Indices& finite, Indices& keep) const
{
  if (max_points_ == 0 || finite.size() <= max_points_) {
    keep = finite;
    return;
  }
  // A partial Fisher-Yates shuffle: the first max_points_ entries are a uniform subset.
  std::uint64_t state = seed_ ^ 0x5bd1e995u;
  for (std::size_t k = 0; k < max_points_; ++k) {
    const std::size_t r =
        k + static_cast<std::size_t>(pcl_astar::core::randomBelow(state, finite.size() - k));
    std::swap(finite[k], finite[r]);
  }
  keep.assign(finite.begin(), finite.begin() + static_cast<std::ptrdiff_t>(max_points_));
  std::sort(keep.begin(), keep.end());
}

template <typename PointT>
void
pcl::StarSubsample<PointT>::spreadSubsample(const Indices& finite, Indices& keep) const
{
  const std::size_t n = finite.size(), m = max_points_;
  if (m == 0 || n <= m) {
    keep = finite;
    return;
  }
  std::vector<float> xyz(3 * n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto& p = (*input_)[static_cast<std::size_t>(finite[k])];
    xyz[3 * k] = p.x;
    xyz[3 * k + 1] = p.y;
    xyz[3 * k + 2] = p.z;
  }
  // finite is ascending, so equal Morton codes come in index order. (The positions are freed
  // before the sort, which needs a second buffer: 10M points peak at 0.3 GB here.)
  auto keyed = pcl_astar::detail::mortonKeys(xyz.data(), n, 3);
  std::vector<float>().swap(xyz);
  pcl_astar::core::sortKeyed(keyed);
  // The k-th kept point is the floor((2k + 1) n / 2m)-th along the curve, stepped in whole
  // numbers (quotient and remainder) so that nothing overflows or rounds: strictly
  // increasing (n > m), the last below n.
  keep.resize(m);
  const std::size_t den = 2 * m, q_step = (2 * n) / den, r_step = (2 * n) % den;
  std::size_t q = n / den, r = n % den;
  for (std::size_t k = 0; k < m; ++k) {
    keep[k] = finite[keyed[q].second];
    q += q_step;
    r += r_step;
    if (r >= den) {
      r -= den;
      ++q;
    }
  }
  std::sort(keep.begin(), keep.end());
}

#define PCL_INSTANTIATE_StarSubsample(T) template class PCL_ASTAR_EXPORTS pcl::StarSubsample<T>;
