/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

/** \file
 * \brief Epsilon from the sampling density (Lien 2007, Section 6.1). An adaptor on
 * pcl_astar::CloudArrays: neighbours come from a k-NN callback, PCL's kd-tree by default. */

#include <pcl_astar/pcl_adaptor.h>
#include <pcl_astar/core/decomposition.h>
#include <pcl_astar/pcl_astar_export.h>

#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace pcl_astar {

/** How epsilon is estimated from the cloud (core::EpsilonRule, an option of
 * core::DecompositionOptions). */
using EpsilonRule = core::EpsilonRule;
using core::toString;


/** \brief What estimateEpsilon found, and the epsilon it chose. */
struct EpsilonEstimate {
  double epsilon = 0.0;          ///< radians
  /** The rule used. */
  EpsilonRule rule = EpsilonRule::Robust;
  /** The quantile of the robust rule. */
  double quantile = 0.5;
  double delta_max = 0.0;        ///< largest 4th-neighbour distance
  double delta_median = 0.0;     ///< median 4th-neighbour distance
  double literal_max = 0.0;      ///< the paper's max (radians), always reported
  double per_point_median = 0.0; ///< median of the per-point epsilon of the chosen rule
  std::size_t finite_points = 0; ///< points with a finite gamma
  /** Points the estimate looked at. */
  std::size_t points = 0;
};

/** k nearest neighbours of a query point (x, y, z; z = 0 in 2D) among the CloudArrays points:
 * fills array indices and squared distances, nearest first, and returns how many. It is called
 * from several threads at once (PCL's kd-trees allow that). */
using KnnSearch = std::function<int(const std::array<float, 3>& query,
                                    int k,
                                    std::vector<std::size_t>& indices,
                                    std::vector<float>& sqr_distances)>;

/** \brief Estimate epsilon from oriented points (2D or 3D CloudArrays).
 * \param[in] knn the neighbour search to use; a pcl::KdTreeFLANN over the arrays when empty
 * \param[in] threads 0: all hardware threads (pcl_astar::core::resolveThreads); the estimate
 * does not depend on it
 * \throws std::invalid_argument with fewer than 5 points or a quantile outside (0, 1]. */
PCL_ASTAR_EXPORTS EpsilonEstimate
estimateEpsilon(const CloudArrays& arrays,
                EpsilonRule rule,
                double quantile = 0.5,
                const KnnSearch& knn = KnnSearch(),
                int threads = 0);

} // namespace pcl_astar
