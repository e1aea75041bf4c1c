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
#include <unordered_map>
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

/** Exact nearest neighbour among fixed points by a uniform hash grid, for many queries near the
 * points: the 27 cells around a query are searched, and the answer is exact when the best
 * distance found is within one cell (anything outside the block is farther); otherwise, or for
 * a query off the grid, it returns -1 and the caller asks a kd-tree. */
class GridNearest {
public:
  GridNearest(const pcl::PointCloud<pcl::PointXYZ>& pts, double cell) : pts_(pts), cell_(cell)
  {
    if (pts.empty() || !(cell > 0.0))
      return;
    lo_[0] = lo_[1] = lo_[2] = HUGE_VAL;
    for (const auto& p : pts) {
      lo_[0] = std::min<double>(lo_[0], p.x);
      lo_[1] = std::min<double>(lo_[1], p.y);
      lo_[2] = std::min<double>(lo_[2], p.z);
    }
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) {
      std::uint64_t k;
      if (!key(pts[i].x, pts[i].y, pts[i].z, 0, 0, 0, k))
        return; // extent too large for the grid: every query falls back
      keyed[i] = {k, static_cast<std::uint32_t>(i)};
    }
    std::sort(keyed.begin(), keyed.end());
    order_.resize(keyed.size());
    cells_.reserve(keyed.size() / 2 + 1);
    for (std::size_t i = 0; i < keyed.size(); ++i) {
      order_[i] = keyed[i].second;
      if (i == 0 || keyed[i].first != keyed[i - 1].first)
        cells_[keyed[i].first] = {static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i)};
      cells_[keyed[i].first].second = static_cast<std::uint32_t>(i + 1);
    }
    usable_ = true;
  }

  /** Index of the nearest point, or -1 when the grid cannot tell for sure. */
  long
  nearest(float x, float y, float z) const
  {
    if (!usable_)
      return -1;
    double best = HUGE_VAL;
    long arg = -1;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          std::uint64_t k;
          if (!key(x, y, z, dx, dy, dz, k))
            return -1;
          const auto it = cells_.find(k);
          if (it == cells_.end())
            continue;
          for (std::uint32_t j = it->second.first; j < it->second.second; ++j) {
            const auto& p = pts_[order_[j]];
            const double d2 = (p.x - static_cast<double>(x)) * (p.x - static_cast<double>(x)) +
                              (p.y - static_cast<double>(y)) * (p.y - static_cast<double>(y)) +
                              (p.z - static_cast<double>(z)) * (p.z - static_cast<double>(z));
            if (d2 < best || (d2 == best && order_[j] < static_cast<std::uint32_t>(arg))) {
              best = d2;
              arg = order_[j];
            }
          }
        }
    return best <= cell_ * cell_ ? arg : -1;
  }

private:
  bool
  key(double x, double y, double z, int dx, int dy, int dz, std::uint64_t& k) const
  {
    constexpr double kHalf = 1048576.0; // 2^20 cells each way
    const double c[3] = {std::floor((x - lo_[0]) / cell_) + dx, std::floor((y - lo_[1]) / cell_) + dy,
                         std::floor((z - lo_[2]) / cell_) + dz};
    k = 0;
    for (const double v : c) {
      if (!(v >= -kHalf && v < kHalf))
        return false;
      k = (k << 21) | static_cast<std::uint64_t>(v + kHalf);
    }
    return true;
  }

  const pcl::PointCloud<pcl::PointXYZ>& pts_;
  double cell_ = 0.0;
  double lo_[3] = {0, 0, 0};
  std::vector<std::uint32_t> order_;
  std::unordered_map<std::uint64_t, std::pair<std::uint32_t, std::uint32_t>> cells_;
  bool usable_ = false;
};

/** Give every finite point of \a full the normal of its nearest point of \a sub (\a copy), or
 * only that normal's sign (flip when they disagree). */
inline void
transferNormals(const pcl::PointCloud<pcl::PointNormal>& sub,
                pcl::PointCloud<pcl::PointNormal>& full,
                bool copy)
{
  // The subsample's points and the queries go in Morton order, so that consecutive queries
  // touch the same cells.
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
  // A hash grid answers most queries (PCL's kd-tree took about 5.7 us per query per thread,
  // 29 s for 10M points); its cell is twice the median spacing of the subsample.
  double cell = 0.0;
  {
    std::vector<float> spacing;
    pcl::Indices nn(2);
    std::vector<float> d2(2);
    const std::size_t step = std::max<std::size_t>(1, xyz->size() / 2000);
    for (std::size_t k = 0; k < xyz->size(); k += step)
      if (tree.nearestKSearch((*xyz)[k], 2, nn, d2) == 2)
        spacing.push_back(std::sqrt(d2[1]));
    if (!spacing.empty()) {
      std::nth_element(spacing.begin(), spacing.begin() + spacing.size() / 2, spacing.end());
      cell = 2.0 * spacing[spacing.size() / 2];
    }
  }
  const GridNearest grid(*xyz, cell);
#pragma omp parallel
  {
    pcl::Indices nn(1);
    std::vector<float> d2(1);
#pragma omp for schedule(dynamic, 4096)
    for (std::int64_t is = 0; is < static_cast<std::int64_t>(full.size()); ++is) {
      auto& p = full[order[static_cast<std::size_t>(is)]];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        continue;
      long near = grid.nearest(p.x, p.y, p.z);
      if (near < 0) {
        if (tree.nearestKSearch(pcl::PointXYZ(p.x, p.y, p.z), 1, nn, d2) < 1)
          continue;
        near = nn[0];
      }
      const auto& q = sub[of[static_cast<std::size_t>(near)]];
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
