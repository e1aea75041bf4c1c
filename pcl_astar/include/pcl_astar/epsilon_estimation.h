/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

/** \file
 * \brief Epsilon from the sampling density (Lien 2007, Section 6.1). An adaptor on
 * pcl_astar::CloudArrays: neighbours come from a k-NN callback, PCL's kd-tree by default. */

#include <pcl_astar/pcl_adaptor.h>
#include <pcl_astar/pcl_astar_export.h>

#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace pcl_astar {

/** How epsilon is estimated from the data (Lien 2007, Section 6.1, Lemma 6.1:
 * epsilon = max_i 2 atan(delta / (4 gamma_i))). */
enum class EpsilonRule {
  /** The paper, literally: delta = the largest distance from a point to its 4th nearest
   * neighbour, gamma_i = half the distance from p_i to its closest back point (among its 64
   * nearest neighbours), the max over all points. Measured unusable on real scans (see
   * docs/decomposition.md): in concave regions a point's own neighbours are back points. */
  Paper,
  /** delta_i = distance from p_i to its 4th nearest neighbour, gamma_i = the radius of the
   * largest ball touching p_i from outside that holds no sample farther than 4 delta_i from p_i
   * (the distance to the external medial axis of the Lemma's proof, by the shrinking-ball
   * method of Ma et al. 2012, with p_i's own neighbourhood ignored so that sampling noise does
   * not shrink the ball), epsilon = a quantile (default: the median) of
   * 2 atan(delta_i / (4 gamma_i)) over the points with a finite ball, clamped to [0.5, 10]
   * degrees. Near a concave crease the external medial axis touches the surface, so gamma_i
   * goes to 0 there and a max (or a high quantile) only measures the creases. */
  Robust
};

/** The rule's name: "paper" or "robust". */
PCL_ASTAR_EXPORTS const char*
toString(EpsilonRule rule);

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
