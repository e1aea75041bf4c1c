/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Table 1 of Lien 2007 on the shared models: points, epsilon, guards (mean and standard
 * deviation over seeds), lower bound, guards / lower bound, seconds. Prints a Markdown table.
 *
 *   bench_models [--seeds N] [--expand none|limited|full] [--models a.obj,b.ply,...]
 *                [--data DIR] [--threads N] [--coverage f] [--tree 0|1]
 */
#include <pcl_astar/io/cloud_io.h>
#include "model_list.h"

#include <pcl_astar/io/mesh_io.h>

#include <pcl_astar/star_decomposition.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

int
main(int argc, char** argv)
{
  std::string data = PCL_ASTAR_SHARED_DATA_DIR;
  std::string models = "cubes.obj,horse.obj,bunny.ply,venus.ply,david.obj,skull.obj,armadillo.obj";
  std::string expand = "limited";
  int seeds = 10, threads = 0;
  double coverage = 1.0;
  bool tree = false;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--seeds")
      seeds = std::stoi(v);
    else if (a == "--expand")
      expand = v;
    else if (a == "--models")
      models = v;
    else if (a == "--data")
      data = v;
    else if (a == "--threads")
      threads = std::stoi(v);
    else if (a == "--coverage")
      coverage = std::stod(v);
    else if (a == "--tree")
      tree = v == "1";
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 1;
    }
  }
  const auto mode = expand == "none"   ? pcl_astar::core::Expansion::None
                    : expand == "full" ? pcl_astar::core::Expansion::Full
                                       : pcl_astar::core::Expansion::Limited;
  std::printf("Machine: %u hardware threads; threads used: %d (0 = all); expansion %s; coverage "
              "%.2f; queries: %s; %d seeds\n\n",
              std::thread::hardware_concurrency(), threads, expand.c_str(), coverage,
              tree ? "box tree" : "flat scan", seeds);
  std::printf("| model | points | epsilon (deg) | paper's literal epsilon (deg) | guards mean ± sd | "
              "lower bound (max) | guards / lower bound | seconds mean (extract(): epsilon when used, decomposition) |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  pcl_astar::bench::forEachModel(data, models, [&](const std::string& name, const pcl::PointCloud<pcl::PointNormal>::Ptr& cloud) {
    // The paper's literal estimate, for the record.
    const auto arrays = pcl_astar::toCloudArrays(*cloud, *cloud, nullptr, 3);
    const auto literal = pcl_astar::estimateEpsilon(arrays, pcl_astar::EpsilonRule::Paper);
    std::vector<double> guards, secs;
    std::size_t lb = 0;
    double eps = 0.0;
    for (int s = 1; s <= seeds; ++s) {
      pcl::StarDecomposition<pcl::PointNormal> astar;
      astar.setInputCloud(cloud);
      astar.setExpansion(mode);
      astar.setSeed(static_cast<std::uint64_t>(s));
      astar.setNumberOfThreads(threads);
      astar.setCoverage(coverage);
      auto options = astar.getOptions();
      options.method = tree ? pcl_astar::core::QueryMethod::BoxTree : pcl_astar::core::QueryMethod::FlatScan;
      astar.setOptions(options);
      std::vector<pcl::PointIndices> comps;
      const auto t0 = std::chrono::steady_clock::now();
      astar.extract(comps);
      secs.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      guards.push_back(static_cast<double>(comps.size()));
      lb = std::max(lb, astar.getLowerBound());
      eps = astar.usesEpsilon() ? astar.getEpsilon() : 0.0;
      std::fprintf(stderr, "\r%s: seed %d/%d, %zu guards   ", name.c_str(), s, seeds, comps.size());
    }
    std::fprintf(stderr, "\n");
    double mean = 0.0, sd = 0.0, tmean = 0.0;
    for (double g : guards)
      mean += g;
    mean /= guards.size();
    for (double g : guards)
      sd += (g - mean) * (g - mean);
    sd = guards.size() > 1 ? std::sqrt(sd / (guards.size() - 1)) : 0.0;
    for (double t : secs)
      tmean += t;
    tmean /= secs.size();
    char eps_text[32] = "not used (discs)";
    if (eps > 0.0)
      std::snprintf(eps_text, sizeof eps_text, "%.2f", eps * 180.0 / M_PI);
    std::printf("| %s | %zu | %s | %.1f | %.1f ± %.1f | %zu | %.1f | %.3f |\n", name.c_str(),
                cloud->size(), eps_text, literal.epsilon * 180.0 / M_PI, mean, sd, lb,
                lb ? mean / static_cast<double>(lb) : 0.0, tmean);
    std::fflush(stdout);
  });
  return 0;
}
