/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Table 1 of Lien 2007 on the shared models: points, epsilon, guards (mean and standard
 * deviation over seeds), lower bound, guards / lower bound, seconds. Prints a Markdown table.
 *
 *   bench_models [--seeds N] [--expand none|limited|full] [--models a.obj,b.ply,...]
 *                [--data DIR] [--threads N] [--coverage f] [--tree 0|1]
 */
#include "bench_common.h"

#include <pcl_astar/io/cloud_io.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

namespace {

using pcl_astar::bench::Cloud;
using pcl_astar::bench::Decomposition;

struct Settings : pcl_astar::bench::SeedSettings {
  std::string tree = "0";
  double coverage = 1.0;

  bool
  parse(int argc, char** argv)
  {
    pcl_astar::bench::Options o;
    bind(o);
    o.add("--coverage", coverage).add("--tree", tree);
    return o.parse(argc, argv, __FILE__);
  }
};

/** One row of Table 1: the paper's literal epsilon, then the decomposition over the seeds. */
void
modelRow(const Settings& s, const std::string& name, const Cloud::Ptr& cloud)
{
  // The paper's literal estimate, for the record.
  const auto arrays = pcl_astar::toCloudArrays(*cloud, *cloud, nullptr, 3);
  const auto literal = pcl_astar::estimateEpsilon(arrays, pcl_astar::EpsilonRule::Paper);
  double eps = 0.0;
  const auto runs = pcl_astar::bench::decomposeOverSeeds(
      cloud, s.seeds, name,
      [&](Decomposition& astar) {
        astar.setExpansion(s.expansion());
        astar.setNumberOfThreads(s.threads);
        astar.setCoverage(s.coverage);
        auto options = astar.getOptions();
        options.method = s.tree == "1" ? pcl_astar::core::QueryMethod::BoxTree : pcl_astar::core::QueryMethod::FlatScan;
        astar.setOptions(options);
      },
      [&](const Decomposition& astar) { eps = astar.usesEpsilon() ? astar.getEpsilon() : 0.0; });
  std::fprintf(stderr, "\n");
  const double mean = runs.meanGuards();
  char eps_text[32] = "not used (discs)";
  if (eps > 0.0)
    std::snprintf(eps_text, sizeof eps_text, "%.2f", eps * 180.0 / M_PI);
  std::printf("| %s | %zu | %s | %.1f | %.1f ± %.1f | %zu | %.1f | %.3f |\n", name.c_str(),
              cloud->size(), eps_text, literal.epsilon * 180.0 / M_PI, mean, runs.sdGuards(),
              runs.lower_bound, runs.lower_bound ? mean / static_cast<double>(runs.lower_bound) : 0.0,
              runs.meanSeconds());
  std::fflush(stdout);
}

} // namespace

int
main(int argc, char** argv)
{
  Settings s;
  if (!s.parse(argc, argv))
    return 1;
  std::printf("Machine: %u hardware threads; threads used: %d (0 = all); expansion %s; coverage "
              "%.2f; queries: %s; %d seeds\n\n",
              std::thread::hardware_concurrency(), s.threads, s.expand.c_str(), s.coverage,
              s.tree == "1" ? "box tree" : "flat scan", s.seeds);
  std::printf("| model | points | epsilon (deg) | paper's literal epsilon (deg) | guards mean ± sd | "
              "lower bound (max) | guards / lower bound | seconds mean (extract(): epsilon when used, decomposition) |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  pcl_astar::bench::forEachModel(s.data, s.models, [&](const std::string& name, const Cloud::Ptr& cloud) {
    modelRow(s, name, cloud);
  });
  return 0;
}
