/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

/** \file
 * \brief The PCL adaptor: a pcl::PointCloud (with its normals and indices) copied once into
 * the plain arrays that pcl_astar_core works on, with every invalid point counted. */

#include <pcl_astar/normal_orientation.h>

#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/types.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <type_traits>
#include <vector>

namespace pcl_astar {

/** \brief What was found while copying a PCL cloud into the core's arrays. */
struct CloudCheck {
  std::size_t considered = 0;         ///< indices looked at
  std::size_t invalid_position = 0;   ///< NaN or infinite coordinates (dropped)
  std::size_t invalid_normal = 0;     ///< zero, NaN or infinite normal (dropped)
  std::size_t renormalised = 0;       ///< normals whose length was not 1 (kept, normalised)

  /** Points dropped: invalid position or normal. */
  std::size_t
  dropped() const
  {
    return invalid_position + invalid_normal;
  }
};

/** \brief Positions and unit normals of the valid points of a cloud, as plain arrays of D
 * floats per point, and the cloud index of each (the adaptor between PCL and the core).
 *
 * A point is valid when its D coordinates are finite and its normal is finite with a length
 * above 1e-6; a valid normal whose length differs from 1 by more than 1e-4 is normalised. */
struct CloudArrays {
  /** 2 or 3. */
  int dim = 3;
  /** dim floats per valid point. */
  std::vector<float> positions;
  /** dim floats per valid point, unit length. */
  std::vector<float> normals;
  /** The cloud index of each valid point. */
  pcl::Indices cloud_index;
  /** What the copy found. */
  CloudCheck check;

  /** Number of valid points. */
  std::size_t
  size() const
  {
    return cloud_index.size();
  }
};

/** \brief The normals a class takes besides its input cloud of PointT, for a point type without
 * normal fields: the part pcl::StarDecomposition and pcl::VisibilityFilter share. Without them
 * the class uses the cloud's own normals when PointT == NormalT (resolveNormals). */
template <typename NormalT>
class InputNormals {
public:
  /** The normals' cloud type. */
  using Normals = pcl::PointCloud<NormalT>;
  /** Shared pointer to const normals. */
  using NormalsConstPtr = typename Normals::ConstPtr;

  /** \brief Normals of the input cloud, one per point (needed when PointT has no normal fields,
   * NormalT differs). */
  void
  setInputNormals(const NormalsConstPtr& normals)
  {
    normals_ = normals;
  }
  /** The normals set with setInputNormals (null: the cloud's own). */
  NormalsConstPtr
  getInputNormals() const
  {
    return normals_;
  }

protected:
  /** The normals set with setInputNormals, or null. */
  NormalsConstPtr normals_;
};

/** \brief The normals to use for an input cloud: the ones given, else the cloud itself when
 * its type has normals (PointT == NormalT). Logs a PCL_ERROR naming \a who and returns null
 * when there are none or when their count differs from the cloud's. */
template <typename PointT, typename NormalT>
typename pcl::PointCloud<NormalT>::ConstPtr
resolveNormals(const typename pcl::PointCloud<PointT>::ConstPtr& input,
               typename pcl::PointCloud<NormalT>::ConstPtr normals,
               const std::string& who)
{
  if constexpr (std::is_same<PointT, NormalT>::value) {
    if (!normals)
      normals = input;
  }
  if (!normals) {
    PCL_ERROR("[%s] No normals: call setInputNormals, or use a point type with normals such as "
              "pcl::PointNormal.\n",
              who.c_str());
    return nullptr;
  }
  if (normals->size() != input->size()) {
    PCL_ERROR("[%s] The normals cloud has %zu points but the input cloud has %zu; they must "
              "match one to one.\n",
              who.c_str(), static_cast<std::size_t>(normals->size()),
              static_cast<std::size_t>(input->size()));
    return nullptr;
  }
  return normals;
}

/** \brief Check that every index lies in [0, \a size). Prints a PCL_ERROR naming the first bad
 * index (and its position in the list) and returns false otherwise; null \a indices are fine. */
inline bool
checkIndices(const pcl::Indices* indices, std::size_t size, const std::string& who)
{
  if (!indices)
    return true;
  for (std::size_t k = 0; k < indices->size(); ++k) {
    const auto idx = (*indices)[k];
    if (idx < 0 || static_cast<std::size_t>(idx) >= size) {
      PCL_ERROR("[%s] Index %lld (entry %zu of the indices) is outside the input cloud of %zu "
                "points: nothing computed.\n",
                who.c_str(), static_cast<long long>(idx), k, size);
      return false;
    }
  }
  return true;
}

/** \brief Whether a point is valid (CloudArrays): its \a dim coordinates finite, its normal
 * finite and longer than 1e-6, whose length goes to \a len. Counts it in \a check (considered,
 * and invalid_position or invalid_normal when it is not). */
template <typename PointT, typename NormalT>
bool
checkPoint(const PointT& p, const NormalT& nrm, int dim, CloudCheck& check, double& len)
{
  ++check.considered;
  const float pv[3] = {p.x, p.y, p.z};
  const float nv[3] = {nrm.normal_x, nrm.normal_y, nrm.normal_z};
  bool finite = true;
  for (int j = 0; j < dim; ++j)
    finite = finite && std::isfinite(pv[j]);
  if (!finite) {
    ++check.invalid_position;
    return false;
  }
  double len2 = 0.0;
  bool nfinite = true;
  for (int j = 0; j < dim; ++j) {
    nfinite = nfinite && std::isfinite(nv[j]);
    len2 += static_cast<double>(nv[j]) * nv[j];
  }
  len = std::sqrt(len2);
  if (!nfinite || !(len > 1e-6)) {
    ++check.invalid_normal;
    return false;
  }
  return true;
}

/** \brief Copy the points given by \a indices (all when null) of \a cloud, with normals from
 * \a normals (same size as cloud, indexed alike), into CloudArrays of dimension \a dim
 * (2 takes x, y and normal_x, normal_y; 3 takes all three). */
template <typename PointT, typename NormalT>
CloudArrays
toCloudArrays(const pcl::PointCloud<PointT>& cloud,
              const pcl::PointCloud<NormalT>& normals,
              const pcl::Indices* indices,
              int dim = 3)
{
  CloudArrays out;
  out.dim = dim;
  const std::size_t count = indices ? indices->size() : cloud.size();
  out.positions.reserve(count * dim);
  out.normals.reserve(count * dim);
  out.cloud_index.reserve(count);
  for (std::size_t k = 0; k < count; ++k) {
    const pcl::index_t idx = indices ? (*indices)[k] : static_cast<pcl::index_t>(k);
    const PointT& p = cloud[idx];
    const NormalT& nrm = normals[idx];
    double len = 0.0;
    if (!checkPoint(p, nrm, dim, out.check, len))
      continue;
    const float pv[3] = {p.x, p.y, p.z};
    const float nv[3] = {nrm.normal_x, nrm.normal_y, nrm.normal_z};
    const bool renorm = std::abs(len - 1.0) > 1e-4;
    out.check.renormalised += renorm;
    for (int j = 0; j < dim; ++j) {
      out.positions.push_back(pv[j]);
      out.normals.push_back(renorm ? static_cast<float>(nv[j] / len) : nv[j]);
    }
    out.cloud_index.push_back(idx);
  }
  return out;
}

/** \brief How outward the normals look: the mean over points of n . (p - c) / |p - c|, with c
 * the centroid. Outward normals of closed shapes scored +0.32 (a comb of boxes) to +0.85 (venus)
 * in our tests, inward ones the opposite; mixed normals (or very elongated shapes) score near
 * 0, so only a clearly negative score says "inward". */
/** \brief The points of \a a with the repeats of an exact position left out, in an order that
 * does not depend on the order of \a a: the Morton (Z-order) curve of their bounding box, ties
 * by position. Density estimates (the sample spacing behind epsilon, the disc radii) would
 * otherwise see a spacing of zero between copies, and a decomposition of the same points
 * stored in another order would differ (its seeds, searches and tie-breaks follow the order).
 * At a repeated position the point whose normal is smallest (x, then y, then z) stays, with
 * its normal and cloud index. \a unique_of, when given, receives for each point of \a a the
 * index of its position's point in the result. */
inline CloudArrays
uniquePositions(const CloudArrays& a, std::vector<std::uint32_t>* unique_of = nullptr)
{
  const std::size_t n = a.size();
  const int d = a.dim;
  // Lexicographic order of (position, normal, index): each position's run starts with the
  // point that stays.
  auto compare = [d](const std::vector<float>& v, std::size_t i, std::size_t j) {
    for (int k = 0; k < d; ++k)
      if (v[i * d + k] != v[j * d + k])
        return v[i * d + k] < v[j * d + k] ? -1 : 1;
    return 0;
  };
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i)
    order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) {
    if (const int c = compare(a.positions, i, j))
      return c < 0;
    if (const int c = compare(a.normals, i, j))
      return c < 0;
    return i < j;
  }); // positions are finite in CloudArrays
  std::vector<std::size_t> kept; // the point that stays at each position, by position
  std::vector<std::uint32_t> rank(n); // per point of a: its position's rank in kept
  for (std::size_t t = 0; t < n; ++t) {
    if (t == 0 || compare(a.positions, order[t - 1], order[t]) != 0)
      kept.push_back(order[t]);
    rank[order[t]] = static_cast<std::uint32_t>(kept.size() - 1);
  }
  // The kept points along the Morton curve (its box and keys do not depend on the order);
  // equal keys keep the position order.
  std::vector<float> kept_pos(kept.size() * d);
  for (std::size_t r = 0; r < kept.size(); ++r)
    std::copy_n(a.positions.begin() + kept[r] * d, d, kept_pos.begin() + r * d);
  auto keyed = detail::mortonKeys(kept_pos.data(), kept.size(), d);
  std::stable_sort(keyed.begin(), keyed.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  CloudArrays out;
  out.dim = d;
  out.check = a.check;
  out.positions.reserve(kept.size() * d);
  out.normals.reserve(kept.size() * d);
  out.cloud_index.reserve(kept.size());
  std::vector<std::uint32_t> slot(kept.size()); // rank in kept -> index in out
  for (std::size_t u = 0; u < keyed.size(); ++u) {
    const std::size_t r = keyed[u].second, i = kept[r];
    slot[r] = static_cast<std::uint32_t>(u);
    out.positions.insert(out.positions.end(), a.positions.begin() + i * d,
                         a.positions.begin() + (i + 1) * d);
    out.normals.insert(out.normals.end(), a.normals.begin() + i * d,
                       a.normals.begin() + (i + 1) * d);
    out.cloud_index.push_back(a.cloud_index[i]);
  }
  if (unique_of) {
    unique_of->resize(n);
    for (std::size_t i = 0; i < n; ++i)
      (*unique_of)[i] = slot[rank[i]];
  }
  return out;
}

/** Below this orientationScore, normals are taken to point inward. */
constexpr double kInwardScore = -0.2;

/** \brief How outward the normals look, in [-1, 1]: the mean of n . (p - c) / |p - c| over the points, c their centroid (about +0.3 to +0.85 for outward normals of closed shapes; below -0.2 they most likely point inward). */
inline double
orientationScore(const CloudArrays& a)
{
  const std::size_t n = a.size();
  if (n == 0)
    return 0.0;
  const int d = a.dim;
  double c[3] = {0, 0, 0};
  for (std::size_t i = 0; i < n; ++i)
    for (int j = 0; j < d; ++j)
      c[j] += a.positions[i * d + j];
  for (int j = 0; j < d; ++j)
    c[j] /= static_cast<double>(n);
  double sum = 0.0;
  std::size_t counted = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double dot = 0.0, len2 = 0.0;
    for (int j = 0; j < d; ++j) {
      const double v = a.positions[i * d + j] - c[j];
      dot += v * a.normals[i * d + j];
      len2 += v * v;
    }
    if (len2 > 0.0) {
      sum += dot / std::sqrt(len2);
      ++counted;
    }
  }
  return counted ? sum / static_cast<double>(counted) : 0.0;
}

} // namespace pcl_astar

/** \brief Expands \a M(PointT, NormalT) for each pair of cloud and normal types that
 * pcl::StarDecomposition and pcl::VisibilityFilter are precompiled for: the point types with
 * normals, as their own normals, and those without, with a pcl::Normal cloud. Other pairs need
 * PCL_NO_PRECOMPILE and the headers under impl/. */
#define PCL_ASTAR_FOR_EACH_CLOUD_AND_NORMALS(M)                                                  \
  M(pcl::PointNormal, pcl::PointNormal)                                                          \
  M(pcl::PointXYZRGBNormal, pcl::PointXYZRGBNormal)                                              \
  M(pcl::PointXYZINormal, pcl::PointXYZINormal)                                                  \
  M(pcl::PointXYZ, pcl::Normal)                                                                  \
  M(pcl::PointXYZRGB, pcl::Normal)                                                               \
  M(pcl::PointXYZRGBA, pcl::Normal)                                                              \
  M(pcl::PointXYZI, pcl::Normal)
