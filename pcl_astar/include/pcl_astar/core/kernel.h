/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_astar/pcl_astar_core_export.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pcl_astar {
namespace core {

/** \brief The kernel of a visible set (Lien 2007, Section 5.3, Lemma 5.2): the intersection of
 * the half-spaces { y : (y - q) . n_q <= 0 } over the visible points q, i.e. the points that are
 * on the inner side of every visible point's tangent plane, clipped to a box.
 *
 * Computed with Qhull's half-space intersection (libqhull_r, option H) around an interior point.
 * That is the dual construction of the paper (each half-space maps to the dual point
 * n_q / ((q - x) . n_q), the facets of their hull are the kernel's vertices), done by Qhull.
 */
template <int D>
struct Kernel {
  bool ok = false;        ///< false when no kernel could be computed (see error)
  std::string error;      ///< why, when !ok
  /** The kernel's vertices (a convex polytope). */
  std::vector<std::array<double, D>> vertices;
  std::array<double, D> interior{}; ///< a point strictly inside (the vertices' centroid)
  std::array<double, D> feasible{}; ///< the interior point handed to Qhull
  std::size_t halfspaces = 0;       ///< half-spaces given to Qhull (box faces included)
  std::size_t dropped = 0;          ///< visible points whose plane could not be kept (see below)
};

/** \brief Compute the kernel of the visible points of guard x.
 *
 * \param[in] positions, normals  D floats per point (unit normals)
 * \param[in] visible  indices of the visible points
 * \param[in] x  the guard: every visible q has (x - q) . n_q <= 0
 * \param[in] box_lo, box_hi  the clipping box (it must contain x)
 *
 * Degenerate cases. Half-spaces whose plane passes (within 1e-9 of the scale) through x, e.g.
 * when x is itself a sample or lies on a flat face, leave x on the kernel's border, where Qhull
 * cannot start: x is then moved a little into the kernel along the mean inward normal of those
 * planes, as far as the other half-spaces allow. Planes that still do not hold x strictly (x in
 * a reflex corner, where the kernel has no interior) are dropped and counted in Kernel::dropped;
 * a kernel point then need not see those points, which the expansion's visibility queries
 * take into account (they compare the visible sets, not trust the kernel). Exactly parallel or
 * repeated planes are fine for Qhull. A visible set of one point gives the box cut by one plane.
 */
template <int D>
PCL_ASTAR_CORE_EXPORTS Kernel<D>
computeKernel(const float* positions,
              const float* normals,
              const std::vector<std::uint32_t>& visible,
              const double* x,
              const double* box_lo,
              const double* box_hi);

} // namespace core
} // namespace pcl_astar
