/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Fewer guards: where guards start and what follows the loop, side by side on the shared
 * models. Per variant (start:refinement) and model, over seeds: guards mean (min to max, and
 * the largest deviation from the mean in percent), the largest pool bound (no cover drawn from
 * the refinement's candidates is smaller), the largest Section 7 lower bound, and the mean
 * seconds of the whole extract(). Prints a Markdown table.
 *
 *   bench_refinement [--seeds N] [--variants surface:none,medial:none,medial:prune,medial:cover,medial:exact]
 *                    [--expand none|limited|full] [--pool N] [--models a.obj,b.ply,...]
 *                    [--data DIR] [--threads N] [--seed-order farthest|random]
 * A variant may end in @k: disc near front reach k median radii (medial:exact@0: the back discs
 * only, the decomposition's default).
 */
#include <pcl_astar/core/exact_cover.h>
#include <pcl_astar/io/mesh_io.h>

#include <pcl_astar/star_decomposition.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace {

struct Variant {
  std::string name;
  pcl_astar::core::Start start = pcl_astar::core::Start::Medial;
  pcl_astar::core::Refinement refinement = pcl_astar::core::Refinement::Cover;
  double near_front = -1.0; ///< "@k": DecompositionOptions::disc_near_front = k; -1: the default
};

bool
parseVariant(const std::string& text, Variant& v)
{
  const auto colon = text.find(':'), at = text.find('@');
  if (colon == std::string::npos)
    return false;
  const std::string s = text.substr(0, colon), r = text.substr(colon + 1, at == std::string::npos ? std::string::npos : at - colon - 1);
  v.name = text;
  if (at != std::string::npos) {
    try {
      v.near_front = std::stod(text.substr(at + 1));
    }
    catch (const std::exception&) {
      return false;
    }
    if (!(v.near_front >= 0.0))
      return false;
  }
  if (s == "surface")
    v.start = pcl_astar::core::Start::Surface;
  else if (s == "deep")
    v.start = pcl_astar::core::Start::Deep;
  else if (s == "medial")
    v.start = pcl_astar::core::Start::Medial;
  else
    return false;
  if (r == "none")
    v.refinement = pcl_astar::core::Refinement::None;
  else if (r == "prune")
    v.refinement = pcl_astar::core::Refinement::Prune;
  else if (r == "cover")
    v.refinement = pcl_astar::core::Refinement::Cover;
  else if (r == "exact")
    v.refinement = pcl_astar::core::Refinement::Exact;
  else
    return false;
  return true;
}

std::vector<std::string>
split(const std::string& s)
{
  std::vector<std::string> out;
  std::stringstream list(s);
  std::string item;
  while (std::getline(list, item, ','))
    out.push_back(item);
  return out;
}

} // namespace

int
main(int argc, char** argv)
{
  std::string data = PCL_ASTAR_SHARED_DATA_DIR;
  std::string models = "cubes.obj,horse.obj,bunny.ply,venus.ply,david.obj,skull.obj,armadillo.obj";
  std::string variants = "surface:none,medial:none,medial:prune,medial:cover,medial:exact", expand = "limited";
  int seeds = 10, threads = 0;
  std::size_t pool = 0; // 0: automatic
  std::string seed_order = pcl_astar::core::toString(pcl_astar::core::DecompositionOptions{}.seed_order);
  if (argc % 2 == 0) {
    std::fprintf(stderr, "options come in pairs (--name value); see the comment at the top of %s\n", __FILE__);
    return 1;
  }
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--seeds")
      seeds = std::stoi(v);
    else if (a == "--variants")
      variants = v;
    else if (a == "--expand")
      expand = v;
    else if (a == "--pool")
      pool = static_cast<std::size_t>(std::stoul(v));
    else if (a == "--models")
      models = v;
    else if (a == "--data")
      data = v;
    else if (a == "--threads")
      threads = std::stoi(v);
    else if (a == "--seed-order")
      seed_order = v;
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 1;
    }
  }
  std::vector<Variant> vs;
  for (const auto& t : split(variants)) {
    Variant v;
    if (!parseVariant(t, v)) {
      std::fprintf(stderr, "a variant is start:refinement[@near_front] (surface|deep|medial : "
                           "none|prune|cover|exact, near front >= 0), got '%s'\n", t.c_str());
      return 1;
    }
    if (v.refinement == pcl_astar::core::Refinement::Exact && !pcl_astar::core::exactCoverAvailable()) {
      std::fprintf(stderr, "skipping %s: this build has no COIN-OR CBC\n", t.c_str());
      continue;
    }
    vs.push_back(v);
  }
  const auto mode = expand == "none"   ? pcl_astar::core::Expansion::None
                    : expand == "full" ? pcl_astar::core::Expansion::Full
                                       : pcl_astar::core::Expansion::Limited;
  const std::string pool_text = pool > 0 ? std::to_string(pool) : std::string("automatic");
  std::printf("Machine: %u hardware threads; threads used: %d (0 = all); expansion %s; pool %s; "
              "disc visibility; %d seeds. Per variant: guards mean (min to max, largest "
              "deviation from the mean) / pool bound (max) / Section 7 bound (max) / seconds mean\n\n",
              std::thread::hardware_concurrency(), threads, expand.c_str(), pool_text.c_str(), seeds);
  std::printf("| model | points |");
  for (const auto& v : vs)
    std::printf(" %s |", v.name.c_str());
  std::printf("\n|---|---|");
  for (std::size_t k = 0; k < vs.size(); ++k)
    std::printf("---|");
  std::printf("\n");
  int missing = 0;
  for (const auto& name : split(models)) {
    const std::string path = data + "/" + name;
    pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
    pcl_astar::MeshReport report;
    std::string error;
    const std::string ext = name.substr(name.find_last_of('.') + 1);
    if (!std::ifstream(path) || !pcl_astar::io::loadMeshAsPoints(path, ext, *cloud, report, error)) {
      std::printf("| %s | (not read from %s%s%s) |\n", name.c_str(), data.c_str(),
                  error.empty() ? "" : ": ", error.c_str());
      ++missing;
      continue;
    }
    std::printf("| %s | %zu |", name.c_str(), cloud->size());
    for (const auto& v : vs) {
      std::vector<double> guards;
      double secs = 0.0;
      std::size_t pool_bound = 0, lb = 0;
      for (int s = 1; s <= seeds; ++s) {
        pcl::StarDecomposition<pcl::PointNormal> astar;
        astar.setInputCloud(cloud);
        astar.setExpansion(mode);
        astar.setStart(v.start);
        astar.setRefinement(v.refinement);
        auto options = astar.getOptions();
        if (v.near_front >= 0.0)
          options.disc_near_front = v.near_front;
        options.pool_size = pool;
        astar.setOptions(options);
        astar.setSeed(static_cast<std::uint64_t>(s));
        astar.setSeedOrder(seed_order == "random" ? pcl_astar::core::SeedOrder::Random
                                                  : pcl_astar::core::SeedOrder::Farthest);
        astar.setNumberOfThreads(threads);
        std::vector<pcl::PointIndices> comps;
        const auto t0 = std::chrono::steady_clock::now();
        astar.extract(comps);
        secs += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        guards.push_back(static_cast<double>(comps.size()));
        pool_bound = std::max({pool_bound, astar.getStatistics().pool_bound, astar.getStatistics().cover_bound});
        lb = std::max(lb, astar.getLowerBound());
        std::fprintf(stderr, "\r%s %s: seed %d/%d, %zu guards   ", name.c_str(), v.name.c_str(), s,
                     seeds, comps.size());
      }
      double mean = 0.0, dev = 0.0;
      for (const double g : guards)
        mean += g / static_cast<double>(guards.size());
      for (const double g : guards)
        dev = std::max(dev, std::abs(g - mean) / mean);
      const auto [lo, hi] = std::minmax_element(guards.begin(), guards.end());
      std::printf(" %.1f (%.0f to %.0f, ±%.0f%%) / %zu / %zu / %.2f |", mean, *lo, *hi, 100.0 * dev,
                  pool_bound, lb, secs / seeds);
      std::fflush(stdout);
    }
    std::fprintf(stderr, "\n");
    std::printf("\n");
  }
  if (missing > 0)
    std::printf("\n%d model(s) not read: set --data or PCL_ASTAR_SHARED_DATA_DIR.\n", missing);
  return 0;
}
