/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Consistent, outward orientation of unoriented normals on plain arrays: the engine of
 * pcl::OutwardNormalEstimation. An adaptor, not part of pcl_astar_core; its neighbour graph
 * comes from the core's grid search (core::nearestNeighbours), or from the caller.
 */
#pragma once

#include <pcl_astar/core/neighbours.h>
#include <pcl_astar/pcl_astar_export.h>

#include <cstddef>
#include <cstdint>
#include <functional>

#include <string>
#include <utility>
#include <vector>

namespace pcl_astar {

/** \brief Settings of orientNormals. */
struct OrientationOptions {
  /// Neighbours per point in the graph over which signs are propagated (symmetrised).
  int neighbours = 10;
  /// Directions (a Fibonacci sphere) whose extreme points vote on each part's outward sign.
  int hull_directions = 64;
  /// Threads for the neighbour search and the edge weights; 0 = all hardware threads.
  int threads = 0;
  /// Check the signs against the winding number of the oriented points, and flip those it
  /// finds wrong (see orientNormals, step 5).
  bool winding_repair = true;
};

/** \brief What orientNormals found and did. */
struct OrientationReport {
  std::size_t points = 0;          ///< points oriented (valid position and normal)
  std::size_t skipped = 0;         ///< points left alone: non-finite position or zero normal
  std::size_t components = 0;      ///< connected parts of the neighbour graph
  /// The noise across the surface (a length, in the positions' unit): the median over the
  /// points of the residual of a quadric fit of their neighbours' offsets along the normal, so
  /// that curvature does not count: the Gaussian sigma of a noisy scan within about 10%, near 0
  /// on a clean surface.
  double noise = 0.0;
  std::size_t small_components = 0; ///< parts of fewer than 10 points (sign barely supported)
  std::size_t edges = 0;           ///< neighbour pairs whose propagation test is reliable
  std::size_t disagreeing_edges = 0; ///< of those, pairs still inconsistent after orienting
  /// Of those, pairs inconsistent with the signs as given (before orienting): well above
  /// disagreeing_edges, the given signs were mixed (unoriented PCA normals, or normals turned
  /// toward a point such as PCL's default viewpoint, the origin).
  std::size_t input_disagreeing_edges = 0;
  std::size_t flipped = 0;         ///< normals whose sign was changed
  std::size_t repaired = 0;        ///< of the signs, those the winding-number check changed
  /// Normals whose direction smoothNoisyNormals averaged (estimated normals of a noisy cloud).
  std::size_t smoothed = 0;
  /// Points at exactly the position of an earlier point (pcl::OutwardNormalEstimation
  /// estimates and orients once per distinct position and copies the result to the others).
  std::size_t duplicates = 0;
  /// Weakest outward-sign vote over parts of 10 points or more: |sum n.d| / sum |n.d| over
  /// the extreme points (1 = unanimous, 0 = a tie). 1 when there is no such part.
  double weakest_sign_vote = 1.0;
  /** Time taken. */
  double seconds = 0.0;

  /** Fraction of reliable neighbour pairs whose normals still disagree. */
  double
  disagreement() const
  {
    return edges ? static_cast<double>(disagreeing_edges) / static_cast<double>(edges) : 0.0;
  }
  /** Fraction of reliable neighbour pairs whose normals disagreed as given. */
  double
  inputDisagreement() const
  {
    return edges ? static_cast<double>(input_disagreeing_edges) / static_cast<double>(edges) : 0.0;
  }
  /** 1 - disagreement, scaled down by a weak sign vote: a single figure for "trust me"; 0 when
   * no point could be oriented. */
  double
  confidence() const
  {
    if (points == 0)
      return 0.0;
    const double vote = weakest_sign_vote < 0.5 ? weakest_sign_vote / 0.5 : 1.0;
    return (1.0 - disagreement()) * vote;
  }
  /** Whether the orientation should be trusted: some point oriented, under 3% disagreement,
   * no weak sign vote. */
  bool
  trustworthy() const
  {
    return points > 0 && disagreement() < 0.03 && weakest_sign_vote >= 0.5;
  }
  /** One line for logs. */
  PCL_ASTAR_EXPORTS std::string
  summary() const;
};

/** \brief A permutation of the \a n points (\a dim floats each; non-finite ones last) that
 * sorts them along a Morton (Z-order) curve of their bounding box, so that points near in
 * space are near in memory: neighbour searches then run several times faster on large
 * clouds stored in scan or random order. */
PCL_ASTAR_EXPORTS std::vector<std::uint32_t>
mortonOrder(const float* positions, std::size_t n, int dim);

namespace detail {
/** mortonOrder's first step, for callers that free the positions before the sort: each
 * point's 63-bit Morton key (~0 for a non-finite one) with its index, in index order; then
 * core::sortKeyed gives the order. */
PCL_ASTAR_EXPORTS std::vector<std::pair<std::uint64_t, std::uint32_t>>
mortonKeys(const float* positions, std::size_t n, int dim);
} // namespace detail

/** \brief Make the signs of unit normals consistent and outward (Hoppe et al. 1992, with a
 * curvature-aware propagation test), in place.
 *
 * \a positions and \a normals hold \a dim (2 or 3) floats per point. Only signs change. Steps:
 *  1. a k-nearest-neighbour graph (OrientationOptions::neighbours, symmetrised);
 *  2. each pair i, j gets s_ij = n_i . R(n_j), with R the reflection across the plane that
 *     bisects the segment p_i p_j. On any circular arc through both points s = +1 for
 *     consistent normals, so sharp edges, creases and the two faces of a thin part keep
 *     |s| near 1, where the plain n_i . n_j of Hoppe et al. is near 0 or wrong. On a noisy
 *     cloud the segment's offset along n_i is mostly noise, which tilts the plane: when the
 *     noise (OrientationReport::noise, estimated from the graph) is at least kSmoothFrom of
 *     the median neighbour distance on 1000 points or more, the part of it within three noise
 *     levels is taken off first, so that the test tends to n_i . n_j where the noise hides the
 *     shape;
 *  3. a minimum spanning forest of the weights 1 - |s_ij| (Kruskal: sorted edges and a
 *     union-find), walked breadth first from each part's root, flipping a child when s < 0;
 *  4. each connected part is made outward on its own: for each of hull_directions directions
 *     d, the part's extreme point along d lies on its convex hull, where an outward normal
 *     has n . d >= 0; the part is flipped when the sum of n . d says so;
 *  5. (OrientationOptions::winding_repair; 1000 points or more) the points that disagree with
 *     their neighbours (their propagation tests sum below 0) are checked against the
 *     generalized winding number of the oriented points (core::WindingNumber): one whose
 *     w(p - d n) - w(p + d n), at d its farthest graph neighbour's distance (at least three
 *     noise levels), is below -0.2 has the shape in front of it, and is flipped; three rounds,
 *     each with the signs of the last. It finds the isolated wrong signs that the forest
 *     leaves (a wrong propagation test on a leaf), not a large part turned as a whole.
 * Points with a non-finite position or a normal of length below 1e-6 are left as they are
 * and counted in OrientationReport::skipped.
 *
 * \param progress optional, called with a phase name ("neighbours", "tree", "signs").
 * \param neighbours optional: the points' nearest neighbours (rows and indices in the order of
 * \a positions, as core::nearestNeighbours gives them), when the caller has them already
 * (pcl::OutwardNormalEstimation shares one search between the plane fits and this graph); the
 * first OrientationOptions::neighbours of each row are used, those that are not valid points
 * left out. Without them the graph's search is run here (core::nearestNeighbours).
 * \throws std::invalid_argument for lists of another size */
PCL_ASTAR_EXPORTS OrientationReport
orientNormals(const std::vector<float>& positions,
              std::vector<float>& normals,
              int dim,
              const OrientationOptions& options = {},
              const std::function<void(const char*)>& progress = {},
              const core::Neighbours* neighbours = nullptr);

/** \brief On a noisy cloud, the directions of oriented normals averaged over their neighbours,
 * in place; nothing when the noise is small against the point spacing.
 *
 * A plane fit over k neighbours tilts with the noise across the surface: at a noise of half a
 * point spacing, about 15 degrees, and that is enough to shrink the kernels the decomposition
 * moves its guards in (each visible point's tangent plane bounds them). When \a noise
 * (OrientationReport::noise) is at least kSmoothFrom of the median distance to the
 * \a neighbours (rows and indices in the order of \a positions, as core::nearestNeighbours
 * gives them), each normal becomes the sum of its own and its neighbours' that agree with it
 * within 30 degrees (so a crease stays a crease), normalised; twice. Signs never change.
 * \returns how many normals changed (0: the cloud is not noisy) */
PCL_ASTAR_EXPORTS std::size_t
smoothNoisyNormals(const std::vector<float>& positions,
                   std::vector<float>& normals,
                   int dim,
                   const core::Neighbours& neighbours,
                   double noise,
                   int threads = 0);

/** The noise, against the median neighbour distance, from which smoothNoisyNormals smooths. */
constexpr double kSmoothFrom = 0.05;

} // namespace pcl_astar
