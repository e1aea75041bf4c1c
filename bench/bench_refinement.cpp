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
#include "bench_common.h"

#include <pcl_astar/core/exact_cover.h>

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace {

using pcl_astar::bench::Cloud;
using pcl_astar::bench::Decomposition;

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
  return pcl_astar::core::fromString(s, v.start) && pcl_astar::core::fromString(r, v.refinement);
}

struct Settings : pcl_astar::bench::SeedSettings {
  std::string variants = "surface:none,medial:none,medial:prune,medial:cover,medial:exact";
  std::size_t pool = 0; // 0: automatic
  std::string seed_order = pcl_astar::core::toString(pcl_astar::core::DecompositionOptions{}.seed_order);

  bool
  parse(int argc, char** argv)
  {
    pcl_astar::bench::Options o;
    bind(o);
    o.add("--variants", variants).add("--pool", pool).add("--seed-order", seed_order);
    return o.parse(argc, argv, __FILE__);
  }
};

/** The variants of --variants, less those this build cannot run; false for one that does not
 * parse. */
bool
parseVariants(const std::string& list, std::vector<Variant>& vs)
{
  for (const auto& t : pcl_astar::bench::split(list)) {
    Variant v;
    if (!parseVariant(t, v)) {
      std::fprintf(stderr, "a variant is start:refinement[@near_front] (surface|deep|medial : "
                           "none|prune|cover|exact, near front >= 0), got '%s'\n", t.c_str());
      return false;
    }
    if (v.refinement == pcl_astar::core::Refinement::Exact && !pcl_astar::core::exactCoverAvailable()) {
      std::fprintf(stderr, "skipping %s: this build has no COIN-OR CBC\n", t.c_str());
      continue;
    }
    vs.push_back(v);
  }
  return true;
}

void
printHeader(const Settings& s, const std::vector<Variant>& vs)
{
  const std::string pool_text = s.pool > 0 ? std::to_string(s.pool) : std::string("automatic");
  std::printf("Machine: %u hardware threads; threads used: %d (0 = all); expansion %s; pool %s; "
              "disc visibility; %d seeds. Per variant: guards mean (min to max, largest "
              "deviation from the mean) / pool bound (max) / Section 7 bound (max) / seconds mean\n\n",
              std::thread::hardware_concurrency(), s.threads, s.expand.c_str(), pool_text.c_str(), s.seeds);
  std::printf("| model | points |");
  for (const auto& v : vs)
    std::printf(" %s |", v.name.c_str());
  std::printf("\n|---|---|");
  for (std::size_t k = 0; k < vs.size(); ++k)
    std::printf("---|");
  std::printf("\n");
}

/** One variant's cell of a model's row: the decomposition over the seeds. */
void
variantCell(const Settings& s, const Variant& v, const std::string& name, const Cloud::Ptr& cloud)
{
  std::size_t pool_bound = 0;
  const auto runs = pcl_astar::bench::decomposeOverSeeds(
      cloud, s.seeds, name + " " + v.name,
      [&](Decomposition& astar) {
        astar.setExpansion(s.expansion());
        astar.setStart(v.start);
        astar.setRefinement(v.refinement);
        auto options = astar.getOptions();
        if (v.near_front >= 0.0)
          options.disc_near_front = v.near_front;
        options.pool_size = s.pool;
        astar.setOptions(options);
        astar.setSeedOrder(pcl_astar::bench::enumOr(s.seed_order, pcl_astar::core::SeedOrder::Farthest));
        astar.setNumberOfThreads(s.threads);
      },
      [&](const Decomposition& astar) {
        pool_bound = std::max({pool_bound, astar.getStatistics().pool_bound, astar.getStatistics().cover_bound});
      });
  const auto [lo, hi] = std::minmax_element(runs.guards.begin(), runs.guards.end());
  std::printf(" %.1f (%.0f to %.0f, ±%.0f%%) / %zu / %zu / %.2f |", runs.meanGuards(), *lo, *hi,
              100.0 * runs.largestDeviation(), pool_bound, runs.lower_bound, runs.meanSeconds());
  std::fflush(stdout);
}

} // namespace

int
main(int argc, char** argv)
{
  Settings s;
  std::vector<Variant> vs;
  if (!s.parse(argc, argv) || !parseVariants(s.variants, vs))
    return 1;
  printHeader(s, vs);
  pcl_astar::bench::forEachModel(s.data, s.models, [&](const std::string& name, const Cloud::Ptr& cloud) {
    std::printf("| %s | %zu |", name.c_str(), cloud->size());
    for (const auto& v : vs)
      variantCell(s, v, name, cloud);
    std::fprintf(stderr, "\n");
    std::printf("\n");
  });
  return 0;
}
