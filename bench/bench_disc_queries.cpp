/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * One visibility query on the shared models, from the viewpoints the decomposition really
 * queries: its own guards (default options, seed 1). Per model, side by side in one run:
 *  - the decomposition's disc query (back discs, pixel-centre test: DecompositionOptions'
 *    defaults) on one thread and on all;
 *  - the visibility filter's disc query (near front discs, bilinear test: DiscModel's defaults)
 *    on one thread;
 *  - the epsilon flat scan at the estimated epsilon (robust rule) on one thread;
 * in milliseconds per query (the best of --reps rounds over all guards, to see past a noisy
 * machine), with the visible fraction as a check. bench_visibility times the same queries on a
 * synthetic torus with Google Benchmark.
 *
 *   bench_disc_queries [--data DIR] [--models a.obj,...] [--reps N]
 */
#include <pcl_astar/core/disc_visibility.h>
#include <pcl_astar/core/neighbours.h>
#include <pcl_astar/core/point_data.h>
#include <pcl_astar/core/visibility.h>
#include <pcl_astar/epsilon_estimation.h>
#include "bench_common.h"

#include <pcl_astar/io/mesh_io.h>
#include <pcl_astar/pcl_adaptor.h>
#include <pcl_astar/star_decomposition.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>
#include <thread>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;
using Guards = std::vector<std::array<double, 3>>;

/** The best over \a reps rounds of the mean milliseconds per query over all guards; \a visible
 * gets the mean visible fraction of the first round. */
double
timeQueries(const Guards& guards, int reps, std::size_t points, const std::function<std::size_t(const double*)>& query,
            double& visible)
{
  double best = 1e300;
  for (int r = 0; r < reps; ++r) {
    std::size_t seen = 0;
    const auto t0 = Clock::now();
    for (const auto& g : guards)
      seen += query(g.data());
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count() /
                      static_cast<double>(guards.size());
    best = std::min(best, ms);
    if (r == 0)
      visible = static_cast<double>(seen) / static_cast<double>(points * guards.size());
  }
  return best;
}

/** One row: the decomposition's guards, then each query timed from all of them. */
void
modelRow(const std::string& name, const pcl_astar::bench::Cloud::Ptr& cloud, int reps, int all)
{
  using namespace pcl_astar::core;
  std::fprintf(stderr, "%s: decomposing for the guards ...\n", name.c_str());
  pcl::StarDecomposition<pcl::PointNormal> astar;
  astar.setInputCloud(cloud);
  std::vector<pcl::PointIndices> comps;
  astar.extract(comps);
  Guards guards;
  for (const auto& g : astar.getGuardPositions())
    guards.push_back({g.x(), g.y(), g.z()});
  if (guards.empty()) {
    std::printf("| %s | no guard |\n", name.c_str());
    return;
  }
  const auto arrays = pcl_astar::toCloudArrays(*cloud, *cloud, nullptr, 3);
  const PointData<3> pd(arrays.positions.data(), arrays.normals.data(), arrays.size(), true, 16);
  const Neighbours nb = nearestNeighbours(pd, 8);
  DiscModel<3> decomposition(pd, nb, DecompositionOptions{}.disc_scale, DiscModel<3>::kDefaultNeighbour);
  decomposition.setTouch(DecompositionOptions{}.disc_touch);
  decomposition.setNearFront(DecompositionOptions{}.disc_near_front);
  decomposition.setSubpixel(DecompositionOptions{}.disc_subpixel);
  DiscModel<3> filter(pd, nb, 0.0, DiscModel<3>::kDefaultNeighbour);
  const double eps = pcl_astar::estimateEpsilon(arrays, pcl_astar::EpsilonRule::Robust).epsilon;
  DiscVisibilityQuery<3> one(decomposition), many(decomposition), fq(filter);
  many.setThreads(all);
  EpsilonVisibilityQuery<3> eq(pd, eps);
  const std::size_t n = pd.size();
  double v1 = 0.0, v2 = 0.0, vf = 0.0, ve = 0.0;
  std::fprintf(stderr, "%s: %zu guards, timing ...\n", name.c_str(), guards.size());
  const double t1 = timeQueries(guards, reps, n, [&](const double* x) { return one.compute(x); }, v1);
  const double t2 = timeQueries(guards, reps, n, [&](const double* x) { return many.compute(x); }, v2);
  const double tf = timeQueries(guards, reps, n, [&](const double* x) { return fq.compute(x); }, vf);
  const double te = timeQueries(guards, reps, n, [&](const double* x) { return eq.compute(x); }, ve);
  std::printf("| %s | %zu | %zu | %d | %.2f (%.3f) | %.2f (%.3f) | %.2f (%.3f) | %.3f (%.2f) (%.3f) | %.1f | %.1f |\n",
              name.c_str(), n, guards.size(), decomposition.resolution(), t1, v1, t2, v2, tf, vf, te,
              eps * 180.0 / M_PI, ve, t1 / te, tf / te);
  std::fflush(stdout);
}

} // namespace

int
main(int argc, char** argv)
{
  std::string data = PCL_ASTAR_SHARED_DATA_DIR, models = pcl_astar::bench::kModels;
  int reps = 5;
  pcl_astar::bench::Options options;
  options.add("--data", data).add("--models", models).add("--reps", reps);
  if (!options.parse(argc, argv, __FILE__))
    return 1;
  reps = std::max(1, reps);
  const int all = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::printf("Machine: %d hardware threads. Viewpoints: the decomposition's guards (default options, "
              "seed 1). Milliseconds per query, the best of %d rounds over all guards; in brackets the "
              "visible fraction.\n\n",
              all, reps);
  std::printf("| model | points | guards | cube map | decomposition's disc query, 1 thread | %d threads | "
              "filter's disc query, 1 thread | epsilon flat scan (deg), 1 thread | decomposition's / "
              "epsilon | filter's / epsilon |\n",
              all);
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  pcl_astar::bench::forEachModel(data, models, [&](const std::string& name, const pcl_astar::bench::Cloud::Ptr& cloud) {
    modelRow(name, cloud, reps, all);
  });
  return 0;
}
