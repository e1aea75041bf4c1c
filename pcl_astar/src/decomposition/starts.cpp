/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Step 2: where a new guard starts. From the seed, a start just inside it that sees it:
 * the inner medial point below it (shrinking ball), two neighbour distances below it
 * (deep), or the seed itself (surface, the paper's start).
 */
#include "internal.h"

namespace pcl_astar {
namespace core {

template <int D>
bool
StarDecomposer<D>::seesSeed(const Viewer& q, std::uint32_t seed, const std::vector<std::uint32_t>& v) const
{
  return std::binary_search(v.begin(), v.end(), seed) && !q.nearestIsBackPoint();
}

template <int D>
bool
StarDecomposer<D>::deepStart(std::uint32_t seed_point,
                             std::array<double, D>& x,
                             std::vector<std::uint32_t>& v)
{
  if constexpr (Geometry<D>::kSupported) {
    const Neighbours& nb = models_->nb;
    if (!models_->closed || !models_->geo.winding || nb.count == 0)
      return false;
    const double depth = 2.0 * nb.kth(seed_point, std::min<std::size_t>(8, nb.count));
    for (int j = 0; j < D; ++j)
      x[j] = pos_[seed_point * D + j] - depth * nrm_[seed_point * D + j];
    if (inside(x.data()) != Inside::Yes)
      return false;
    visibleSet(x.data(), v);
    return seesSeed(*queries_pool_[0], seed_point, v);
  }
  else
    return false;
}

template <int D>
bool
StarDecomposer<D>::medialPoint(std::uint32_t i,
                               std::array<double, D>& x,
                               std::vector<std::pair<float, std::uint32_t>>& scratch) const
{
  // The inward ball, its wall the samples within two neighbour distances (as deepStart's depth):
  // a centre nearer the surface than that is left to deepStart.
  const Neighbours& nb = models_->nb;
  if (!models_->closed || nb.count == 0)
    return false;
  const double wall = 2.0 * nb.kth(i, std::min<std::size_t>(8, nb.count));
  const double r = inwardBall(data_, pos_ + std::size_t(i) * D, nrm_ + std::size_t(i) * D, wall,
                              0.5 * diagonal_, scratch);
  if (!(r > wall))
    return false;
  for (int j = 0; j < D; ++j)
    x[j] = pos_[i * D + j] - r * nrm_[i * D + j];
  // The ball ignored p's own wall; near a reflex edge that wall can come close to the centre,
  // and a guard there sees along it at grazing angles. Taken only with half the radius clear
  // (on the shared models this dropped only pool candidates the cover did not choose).
  float c[D];
  for (int j = 0; j < D; ++j)
    c[j] = static_cast<float>(x[j]);
  nearestTo(data_, c, 1, scratch);
  return !scratch.empty() && scratch[0].first >= 0.5 * r;
}

template <int D>
bool
StarDecomposer<D>::medialStart(std::uint32_t seed_point,
                               std::array<double, D>& x,
                               std::vector<std::uint32_t>& v)
{
  if constexpr (Geometry<D>::kSupported) {
    if (!models_->geo.winding || !medialPoint(seed_point, x, ball_scratch_))
      return false;
    if (inside(x.data()) != Inside::Yes)
      return false;
    visibleSet(x.data(), v);
    return seesSeed(*queries_pool_[0], seed_point, v);
  }
  else
    return false;
}

template <int D>
bool
StarDecomposer<D>::startGuard(std::uint32_t seed_point,
                              std::array<double, D>& x,
                              std::vector<std::uint32_t>& v,
                              std::size_t& unguardable)
{
  // Start just inside the seed point. Should that start not see it (a sliver thinner than the
  // offset, a reflex corner), come closer, and finally start at the point itself, which always
  // sees itself: so every guard covers at least its seed and the loop ends. (Going deeper
  // instead could cross a thin wall and put the guard outside the shape.)
  //
  // On a closed surface the winding number can look deeper: first try two neighbour distances
  // inside, where it decides; taken only when it says inside and the start sees its seed (a
  // start that deep is not at the mercy of the sample's own tangent plane).
  if (opt_.start == Start::Medial && medialStart(seed_point, x, v))
    return true;
  if (opt_.start != Start::Surface && deepStart(seed_point, x, v))
    return true;
  const double offset = opt_.guard_offset * diagonal_;
  for (const double depth : {1.0, 0.1, 0.01, 0.0}) {
    for (int j = 0; j < D; ++j)
      x[j] = pos_[seed_point * D + j] - depth * offset * nrm_[seed_point * D + j];
    // (Outside the shape when the winding number says so, or when the nearest sample faces
    // the start: a sliver thinner than the offset was crossed.)
    const bool refused = depth > 0.0 && outside(x.data(), false);
    refused_outside_ += refused;
    if (!refused) {
      visibleSet(x.data(), v);
      if (std::binary_search(v.begin(), v.end(), seed_point) &&
          !queries_pool_[0]->nearestIsBackPoint())
        return true;
    }
    if (depth == 1.0)
      ++unguardable;
  }
  return false;
}

#define PCL_ASTAR_INSTANTIATE_HERE(D) \
  template bool StarDecomposer<D>::seesSeed(const Viewer& q, std::uint32_t seed, const std::vector<std::uint32_t>& v) const; \
  template bool StarDecomposer<D>::deepStart(std::uint32_t seed_point, std::array<double, D>& x, std::vector<std::uint32_t>& v); \
  template bool StarDecomposer<D>::medialPoint(std::uint32_t i, std::array<double, D>& x, std::vector<std::pair<float, std::uint32_t>>& scratch) const; \
  template bool StarDecomposer<D>::medialStart(std::uint32_t seed_point, std::array<double, D>& x, std::vector<std::uint32_t>& v); \
  template bool StarDecomposer<D>::startGuard(std::uint32_t seed_point, std::array<double, D>& x, std::vector<std::uint32_t>& v, std::size_t& unguardable);
PCL_ASTAR_FOR_EACH_DIMENSION(PCL_ASTAR_INSTANTIATE_HERE)
#undef PCL_ASTAR_INSTANTIATE_HERE

} // namespace core
} // namespace pcl_astar
