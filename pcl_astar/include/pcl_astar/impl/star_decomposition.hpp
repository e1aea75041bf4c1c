/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_astar/pcl_adaptor.h>
#include <pcl_astar/core/threads.h>
#include <pcl_astar/label_colours.h>
#include <pcl_astar/normal_transfer.h>
#include <pcl_astar/star_decomposition.h>

#include <pcl/console/print.h>
#include <pcl/exceptions.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/search/kdtree.h>

#include <chrono>
#include <cmath>
#include <exception>
#include <type_traits>

template <typename PointT, typename NormalT>
void
pcl::StarDecomposition<PointT, NormalT>::setOptions(const pcl_astar::core::DecompositionOptions& options)
{
  commit("setOptions", Options(options));
}

template <typename PointT, typename NormalT>
void
pcl::StarDecomposition<PointT, NormalT>::commit(const char* setter, Options&& o)
{
  try {
    o.validate();
  }
  catch (const std::invalid_argument& e) {
    PCL_THROW_EXCEPTION(pcl::PCLException, "[pcl::StarDecomposition::" << setter << "] "
                                                                        << e.what());
  }
  options_ = std::move(o);
}

template <typename PointT, typename NormalT>
void
pcl::StarDecomposition<PointT, NormalT>::clearOutputs()
{
  estimate_ = pcl_astar::EpsilonEstimate{};
  stats_ = pcl_astar::StarDecompositionStatistics{};
  used_epsilon_ = 0.0;
  guards_.clear();
  visible_sets_.clear();
  labels_.clear();
  witnesses_.clear();
}

namespace pcl_astar {
namespace detail {

/** extract(): the warning naming the points left out and why, when there are any. */
inline void
warnLeftOut(const CloudCheck& check)
{
  if (check.dropped() > 0)
    PCL_WARN("[pcl::StarDecomposition::extract] %zu of %zu points left out (label 0): %zu with a "
             "non-finite position, %zu with a zero or non-finite normal.\n",
             check.dropped(), check.considered, check.invalid_position, check.invalid_normal);
}

/** extract(): the warning that the normals look inward, when the orientation \a score says so. */
inline void
warnInward(double score)
{
  if (score < kInwardScore)
    PCL_WARN("[pcl::StarDecomposition::extract] The normals look inward (orientation score "
             "%.2f; outward normals of closed shapes scored +0.3 to +0.85 in our tests). The "
             "method needs outward normals: negate them, or make them consistent and outward "
             "with pcl::OutwardNormalEstimation (setInputNormals), or turn them toward the "
             "sensor for a single view (pcl_astar::orientTowardViewpoint).\n",
             score);
}

} // namespace detail
} // namespace pcl_astar

template <typename PointT, typename NormalT>
void
pcl::StarDecomposition<PointT, NormalT>::extract(std::vector<pcl::PointIndices>& components)
{
  // Check the input, copy it into arrays, choose epsilon, run the core, collect the results.
  components.clear();
  clearOutputs();
  if (!initCompute()) {
    PCL_ERROR("[pcl::StarDecomposition::extract] No input cloud, or invalid indices.\n");
    return;
  }
  const NormalsConstPtr normals = pcl_astar::resolveNormals<PointT, NormalT>(
      input_, normals_, "pcl::StarDecomposition::extract");
  if (!normals || !pcl_astar::checkIndices(indices_.get(), input_->size(),
                                           "pcl::StarDecomposition::extract")) {
    deinitCompute();
    return;
  }
  pcl_astar::CloudArrays arrays =
      pcl_astar::toCloudArrays(*input_, *normals, indices_.get(), options_.dim);
  stats_.invalid_points = arrays.check.dropped();
  stats_.valid_points = arrays.size();
  pcl_astar::detail::warnLeftOut(arrays.check);
  stats_.orientation_score = pcl_astar::orientationScore(arrays);
  pcl_astar::detail::warnInward(stats_.orientation_score);
  if (arrays.size() == 0) {
    PCL_ERROR("[pcl::StarDecomposition::extract] No valid point (finite position and non-zero "
              "normal) to decompose.\n");
    labels_.assign(input_->size(), 0);
    deinitCompute();
    return;
  }
  try {
    const double epsilon = chooseEpsilon(arrays);
    if (options_.dim == 2)
      run<2>(arrays, epsilon);
    else
      run<3>(arrays, epsilon);
    used_epsilon_ = epsilon;
  }
  catch (const std::exception& e) {
    PCL_ERROR("[pcl::StarDecomposition::extract] %s\n", e.what());
    const auto kept = stats_;
    clearOutputs();
    stats_.valid_points = kept.valid_points; // what the input was stays known
    stats_.invalid_points = kept.invalid_points;
    stats_.orientation_score = kept.orientation_score;
    deinitCompute();
    return;
  }
  makeComponents(components);
  deinitCompute();
}

template <typename PointT, typename NormalT>
pcl_astar::KnnSearch
pcl::StarDecomposition<PointT, NormalT>::searchCallback(const pcl_astar::CloudArrays& arrays) const
{
  pcl::IndicesPtr valid(new pcl::Indices(arrays.cloud_index));
  search_->setInputCloud(input_, valid);
  std::vector<std::size_t> array_of(input_->size(), 0);
  for (std::size_t j = 0; j < arrays.size(); ++j)
    array_of[static_cast<std::size_t>(arrays.cloud_index[j])] = j;
  if (options_.dim == 2)
    PCL_WARN("[pcl::StarDecomposition::extract] In 2D mode the search method sees the "
             "points' z too; set z = 0 for a planar estimate.\n");
  const SearchPtr search = search_;
  const bool planar = options_.dim == 2;
  return [search, planar, array_of](const std::array<float, 3>& q, int k,
                                     std::vector<std::size_t>& idx, std::vector<float>& d2) {
    PointT p;
    p.x = q[0];
    p.y = q[1];
    p.z = planar ? 0.f : q[2];
    pcl::Indices nn;
    const int found = search->nearestKSearch(p, k, nn, d2);
    idx.resize(static_cast<std::size_t>(std::max(0, found)));
    for (std::size_t t = 0; t < idx.size(); ++t)
      idx[t] = array_of[static_cast<std::size_t>(nn[t])];
    return found;
  };
}

template <typename PointT, typename NormalT>
double
pcl::StarDecomposition<PointT, NormalT>::chooseEpsilon(const pcl_astar::CloudArrays& arrays)
{
  if (!options_.auto_epsilon || !usesEpsilon())
    return options_.epsilon;
  const auto t0 = std::chrono::steady_clock::now();
  const pcl_astar::KnnSearch knn = search_ ? searchCallback(arrays) : pcl_astar::KnnSearch{};
  double epsilon = 2.0 * M_PI / 180.0;
  if (arrays.size() < 5)
    PCL_WARN("[pcl::StarDecomposition::extract] Only %zu valid points: epsilon cannot be "
             "estimated, using 2 degrees.\n", arrays.size());
  else {
    // Exact repeats of a point would make the sample spacing zero: the estimate sees each
    // position once (with a search method of the caller's, its indices are kept as given).
    estimate_ = knn ? pcl_astar::estimateEpsilon(arrays, options_.epsilon_rule, options_.epsilon_quantile, knn,
                                                 options_.threads)
                    : pcl_astar::estimateEpsilon(pcl_astar::uniquePositions(arrays),
                                                 options_.epsilon_rule, options_.epsilon_quantile, knn,
                                                 options_.threads);
    epsilon = estimate_.epsilon;
  }
  stats_.seconds_epsilon =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return epsilon;
}

template <typename PointT, typename NormalT>
template <int D>
void
pcl::StarDecomposition<PointT, NormalT>::run(pcl_astar::CloudArrays& arrays, double epsilon)
{
  // Repeats of a position are decomposed once (they would make the sample spacing, and with it
  // the discs, vanish) and take their position's results. The unique points move into PointData,
  // whose box tree also carries the neighbour search, the discs and the winding number.
  std::vector<std::uint32_t> unique_of;
  pcl_astar::CloudArrays unique = pcl_astar::uniquePositions(arrays, &unique_of);
  arrays.positions.clear();
  arrays.positions.shrink_to_fit();
  arrays.normals.clear();
  arrays.normals.shrink_to_fit();
  pcl_astar::core::PointData<D> data(std::move(unique.positions), std::move(unique.normals),
                                     true, options_.leaf_size);
  pcl_astar::core::StarDecomposer<D> dec(data, atEpsilon(epsilon));
  const pcl_astar::core::DecompositionResult<D> r = dec.run();
  keepGuards<D>(r, arrays);
  const std::size_t covered = keepLabels<D>(r, arrays, unique_of);
  keepVisibleSets<D>(r, arrays, unique_of, unique.size());
  for (const auto u : r.lower_bound_points)
    witnesses_.push_back(unique.cloud_index[u]);
  stats_.covered = covered;
  stats_.coverage = arrays.size() ? static_cast<double>(covered) / static_cast<double>(arrays.size()) : 0.0;
  keepStatistics<D>(r);
}

template <typename PointT, typename NormalT>
template <int D>
void
pcl::StarDecomposition<PointT, NormalT>::keepGuards(const pcl_astar::core::DecompositionResult<D>& r,
                                                    const pcl_astar::CloudArrays& arrays)
{
  // In 2D the guards lie in the cloud's plane: the mean z of the points (their common z for a
  // planar cloud), not z = 0.
  double plane_z = 0.0;
  if (D == 2) {
    std::size_t counted = 0;
    for (const auto idx : arrays.cloud_index) {
      const float z = (*input_)[static_cast<std::size_t>(idx)].z;
      if (std::isfinite(z)) {
        plane_z += z;
        ++counted;
      }
    }
    plane_z = counted ? plane_z / static_cast<double>(counted) : 0.0;
  }
  for (const auto& g : r.guards)
    guards_.emplace_back(g[0], g[1], D == 2 ? plane_z : g[D - 1]);
}

template <typename PointT, typename NormalT>
template <int D>
std::size_t
pcl::StarDecomposition<PointT, NormalT>::keepLabels(const pcl_astar::core::DecompositionResult<D>& r,
                                                    const pcl_astar::CloudArrays& arrays,
                                                    const std::vector<std::uint32_t>& unique_of)
{
  labels_.assign(input_->size(), 0);
  std::size_t covered = 0;
  for (std::size_t j = 0; j < arrays.size(); ++j)
    if (r.label[unique_of[j]] >= 0) {
      labels_[static_cast<std::size_t>(arrays.cloud_index[j])] =
          static_cast<std::uint32_t>(r.label[unique_of[j]]) + 1;
      ++covered;
    }
  return covered;
}

template <typename PointT, typename NormalT>
template <int D>
void
pcl::StarDecomposition<PointT, NormalT>::keepVisibleSets(const pcl_astar::core::DecompositionResult<D>& r,
                                                         const pcl_astar::CloudArrays& arrays,
                                                         const std::vector<std::uint32_t>& unique_of,
                                                         std::size_t unique)
{
  // The points (array indices) at each unique position, as compressed rows; the sets as cloud
  // indices, each once, ascending.
  std::vector<std::uint32_t> row, members;
  pcl_astar::core::pointsNear(unique_of, unique, row, members);
  visible_sets_.resize(r.visible.size());
  for (std::size_t g = 0; g < r.visible.size(); ++g) {
    auto& out = visible_sets_[g];
    out.reserve(r.visible[g].size());
    for (const auto u : r.visible[g])
      for (std::uint32_t m = row[u]; m < row[u + 1]; ++m)
        out.push_back(arrays.cloud_index[members[m]]);
    std::sort(out.begin(), out.end());
  }
}

template <typename PointT, typename NormalT>
template <int D>
void
pcl::StarDecomposition<PointT, NormalT>::keepStatistics(const pcl_astar::core::DecompositionResult<D>& r)
{
  static_cast<pcl_astar::core::DecompositionCounters&>(stats_) = r; // the core's own counters
  stats_.inside_test_ran = !r.guard_inside.empty();
  stats_.guards_inside = static_cast<std::size_t>(
      std::count(r.guard_inside.begin(), r.guard_inside.end(), pcl_astar::core::Inside::Yes));
}

template <typename PointT, typename NormalT>
void
pcl::StarDecomposition<PointT, NormalT>::makeComponents(
    std::vector<pcl::PointIndices>& components) const
{
  // Ascending cloud indices per guard, as the labels are walked in index order.
  components.assign(guards_.size(), pcl::PointIndices{});
  for (std::size_t i = 0; i < labels_.size(); ++i)
    if (labels_[i] > 0)
      components[labels_[i] - 1].indices.push_back(static_cast<pcl::index_t>(i));
  for (auto& c : components)
    c.header = input_->header;
}

namespace pcl_astar {
namespace detail {

/** Per valid point of \a arrays, the closest of \a guards that sees it under \a opt's
 * visibility model (-1: none). */
inline std::vector<std::int32_t>
closestSeeingGuard(const CloudArrays& arrays,
                   int dim,
                   const core::DecompositionOptions& opt,
                   const std::vector<Eigen::Vector3d>& guards,
                   const std::function<void(std::size_t, std::size_t)>& progress)
{
  const bool tree = opt.visibility == core::VisibilityModel::Disc;
  if (dim == 2) {
    core::PointData<2> data(arrays.positions.data(), arrays.normals.data(), arrays.size(), tree);
    std::vector<std::array<double, 2>> g2;
    for (const auto& x : guards)
      g2.push_back({x[0], x[1]});
    return core::assignToGuards<2>(data, opt, g2, progress);
  }
  core::PointData<3> data(arrays.positions.data(), arrays.normals.data(), arrays.size(), tree);
  std::vector<std::array<double, 3>> g3;
  for (const auto& x : guards)
    g3.push_back({x[0], x[1], x[2]});
  return core::assignToGuards<3>(data, opt, g3, progress);
}

/** labelCloud: each valid point's nearest decomposed (unique) position, from \a nearest_input
 * where it names a decomposed point, else searched (all of them without nearest_input);
 * core::kNotLabelled for the points that are not valid, which go to \a invalid (and \a check). */
template <typename PointT, typename NormalT>
std::vector<std::uint32_t>
nearestDecomposed(const pcl::PointCloud<PointT>& cloud,
                  const pcl::PointCloud<NormalT>& normals,
                  int dim,
                  const CloudArrays& unique,
                  const std::vector<std::uint32_t>& unique_of_cloud,
                  const std::vector<std::uint32_t>* nearest_input,
                  int threads,
                  CloudCheck& check,
                  std::vector<std::uint32_t>& invalid)
{
  const std::size_t n = cloud.size();
  std::vector<std::uint32_t> nearest(n, core::kNotLabelled);
  std::vector<std::uint32_t> ask;
  for (std::size_t i = 0; i < n; ++i) {
    double len = 0.0;
    if (!checkPoint(cloud[i], normals[i], dim, check, len)) {
      invalid.push_back(static_cast<std::uint32_t>(i));
      continue;
    }
    const std::uint32_t at = nearest_input ? (*nearest_input)[i] : kNoPoint;
    if (at < unique_of_cloud.size() && unique_of_cloud[at] != kNoPoint)
      nearest[i] = unique_of_cloud[at];
    else
      ask.push_back(static_cast<std::uint32_t>(i));
  }
  if (ask.empty())
    return nearest;
  pcl::PointCloud<pcl::PointXYZ> fixed;
  fixed.resize(unique.size());
  for (std::size_t u = 0; u < unique.size(); ++u)
    fixed[u] = pcl::PointXYZ(unique.positions[u * dim], unique.positions[u * dim + 1],
                             dim == 3 ? unique.positions[u * dim + 2] : 0.f);
  std::vector<float> queries(3 * ask.size(), 0.f);
  for (std::size_t a = 0; a < ask.size(); ++a) {
    const PointT& p = cloud[ask[a]];
    queries[3 * a] = p.x;
    queries[3 * a + 1] = p.y;
    queries[3 * a + 2] = dim == 3 ? p.z : 0.f;
  }
  const std::vector<std::uint32_t> found = nearestPoints(fixed, queries.data(), ask.size(), threads);
  for (std::size_t a = 0; a < ask.size(); ++a)
    nearest[ask[a]] = found[a];
  return nearest;
}

/** labelCloud: the points of a (non-empty) cloud and their normals as core::StridedPoints, read
 * in place when the point types hold x y z and normal_x normal_y normal_z as consecutive floats
 * (every PCL type does), else copied into \a packed_pos and \a packed_nrm. */
template <typename PointT, typename NormalT>
core::StridedPoints
pointsOf(const pcl::PointCloud<PointT>& cloud,
         const pcl::PointCloud<NormalT>& normals,
         std::vector<float>& packed_pos,
         std::vector<float>& packed_nrm)
{
  static_assert(sizeof(PointT) % sizeof(float) == 0 && sizeof(NormalT) % sizeof(float) == 0,
                "point types are records of floats");
  const std::size_t n = cloud.size();
  const auto gap = [](const float& a, const float& b) {
    return reinterpret_cast<const char*>(&b) - reinterpret_cast<const char*>(&a);
  };
  if (gap(cloud[0].x, cloud[0].y) == 4 && gap(cloud[0].x, cloud[0].z) == 8 &&
      gap(normals[0].normal_x, normals[0].normal_y) == 4 &&
      gap(normals[0].normal_x, normals[0].normal_z) == 8)
    return {&cloud[0].x, sizeof(PointT) / sizeof(float), &normals[0].normal_x,
            sizeof(NormalT) / sizeof(float), n};
  packed_pos.resize(3 * n);
  packed_nrm.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const float pv[3] = {cloud[i].x, cloud[i].y, cloud[i].z};
    const float nv[3] = {normals[i].normal_x, normals[i].normal_y, normals[i].normal_z};
    std::copy(pv, pv + 3, packed_pos.begin() + 3 * static_cast<std::ptrdiff_t>(i));
    std::copy(nv, nv + 3, packed_nrm.begin() + 3 * static_cast<std::ptrdiff_t>(i));
  }
  return {packed_pos.data(), 3, packed_nrm.data(), 3, n};
}

/** labelCloud's checks of its arguments, each failure logged: extract() succeeded
 * (\a decomposed), there is a \a cloud, and \a nearest_input, when given, has one entry per
 * point of it. */
template <typename CloudT>
bool
canLabel(bool decomposed, const CloudT* cloud, const std::vector<std::uint32_t>* nearest_input)
{
  if (!decomposed) {
    PCL_ERROR("[pcl::StarDecomposition::labelCloud] Call extract() successfully first.\n");
    return false;
  }
  if (!cloud) {
    PCL_ERROR("[pcl::StarDecomposition::labelCloud] No cloud to label.\n");
    return false;
  }
  if (nearest_input && nearest_input->size() != cloud->size()) {
    PCL_ERROR("[pcl::StarDecomposition::labelCloud] %zu nearest input points for a cloud of %zu "
              "points; they must match one to one.\n",
              nearest_input->size(), static_cast<std::size_t>(cloud->size()));
    return false;
  }
  return true;
}

/** labelCloud's path without discs: per point of \a cloud, the closest of \a guards that sees
 * it (closestSeeingGuard; -1: none), \a invalid_guard for the points that are not valid, whose
 * number goes to \a invalid. */
template <typename PointT, typename NormalT>
std::vector<std::int32_t>
closestSeeingGuardPerPoint(const pcl::PointCloud<PointT>& cloud,
                           const pcl::PointCloud<NormalT>& normals,
                           int dim,
                           const core::DecompositionOptions& opt,
                           const std::vector<Eigen::Vector3d>& guards,
                           const std::function<void(std::size_t, std::size_t)>& progress,
                           std::int32_t invalid_guard,
                           std::size_t& invalid)
{
  const CloudArrays arrays = toCloudArrays(cloud, normals, nullptr, dim);
  invalid = arrays.check.dropped();
  const std::vector<std::int32_t> by_valid = closestSeeingGuard(arrays, dim, opt, guards, progress);
  std::vector<std::int32_t> g(cloud.size(), invalid_guard);
  for (std::size_t j = 0; j < arrays.size(); ++j)
    g[static_cast<std::size_t>(arrays.cloud_index[j])] = by_valid[j];
  return g;
}

/** throughSubsample: per guard, the unique positions (ascending, each once) of the cloud
 * indices in its \a visible_sets, through \a unique_of_cloud (kNoPoint: not decomposed). */
inline std::vector<std::vector<std::uint32_t>>
seenByUnique(const std::vector<pcl::Indices>& visible_sets,
             const std::vector<std::uint32_t>& unique_of_cloud)
{
  std::vector<std::vector<std::uint32_t>> seen_by(visible_sets.size());
  for (std::size_t k = 0; k < visible_sets.size(); ++k) {
    for (const auto idx : visible_sets[k])
      if (unique_of_cloud[static_cast<std::size_t>(idx)] != kNoPoint)
        seen_by[k].push_back(unique_of_cloud[static_cast<std::size_t>(idx)]);
    std::sort(seen_by[k].begin(), seen_by[k].end());
    seen_by[k].erase(std::unique(seen_by[k].begin(), seen_by[k].end()), seen_by[k].end());
  }
  return seen_by;
}

/** throughSubsample: per unique position (of \a unique), the guard of its component from the
 * decomposed cloud's \a labels (component + 1 per cloud index; -1: uncovered). */
inline std::vector<std::int32_t>
subsampleLabels(const std::vector<std::uint32_t>& labels,
                const std::vector<std::uint32_t>& unique_of_cloud,
                std::size_t unique)
{
  std::vector<std::int32_t> sub_label(unique, -1);
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (unique_of_cloud[i] != kNoPoint && labels[i] > 0)
      sub_label[unique_of_cloud[i]] = static_cast<std::int32_t>(labels[i]) - 1;
  return sub_label;
}

/** throughSubsample's assignment in dimension D (core::assignThroughSubsample): the subsample's
 * discs on \a unique's positions and normals (moved out of it), the \a guards, and at most
 * \a max_added guards more for the points none sees, appended to \a added (in 2D in the
 * guards' plane). */
template <int D>
std::vector<std::int32_t>
assignInDimension(CloudArrays& unique,
                  const core::DecompositionOptions& opt,
                  const std::vector<Eigen::Vector3d>& guards,
                  const std::vector<std::vector<std::uint32_t>>& seen_by,
                  const core::StridedPoints& points,
                  std::vector<std::uint32_t> nearest,
                  const std::function<void(std::size_t, std::size_t)>& progress,
                  std::size_t max_added,
                  const std::vector<std::int32_t>& sub_label,
                  std::vector<Eigen::Vector3d>& added)
{
  const core::PointData<D> sub(std::move(unique.positions), std::move(unique.normals), true,
                               opt.leaf_size);
  std::vector<std::array<double, D>> g;
  for (const auto& x : guards) {
    std::array<double, D> a;
    for (int c = 0; c < D; ++c)
      a[static_cast<std::size_t>(c)] = x[c];
    g.push_back(a);
  }
  std::vector<std::array<double, D>> more;
  std::vector<std::int32_t> label = core::assignThroughSubsample<D>(
      sub, opt, g, seen_by, points, std::move(nearest), progress, &more, max_added, &sub_label);
  const double plane_z = guards.front()[2]; // 2D: the guards' plane
  for (const auto& a : more)
    added.emplace_back(a[0], a[1], D == 3 ? a[D - 1] : plane_z);
  return label;
}

} // namespace detail
} // namespace pcl_astar

template <typename PointT, typename NormalT>
bool
pcl::StarDecomposition<PointT, NormalT>::labelCloud(
    const typename PointCloud::ConstPtr& cloud,
    const NormalsConstPtr& cloud_normals,
    std::vector<std::uint32_t>& labels,
    LabelReport* report,
    const std::function<void(std::size_t, std::size_t)>& progress,
    const std::vector<std::uint32_t>* nearest_input) const
{
  // The closest guard that sees a point labels it; the others take their nearest labelled
  // input point's label.
  const auto t0 = std::chrono::steady_clock::now();
  labels.clear();
  const bool decomposed = !guards_.empty() && input_ && labels_.size() == input_->size();
  if (!pcl_astar::detail::canLabel(decomposed, cloud.get(), nearest_input))
    return false;
  const NormalsConstPtr normals = pcl_astar::resolveNormals<PointT, NormalT>(
      cloud, cloud_normals, "pcl::StarDecomposition::labelCloud");
  if (!normals)
    return false;
  LabelReport rep;
  // Per cloud point: its guard, -1 when none sees it, kInvalid when it is not valid.
  std::vector<std::int32_t> g;
  try {
    if (options_.visibility == pcl_astar::core::VisibilityModel::Disc) {
      pcl_astar::CloudCheck check;
      g = throughSubsample(*cloud, *normals, progress, nearest_input, check, rep.added_guards);
      rep.invalid = check.dropped();
    }
    else
      g = pcl_astar::detail::closestSeeingGuardPerPoint(*cloud, *normals, options_.dim,
                                                        atEpsilon(used_epsilon_), guards_,
                                                        progress, kInvalid, rep.invalid);
  }
  catch (const std::exception& e) {
    PCL_ERROR("[pcl::StarDecomposition::labelCloud] %s\n", e.what());
    labels.clear();
    return false;
  }
  labels.assign(cloud->size(), 0);
  for (std::size_t i = 0; i < g.size(); ++i)
    if (g[i] >= 0) {
      labels[i] = static_cast<std::uint32_t>(g[i]) + 1;
      ++(static_cast<std::size_t>(g[i]) < guards_.size() ? rep.by_guard : rep.by_added_guard);
    }
  rep.fallback = labelByNearest(*cloud, g, labels);
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (report)
    *report = rep;
  return true;
}

template <typename PointT, typename NormalT>
std::vector<std::int32_t>
pcl::StarDecomposition<PointT, NormalT>::throughSubsample(
    const PointCloud& cloud,
    const pcl::PointCloud<NormalT>& cloud_normals,
    const std::function<void(std::size_t, std::size_t)>& progress,
    const std::vector<std::uint32_t>* nearest_input,
    pcl_astar::CloudCheck& check,
    std::vector<Eigen::Vector3d>& added) const
{
  // The decomposed points again, each position once (as extract() had them), their discs,
  // and per guard the ones it saw; each point of the dense cloud is tested against the guards
  // that see its nearest decomposed point (pcl_astar::core::assignThroughSubsample), read where
  // it lies in the cloud: at 10M points a copy would be 280 MB.
  const NormalsConstPtr normals = pcl_astar::resolveNormals<PointT, NormalT>(
      input_, normals_, "pcl::StarDecomposition::labelCloud");
  if (!normals)
    throw std::invalid_argument("the decomposed cloud's normals are gone");
  const pcl_astar::CloudArrays arrays =
      pcl_astar::toCloudArrays(*input_, *normals, indices_.get(), options_.dim);
  std::vector<std::uint32_t> unique_of;
  pcl_astar::CloudArrays unique = pcl_astar::uniquePositions(arrays, &unique_of);
  std::vector<std::uint32_t> unique_of_cloud(input_->size(), pcl_astar::kNoPoint);
  for (std::size_t j = 0; j < arrays.size(); ++j)
    unique_of_cloud[static_cast<std::size_t>(arrays.cloud_index[j])] = unique_of[j];
  const std::vector<std::vector<std::uint32_t>> seen_by =
      pcl_astar::detail::seenByUnique(visible_sets_, unique_of_cloud);
  // Per decomposed position, the guard of its component (-1: uncovered): the dense points keep
  // it where it sees them.
  const std::vector<std::int32_t> sub_label =
      pcl_astar::detail::subsampleLabels(labels_, unique_of_cloud, unique.size());
  const int dim = options_.dim;
  const std::size_t n = cloud.size();
  std::vector<std::uint32_t> invalid;
  std::vector<std::uint32_t> nearest = pcl_astar::detail::nearestDecomposed(
      cloud, cloud_normals, dim, unique, unique_of_cloud, nearest_input, options_.threads, check,
      invalid);
  if (n == 0)
    return {};
  std::vector<float> packed_pos, packed_nrm;
  const pcl_astar::core::StridedPoints points =
      pcl_astar::detail::pointsOf(cloud, cloud_normals, packed_pos, packed_nrm);
  const pcl_astar::core::DecompositionOptions opt = atEpsilon(used_epsilon_);
  // Full coverage asked for: the points no guard sees get guards; partial coverage leaves them.
  const std::size_t max_added =
      options_.coverage < 1.0 ? 0 : std::max<std::size_t>(kMinAddedGuards, guards_.size());
  std::vector<std::int32_t> guard =
      dim == 2 ? pcl_astar::detail::assignInDimension<2>(unique, opt, guards_, seen_by, points,
                                                         std::move(nearest), progress, max_added,
                                                         sub_label, added)
               : pcl_astar::detail::assignInDimension<3>(unique, opt, guards_, seen_by, points,
                                                         std::move(nearest), progress, max_added,
                                                         sub_label, added);
  for (const auto i : invalid)
    guard[i] = kInvalid;
  return guard;
}

template <typename PointT, typename NormalT>
std::size_t
pcl::StarDecomposition<PointT, NormalT>::labelByNearest(const PointCloud& cloud,
                                                        const std::vector<std::int32_t>& guard,
                                                        std::vector<std::uint32_t>& labels) const
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr labelled(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<std::uint32_t> labelled_label;
  const bool planar = options_.dim == 2;
  for (std::size_t i = 0; i < input_->size(); ++i)
    if (labels_[i] > 0) {
      const PointT& p = (*input_)[i];
      labelled->push_back(pcl::PointXYZ(p.x, p.y, planar ? 0.f : p.z));
      labelled_label.push_back(labels_[i]);
    }
  if (labelled->empty())
    return 0;
  pcl::KdTreeFLANN<pcl::PointXYZ> tree(false);
  tree.setInputCloud(labelled);
  std::size_t fallback = 0;
  pcl::Indices nn(1);
  std::vector<float> d2(1);
  for (std::size_t i = 0; i < guard.size(); ++i) {
    if (guard[i] != -1)
      continue;
    const PointT& p = cloud[i];
    if (tree.nearestKSearch(pcl::PointXYZ(p.x, p.y, planar ? 0.f : p.z), 1, nn, d2) > 0) {
      labels[i] = labelled_label[static_cast<std::size_t>(nn[0])];
      ++fallback;
    }
  }
  return fallback;
}

template <typename PointT, typename NormalT>
pcl::PointCloud<pcl::PointXYZ>::Ptr
pcl::StarDecomposition<PointT, NormalT>::getGuards() const
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr out(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& g : guards_)
    out->push_back(pcl::PointXYZ(static_cast<float>(g[0]), static_cast<float>(g[1]),
                                 static_cast<float>(g[2])));
  return out;
}

namespace pcl_astar {
namespace detail {
/** The input's geometry, organisation and density copied into a cloud of another type, with
 * set(point, label) filling in the rest of each point. */
template <typename OutT, typename InT, typename SetT>
typename pcl::PointCloud<OutT>::Ptr
labelledCopy(const typename pcl::PointCloud<InT>::ConstPtr& input,
             const std::vector<std::uint32_t>& labels,
             SetT set)
{
  typename pcl::PointCloud<OutT>::Ptr out(new pcl::PointCloud<OutT>);
  if (!input || labels.size() != input->size())
    return out;
  out->resize(input->size());
  out->width = input->width;
  out->height = input->height;
  out->is_dense = input->is_dense;
  for (std::size_t i = 0; i < input->size(); ++i) {
    auto& p = (*out)[i];
    p.x = (*input)[i].x;
    p.y = (*input)[i].y;
    p.z = (*input)[i].z;
    set(p, labels[i]);
  }
  return out;
}
} // namespace detail
} // namespace pcl_astar

template <typename PointT, typename NormalT>
pcl::PointCloud<pcl::PointXYZL>::Ptr
pcl::StarDecomposition<PointT, NormalT>::getLabeledCloud() const
{
  return pcl_astar::detail::labelledCopy<pcl::PointXYZL, PointT>(
      input_, labels_, [](pcl::PointXYZL& p, std::uint32_t l) { p.label = l; });
}

template <typename PointT, typename NormalT>
pcl::PointCloud<pcl::PointXYZRGB>::Ptr
pcl::StarDecomposition<PointT, NormalT>::getColoredCloud() const
{
  return pcl_astar::detail::labelledCopy<pcl::PointXYZRGB, PointT>(
      input_, labels_, [](pcl::PointXYZRGB& p, std::uint32_t l) {
        const auto c = pcl_astar::labelColour(l);
        p.r = c[0];
        p.g = c[1];
        p.b = c[2];
      });
}

#define PCL_INSTANTIATE_StarDecomposition(T, NT)                                                \
  template class PCL_ASTAR_EXPORTS pcl::StarDecomposition<T, NT>;
