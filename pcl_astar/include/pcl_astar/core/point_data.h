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

/** \brief One node of a BoxTree: the tight axis-aligned box of the points
 * [begin, end) of the tree order, and its children [first_child, first_child + num_children). */
template <int D>
struct BoxNode {
  /** Lower corner of the box. */
  std::array<float, D> lo;
  /** Upper corner of the box. */
  std::array<float, D> hi;
  /** First point (storage order) of the node. */
  std::uint32_t begin = 0;
  /** One past its last point. */
  std::uint32_t end = 0;
  /** Index of its first child in PointData::nodes(). */
  std::uint32_t first_child = 0;
  /** Number of children (0: a leaf). */
  std::uint32_t num_children = 0;

  /** Whether the node is a leaf. */
  bool
  isLeaf() const
  {
    return num_children == 0;
  }
};

/** Largest coordinate (absolute value) the method accepts: squared distances, single
 * precision in the neighbour search, the discs and the winding number, stay below float's
 * largest (3.4e38) with room to spare (cubes scaled by 1e20 failed deep inside). */
constexpr double kMaxCoordinate = 1e18;
/** Smallest span (bounding-box diagonal) the method accepts for points not all at one
 * position: their spacing, squared, stays far above float's smallest normal number (1.2e-38;
 * cubes scaled by 1e-25 got 21 guards instead of 4, without a word). */
constexpr double kMinSpan = 1e-12;

/** \brief Why \a n points of \a dim coordinates each lie outside the scales the method
 * holds (a coordinate beyond kMaxCoordinate in absolute value, or a span below kMinSpan and
 * above 0), as a sentence that says what to do; empty when they do not. Non-finite
 * coordinates are skipped. */
PCL_ASTAR_CORE_EXPORTS std::string
scaleProblem(const float* positions, std::size_t n, int dim);

/** \brief Oriented points in dimension D, owned in plain arrays, with an optional box tree
 * (Lien 2007, Section 5.2).
 *
 * The points are stored in "storage order": the order of the box tree's leaves when a tree is
 * built (so that every node holds a contiguous range), the input order otherwise.
 * originalIndex(i) maps storage position i back to the input index.
 *
 * The caller must give finite unit normals; positions that are not finite, or that lie outside
 * the scales of kMaxCoordinate and kMinSpan, are refused. The PCL adaptors drop non-finite
 * points and normalise the normals first (see pcl_adaptor.h). Nothing here knows about PCL
 * point types.
 *
 * The tree: the root is the tight box of all points; a node with more than leaf_size points is
 * split at the centre of its box into up to 2^D children (empty ones are dropped), each again
 * the tight box of its points. A node whose points cannot be separated (all coincident) stays a
 * leaf whatever its size.
 */
template <int D>
class PCL_ASTAR_CORE_EXPORTS PointData
{
public:
  /** \param[in] positions n*D coordinates, point after point
   * \param[in] normals n*D unit normal coordinates, point after point
   * \param[in] n number of points (at most 2^32 - 1)
   * \param[in] build_tree build the box tree (needed for EpsilonVisibilityQuery::computeTree)
   * \param[in] leaf_size largest number of points in a leaf (at least 1)
   * \throws std::invalid_argument on n too large, leaf_size 0, a non-finite coordinate, or
   * points outside the scales the method's single-precision squared distances hold
   * (scaleProblem) */
  PointData(const float* positions,
            const float* normals,
            std::size_t n,
            bool build_tree = true,
            std::size_t leaf_size = 16);
  /** \brief The same from arrays given away (moved in): the points are not copied.
   * \throws std::invalid_argument when the arrays' sizes differ or are not a multiple of D,
   * or as the constructor above */
  PointData(std::vector<float>&& positions,
            std::vector<float>&& normals,
            bool build_tree = true,
            std::size_t leaf_size = 16);

  /** Number of points. */
  std::size_t
  size() const
  {
    return n_;
  }
  /** Position of the point at storage position i (D floats). */
  const float*
  position(std::size_t i) const
  {
    return positions_.data() + i * D;
  }
  /** Unit normal of the point at storage position i (D floats). */
  const float*
  normal(std::size_t i) const
  {
    return normals_.data() + i * D;
  }
  /** Input index of the point at storage position i. */
  std::uint32_t
  originalIndex(std::size_t i) const
  {
    return perm_[i];
  }
  /** Input index of every storage position (size() of them). */
  const std::uint32_t*
  originalIndices() const
  {
    return perm_.data();
  }
  /** Storage position of input point k. */
  std::uint32_t
  storageIndex(std::size_t k) const
  {
    return inverse_perm_[k];
  }
  /** Whether the box tree was built. */
  bool
  hasTree() const
  {
    return !nodes_.empty();
  }
  /** The box tree's nodes, the root first. */
  const std::vector<BoxNode<D>>&
  nodes() const
  {
    return nodes_;
  }

private:
  /** Throws when a coordinate is not finite or scaleProblem() finds one. */
  void
  checkScale() const;
  /** Checks, the identity permutation, the tree when asked for, the inverse permutation. */
  void
  init(bool build_tree);
  /** The box tree (Section 5.2) over the points, and the arrays put in its order. */
  void
  buildTree();
  /** Split node \a id at its box centre into its non-empty children; returns how many (0: a
   * leaf). \a order is the permutation being built, \a scratch space of the same size. */
  std::uint32_t
  splitNode(std::uint32_t id, std::vector<std::uint32_t>& order, std::vector<std::uint32_t>& scratch);
  /** The tight box of the points order[node.begin, node.end). */
  void
  tightBox(BoxNode<D>& node, const std::vector<std::uint32_t>& order) const;
  /** Positions and normals rearranged into \a order, which becomes perm_. */
  void
  reorder(const std::vector<std::uint32_t>& order);

  std::size_t n_ = 0;
  std::size_t leaf_size_ = 16;
  std::vector<float> positions_;
  std::vector<float> normals_;
  std::vector<std::uint32_t> perm_;
  std::vector<std::uint32_t> inverse_perm_;
  std::vector<BoxNode<D>> nodes_;
};

extern template class PointData<2>;
extern template class PointData<3>;
extern template class PointData<4>;

} // namespace core
} // namespace pcl_astar
