// SPDX-License-Identifier: BSD-3-Clause
//
// Decompose a cloud with outward normals into approximately star-shaped components and print
// each component's guard and size.
//
//   decompose_pcd cloud_with_normals.pcd
#include <pcl_astar/star_decomposition.h>

#include <pcl/io/pcd_io.h>

#include <cstdio>

int
main(int argc, char** argv)
{
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s cloud_with_normals.pcd\n", argv[0]);
    return 2;
  }
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
  if (pcl::io::loadPCDFile(argv[1], *cloud) < 0)
    return 1;

  pcl::StarDecomposition<pcl::PointNormal> astar;
  astar.setInputCloud(cloud);
  astar.setSeed(1); // the same seed gives the same components, whatever the thread count
  std::vector<pcl::PointIndices> components;
  astar.extract(components);
  if (components.empty())
    return 1; // the reason was logged through PCL_ERROR

  const auto guards = astar.getGuards();
  std::printf("epsilon %.3f degrees, %zu components (lower bound %zu), coverage %.1f%%\n",
              astar.getEpsilon() * 180.0 / M_PI, components.size(), astar.getLowerBound(),
              100.0 * astar.getCoverageReached());
  for (std::size_t i = 0; i < components.size(); ++i)
    std::printf("  component %zu: %zu points, guard (%.4f, %.4f, %.4f)\n", i + 1,
                components[i].indices.size(), (*guards)[i].x, (*guards)[i].y, (*guards)[i].z);
  return 0;
}
