/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The winding-number check of orientNormals (normal_orientation.cpp), apart: private to the
 * library.
 */
#pragma once

#include <pcl_astar/core/point_data.h>
#include <pcl_astar/core/threads.h>
#include <pcl_astar/core/winding_number.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

namespace pcl_astar {
namespace detail {

/** The winding-number check's probe distance, in reaches (the farthest graph neighbour). */
constexpr double kProbe = 1.0;
/** The winding-number check flips a sign when w(p - d n) - w(p + d n) is below -kRepairVote. */
constexpr double kRepairVote = 0.2;
/** Rounds of the winding-number check (each evaluates the field with the signs of the last). */
constexpr int kRepairRounds = 3;

/** The winding-number check of the signs (Barill et al. 2018): an outward normal has the
 * shape behind it, so w(p - d n) - w(p + d n) is near +1 for a right sign and near -1 for a
 * wrong one, at a probe distance d a little over the point spacing (and over three noise
 * levels). Points whose check is below -kRepairVote are flipped, and the field is evaluated
 * again with the new signs, up to kRepairRounds times. \a pos and \a nrm hold D floats per
 * point (unit normals, signs as oriented), \a reach each point's farthest graph neighbour.
 * Returns the number of points whose sign changed (their flag in \a flipped). */
template <int D>
inline std::size_t
windingRepair(const std::vector<float>& pos, std::vector<float> nrm, const std::vector<float>& reach,
              const std::vector<std::uint32_t>& suspects, double noise, int threads,
              std::vector<signed char>& flipped)
{
  const std::size_t n = reach.size();
  flipped.assign(n, 0);
  std::vector<float> areas(n);
  for (std::size_t i = 0; i < n; ++i)
    areas[i] = static_cast<float>(D == 2 ? reach[i] / 5.0 : M_PI * reach[i] * reach[i] / 10.0);
  std::size_t changed = 0;
  std::vector<double> vote(suspects.size());
  for (int round = 0; round < kRepairRounds; ++round) {
    std::unique_ptr<core::PointData<D>> data;
    try {
      data = std::make_unique<core::PointData<D>>(pos.data(), nrm.data(), n, true);
    }
    catch (const std::invalid_argument&) {
      return changed; // out of the scales the box tree holds: no check
    }
    const core::WindingNumber<D> w(*data, areas);
#pragma omp parallel for schedule(dynamic, 256) num_threads(core::resolveThreads(threads))
    for (std::int64_t is = 0; is < static_cast<std::int64_t>(suspects.size()); ++is) {
      const std::size_t i = suspects[static_cast<std::size_t>(is)];
      const double d = std::max(kProbe * reach[i], 3.0 * noise);
      double in[D], out[D];
      for (int j = 0; j < D; ++j) {
        in[j] = pos[i * D + j] - d * nrm[i * D + j];
        out[j] = pos[i * D + j] + d * nrm[i * D + j];
      }
      vote[static_cast<std::size_t>(is)] = w(in) - w(out);
    }
    std::size_t now = 0;
    for (std::size_t s = 0; s < suspects.size(); ++s)
      if (vote[s] < -kRepairVote) {
        const std::size_t i = suspects[s];
        ++now;
        flipped[i] = static_cast<signed char>(!flipped[i]);
        for (int j = 0; j < D; ++j)
          nrm[i * D + j] = -nrm[i * D + j];
      }
    if (now == 0)
      break;
    changed = 0;
    for (const signed char f : flipped)
      changed += f != 0;
  }
  return changed;
}

} // namespace detail
} // namespace pcl_astar
