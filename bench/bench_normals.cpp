/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Normal estimation and outward orientation (pcl::OutwardNormalEstimation) on the shared
 * meshes, against their face normals, and the decomposition on estimated against true normals.
 * Points are sampled uniformly on each mesh (seed 1); the estimate sees x y z only.
 *
 *   bench_normals [--models a.obj,...] [--data DIR] [--points N] [--k K] [--seeds S]
 *                 [--write DIR]   (also write DIR/<model>.pcd: x y z + face normals, for
 *                                  bench/open3d_normals.py)
 *                 [--plates]      (the thin-plate sweep only)
 *                 [--noise F]     (Gaussian noise of F times the bounding-box diagonal on the
 *                                  positions the estimate sees; the truth keeps the clean ones)
 *                 [--seeds 0]     (no decompositions: the orientation columns only)
 * Prints Markdown tables.
 */
#include "mesh_sampling.h"
#include "pcl_shapes.h"

#include <pcl_astar/normal_orientation.h>
#include <pcl_astar/outward_normal_estimation.h>
#include <pcl_astar/star_decomposition.h>

#include <pcl/io/pcd_io.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

double
now()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

struct Oriented {
  double outward = 0.0, seconds = 0.0;
  pcl_astar::OrientationReport report;
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud;
};

/** The diagonal of the points' bounding box. */
double
diagonal(const pcl::PointCloud<pcl::PointNormal>& c)
{
  Eigen::Array3f lo = Eigen::Array3f::Constant(HUGE_VALF), hi = -lo;
  for (const auto& p : c) {
    lo = lo.min(p.getArray3fMap());
    hi = hi.max(p.getArray3fMap());
  }
  return (hi - lo).matrix().norm();
}

Oriented
estimate(const pcl::PointCloud<pcl::PointNormal>& truth, int k, double noise = 0.0)
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(new pcl::PointCloud<pcl::PointXYZ>);
  xyz->resize(truth.size());
  std::mt19937 rng(7);
  std::normal_distribution<float> gauss(0.f, static_cast<float>(noise * diagonal(truth)));
  for (std::size_t i = 0; i < truth.size(); ++i)
    (*xyz)[i] = noise > 0.0 ? pcl::PointXYZ(truth[i].x + gauss(rng), truth[i].y + gauss(rng),
                                            truth[i].z + gauss(rng))
                            : pcl::PointXYZ(truth[i].x, truth[i].y, truth[i].z);
  pcl::OutwardNormalEstimation<pcl::PointXYZ, pcl::PointNormal> ne;
  ne.setInputCloud(xyz);
  ne.setKSearch(k);
  Oriented o;
  o.cloud.reset(new pcl::PointCloud<pcl::PointNormal>);
  const double t0 = now();
  ne.compute(*o.cloud);
  o.seconds = now() - t0;
  o.report = ne.getReport();
  std::fprintf(stderr, "noise estimate %.3g (%.3g of the diagonal; added %.3g), %zu signs changed by the winding-number check\n",
               o.report.noise, o.report.noise / diagonal(truth), noise, o.report.repaired);
  std::size_t good = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const auto &a = (*o.cloud)[i], &b = truth[i];
    good += a.normal_x * b.normal_x + a.normal_y * b.normal_y + a.normal_z * b.normal_z > 0.f;
  }
  o.outward = static_cast<double>(good) / static_cast<double>(truth.size());

  return o;
}

double
meanGuards(const pcl::PointCloud<pcl::PointNormal>::Ptr& cloud, int seeds)
{
  if (seeds < 1)
    return 0.0;
  double sum = 0.0;
  for (int s = 1; s <= seeds; ++s) {
    pcl::StarDecomposition<pcl::PointNormal> astar;
    astar.setInputCloud(cloud);
    astar.setSeed(static_cast<std::uint64_t>(s));
    auto options = astar.getOptions();
    options.lower_bound_samples = 0;
    astar.setOptions(options);
    std::vector<pcl::PointIndices> comps;
    astar.extract(comps);
    sum += static_cast<double>(comps.size());
  }
  return sum / seeds;
}

void
plates(int k)
{
  using namespace pcl_astar::test;
  std::printf("\n### Thin plates\n\nA 1 x 1 x t box, 40,000 samples on its boundary (spacing h = "
              "0.0071 on each face); fraction of normals outward after estimation and "
              "orientation (k = %d), and after orienting the true normals with random signs.\n\n",
              k);
  std::printf("| t / h | t | estimated + oriented: outward | true normals, random signs: "
              "outward | disagreeing pairs |\n|---|---|---|---|---|\n");
  const double h = std::sqrt(2.0 / 40000.0);
  for (const double ratio : {8.0, 4.0, 2.0, 1.0, 0.5, 0.25}) {
    const double t = ratio * h;
    const Samples s = sampleBoxUnion({Box{{0, 0, 0}, {1, 1, t}}}, 40000, 12);
    const Oriented o = estimate(*toCloud(s), k);
    std::vector<float> n = s.nrm;
    std::mt19937 rng(3);
    for (std::size_t i = 0; i < s.size(); ++i)
      if (rng() & 1u)
        for (int j = 0; j < 3; ++j)
          n[3 * i + j] = -n[3 * i + j];
    pcl_astar::orientNormals(s.pos, n, 3);
    std::size_t good = 0;
    for (std::size_t i = 0; i < s.size(); ++i)
      good += n[3 * i] * s.nrm[3 * i] + n[3 * i + 1] * s.nrm[3 * i + 1] +
                  n[3 * i + 2] * s.nrm[3 * i + 2] > 0.f;
    std::printf("| %.2f | %.4f | %.4f | %.4f | %.2f%% |\n", ratio, t, o.outward,
                static_cast<double>(good) / s.size(), 100.0 * o.report.disagreement());
    std::fflush(stdout);
  }
}

/** The table of the shared meshes: normals estimated on \a points samples of each, against its
 * face normals, and the guards on either (with \a write, the samples go to DIR/<model>.pcd). */
void
modelsTable(const std::string& data, const std::string& models, std::size_t points, int k, int seeds,
            const std::string& write, double noise)
{
  std::printf("### Normals estimated and oriented on the shared meshes\n\n%zu points sampled "
              "uniformly on each mesh, Gaussian noise of %g%% of the diagonal; k = %d for the "
              "normals, 10 for the orientation graph; guards: mean over %d seeds, limited "
              "expansion.\n\n",
              points, 100.0 * noise, k, seeds);
  std::printf("| model | points | outward (vs face normals) | disagreeing pairs | parts | "
              "estimate s | orient s | guards, true normals | guards, estimated |\n"
              "|---|---|---|---|---|---|---|---|---|\n");
  std::stringstream list(models);
  std::string m;
  while (std::getline(list, m, ',')) {
    pcl::PointCloud<pcl::PointNormal>::Ptr truth(new pcl::PointCloud<pcl::PointNormal>);
    std::string error;
    if (!pcl_astar::bench::sampleMeshFile(data + "/" + m, points, 1, *truth, error)) {
      std::printf("| %s | skipped: %s |\n", m.c_str(), error.c_str());
      continue;
    }
    const std::string name = m.substr(0, m.find('.'));
    if (!write.empty())
      pcl::io::savePCDFileBinary(write + "/" + name + ".pcd", *truth);
    const Oriented o = estimate(*truth, k, noise);
    const double g_true = meanGuards(truth, seeds); // (the clean positions: noise is not scored)
    const double g_est = meanGuards(o.cloud, seeds);
    std::printf("| %s | %zu | %.4f | %.2f%% | %zu | %.2f | %.2f | %.1f | %.1f |\n",
                name.c_str(), truth->size(), o.outward, 100.0 * o.report.disagreement(),
                o.report.components, o.seconds - o.report.seconds, o.report.seconds, g_true,
                g_est);
    std::fflush(stdout);
  }
}

} // namespace

int
main(int argc, char** argv)
{
  std::string models = "cubes.obj,horse.obj,bunny.ply,venus.ply,david.obj,skull.obj,armadillo.obj";
  std::string data = PCL_ASTAR_SHARED_DATA_DIR, write;
  std::size_t points = 50000;
  int k = 16, seeds = 3;
  bool plates_only = false;
  double noise = 0.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const std::string v = i + 1 < argc ? argv[i + 1] : "";
    if (a == "--models")
      models = v, ++i;
    else if (a == "--data")
      data = v, ++i;
    else if (a == "--points")
      points = std::stoul(v), ++i;
    else if (a == "--k")
      k = std::stoi(v), ++i;
    else if (a == "--seeds")
      seeds = std::stoi(v), ++i;
    else if (a == "--write")
      write = v, ++i;
    else if (a == "--noise")
      noise = std::stod(v), ++i;
    else if (a == "--plates")
      plates_only = true;
    else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 1;
    }
  }
  if (!plates_only)
    modelsTable(data, models, points, k, seeds, write, noise);
  if (plates_only || noise == 0.0)
    plates(k);
  return 0;
}
