/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_astar/core/threads.h>
#include <pcl_astar/normal_orientation.h>
#include <pcl_astar/core/neighbours.h>
#include <pcl_astar/normal_transfer.h>

#include <pcl/kdtree/kdtree_flann.h>

#include <algorithm>
#include <cmath>

namespace pcl_astar {

GridNearest::GridNearest(const pcl::PointCloud<pcl::PointXYZ>& pts, double cell)
: pts_(pts), cell_(cell)
{
  if (pts.empty() || !(cell > 0.0) || !std::isfinite(cell))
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
  sorted_.resize(3 * keyed.size());
  for (std::size_t i = 0; i < keyed.size(); ++i) {
    const auto& p = pts[keyed[i].second];
    sorted_[3 * i] = p.x;
    sorted_[3 * i + 1] = p.y;
    sorted_[3 * i + 2] = p.z;
  }
  cells_.reserve(keyed.size() / 2 + 1);
  for (std::size_t i = 0; i < keyed.size(); ++i) {
    order_[i] = keyed[i].second;
    if (i == 0 || keyed[i].first != keyed[i - 1].first)
      cells_[keyed[i].first] = {static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i)};
    cells_[keyed[i].first].second = static_cast<std::uint32_t>(i + 1);
  }
  usable_ = true;
}

long
GridNearest::nearest(float x, float y, float z) const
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
          const float* p = &sorted_[3 * static_cast<std::size_t>(j)];
          const double ex = p[0] - static_cast<double>(x), ey = p[1] - static_cast<double>(y),
                       ez = p[2] - static_cast<double>(z);
          const double d2 = ex * ex + ey * ey + ez * ez;
          if (d2 < best || (d2 == best && order_[j] < static_cast<std::uint32_t>(arg))) {
            best = d2;
            arg = order_[j];
          }
        }
      }
  return best <= cell_ * cell_ ? arg : -1;
}

bool
GridNearest::key(double x, double y, double z, int dx, int dy, int dz, std::uint64_t& k) const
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

namespace {

/** The finite points (with finite normals) of \a sub in Morton order, and for each its index
 * in \a sub. */
void
mortonSortedSubsample(const pcl::PointCloud<pcl::PointNormal>& sub,
                      pcl::PointCloud<pcl::PointXYZ>& xyz,
                      std::vector<std::size_t>& of)
{
  std::vector<float> pos;
  std::vector<std::size_t> finite;
  for (std::size_t i = 0; i < sub.size(); ++i)
    if (std::isfinite(sub[i].x) && std::isfinite(sub[i].y) && std::isfinite(sub[i].z) &&
        std::isfinite(sub[i].normal_x)) {
      pos.insert(pos.end(), {sub[i].x, sub[i].y, sub[i].z});
      finite.push_back(i);
    }
  const std::vector<std::uint32_t> order = mortonOrder(pos.data(), finite.size(), 3);
  of.resize(finite.size());
  xyz.resize(finite.size());
  for (std::size_t k = 0; k < finite.size(); ++k) {
    of[k] = finite[order[k]];
    const auto& q = sub[of[k]];
    xyz[k] = pcl::PointXYZ(q.x, q.y, q.z);
  }
}

} // namespace

std::vector<std::uint32_t>
nearestPoints(const pcl::PointCloud<pcl::PointXYZ>& fixed, const float* queries, std::size_t n, int threads,
              std::size_t stride)
{
  // The core's grid search (exact, queries cell by cell); GridNearest with PCL's kd-tree behind
  // it took 9 s for 10M queries among 1M points, mostly in hash lookups and the tree's setup.
  if (stride == 0)
    stride = 3;
  std::vector<std::uint32_t> out(n, kNoPoint);
  if (fixed.empty() || n == 0)
    return out;
  std::vector<float> pts(3 * fixed.size());
  for (std::size_t i = 0; i < fixed.size(); ++i) {
    pts[3 * i] = fixed[i].x;
    pts[3 * i + 1] = fixed[i].y;
    pts[3 * i + 2] = fixed[i].z;
  }
  auto finiteQuery = [&](std::size_t i) {
    const float* q = queries + i * stride;
    return std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2]);
  };
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i)
    count += finiteQuery(i);
  if (count == n)
    return core::nearestIndices<3>(pts.data(), fixed.size(), queries, n, threads, stride);
  std::vector<std::uint32_t> finite;
  finite.reserve(count);
  for (std::size_t i = 0; i < n; ++i)
    if (finiteQuery(i))
      finite.push_back(static_cast<std::uint32_t>(i));
  std::vector<float> q(3 * finite.size());
  for (std::size_t f = 0; f < finite.size(); ++f)
    std::copy_n(queries + stride * finite[f], 3, q.data() + 3 * f);
  const std::vector<std::uint32_t> near =
      core::nearestIndices<3>(pts.data(), fixed.size(), q.data(), finite.size(), threads);
  for (std::size_t f = 0; f < finite.size(); ++f)
    out[finite[f]] = near[f];
  return out;
}

std::size_t
transferNormals(const pcl::PointCloud<pcl::PointNormal>& sub,
                pcl::PointCloud<pcl::PointNormal>& full,
                NormalTransfer mode,
                int threads,
                std::vector<std::uint32_t>* nearest)
{
  pcl::PointCloud<pcl::PointXYZ> xyz;
  std::vector<std::size_t> of;
  mortonSortedSubsample(sub, xyz, of);
  if (nearest)
    nearest->assign(full.size(), kNoPoint);
  if (xyz.empty())
    return 0;
  // The queries read in place (at 10M points a copy would be 120 MB).
  const std::vector<std::uint32_t> near =
      full.empty() ? std::vector<std::uint32_t>()
                   : nearestPoints(xyz, &full[0].x, full.size(), threads,
                                   sizeof(pcl::PointNormal) / sizeof(float));
  std::size_t done = 0;
#pragma omp parallel for schedule(static) num_threads(core::resolveThreads(threads)) reduction(+ : done)
  for (std::int64_t is = 0; is < static_cast<std::int64_t>(full.size()); ++is) {
    const auto i = static_cast<std::size_t>(is);
    if (near[i] == kNoPoint)
      continue;
    auto& p = full[i];
    const auto& q = sub[of[near[i]]];
    if (nearest)
      (*nearest)[i] = static_cast<std::uint32_t>(of[near[i]]);
    ++done;
    if (mode == NormalTransfer::Copy) {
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
  return done;
}

} // namespace pcl_astar
