/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Template bodies of PointData: the copy of the points and the box tree of Lien 2007, Section
 * 5.2 (a 2^D-ary tree of tight boxes split at their centres). The library instantiates them for
 * D = 2, 3 and 4; include this file to use another dimension.
 */
#pragma once

#include <pcl_astar/core/point_data.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace pcl_astar {
namespace core {

template <int D>
PointData<D>::PointData(const float* positions,
                        const float* normals,
                        std::size_t n,
                        bool build_tree,
                        std::size_t leaf_size)
: n_(n), leaf_size_(leaf_size)
{
  if (n >= std::size_t{0xffffffffu})
    throw std::invalid_argument("PointData: at most 2^32 - 2 points are supported, got " +
                                std::to_string(n));
  if (n > 0 && (positions == nullptr || normals == nullptr))
    throw std::invalid_argument("PointData: null position or normal array");
  if (n > 0) {
    positions_.assign(positions, positions + n * D);
    normals_.assign(normals, normals + n * D);
  }
  init(build_tree);
}

template <int D>
PointData<D>::PointData(std::vector<float>&& positions,
                        std::vector<float>&& normals,
                        bool build_tree,
                        std::size_t leaf_size)
: n_(positions.size() / D), leaf_size_(leaf_size)
{
  if (positions.size() != normals.size() || positions.size() % D != 0)
    throw std::invalid_argument("PointData: positions and normals must hold D floats per point");
  positions_ = std::move(positions);
  normals_ = std::move(normals);
  init(build_tree);
}

template <int D>
void
PointData<D>::init(bool build_tree)
{
  if (n_ >= std::size_t{0xffffffffu})
    throw std::invalid_argument("PointData: at most 2^32 - 2 points are supported, got " +
                                std::to_string(n_));
  if (leaf_size_ == 0)
    throw std::invalid_argument("PointData: the box tree leaf size must be at least 1");
  checkScale();
  perm_.resize(n_);
  for (std::size_t i = 0; i < n_; ++i)
    perm_[i] = static_cast<std::uint32_t>(i);
  if (build_tree && n_ > 0)
    buildTree();
  inverse_perm_.resize(n_);
  for (std::size_t i = 0; i < n_; ++i)
    inverse_perm_[perm_[i]] = static_cast<std::uint32_t>(i);
}

template <int D>
void
PointData<D>::checkScale() const
{
  for (std::size_t k = 0; k < n_ * D; ++k)
    if (!std::isfinite(positions_[k]))
      throw std::invalid_argument("PointData: point " + std::to_string(k / D) +
                                  " has a non-finite coordinate");
  const std::string problem = scaleProblem(positions_.data(), n_, D);
  if (!problem.empty())
    throw std::invalid_argument("PointData: " + problem);
}

template <int D>
void
PointData<D>::tightBox(BoxNode<D>& node, const std::vector<std::uint32_t>& order) const
{
  node.lo.fill(std::numeric_limits<float>::infinity());
  node.hi.fill(-std::numeric_limits<float>::infinity());
  for (std::uint32_t k = node.begin; k < node.end; ++k) {
    const float* p = positions_.data() + std::size_t{order[k]} * D;
    for (int j = 0; j < D; ++j) {
      node.lo[j] = std::min(node.lo[j], p[j]);
      node.hi[j] = std::max(node.hi[j], p[j]);
    }
  }
}

template <int D>
void
PointData<D>::buildTree()
{
  // Depth first from the root: every node with more than leaf_size_ points is split.
  std::vector<std::uint32_t> order = perm_, scratch(n_);
  nodes_.clear();
  nodes_.reserve(2 * n_ / std::max<std::size_t>(1, leaf_size_) + 1);
  BoxNode<D> root;
  root.begin = 0;
  root.end = static_cast<std::uint32_t>(n_);
  tightBox(root, order);
  nodes_.push_back(root);
  std::vector<std::uint32_t> work{0u};
  while (!work.empty()) {
    const std::uint32_t id = work.back();
    work.pop_back();
    const std::uint32_t children = splitNode(id, order, scratch);
    for (std::uint32_t c = 0; c < children; ++c)
      work.push_back(nodes_[id].first_child + c);
  }
  reorder(order);
}

template <int D>
std::uint32_t
PointData<D>::splitNode(std::uint32_t id,
                        std::vector<std::uint32_t>& order,
                        std::vector<std::uint32_t>& scratch)
{
  constexpr std::size_t kChildren = std::size_t{1} << D;
  const BoxNode<D> node = nodes_[id];
  if (node.end - node.begin <= leaf_size_)
    return 0;
  float centre[D];
  bool splittable = false;
  for (int j = 0; j < D; ++j) {
    centre[j] = 0.5f * (node.lo[j] + node.hi[j]);
    splittable = splittable || node.hi[j] > node.lo[j];
  }
  if (!splittable)
    return 0; // all points coincide
  auto child_of = [&](std::uint32_t pi) {
    const float* p = positions_.data() + std::size_t{pi} * D;
    std::size_t c = 0;
    for (int j = 0; j < D; ++j)
      c |= static_cast<std::size_t>(p[j] > centre[j]) << j;
    return c;
  };
  std::size_t counts[kChildren] = {};
  std::size_t offsets[kChildren];
  for (std::uint32_t k = node.begin; k < node.end; ++k)
    ++counts[child_of(order[k])];
  std::size_t non_empty = 0, acc = node.begin;
  for (std::size_t c = 0; c < kChildren; ++c) {
    offsets[c] = acc;
    acc += counts[c];
    non_empty += counts[c] > 0;
  }
  if (non_empty < 2)
    return 0; // centre split separates nothing (rounding on tiny boxes)
  // A counting sort of the node's points by child, then one tight box per non-empty child.
  for (std::uint32_t k = node.begin; k < node.end; ++k)
    scratch[offsets[child_of(order[k])]++] = order[k];
  std::copy(scratch.begin() + node.begin, scratch.begin() + node.end, order.begin() + node.begin);
  const auto first = static_cast<std::uint32_t>(nodes_.size());
  std::size_t begin = node.begin;
  for (std::size_t c = 0; c < kChildren; ++c) {
    if (counts[c] == 0)
      continue;
    BoxNode<D> child;
    child.begin = static_cast<std::uint32_t>(begin);
    child.end = static_cast<std::uint32_t>(begin + counts[c]);
    begin += counts[c];
    tightBox(child, order);
    nodes_.push_back(child);
  }
  nodes_[id].first_child = first;
  nodes_[id].num_children = static_cast<std::uint32_t>(non_empty);
  return static_cast<std::uint32_t>(non_empty);
}

template <int D>
void
PointData<D>::reorder(const std::vector<std::uint32_t>& order)
{
  // The arrays in tree order, so that a leaf's points are contiguous.
  std::vector<float> pos(n_ * D), nrm(n_ * D);
  for (std::size_t k = 0; k < n_; ++k) {
    std::copy_n(positions_.data() + std::size_t{order[k]} * D, D, pos.data() + k * D);
    std::copy_n(normals_.data() + std::size_t{order[k]} * D, D, nrm.data() + k * D);
  }
  positions_.swap(pos);
  normals_.swap(nrm);
  perm_ = order;
}

} // namespace core
} // namespace pcl_astar
