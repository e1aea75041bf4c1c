/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * What the model benches share: their command line (--name value pairs), the shared models of
 * a --models list loaded one at a time, the option enums read by name, and the decompositions
 * over seeds with the summary of their guards and seconds.
 */
#pragma once

#include <pcl_astar/io/mesh_io.h>
#include <pcl_astar/star_decomposition.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace pcl_astar {
namespace bench {

using Cloud = pcl::PointCloud<pcl::PointNormal>;
using Decomposition = pcl::StarDecomposition<pcl::PointNormal>;

/** The shared models every bench runs on unless --models says otherwise. */
inline const std::string kModels = "cubes.obj,horse.obj,bunny.ply,venus.ply,david.obj,skull.obj,armadillo.obj";

/** The comma-separated items of \a s. */
inline std::vector<std::string>
split(const std::string& s)
{
  std::vector<std::string> out;
  std::stringstream list(s);
  std::string item;
  while (std::getline(list, item, ','))
    out.push_back(item);
  return out;
}

/** Seconds on the steady clock since \a t0. */
inline double
secondsSince(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/** The value of option enum E named \a name ("none", "disc", ...), or \a fallback for any other
 * name: the benches take an unknown name for their default. */
template <typename E>
E
enumOr(const std::string& name, E fallback)
{
  pcl_astar::core::fromString(name, fallback);
  return fallback;
}

/** A bench's command line: "--name value" pairs, each name bound to the variable it sets. */
class Options {
public:
  Options&
  add(const std::string& name, std::string& v)
  {
    set_[name] = [&v](const std::string& s) { v = s; };
    return *this;
  }
  Options&
  add(const std::string& name, int& v)
  {
    set_[name] = [&v](const std::string& s) { v = std::stoi(s); };
    return *this;
  }
  Options&
  add(const std::string& name, double& v)
  {
    set_[name] = [&v](const std::string& s) { v = std::stod(s); };
    return *this;
  }
  Options&
  add(const std::string& name, std::size_t& v)
  {
    set_[name] = [&v](const std::string& s) { v = static_cast<std::size_t>(std::stoul(s)); };
    return *this;
  }
  /** Sets the bound variables from \a argv; false, after saying why on stderr, for an argument
   * without its value or a name not bound. \a file: the bench's source, whose opening comment
   * lists its options. */
  bool
  parse(int argc, char** argv, const char* file) const
  {
    if (argc % 2 == 0) {
      std::fprintf(stderr, "options come in pairs (--name value); see the comment at the top of %s\n", file);
      return false;
    }
    for (int i = 1; i + 1 < argc; i += 2) {
      const auto at = set_.find(argv[i]);
      if (at == set_.end()) {
        std::fprintf(stderr, "unknown option %s\n", argv[i]);
        return false;
      }
      at->second(argv[i + 1]);
    }
    return true;
  }

private:
  std::map<std::string, std::function<void(const std::string&)>> set_;
};

/** The options of the benches that decompose each model over seeds: --data, --models, --seeds,
 * --threads and --expand. */
struct SeedSettings {
  std::string data = PCL_ASTAR_SHARED_DATA_DIR, models = kModels, expand = "limited";
  int seeds = 10, threads = 0;

  /** Binds these options on \a o. */
  void
  bind(Options& o)
  {
    o.add("--data", data).add("--models", models).add("--seeds", seeds).add("--threads", threads);
    o.add("--expand", expand);
  }
  /** The decomposition's expansion (limited for an unknown name). */
  pcl_astar::core::Expansion
  expansion() const
  {
    return enumOr(expand, pcl_astar::core::Expansion::Limited);
  }
};

/** Calls fn(name, cloud) for each model of the comma-separated \a models under \a data, loaded
 * as mesh points (vertices, area-weighted face normals). A model that is missing or unreadable
 * gets a table row saying so instead; returns how many were missing. */
inline int
forEachModel(const std::string& data, const std::string& models,
             const std::function<void(const std::string&, const Cloud::Ptr&)>& fn)
{
  int missing = 0;
  for (const std::string& name : split(models)) {
    const std::string path = data + "/" + name;
    if (!std::ifstream(path)) {
      std::printf("| %s | (not found under %s) |\n", name.c_str(), data.c_str());
      ++missing;
      continue;
    }
    Cloud::Ptr cloud(new Cloud);
    pcl_astar::MeshReport report;
    std::string error;
    const std::string ext = name.substr(name.find_last_of('.') + 1);
    if (!pcl_astar::io::loadMeshAsPoints(path, ext, *cloud, report, error)) {
      std::printf("| %s | %s |\n", name.c_str(), error.c_str());
      continue;
    }
    fn(name, cloud);
  }
  if (missing > 0)
    std::printf("\n%d model(s) not found: set --data or PCL_ASTAR_SHARED_DATA_DIR.\n", missing);
  return missing;
}

/** The guards and seconds of one decomposition per seed. */
struct SeedRuns {
  std::vector<double> guards, seconds; ///< per seed: components, seconds of extract()
  std::size_t lower_bound = 0;         ///< the largest lower bound over the seeds

  double
  meanGuards() const
  {
    return mean(guards);
  }
  double
  meanSeconds() const
  {
    return mean(seconds);
  }
  /** The sample standard deviation of the guards (0 for one seed). */
  double
  sdGuards() const
  {
    const double m = meanGuards();
    double sd = 0.0;
    for (const double g : guards)
      sd += (g - m) * (g - m);
    return guards.size() > 1 ? std::sqrt(sd / (guards.size() - 1)) : 0.0;
  }
  /** The largest deviation of the guards from their mean, as a fraction of the mean. */
  double
  largestDeviation() const
  {
    const double m = meanGuards();
    double dev = 0.0;
    for (const double g : guards)
      dev = std::max(dev, std::abs(g - m) / m);
    return dev;
  }

private:
  static double
  mean(const std::vector<double>& v)
  {
    double sum = 0.0;
    for (const double x : v)
      sum += x;
    return sum / v.size();
  }
};

/** Decomposes \a cloud once per seed 1 to \a seeds, each run set up by \a configure and then
 * given its seed; \a each sees every finished run. Progress ("<label>: seed s/n, g guards")
 * goes to stderr. */
inline SeedRuns
decomposeOverSeeds(const Cloud::Ptr& cloud, int seeds, const std::string& label,
                   const std::function<void(Decomposition&)>& configure,
                   const std::function<void(const Decomposition&)>& each = {})
{
  SeedRuns runs;
  for (int s = 1; s <= seeds; ++s) {
    Decomposition astar;
    astar.setInputCloud(cloud);
    configure(astar);
    astar.setSeed(static_cast<std::uint64_t>(s));
    std::vector<pcl::PointIndices> comps;
    const auto t0 = std::chrono::steady_clock::now();
    astar.extract(comps);
    runs.seconds.push_back(secondsSince(t0));
    runs.guards.push_back(static_cast<double>(comps.size()));
    runs.lower_bound = std::max(runs.lower_bound, astar.getLowerBound());
    if (each)
      each(astar);
    std::fprintf(stderr, "\r%s: seed %d/%d, %zu guards   ", label.c_str(), s, seeds, comps.size());
  }
  return runs;
}

} // namespace bench
} // namespace pcl_astar
