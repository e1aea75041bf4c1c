/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * DiscModel: each sample an oriented disc, its radius from its neighbours' spacing, and the
 * settings of the queries over it (resolution, touch slack, near front).
 */
#include <pcl_astar/core/disc_visibility.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pcl_astar {
namespace core {

template <int D>
DiscModel<D>::DiscModel(const PointData<D>& data, const Neighbours& nb, double scale, std::size_t neighbour)
: data_(data)
{
  if (!(scale >= 0.0) || !std::isfinite(scale))
    throw std::invalid_argument("DiscModel: the radius scale must be finite and >= 0 (0: from "
                                "the sampling), got " + std::to_string(scale));
  if (neighbour == 0)
    throw std::invalid_argument("DiscModel: the neighbour rank must be at least 1");
  const std::size_t n = data.size();
  if (n > 1 && (nb.index.size() != n * nb.count || nb.count == 0))
    throw std::invalid_argument("DiscModel: the neighbours are not those of this cloud");
  if (scale == 0.0)
    scale = scaleFromSampling(nb);
  scale_ = scale;
  radius_.assign(n, 0.f);
  const std::size_t j = std::min(neighbour, nb.count);
  for (std::size_t i = 0; i < n && j > 0; ++i)
    radius_[i] = static_cast<float>(scale * nb.kth(data.originalIndex(i), j));
  frontRadii(nb);
  init();
}

template <int D>
double
DiscModel<D>::scaleFromSampling(const Neighbours& nb)
{
  if (D != 3 || nb.count < 6)
    return kDefaultScale;
  const std::size_t n = nb.distance.size() / nb.count;
  std::vector<float> ratio;
  ratio.reserve(n);
  for (std::size_t k = 0; k < n; ++k)
    if (nb.kth(k, 6) > 0.f)
      ratio.push_back(nb.kth(k, 1) / nb.kth(k, 6));
  if (ratio.empty())
    return kDefaultScale;
  std::nth_element(ratio.begin(), ratio.begin() + static_cast<std::ptrdiff_t>(ratio.size() / 2),
                   ratio.end());
  const double m = ratio[ratio.size() / 2];
  const double t = std::clamp((m - 0.40) / (0.50 - 0.40), 0.0, 1.0);
  return 1.0 + t * (kDefaultScale - 1.0);
}

template <int D>
void
DiscModel<D>::frontRadii(const Neighbours& nb)
{
  // Where the surface bends out of a disc's plane on its outer side (a crease or a valley seen
  // from outside: two boxes' inner edge, the gap between two fingers), the disc's rim stands
  // inside the shape, and a ray that passes by the crease inside would be stopped. Measured on
  // the shared models (bench_exact_visibility --near-front): with discs at 0.7 of their radius the
  // cubes' recall fell from 0.972 to 0.949; the armadillo's disc hits of the points hidden so
  // were all inside the mesh, 85% of them on the outer third of the disc. So a disc stops, for this test, where it would
  // pass to the inner side of a neighbour's tangent plane.
  const std::size_t n = data_.size();
  front_radius_ = radius_;
  if (n < 2 || nb.count == 0)
    return;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t in = data_.originalIndex(i);
    const float* p = data_.position(i);
    const float* np = data_.normal(i);
    for (std::size_t k = 0; k < nb.count; ++k) {
      const std::size_t o = data_.storageIndex(nb.index[in * nb.count + k]);
      const float* q = data_.position(o);
      const float* nq = data_.normal(o);
      // t: how far p lies on the outer side of q's tangent plane; the disc of p meets that
      // plane t / sin(angle between the planes) from p, and is on its inner side beyond.
      double t = 0.0, c = 0.0;
      for (int j = 0; j < D; ++j) {
        t += nq[j] * (static_cast<double>(p[j]) - q[j]);
        c += static_cast<double>(np[j]) * nq[j];
      }
      const double sin2 = std::max(0.0, 1.0 - c * c);
      // ... on the side of q (with noisy normals on a flat part the planes meet anywhere)
      double side = 0.0;
      for (int j = 0; j < D; ++j)
        side -= (static_cast<double>(q[j]) - p[j]) * (nq[j] - c * np[j]);
      if (t >= 0.0 && side > 0.0 && sin2 > kCreaseSin * kCreaseSin)
        front_radius_[i] = std::min(front_radius_[i], static_cast<float>(t / std::sqrt(sin2)));
    }
  }
}

template <int D>
DiscModel<D>::DiscModel(const PointData<D>& data, const std::vector<float>& radii) : data_(data)
{
  if (radii.size() != data.size())
    throw std::invalid_argument("DiscModel: " + std::to_string(radii.size()) + " radii for " +
                                std::to_string(data.size()) + " points");
  radius_.resize(data.size());
  for (std::size_t i = 0; i < data.size(); ++i) {
    const float r = radii[data.originalIndex(i)];
    if (!(r >= 0.f) || !std::isfinite(r))
      throw std::invalid_argument("DiscModel: radii must be finite and >= 0");
    radius_[i] = r;
  }
  init();
}

template <int D>
void
DiscModel<D>::init()
{
  const std::size_t n = data_.size();
  if (n == 0)
    return;
  std::vector<float> sorted(radius_);
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(n / 2), sorted.end());
  median_radius_ = sorted[n / 2];
  double lo[D], hi[D];
  std::fill(lo, lo + D, std::numeric_limits<double>::infinity());
  std::fill(hi, hi + D, -std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < n; ++i)
    for (int j = 0; j < D; ++j) {
      lo[j] = std::min(lo[j], static_cast<double>(data_.position(i)[j]));
      hi[j] = std::max(hi[j], static_cast<double>(data_.position(i)[j]));
    }
  double d2 = 0.0;
  for (int j = 0; j < D; ++j)
    d2 += (hi[j] - lo[j]) * (hi[j] - lo[j]);
  // A face spans 90 degrees over resolution pixels: a pixel as wide as the median disc seen
  // from half the diagonal.
  const double want = median_radius_ > 0.0 ? M_PI / 4.0 * std::sqrt(d2) / median_radius_ : 64.0;
  const double cap = D == 2 ? 65536.0 : 1024.0;
  resolution_ = static_cast<int>(std::clamp(std::ceil(want), 16.0, cap));
}

template <int D>
void
DiscModel<D>::setResolution(int pixels)
{
  const int cap = D == 2 ? (1 << 20) : 4096;
  if (pixels < 4 || pixels > cap)
    throw std::invalid_argument("DiscModel: resolution must be in [4, " + std::to_string(cap) +
                                "], got " + std::to_string(pixels));
  resolution_ = pixels;
}

namespace {
/** \a value when finite and >= 0; else std::invalid_argument naming \a what. */
double
finiteNonNegative(double value, const char* what)
{
  if (!(value >= 0.0) || !std::isfinite(value))
    throw std::invalid_argument(std::string("DiscModel: the ") + what + " must be finite and >= 0, got " +
                                std::to_string(value));
  return value;
}
} // namespace

template <int D>
void
DiscModel<D>::setTouch(double factor)
{
  touch_ = finiteNonNegative(factor, "touch factor");
}

template <int D>
void
DiscModel<D>::setDepthSlack(double length)
{
  depth_slack_ = finiteNonNegative(length, "depth slack");
}

template <int D>
void
DiscModel<D>::setNearFront(double median_radii)
{
  near_front_ = finiteNonNegative(median_radii, "near front distance");
}

template class DiscModel<2>;
template class DiscModel<3>;

} // namespace core
} // namespace pcl_astar
