/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_astar/core/point_data.h>
#include <pcl_astar/pcl_astar_core_export.h>

#include <array>
#include <cstdint>
#include <vector>

namespace pcl_astar {
namespace core {

/** \brief What a winding number says about a location. */
enum class Inside : std::uint8_t {
  No,        ///< outside the shape
  Yes,       ///< inside the shape
  Undecided  ///< too close to the surface (or to a hole in the sampling) to tell
};

/** \brief The generalized winding number of an oriented point set (Barill et al., "Fast Winding
 * Numbers for Soups and Clouds", SIGGRAPH 2018), in dimension D = 2 or 3.
 *
 * Each sample p_i with outward unit normal n_i and area a_i is a dipole; the winding number at
 * x is w(x) = sum_i a_i (p_i - x) . n_i / (S_D |p_i - x|^D), with S_2 = 2 pi and S_3 = 4 pi: about
 * 1 inside a closed, well-sampled surface and 0 outside. The sum runs over the box tree of the
 * PointData (Barnes-Hut): a node whose area-weighted centre is farther than beta times the
 * node's radius is replaced by one dipole (its summed area-weighted normal at that centre);
 * leaves and near nodes are summed point by point.
 *
 * Near the surface w tends to 1/2, so classify() says Undecided in a band around it rather than
 * guess. Deterministic: the same points give the same value bit for bit, whatever the threads.
 */
template <int D>
class PCL_ASTAR_CORE_EXPORTS WindingNumber
{
public:
  /** \param data the points, with their box tree (built with build_tree = true)
   * \param areas the area of each point, in input order (one per point, finite, >= 0): with
   *        uniform sampling, the surface area over the number of points
   * \param beta the far-field criterion (2: Barill et al.'s choice), > 0
   * \throws std::invalid_argument without a tree, with the wrong number of areas, a negative or
   *         non-finite area, or beta <= 0 */
  WindingNumber(const PointData<D>& data, const std::vector<float>& areas, double beta = 2.0);

  /** \brief The winding number at \a x (D coordinates). */
  double
  operator()(const double* x) const;

  /** \brief Inside when w >= 1/2 + margin, outside when w <= 1/2 - margin, else Undecided
   * (margin in (0, 1/2), default 1/4). */
  Inside
  classify(const double* x, double margin = 0.25) const;

private:
  /** Per node of the tree: the area-weighted normal sum, the area-weighted centre, and the
   * radius of the node's box about that centre. */
  struct Moment {
    std::array<double, D> normal{};
    std::array<double, D> centre{};
    double radius = 0.0;
  };
  /** The dipole term of a sample or a node at \a p with area-weighted normal \a an. */
  static double
  dipole(const double* p, const double* an, const double* x);

  const PointData<D>& data_;
  double beta_;
  std::vector<double> area_; ///< storage order
  std::vector<Moment> moments_;
};

extern template class WindingNumber<2>;
extern template class WindingNumber<3>;

} // namespace core
} // namespace pcl_astar
