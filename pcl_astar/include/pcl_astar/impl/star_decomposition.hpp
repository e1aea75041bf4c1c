/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_astar/cloud_arrays.h>
#include <pcl_astar/label_colours.h>
#include <pcl_astar/star_decomposition.h>

#include <pcl/console/print.h>
#include <pcl/exceptions.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/search/kdtree.h>

#include <chrono>
#include <cmath>
#include <exception>
#include <thread>
#include <type_traits>

template <typename PointT, typename NormalT>
void
pcl::StarDecomposition<PointT, NormalT>::setEpsilon(double epsilon)
{
  if (!std::isfinite(epsilon) || !(epsilon > 0.0) || !(epsilon <= M_PI / 2.0 + 1e-12))
    PCL_THROW_EXCEPTION(pcl::PCLException, "[pcl::StarDecomposition::setEpsilon] epsilon must be "
                                           "in (0, pi/2] radians, got " << epsilon);
  epsilon_ = epsilon;
  auto_epsilon_ = false;
}

template <typename PointT, typename NormalT>
void
pcl::StarDecomposition<PointT, NormalT>::setAutomaticEpsilon(pcl_astar::EpsilonRule rule,
                                                            double quantile)
{
  if (!std::isfinite(quantile) || !(quantile > 0.0) || !(quantile <= 1.0))
    PCL_THROW_EXCEPTION(pcl::PCLException, "[pcl::StarDecomposition::setAutomaticEpsilon] the "
                                           "quantile must be in (0, 1], got " << quantile);
  rule_ = rule;
  quantile_ = quantile;
  auto_epsilon_ = true;
}

template <typename PointT, typename NormalT>
void
pcl::StarDecomposition<PointT, NormalT>::setExpansionConstant(double c)
{
  if (!std::isfinite(c) || !(c > 0.0))
    PCL_THROW_EXCEPTION(pcl::PCLException, "[pcl::StarDecomposition::setExpansionConstant] c "
                                           "must be a positive number, got " << c);
  options_.c = c;
}

template <typename PointT, typename NormalT>
void
pcl::StarDecomposition<PointT, NormalT>::setCoverage(double coverage)
{
  if (!std::isfinite(coverage) || !(coverage > 0.0) || !(coverage <= 1.0))
    PCL_THROW_EXCEPTION(pcl::PCLException, "[pcl::StarDecomposition::setCoverage] coverage must "
                                           "be in (0, 1], got " << coverage);
  options_.coverage = coverage;
}

template <typename PointT, typename NormalT>
void
pcl::StarDecomposition<PointT, NormalT>::setNumberOfThreads(int threads)
{
  if (threads < 0)
    PCL_THROW_EXCEPTION(pcl::PCLException, "[pcl::StarDecomposition::setNumberOfThreads] threads "
                                           "must be 0 (all) or positive, got " << threads);
  options_.threads = threads;
}

template <typename PointT, typename NormalT>
void
pcl::StarDecomposition<PointT, NormalT>::setLeafSize(std::size_t leaf_size)
{
  if (leaf_size == 0)
    PCL_THROW_EXCEPTION(pcl::PCLException,
                        "[pcl::StarDecomposition::setLeafSize] the leaf size must be at least 1");
  leaf_size_ = leaf_size;
}

template <typename PointT, typename NormalT>
void
pcl::StarDecomposition<PointT, NormalT>::setDimension(int dim)
{
  if (dim != 2 && dim != 3)
    PCL_THROW_EXCEPTION(pcl::PCLException,
                        "[pcl::StarDecomposition::setDimension] the dimension must be 2 or 3, got "
                            << dim);
  dim_ = dim;
}

template <typename PointT, typename NormalT>
void
pcl::StarDecomposition<PointT, NormalT>::setCandidatePull(double pull)
{
  if (!std::isfinite(pull) || pull < 0.0 || pull >= 1.0)
    PCL_THROW_EXCEPTION(pcl::PCLException, "[pcl::StarDecomposition::setCandidatePull] the pull "
                                           "must be in [0, 1), got " << pull);
  options_.candidate_pull = pull;
}

template <typename PointT, typename NormalT>
void
pcl::StarDecomposition<PointT, NormalT>::clearOutputs()
{
  result_ = pcl_astar::core::DecompositionResult<3>{};
  visible_sets_.clear();
  labels_.clear();
  num_invalid_ = num_valid_ = 0;
  seconds_epsilon_ = 0.0;
}

template <typename PointT, typename NormalT>
void
pcl::StarDecomposition<PointT, NormalT>::extract(std::vector<pcl::PointIndices>& components)
{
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
  const pcl_astar::CloudArrays arrays =
      pcl_astar::toCloudArrays(*input_, *normals, indices_.get(), dim_);
  num_invalid_ = arrays.check.dropped();
  num_valid_ = arrays.size();
  if (num_invalid_ > 0)
    PCL_WARN("[pcl::StarDecomposition::extract] %zu of %zu points left out (label 0): %zu with a "
             "non-finite position, %zu with a zero or non-finite normal.\n",
             num_invalid_, arrays.check.considered, arrays.check.invalid_position,
             arrays.check.invalid_normal);
  orientation_score_ = pcl_astar::orientationScore(arrays);
  if (orientation_score_ < pcl_astar::kInwardScore)
    PCL_WARN("[pcl::StarDecomposition::extract] The normals look inward (orientation score "
             "%.2f; outward normals of closed shapes scored +0.3 to +0.85 in our tests). The "
             "method needs outward normals: negate them, or make them consistent and outward "
             "with pcl::OutwardNormalEstimation (setInputNormals), or turn them toward the "
             "sensor for a single view (pcl_astar::orientTowardViewpoint).\n",
             orientation_score_);
  if (arrays.size() == 0) {
    PCL_ERROR("[pcl::StarDecomposition::extract] No valid point (finite position and non-zero "
              "normal) to decompose.\n");
    labels_.assign(input_->size(), 0);
    deinitCompute();
    return;
  }
  try {
    if (auto_epsilon_) {
      const auto t0 = std::chrono::steady_clock::now();
      pcl_astar::KnnSearch knn;
      pcl::IndicesPtr valid(new pcl::Indices(arrays.cloud_index));
      if (search_) {
        search_->setInputCloud(input_, valid);
        std::vector<std::size_t> array_of(input_->size(), 0);
        for (std::size_t j = 0; j < arrays.size(); ++j)
          array_of[static_cast<std::size_t>(arrays.cloud_index[j])] = j;
        knn = [this, array_of](const std::array<float, 3>& q, int k, std::vector<std::size_t>& idx,
                               std::vector<float>& d2) {
          PointT p;
          p.x = q[0];
          p.y = q[1];
          p.z = dim_ == 2 ? 0.f : q[2];
          pcl::Indices nn;
          const int found = search_->nearestKSearch(p, k, nn, d2);
          idx.resize(static_cast<std::size_t>(std::max(0, found)));
          for (std::size_t t = 0; t < idx.size(); ++t)
            idx[t] = array_of[static_cast<std::size_t>(nn[t])];
          return found;
        };
        if (dim_ == 2)
          PCL_WARN("[pcl::StarDecomposition::extract] In 2D mode the search method sees the "
                   "points' z too; set z = 0 for a planar estimate.\n");
      }
      if (arrays.size() < 5) {
        PCL_WARN("[pcl::StarDecomposition::extract] Only %zu valid points: epsilon cannot be "
                 "estimated, using 2 degrees.\n", arrays.size());
        epsilon_ = 2.0 * M_PI / 180.0;
      }
      else {
        // Exact repeats of a point would make the sample spacing zero: the estimate sees each
        // position once (with a search method of the caller's, its indices are kept as given).
        estimate_ = knn ? pcl_astar::estimateEpsilon(arrays, rule_, quantile_, knn)
                        : pcl_astar::estimateEpsilon(pcl_astar::uniquePositions(arrays), rule_,
                                                     quantile_, knn);
        epsilon_ = estimate_.epsilon;
      }
      seconds_epsilon_ =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    if (dim_ == 2)
      run<2>(arrays);
    else
      run<3>(arrays);
  }
  catch (const std::exception& e) {
    PCL_ERROR("[pcl::StarDecomposition::extract] %s\n", e.what());
    clearOutputs();
    deinitCompute();
    return;
  }
  // Components: cloud indices per guard, ascending.
  components.resize(result_.guards.size());
  labels_.assign(input_->size(), 0);
  for (std::size_t j = 0; j < arrays.size(); ++j) {
    const std::int32_t g = result_.label[j];
    if (g < 0)
      continue;
    const auto idx = arrays.cloud_index[j];
    components[static_cast<std::size_t>(g)].indices.push_back(idx);
    labels_[static_cast<std::size_t>(idx)] = static_cast<std::uint32_t>(g) + 1;
  }
  for (auto& c : components)
    std::sort(c.indices.begin(), c.indices.end());
  visible_sets_.resize(result_.visible.size());
  for (std::size_t g = 0; g < result_.visible.size(); ++g) {
    auto& out = visible_sets_[g];
    out.reserve(result_.visible[g].size());
    for (const auto j : result_.visible[g])
      out.push_back(arrays.cloud_index[j]);
    std::sort(out.begin(), out.end());
  }
  deinitCompute();
}

template <typename PointT, typename NormalT>
template <int D>
void
pcl::StarDecomposition<PointT, NormalT>::run(const pcl_astar::CloudArrays& arrays)
{
  pcl_astar::core::PointData<D> data(arrays.positions.data(), arrays.normals.data(),
                                     arrays.size(), use_box_tree_, leaf_size_);
  pcl_astar::core::DecompositionOptions opt = options_;
  opt.epsilon = epsilon_;
  opt.method = use_box_tree_ ? pcl_astar::core::QueryMethod::BoxTree
                             : pcl_astar::core::QueryMethod::FlatScan;
  pcl_astar::core::StarDecomposer<D> dec(data, opt);
  pcl_astar::core::DecompositionResult<D> r = dec.run();
  result_ = pcl_astar::core::DecompositionResult<3>{};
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
  for (const auto& g : r.guards) {
    std::array<double, 3> g3{0.0, 0.0, plane_z};
    for (int j = 0; j < D; ++j)
      g3[j] = g[j];
    result_.guards.push_back(g3);
  }
  result_.visible = std::move(r.visible);
  result_.label = std::move(r.label);
  result_.covered = r.covered;
  result_.coverage = r.coverage;
  result_.unguardable = r.unguardable;
  result_.lower_bound = r.lower_bound;
  result_.lower_bound_points = std::move(r.lower_bound_points);
  result_.queries = r.queries;
  result_.kernels = r.kernels;
  result_.kernel_failures = r.kernel_failures;
  result_.expansion_rounds = r.expansion_rounds;
  result_.seconds_guards = r.seconds_guards;
  result_.seconds_assign = r.seconds_assign;
  result_.seconds_lower_bound = r.seconds_lower_bound;
}

template <typename PointT, typename NormalT>
bool
pcl::StarDecomposition<PointT, NormalT>::labelCloud(
    const typename PointCloud::ConstPtr& cloud,
    const NormalsConstPtr& cloud_normals,
    std::vector<std::uint32_t>& labels,
    LabelReport* report,
    const std::function<void(std::size_t, std::size_t)>& progress) const
{
  const auto t0 = std::chrono::steady_clock::now();
  labels.clear();
  if (result_.guards.empty() || !input_ || labels_.size() != input_->size()) {
    PCL_ERROR("[pcl::StarDecomposition::labelCloud] Call extract() successfully first.\n");
    return false;
  }
  if (!cloud) {
    PCL_ERROR("[pcl::StarDecomposition::labelCloud] No cloud to label.\n");
    return false;
  }
  const NormalsConstPtr normals = pcl_astar::resolveNormals<PointT, NormalT>(
      cloud, cloud_normals, "pcl::StarDecomposition::labelCloud");
  if (!normals)
    return false;
  const int threads = options_.threads > 0
                          ? options_.threads
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  LabelReport rep;
  const pcl_astar::CloudArrays arrays = pcl_astar::toCloudArrays(*cloud, *normals, nullptr, dim_);
  rep.invalid = arrays.check.dropped();
  labels.assign(cloud->size(), 0);
  std::vector<std::int32_t> g;
  try {
    if (dim_ == 2) {
      pcl_astar::core::PointData<2> data(arrays.positions.data(), arrays.normals.data(),
                                         arrays.size(), false);
      std::vector<std::array<double, 2>> guards;
      for (const auto& x : result_.guards)
        guards.push_back({x[0], x[1]});
      g = pcl_astar::core::assignToGuards<2>(data, epsilon_, guards, threads, progress);
    }
    else {
      pcl_astar::core::PointData<3> data(arrays.positions.data(), arrays.normals.data(),
                                         arrays.size(), false);
      g = pcl_astar::core::assignToGuards<3>(data, epsilon_, result_.guards, threads,
                                             progress);
    }
  }
  catch (const std::exception& e) {
    PCL_ERROR("[pcl::StarDecomposition::labelCloud] %s\n", e.what());
    labels.clear();
    return false;
  }
  // Fallback: the nearest labelled input point.
  pcl::PointCloud<pcl::PointXYZ>::Ptr labelled(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<std::uint32_t> labelled_label;
  for (std::size_t i = 0; i < input_->size(); ++i)
    if (labels_[i] > 0) {
      const PointT& p = (*input_)[i];
      labelled->push_back(pcl::PointXYZ(p.x, p.y, dim_ == 2 ? 0.f : p.z));
      labelled_label.push_back(labels_[i]);
    }
  pcl::KdTreeFLANN<pcl::PointXYZ> tree(false);
  if (!labelled->empty())
    tree.setInputCloud(labelled);
  for (std::size_t j = 0; j < arrays.size(); ++j) {
    const auto idx = static_cast<std::size_t>(arrays.cloud_index[j]);
    if (g[j] >= 0) {
      labels[idx] = static_cast<std::uint32_t>(g[j]) + 1;
      ++rep.by_guard;
    }
    else if (!labelled->empty()) {
      const PointT& p = (*cloud)[idx];
      pcl::Indices nn(1);
      std::vector<float> d2(1);
      if (tree.nearestKSearch(pcl::PointXYZ(p.x, p.y, dim_ == 2 ? 0.f : p.z), 1, nn, d2) > 0) {
        labels[idx] = labelled_label[static_cast<std::size_t>(nn[0])];
        ++rep.fallback;
      }
    }
  }
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (report)
    *report = rep;
  return true;
}

template <typename PointT, typename NormalT>
pcl::PointCloud<pcl::PointXYZ>::Ptr
pcl::StarDecomposition<PointT, NormalT>::getGuards() const
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr out(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& g : result_.guards)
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
