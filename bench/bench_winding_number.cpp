/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * bench_winding_number: pcl_astar::core::WindingNumber (the point-cloud winding number of the
 * mesh vertices with their area-weighted normals) against the exact inside test of the mesh
 * (vtkOBBTree::InsideOrOutside), on the shared models.
 *
 * Per model: 4000 random points in the bounding box (seeded), split by their distance to the
 * nearest vertex in units of the median vertex spacing d1 (under 1, 1 to 2, 2 or more); for
 * each band the fraction decided, and of the decided the fraction right. Vertex areas: pi d8^2
 * / 8 (d8: distance to the 8th neighbour), as Barill et al. suggest for clouds. Also the time of
 * one query. Prints a Markdown table.
 *
 *   bench_winding_number [--data dir] [--models a.obj,b.ply,...]
 */
#include "bench_common.h"
#include "vtk_mesh.h"

#include <pcl_astar/core/winding_number.h>
#include <pcl_astar/io/mesh_io.h>

#include <pcl/kdtree/kdtree_flann.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

namespace {

struct Band {
  std::size_t points = 0, decided = 0, right = 0;
};

/** pi d8^2 / 8 per point, and the median nearest-neighbour distance. */
std::vector<float>
vertexAreas(const pcl::PointCloud<pcl::PointXYZ>::Ptr& xyz, double& spacing)
{
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(xyz);
  std::vector<float> areas(xyz->size());
  std::vector<double> d1(xyz->size());
  pcl::Indices nn;
  std::vector<float> d2;
  for (std::size_t i = 0; i < xyz->size(); ++i) {
    const int found = tree.nearestKSearch((*xyz)[i], 9, nn, d2);
    areas[i] = found == 9 ? static_cast<float>(M_PI * d2[8] / 8.0) : 0.f;
    d1[i] = found > 1 ? std::sqrt(d2[1]) : 0.0;
  }
  std::nth_element(d1.begin(), d1.begin() + d1.size() / 2, d1.end());
  spacing = d1[d1.size() / 2];
  return areas;
}

/** The vertices with a normal (those in no face have none), as points and as the core's
 * arrays. */
struct Vertices {
  explicit Vertices(const pcl::PointCloud<pcl::PointNormal>& cloud) : xyz(new pcl::PointCloud<pcl::PointXYZ>)
  {
    for (const auto& p : cloud)
      if (p.normal_x != 0.f || p.normal_y != 0.f || p.normal_z != 0.f) {
        xyz->push_back(pcl::PointXYZ(p.x, p.y, p.z));
        pos.insert(pos.end(), {p.x, p.y, p.z});
        nrm.insert(nrm.end(), {p.normal_x, p.normal_y, p.normal_z});
      }
  }
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz;
  std::vector<float> pos, nrm;
};

/** 4000 random points of the box \a b, each classified by the winding number \a wn and by the
 * exact inside test \a obb, in the band of its distance to the nearest vertex; \a seconds gets
 * the time of the winding number's queries. */
void
classifyRandomPoints(const pcl_astar::core::WindingNumber<3>& wn, vtkOBBTree* obb,
                     const pcl_astar::bench::Bounds& b, const Vertices& vertices, double spacing,
                     Band (&bands)[3], double& seconds)
{
  pcl::KdTreeFLANN<pcl::PointXYZ> near;
  near.setInputCloud(vertices.xyz);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  pcl::Indices nn;
  std::vector<float> d2;
  for (int q = 0; q < 4000; ++q) {
    double x[3];
    for (int j = 0; j < 3; ++j)
      x[j] = b.lo[j] + u(rng) * (b.hi[j] - b.lo[j]);
    near.nearestKSearch(pcl::PointXYZ(static_cast<float>(x[0]), static_cast<float>(x[1]),
                                      static_cast<float>(x[2])),
                        1, nn, d2);
    const double d = std::sqrt(d2[0]) / spacing;
    Band& band = bands[d < 1.0 ? 0 : d < 2.0 ? 1 : 2];
    const bool inside = obb->InsideOrOutside(x) == -1;
    const auto t0 = std::chrono::steady_clock::now();
    const pcl_astar::core::Inside got = wn.classify(x);
    seconds += pcl_astar::bench::secondsSince(t0);
    ++band.points;
    if (got == pcl_astar::core::Inside::Undecided)
      continue;
    ++band.decided;
    band.right += (got == pcl_astar::core::Inside::Yes) == inside;
  }
}

void
benchModel(const std::string& dir, const std::string& name)
{
  const std::string path = dir + "/" + name;
  std::vector<std::array<double, 3>> v;
  std::vector<std::vector<long>> faces;
  std::string error;
  pcl::PointCloud<pcl::PointNormal> cloud;
  pcl_astar::MeshReport report;
  if (!pcl_astar::io::readMesh(path, name.substr(name.find_last_of('.') + 1), v, faces, error) ||
      !pcl_astar::meshToPointNormals(v, faces, cloud, report, error)) {
    std::printf("| %s | (not available: %s) |\n", name.c_str(), error.c_str());
    return;
  }
  const pcl_astar::bench::Bounds bounds = pcl_astar::bench::boundsOf(v);
  const auto mesh = pcl_astar::bench::polyData(v, faces);
  const auto obb = pcl_astar::bench::obbTree(mesh, bounds.diag);
  const Vertices vertices(cloud);
  double spacing = 0.0;
  const std::vector<float> areas = vertexAreas(vertices.xyz, spacing);
  const pcl_astar::core::PointData<3> data(vertices.pos.data(), vertices.nrm.data(), vertices.xyz->size(), true, 16);
  const pcl_astar::core::WindingNumber<3> wn(data, areas);
  Band bands[3];
  double seconds = 0.0;
  classifyRandomPoints(wn, obb, bounds, vertices, spacing, bands, seconds);
  std::printf("| %s | %zu |", name.c_str(), vertices.xyz->size());
  for (const Band& b : bands)
    std::printf(" %zu: %.1f%% decided, %.2f%% right |", b.points,
                b.points ? 100.0 * b.decided / b.points : 0.0,
                b.decided ? 100.0 * b.right / b.decided : 100.0);
  std::printf(" %.1f |\n", 1e6 * seconds / 4000.0);
  std::fflush(stdout);
}

} // namespace

int
main(int argc, char** argv)
{
  std::string data = PCL_ASTAR_SHARED_DATA_DIR, models = pcl_astar::bench::kModels;
  pcl_astar::bench::Options options;
  options.add("--models", models).add("--data", data);
  if (!options.parse(argc, argv, __FILE__))
    return 1;
  std::printf("| model | points | nearer than 1 spacing | 1 to 2 spacings | 2 or more spacings | "
              "us per query |\n|---|---|---|---|---|---|\n");
  for (const std::string& name : pcl_astar::bench::split(models))
    benchModel(data, name);
  return 0;
}
