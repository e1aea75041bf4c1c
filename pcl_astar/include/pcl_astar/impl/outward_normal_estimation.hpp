/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_astar/pcl_adaptor.h>
#include <pcl_astar/core/huge_pages.h>
#include <pcl_astar/core/neighbours.h>
#include <pcl_astar/core/point_data.h>
#include <pcl_astar/core/threads.h>
#include <pcl_astar/outward_normal_estimation.h>

#include <pcl/common/copy_point.h>
#include <pcl/console/print.h>
#include <pcl/exceptions.h>
#include <pcl/features/normal_3d.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <type_traits>

namespace pcl_astar {
namespace detail {
/** The \a k nearest neighbours of the finite points among \a pos (3 floats each; rows and
 * indices in that order). A row of a non-finite point lists the point itself; no row lists a
 * non-finite point. */
inline core::Neighbours
finiteNeighbours(const std::vector<float>& pos, std::size_t k, int threads)
{
  const std::size_t m = pos.size() / 3;
  std::vector<std::uint32_t> finite;
  finite.reserve(m);
  for (std::size_t i = 0; i < m; ++i)
    if (std::isfinite(pos[3 * i]) && std::isfinite(pos[3 * i + 1]) && std::isfinite(pos[3 * i + 2]))
      finite.push_back(static_cast<std::uint32_t>(i));
  if (finite.size() == m)
    return core::nearestNeighbours<3>(pos.data(), m, k, threads);
  std::vector<float> compact(finite.size() * 3);
  for (std::size_t f = 0; f < finite.size(); ++f)
    std::copy_n(pos.data() + 3 * static_cast<std::size_t>(finite[f]), 3, compact.data() + 3 * f);
  const core::Neighbours sub = core::nearestNeighbours<3>(compact.data(), finite.size(), k, threads);
  core::Neighbours nb;
  nb.count = sub.count;
  nb.index.resize(m * nb.count);
  nb.distance.assign(m * nb.count, 0.f);
  for (std::size_t i = 0; i < m; ++i)
    std::fill_n(nb.index.begin() + static_cast<std::ptrdiff_t>(i * nb.count), nb.count,
                static_cast<std::uint32_t>(i));
  for (std::size_t f = 0; f < finite.size(); ++f)
    for (std::size_t j = 0; j < nb.count; ++j) {
      nb.index[finite[f] * nb.count + j] = finite[sub.index[f * nb.count + j]];
      nb.distance[finite[f] * nb.count + j] = sub.distance[f * nb.count + j];
    }
  return nb;
}

/** The entries of \a all at distinct positions: \a distinct gets the cloud index of the first
 * point at each position (in the order of \a all), \a slot_of[k] the place in \a distinct of
 * entry k's position. Points with a non-finite coordinate stand alone (NaN has no order). */
template <typename PointT>
void
distinctPositions(const pcl::PointCloud<PointT>& cloud,
                  const pcl::Indices& all,
                  pcl::Indices& distinct,
                  std::vector<std::size_t>& slot_of)
{
  std::vector<std::size_t> first_of;
  core::resizeHuge(first_of, all.size());
  // (x, y, z, entry) sorted as one contiguous array (a comparator reaching into the cloud was
  // a tenth of the normals' time at 1M points); the entry breaks ties, so each run of one
  // position starts with its first entry.
  struct Keyed {
    float x, y, z;
    std::uint32_t k;
    bool
    operator<(const Keyed& o) const
    {
      return std::tie(x, y, z, k) < std::tie(o.x, o.y, o.z, o.k);
    }
    bool
    samePlace(const Keyed& o) const
    {
      return x == o.x && y == o.y && z == o.z;
    }
  };
  std::vector<Keyed> order;
  core::reserveHuge(order, all.size());
  for (std::size_t k = 0; k < all.size(); ++k) {
    const PointT& p = cloud[all[k]];
    first_of[k] = k;
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))
      order.push_back({p.x, p.y, p.z, static_cast<std::uint32_t>(k)});
  }
  std::sort(order.begin(), order.end());
  for (std::size_t t = 1; t < order.size(); ++t)
    if (order[t - 1].samePlace(order[t]))
      first_of[order[t].k] = first_of[order[t - 1].k];
  distinct.clear();
  core::reserveHuge(distinct, all.size());
  core::assignHuge(slot_of, all.size(), 0);
  for (std::size_t k = 0; k < all.size(); ++k)
    if (first_of[k] == k) {
      slot_of[k] = distinct.size();
      distinct.push_back(all[k]);
    }
  for (std::size_t k = 0; k < all.size(); ++k)
    slot_of[k] = slot_of[first_of[k]];
}

/** compute()'s one search for the plane fits (\a k - 1 neighbours each) and the orientation's
 * graph (\a neighbours each), announced to \a progress. */
template <typename ProgressT>
core::Neighbours
sharedNeighbours(const std::vector<float>& pos, int k, int neighbours, int threads,
                 const ProgressT& progress)
{
  if (progress)
    progress("neighbours");
  return finiteNeighbours(pos, std::max<std::size_t>(static_cast<std::size_t>(k - 1),
                                                     static_cast<std::size_t>(neighbours)),
                          threads);
}

/** compute(): the \a given normals of the points \a idx names, in that order. */
template <typename NormalsT>
void
givenAt(const NormalsT& given, const pcl::Indices& idx, NormalsT& normals)
{
  normals.resize(idx.size());
  for (std::size_t k = 0; k < idx.size(); ++k)
    normals[k] = given[idx[k]];
}

/** compute(): the first \a m of \a normals as 3 floats each into \a nrm (sized already). */
template <typename NormalsT>
void
normalComponents(const NormalsT& normals, std::size_t m, std::vector<float>& nrm)
{
  for (std::size_t k = 0; k < m; ++k) {
    nrm[3 * k] = normals[k].normal_x;
    nrm[3 * k + 1] = normals[k].normal_y;
    nrm[3 * k + 2] = normals[k].normal_z;
  }
}

/** compute(): the warning that many of the \a points coincide, when the \a distinct positions
 * are at most nine tenths of them. */
inline void
warnDuplicates(std::size_t distinct, std::size_t points)
{
  if (10 * (points - distinct) >= points)
    PCL_WARN("[pcl::OutwardNormalEstimation::compute] Only %zu distinct positions among %zu "
             "points: many points coincide (repeated points, or coordinates so far from the "
             "origin that float32 rounds them together; subtract an offset before storing them "
             "as floats). Normals were computed once per distinct position.\n",
             distinct, points);
}

/** compute(): the warning that the orientation \a report is not to be trusted, when it is not. */
inline void
warnDoubtful(const OrientationReport& report)
{
  if (!report.trustworthy())
    PCL_WARN("[pcl::OutwardNormalEstimation] The orientation is doubtful: %s. Thin parts or "
             "sparse sampling are the usual causes; try more neighbours (setKSearch) or check "
             "the result.\n",
             report.summary().c_str());
}

/** The setters' range check: a pcl::PCLException when \a value is outside [\a lo, \a hi], its
 * message \a before, the value, then \a after. */
inline void
requireInRange(int value, int lo, int hi, const char* before, const char* after)
{
  if (value < lo || value > hi)
    PCL_THROW_EXCEPTION(pcl::PCLException, before << value << after);
}
} // namespace detail
} // namespace pcl_astar

namespace pcl {

template <typename PointInT, typename PointOutT>
void
OutwardNormalEstimation<PointInT, PointOutT>::setKSearch(int k)
{
  pcl_astar::detail::requireInRange(k, 3, 1000, "[pcl::OutwardNormalEstimation::setKSearch] k = ",
                                    ": a plane needs 3 to 1000 neighbours");
  k_ = k;
  radius_ = 0.0;
}

template <typename PointInT, typename PointOutT>
void
OutwardNormalEstimation<PointInT, PointOutT>::setRadiusSearch(double radius)
{
  if (!(radius >= 0.0) || !std::isfinite(radius))
    PCL_THROW_EXCEPTION(pcl::PCLException, "[pcl::OutwardNormalEstimation::setRadiusSearch] "
                                           "radius "
                                               << radius << " must be finite and >= 0 (0 = use k)");
  radius_ = radius;
}

template <typename PointInT, typename PointOutT>
void
OutwardNormalEstimation<PointInT, PointOutT>::setOrientationNeighbours(int k)
{
  pcl_astar::detail::requireInRange(
      k, 1, 100, "[pcl::OutwardNormalEstimation::setOrientationNeighbours] ", " is outside 1..100");
  options_.neighbours = k;
}

template <typename PointInT, typename PointOutT>
void
OutwardNormalEstimation<PointInT, PointOutT>::setNumberOfThreads(int threads)
{
  pcl_astar::detail::requireInRange(threads, 0, 1024,
                                    "[pcl::OutwardNormalEstimation::setNumberOfThreads] ",
                                    " is outside 0..1024 (0 = all)");
  threads_ = threads;
  options_.threads = threads;
}

template <typename PointInT, typename PointOutT>
bool
OutwardNormalEstimation<PointInT, PointOutT>::checkInput() const
{
  if (indices_->empty()) {
    PCL_ERROR("[pcl::OutwardNormalEstimation::compute] The indices are empty.\n");
    return false;
  }
  if (!pcl_astar::checkIndices(indices_.get(), input_->size(),
                               "pcl::OutwardNormalEstimation::compute"))
    return false;
  if (given_ && given_->size() != input_->size()) {
    PCL_ERROR("[pcl::OutwardNormalEstimation::compute] %zu given normals for %zu points; they "
              "must match one to one.\n",
              static_cast<std::size_t>(given_->size()), static_cast<std::size_t>(input_->size()));
    return false;
  }
  return true;
}

template <typename PointInT, typename PointOutT>
void
OutwardNormalEstimation<PointInT, PointOutT>::estimate(const pcl::Indices& idx, Normals& normals) const
{
  // PCA over a copy in Morton order: neighbours near in memory make the search several times
  // faster on clouds stored in random or scan order.
  const std::vector<float> xyz = positionsOf(idx);
  const std::vector<std::uint32_t> order = pcl_astar::mortonOrder(xyz.data(), idx.size(), 3);
  typename PointCloudIn::Ptr sorted(new PointCloudIn);
  sorted->resize(idx.size());
  for (std::size_t k = 0; k < idx.size(); ++k)
    (*sorted)[k] = (*input_)[idx[order[k]]];
  sorted->is_dense = false;
  pcl::NormalEstimationOMP<PointInT, pcl::Normal> ne(
      static_cast<unsigned>(pcl_astar::core::resolveThreads(threads_)));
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

template <typename PointInT, typename PointOutT>
void
OutwardNormalEstimation<PointInT, PointOutT>::estimate(const std::vector<float>& pos,
                                                       const pcl_astar::core::Neighbours& nb,
                                                       Normals& normals) const
{
  // PCL's own plane fit (computePointNormal, flipped toward the origin as NormalEstimation does
  // by default) over each point and its k - 1 nearest others, from the shared search.
  const std::size_t m = pos.size() / 3;
  pcl::PointCloud<pcl::PointXYZ> xyz;
  pcl_astar::core::resizeHuge(xyz.points, m);
  xyz.width = static_cast<std::uint32_t>(m);
  xyz.height = 1;
  for (std::size_t i = 0; i < m; ++i)
    xyz[i] = pcl::PointXYZ(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
  pcl_astar::core::resizeHuge(normals.points, m);
  normals.width = static_cast<std::uint32_t>(m);
  normals.height = 1;
  const std::size_t others = std::min(static_cast<std::size_t>(k_ - 1), nb.count);
  const float nan = std::numeric_limits<float>::quiet_NaN();
#pragma omp parallel num_threads(pcl_astar::core::resolveThreads(threads_))
  {
    pcl::Indices nn(others + 1);
#pragma omp for schedule(static, 4096)
    for (std::int64_t is = 0; is < static_cast<std::int64_t>(m); ++is) {
      const auto i = static_cast<std::size_t>(is);
      pcl::Normal& out = normals[i];
      if (!pcl::isFinite(xyz[i])) {
        out.normal_x = out.normal_y = out.normal_z = out.curvature = nan;
        continue;
      }
      nn[0] = static_cast<pcl::index_t>(i);
      for (std::size_t j = 0; j < others; ++j)
        nn[j + 1] = static_cast<pcl::index_t>(nb.index[i * nb.count + j]);
      Eigen::Vector4f plane;
      if (!pcl::computePointNormal(xyz, nn, plane, out.curvature)) {
        out.normal_x = out.normal_y = out.normal_z = out.curvature = nan;
        continue;
      }
      out.normal_x = plane[0];
      out.normal_y = plane[1];
      out.normal_z = plane[2];
      pcl::flipNormalTowardsViewpoint(xyz[i], 0.f, 0.f, 0.f, out.normal_x, out.normal_y,
                                      out.normal_z);
    }
  }
}

template <typename PointInT, typename PointOutT>
std::vector<float>
OutwardNormalEstimation<PointInT, PointOutT>::positionsOf(const pcl::Indices& idx) const
{
  std::vector<float> xyz;
  pcl_astar::core::resizeHuge(xyz, idx.size() * 3);
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const PointInT& p = (*input_)[idx[k]];
    xyz[3 * k] = p.x;
    xyz[3 * k + 1] = p.y;
    xyz[3 * k + 2] = p.z;
  }
  return xyz;
}

template <typename PointInT, typename PointOutT>
void
OutwardNormalEstimation<PointInT, PointOutT>::mortonSort(pcl::Indices& idx,
                                                         std::vector<std::size_t>& first_of) const
{
  // Points near in space made near in memory: a cloud stored in scan or random order then
  // costs no more than a sorted one (the search writes each point's row, the fits and the
  // graph read its neighbours'): 1M points in random order, 4.5 s before, 3.6 s after.
  const std::vector<float> xyz = positionsOf(idx);
  const std::vector<std::uint32_t> order = pcl_astar::mortonOrder(xyz.data(), idx.size(), 3);
  pcl::Indices sorted(idx.size());
  std::vector<std::size_t> slot(idx.size());
  for (std::size_t s = 0; s < idx.size(); ++s) {
    sorted[s] = idx[order[s]];
    slot[order[s]] = s;
  }
  idx.swap(sorted);
  for (auto& f : first_of)
    f = slot[f];
}

template <typename PointInT, typename PointOutT>
bool
OutwardNormalEstimation<PointInT, PointOutT>::compute(PointCloudOut& output)
{
  // Check, group duplicates, estimate (or take) normals, orient them, write one per index.
  report_ = {};
  if (!input_ || input_->empty()) {
    PCL_ERROR("[pcl::OutwardNormalEstimation::compute] The input cloud is missing or empty.\n");
    return false;
  }
  if (!initCompute())
    return false;
  if (!checkInput()) {
    deinitCompute();
    return false;
  }
  const pcl::Indices& all = *indices_;
  // Exact duplicates would fill each other's neighbourhoods (a degenerate plane fit and a
  // neighbour graph in pieces): normals are computed once per distinct position (the first
  // point there, and its given normal) and copied to the others.
  std::vector<std::size_t> first_of;
  pcl::Indices idx;
  pcl_astar::detail::distinctPositions(*input_, all, idx, first_of);
  const bool shared = !(radius_ > 0.0);
  if (shared)
    mortonSort(idx, first_of);
  const std::vector<float> pos = positionsOf(idx);
  if (const std::string problem = pcl_astar::core::scaleProblem(pos.data(), idx.size(), 3); !problem.empty()) {
    PCL_ERROR("[pcl::OutwardNormalEstimation::compute] No normal can be estimated: %s.\n", problem.c_str());
    deinitCompute();
    return false;
  }
  std::vector<float> nrm(idx.size() * 3);
  // With k neighbours (not a radius) one search serves the plane fits and the orientation's
  // graph.
  pcl_astar::core::Neighbours nb;
  if (shared)
    nb = pcl_astar::detail::sharedNeighbours(pos, k_, options_.neighbours, threads_, progress_);
  Normals normals;
  if (given_)
    pcl_astar::detail::givenAt(*given_, idx, normals);
  else {
    if (progress_)
      progress_("estimating");
    if (shared)
      estimate(pos, nb, normals);
    else
      estimate(idx, normals);
  }
  pcl_astar::detail::normalComponents(normals, idx.size(), nrm);
  report_ = pcl_astar::orientNormals(pos, nrm, 3, options_, progress_, shared ? &nb : nullptr);
  if (!given_ && shared) // (given normals keep their directions)
    report_.smoothed = pcl_astar::smoothNoisyNormals(pos, nrm, 3, nb, report_.noise, threads_);
  report_.duplicates = all.size() - idx.size();
  pcl_astar::detail::warnDuplicates(idx.size(), all.size());
  writeOutput(first_of, pos, nrm, normals, output);
  pcl_astar::detail::warnDoubtful(report_);
  deinitCompute();
  return true;
}

template <typename PointInT, typename PointOutT>
void
OutwardNormalEstimation<PointInT, PointOutT>::writeOutput(const std::vector<std::size_t>& first_of,
                                                          const std::vector<float>& pos,
                                                          const std::vector<float>& nrm,
                                                          const Normals& normals,
                                                          PointCloudOut& output) const
{
  const pcl::Indices& all = *indices_;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  output.resize(all.size());
  output.header = input_->header;
  // As PCL's features: the input's layout when every point is computed, else one row.
  const bool whole = all.size() == input_->size();
  output.width = whole ? input_->width : static_cast<std::uint32_t>(all.size());
  output.height = whole ? input_->height : 1;
  output.sensor_origin_ = input_->sensor_origin_;
  output.sensor_orientation_ = input_->sensor_orientation_;
  output.is_dense = true;
  for (std::size_t kk = 0; kk < all.size(); ++kk) {
    PointOutT& o = output[kk];
    if constexpr (!std::is_same<PointOutT, pcl::Normal>::value)
      pcl::copyPoint((*input_)[all[kk]], o);
    const std::size_t k = first_of[kk];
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
}

} // namespace pcl

#define PCL_INSTANTIATE_OutwardNormalEstimation(T, OutT)                                       \
  template class PCL_ASTAR_EXPORTS pcl::OutwardNormalEstimation<T, OutT>;
