/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The outliers of prepareInput (docs/bad_inputs.md): found on the input before any normal is
 * estimated, left out of the points decomposed, labelled 0 by labelInput.
 */
#include "input_outliers.h"

#include <pcl/console/print.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace pcl_astar {
namespace detail {

void
findInputOutliers(const InputOptions& o, PreparedInput& p)
{
  if (!o.outliers)
    return;
  OutlierOptions options = o.outlier;
  options.threads = o.threads;
  const std::size_t n = p.cloud->size();
  const float* first = reinterpret_cast<const float*>(p.cloud->points.data());
  const std::vector<std::uint8_t> flag = findOutliers(
      first, n, p.dim, options, &p.outlier_report, sizeof(pcl::PointNormal) / sizeof(float));
  p.outliers_checked = true;
  for (std::size_t i = 0; i < n; ++i)
    if (flag[i])
      p.outliers.push_back(static_cast<std::uint32_t>(i));
  if (p.outliers.empty())
    return;
  const OutlierReport& r = p.outlier_report;
  pcl::console::print_warn("%zu isolated point%s (outliers: %zu far from everything, %zu off the "
                           "surface their neighbours sample), found in %.3f s: left out of the "
                           "decomposition, label 0 (-outliers off decomposes them).\n",
                           r.found, r.found == 1 ? "" : "s", r.sparse, r.off_surface, r.seconds);
}

pcl::IndicesPtr
inlierIndices(const PreparedInput& p)
{
  pcl::IndicesPtr kept(new pcl::Indices);
  kept->reserve(p.cloud->size() - p.outliers.size());
  std::size_t next = 0;
  for (std::size_t i = 0; i < p.cloud->size(); ++i) {
    if (next < p.outliers.size() && p.outliers[next] == i) {
      ++next;
      continue;
    }
    kept->push_back(static_cast<pcl::index_t>(i));
  }
  return kept;
}

void
keepInliers(PreparedInput& p)
{
  const pcl::IndicesPtr kept = inlierIndices(p);
  pcl::PointCloud<pcl::PointNormal>::Ptr work(new pcl::PointCloud<pcl::PointNormal>);
  work->header = p.cloud->header;
  work->sensor_origin_ = p.cloud->sensor_origin_;
  work->sensor_orientation_ = p.cloud->sensor_orientation_;
  work->reserve(kept->size());
  p.work_index.clear();
  p.work_index.reserve(kept->size());
  for (const auto i : *kept) {
    work->push_back((*p.cloud)[i]);
    p.work_index.push_back(static_cast<std::uint32_t>(i));
  }
  work->is_dense = p.cloud->is_dense;
  p.work = work;
}

void
carryToCloud(PreparedInput& p)
{
  if (p.work_index.empty() || p.work == p.cloud)
    return;
  for (std::size_t j = 0; j < p.work_index.size(); ++j) {
    const auto& from = (*p.work)[j];
    auto& to = (*p.cloud)[p.work_index[j]];
    to.normal_x = from.normal_x;
    to.normal_y = from.normal_y;
    to.normal_z = from.normal_z;
    to.curvature = from.curvature;
  }
}

void
clearOutlierNormals(PreparedInput& p)
{
  for (const auto i : p.outliers) {
    auto& q = (*p.cloud)[i];
    q.normal_x = q.normal_y = q.normal_z = 0.f;
    q.curvature = 0.f;
  }
}

} // namespace detail

namespace {

using Decomposition = pcl::StarDecomposition<pcl::PointNormal>;

/** A subsample: labelCloud over cloud, the outliers' normals zero meanwhile. */
bool
labelThroughSubsample(const PreparedInput& p, const Decomposition& astar,
                      std::vector<std::uint32_t>& labels, Decomposition::LabelReport* report,
                      const std::function<void(std::size_t, std::size_t)>& progress)
{
  std::vector<std::array<float, 3>> kept_normals;
  kept_normals.reserve(p.outliers.size());
  for (const auto i : p.outliers) {
    auto& q = (*p.cloud)[i];
    kept_normals.push_back({q.normal_x, q.normal_y, q.normal_z});
    q.normal_x = q.normal_y = q.normal_z = 0.f;
  }
  Decomposition::LabelReport local;
  Decomposition::LabelReport& r = report ? *report : local;
  const bool ok = astar.labelCloud(p.cloud, nullptr, labels, &r, progress,
                                   p.nearest_work.empty() ? nullptr : &p.nearest_work);
  for (std::size_t t = 0; t < p.outliers.size(); ++t) {
    auto& q = (*p.cloud)[p.outliers[t]];
    q.normal_x = kept_normals[t][0];
    q.normal_y = kept_normals[t][1];
    q.normal_z = kept_normals[t][2];
  }
  if (!ok)
    return false;
  r.invalid -= std::min(r.invalid, p.outliers.size()); // each counted once, as zero normals
  for (const auto i : p.outliers)
    labels[i] = 0;
  return true;
}

} // namespace

bool
labelInput(const PreparedInput& p, const Decomposition& astar, std::vector<std::uint32_t>& labels,
           Decomposition::LabelReport* report,
           const std::function<void(std::size_t, std::size_t)>& progress)
{
  if (p.subsampled())
    return labelThroughSubsample(p, astar, labels, report, progress);
  const std::vector<std::uint32_t>& own = astar.getLabels();
  if (p.work == p.cloud) {
    labels = own;
    return true;
  }
  labels.assign(p.cloud->size(), 0);
  for (std::size_t j = 0; j < p.work_index.size() && j < own.size(); ++j)
    labels[p.work_index[j]] = own[j];
  return true;
}

} // namespace pcl_astar
