/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * pcl_astar_sample_mesh mesh.{obj,ply} N out.pcd [--no-normals] [--seed S]
 * Writes N points sampled uniformly on the mesh, with the face normals (or x y z only).
 */
#include "mesh_sampling.h"

#include <pcl/io/pcd_io.h>

#include <cstdio>
#include <cstdlib>
#include <string>

int
main(int argc, char** argv)
{
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s mesh.{obj,ply} N out.pcd [--no-normals] [--seed S]\n", argv[0]);
    return 1;
  }
  const std::string mesh = argv[1], out = argv[3];
  char* end = nullptr;
  const long long n = std::strtoll(argv[2], &end, 10);
  if (!end || *end || n < 1 || n > 2000000000LL) {
    std::fprintf(stderr, "N must be a whole number in [1, 2e9], got '%s'\n", argv[2]);
    return 1;
  }
  bool normals = true;
  unsigned seed = 1;
  for (int i = 4; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--no-normals")
      normals = false;
    else if (a == "--seed" && i + 1 < argc)
      seed = static_cast<unsigned>(std::strtoul(argv[++i], nullptr, 10));
    else {
      std::fprintf(stderr, "unknown argument '%s'\n", a.c_str());
      return 1;
    }
  }
  pcl::PointCloud<pcl::PointNormal> cloud;
  std::string error;
  if (!pcl_astar::bench::sampleMeshFile(mesh, static_cast<std::size_t>(n), seed, cloud, error)) {
    std::fprintf(stderr, "%s: %s\n", mesh.c_str(), error.c_str());
    return 1;
  }
  int rc;
  if (normals)
    rc = pcl::io::savePCDFileBinary(out, cloud);
  else {
    pcl::PointCloud<pcl::PointXYZ> xyz;
    xyz.resize(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i)
      xyz[i] = pcl::PointXYZ(cloud[i].x, cloud[i].y, cloud[i].z);
    rc = pcl::io::savePCDFileBinary(out, xyz);
  }
  if (rc < 0) {
    std::fprintf(stderr, "cannot write %s\n", out.c_str());
    return 1;
  }
  return 0;
}
