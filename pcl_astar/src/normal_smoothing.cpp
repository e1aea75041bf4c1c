/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * smoothNoisyNormals (normal_orientation.h): the directions of a noisy cloud's estimated normals
 * averaged over agreeing neighbours.
 */
#include <pcl_astar/core/threads.h>
#include <pcl_astar/normal_orientation.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pcl_astar {

std::size_t
smoothNoisyNormals(const std::vector<float>& positions,
                   std::vector<float>& normals,
                   int dim,
                   const core::Neighbours& nb,
                   double noise,
                   int threads)
{
  const std::size_t n = dim > 0 ? positions.size() / static_cast<std::size_t>(dim) : 0;
  if (nb.count == 0 || n == 0 || nb.index.size() != n * nb.count || normals.size() != positions.size())
    return 0;
  std::vector<float> d(nb.distance);
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  const double spacing = d[d.size() / 2];
  if (!(noise >= kSmoothFrom * spacing) || !std::isfinite(noise))
    return 0;
  const std::size_t dn = static_cast<std::size_t>(dim);
  const double agree = std::cos(30.0 * M_PI / 180.0);
  std::vector<float> next(normals.size());
  for (int round = 0; round < 2; ++round) {
#pragma omp parallel for schedule(static) num_threads(core::resolveThreads(threads))
    for (std::int64_t is = 0; is < static_cast<std::int64_t>(n); ++is) {
      const std::size_t i = static_cast<std::size_t>(is);
      const float* ni = &normals[i * dn];
      double sum[3] = {0, 0, 0};
      for (std::size_t c = 0; c < dn; ++c)
        sum[c] = ni[c];
      for (std::size_t j = 0; j < nb.count; ++j) {
        const std::uint32_t k = nb.index[i * nb.count + j];
        if (k >= n)
          continue;
        const float* nk = &normals[k * dn];
        double dot = 0.0;
        for (std::size_t c = 0; c < dn; ++c)
          dot += static_cast<double>(ni[c]) * nk[c];
        if (dot >= agree && std::isfinite(dot))
          for (std::size_t c = 0; c < dn; ++c)
            sum[c] += nk[c];
      }
      double len = 0.0;
      for (std::size_t c = 0; c < dn; ++c)
        len += sum[c] * sum[c];
      len = std::sqrt(len);
      for (std::size_t c = 0; c < dn; ++c)
        next[i * dn + c] = len > 0.0 ? static_cast<float>(sum[c] / len) : ni[c];
    }
    normals.swap(next);
  }
  return n;
}

} // namespace pcl_astar
