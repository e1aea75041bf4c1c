/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The generalized winding number of an oriented point set over the box tree (Barill et al.
 * 2018, order-0 Barnes-Hut).
 */
#include <pcl_astar/core/winding_number.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pcl_astar {
namespace core {

template <int D>
WindingNumber<D>::WindingNumber(const PointData<D>& data, const std::vector<float>& areas, double beta)
: data_(data), beta_(beta)
{
  if (!(beta > 0.0) || !std::isfinite(beta))
    throw std::invalid_argument("WindingNumber: beta must be positive, got " + std::to_string(beta));
  if (areas.size() != data.size())
    throw std::invalid_argument("WindingNumber: " + std::to_string(areas.size()) + " areas for " +
                                std::to_string(data.size()) + " points");
  if (data.size() > 0 && !data.hasTree())
    throw std::invalid_argument("WindingNumber: the PointData needs its box tree");
  area_.resize(data.size());
  for (std::size_t i = 0; i < data.size(); ++i) {
    const float a = areas[data.originalIndex(i)];
    if (!(a >= 0.f) || !std::isfinite(a))
      throw std::invalid_argument("WindingNumber: point areas must be finite and >= 0");
    area_[i] = a;
  }
  // Each node's moments over its own points (contiguous in storage order): O(n log n) in all.
  const auto& nodes = data.nodes();
  moments_.assign(nodes.size(), Moment{});
  for (std::size_t id = 0; id < nodes.size(); ++id) {
    Moment& m = moments_[id];
    const auto& node = nodes[id];
    double w = 0.0;
    for (std::uint32_t i = node.begin; i < node.end; ++i) { // area-weighted centre and normal
      const float* p = data.position(i);
      const float* n = data.normal(i);
      for (int j = 0; j < D; ++j) {
        m.normal[j] += area_[i] * n[j];
        m.centre[j] += area_[i] * p[j];
      }
      w += area_[i];
    }
    for (int j = 0; j < D; ++j)
      m.centre[j] = w > 0.0 ? m.centre[j] / w : 0.5 * (node.lo[j] + node.hi[j]);
    double r2 = 0.0; // the farthest box corner from the centre
    for (int j = 0; j < D; ++j) {
      const double e = std::max(std::abs(node.hi[j] - m.centre[j]), std::abs(m.centre[j] - node.lo[j]));
      r2 += e * e;
    }
    m.radius = std::sqrt(r2);
  }
}

template <int D>
double
WindingNumber<D>::dipole(const double* p, const double* an, const double* x)
{
  constexpr double kSphere = D == 2 ? 2.0 * M_PI : 4.0 * M_PI;
  double d2 = 0.0, dot = 0.0;
  for (int j = 0; j < D; ++j) {
    const double d = p[j] - x[j];
    d2 += d * d;
    dot += d * an[j];
  }
  if (!(d2 > 0.0))
    return 0.0; // at a sample: its own term is undefined, and contributes nothing
  const double len = std::sqrt(d2);
  return dot / (kSphere * (D == 2 ? d2 : d2 * len));
}

template <int D>
double
WindingNumber<D>::operator()(const double* x) const
{
  const auto& nodes = data_.nodes();
  if (nodes.empty())
    return 0.0;
  double w = 0.0;
  std::vector<std::uint32_t> stack{0u};
  while (!stack.empty()) {
    const std::uint32_t id = stack.back();
    stack.pop_back();
    const auto& node = nodes[id];
    const Moment& m = moments_[id];
    double d2 = 0.0;
    for (int j = 0; j < D; ++j)
      d2 += (m.centre[j] - x[j]) * (m.centre[j] - x[j]);
    if (d2 > beta_ * beta_ * m.radius * m.radius) { // far: one dipole for the whole node
      w += dipole(m.centre.data(), m.normal.data(), x);
      continue;
    }
    if (!node.isLeaf()) {
      for (std::uint32_t c = 0; c < node.num_children; ++c)
        stack.push_back(node.first_child + c);
      continue;
    }
    for (std::uint32_t i = node.begin; i < node.end; ++i) { // near leaf: point by point
      double p[D], an[D];
      for (int j = 0; j < D; ++j) {
        p[j] = data_.position(i)[j];
        an[j] = area_[i] * data_.normal(i)[j];
      }
      w += dipole(p, an, x);
    }
  }
  return w;
}

template <int D>
Inside
WindingNumber<D>::classify(const double* x, double margin) const
{
  if (!(margin > 0.0) || !(margin < 0.5))
    throw std::invalid_argument("WindingNumber::classify: margin must be in (0, 1/2)");
  const double w = (*this)(x);
  if (w >= 0.5 + margin)
    return Inside::Yes;
  if (w <= 0.5 - margin)
    return Inside::No;
  return Inside::Undecided;
}

template class WindingNumber<2>;
template class WindingNumber<3>;

} // namespace core
} // namespace pcl_astar
