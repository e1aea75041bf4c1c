/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Subsampling a large cloud for pcl_astar_decomp -voxel / -max-points, and carrying the
 * subsample's normals back to every point.
 */
#pragma once

#include <pcl_astar/core/decomposition.h>
#include <pcl_astar/normal_orientation.h>

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <unordered_set>
#include <vector>

namespace pcl_astar {
namespace tools {

/** Indices (ascending) of a subsample of the finite points of \a cloud: with \a voxel > 0, the
 * first point of each occupied voxel of that size (a grid anchored at the minimum corner);
 * otherwise a uniform random subset of \a max_points points drawn with \a seed (all of them
 * when there are fewer). Returns false with \a why when the voxel is too small to index. */
template <typename PointT>
bool
subsample(const pcl::PointCloud<PointT>& cloud,
          double voxel,
          std::size_t max_points,
          std::uint64_t seed,
          pcl::Indices& keep,
          std::string& why)
{
  keep.clear();
  pcl::Indices valid;
  valid.reserve(cloud.size());
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      continue;
    valid.push_back(static_cast<pcl::index_t>(i));
    const double v[3] = {p.x, p.y, p.z};
    for (int j = 0; j < 3; ++j) {
      lo[j] = std::min(lo[j], v[j]);
      hi[j] = std::max(hi[j], v[j]);
    }
  }
  if (voxel > 0.0) {
    constexpr double kCells = 2097152.0; // 2^21 cells per axis fit a 64-bit key
    for (int j = 0; j < 3; ++j)
      if (!valid.empty() && (hi[j] - lo[j]) / voxel >= kCells - 1.0) {
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "-voxel %g is too small for the cloud's extent (%g along one axis): at "
                      "most 2^21 voxels per axis.",
                      voxel, hi[j] - lo[j]);
        why = buf;
        return false;
      }
    std::unordered_set<std::uint64_t> seen;
    seen.reserve(valid.size() / 4 + 16);
    for (const auto i : valid) {
      const auto& p = cloud[static_cast<std::size_t>(i)];
      const double v[3] = {p.x, p.y, p.z};
      std::uint64_t key = 0;
      for (int j = 0; j < 3; ++j)
        key = (key << 21) | static_cast<std::uint64_t>(std::floor((v[j] - lo[j]) / voxel));
      if (seen.insert(key).second)
        keep.push_back(i);
    }
    return true;
  }
  if (valid.size() <= max_points) {
    keep = valid;
    return true;
  }
  std::uint64_t state = seed ^ 0x5bd1e995u;
  for (std::size_t k = 0; k < max_points; ++k) {
    const std::size_t r = k + static_cast<std::size_t>(
                                  core::randomBelow(state, valid.size() - k));
    std::swap(valid[k], valid[r]);
  }
  keep.assign(valid.begin(), valid.begin() + static_cast<std::ptrdiff_t>(max_points));
  std::sort(keep.begin(), keep.end());
  return true;
}

/** Give every finite point of \a full the normal of its nearest point of \a sub (\a copy), or
 * only that normal's sign (flip when they disagree). */
inline void
transferNormals(const pcl::PointCloud<pcl::PointNormal>& sub,
                pcl::PointCloud<pcl::PointNormal>& full,
                bool copy)
{
  // Both the tree's points and the queries go in Morton order, so that the searches stay in
  // cache (10M random-order queries took 32 s without it).
  std::vector<float> sub_pos;
  std::vector<std::size_t> finite_sub;
  for (std::size_t i = 0; i < sub.size(); ++i)
    if (std::isfinite(sub[i].x) && std::isfinite(sub[i].y) && std::isfinite(sub[i].z) &&
        std::isfinite(sub[i].normal_x)) {
      sub_pos.insert(sub_pos.end(), {sub[i].x, sub[i].y, sub[i].z});
      finite_sub.push_back(i);
    }
  if (finite_sub.empty())
    return;
  const std::vector<std::uint32_t> sub_order =
      pcl_astar::mortonOrder(sub_pos.data(), finite_sub.size(), 3);
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<std::size_t> of(finite_sub.size());
  xyz->resize(finite_sub.size());
  for (std::size_t k = 0; k < finite_sub.size(); ++k) {
    of[k] = finite_sub[sub_order[k]];
    const auto& q = sub[of[k]];
    (*xyz)[k] = pcl::PointXYZ(q.x, q.y, q.z);
  }
  std::vector<float> full_pos(3 * full.size());
  for (std::size_t i = 0; i < full.size(); ++i) {
    full_pos[3 * i] = full[i].x;
    full_pos[3 * i + 1] = full[i].y;
    full_pos[3 * i + 2] = full[i].z;
  }
  const std::vector<std::uint32_t> order = pcl_astar::mortonOrder(full_pos.data(), full.size(), 3);
  std::vector<float>().swap(full_pos);
  pcl::KdTreeFLANN<pcl::PointXYZ> tree(false);
  tree.setInputCloud(xyz);
#pragma omp parallel
  {
    pcl::Indices nn(1);
    std::vector<float> d2(1);
#pragma omp for schedule(dynamic, 4096)
    for (std::int64_t is = 0; is < static_cast<std::int64_t>(full.size()); ++is) {
      auto& p = full[order[static_cast<std::size_t>(is)]];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        continue;
      if (tree.nearestKSearch(pcl::PointXYZ(p.x, p.y, p.z), 1, nn, d2) < 1)
        continue;
      const auto& q = sub[of[static_cast<std::size_t>(nn[0])]];
      if (copy) {
        p.normal_x = q.normal_x;
        p.normal_y = q.normal_y;
        p.normal_z = q.normal_z;
        p.curvature = q.curvature;
      }
      else if (p.normal_x * q.normal_x + p.normal_y * q.normal_y + p.normal_z * q.normal_z < 0.f) {
        p.normal_x = -p.normal_x;
        p.normal_y = -p.normal_y;
        p.normal_z = -p.normal_z;
      }
    }
  }
}

} // namespace tools
} // namespace pcl_astar
