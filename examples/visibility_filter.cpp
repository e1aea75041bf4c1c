// SPDX-License-Identifier: BSD-3-Clause
//
// The points of a cloud with outward normals that are epsilon-visible from a viewpoint
// (Lien 2007, Section 4): a pcl::FilterIndices, like pcl::CropBox.
//
//   visibility_filter cloud_with_normals.pcd x y z [epsilon_degrees]
#include <pcl_astar/visibility_filter.h>

#include <pcl/io/pcd_io.h>

#include <cstdio>
#include <cstdlib>

int
main(int argc, char** argv)
{
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s cloud_with_normals.pcd x y z [epsilon_degrees]\n", argv[0]);
    return 2;
  }
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
  if (pcl::io::loadPCDFile(argv[1], *cloud) < 0)
    return 1;

  pcl::VisibilityFilter<pcl::PointNormal> visibility;
  visibility.setInputCloud(cloud);
  visibility.setViewPoint(std::strtof(argv[2], nullptr), std::strtof(argv[3], nullptr),
                          std::strtof(argv[4], nullptr));
  visibility.setVisibilityModel(pcl_astar::core::VisibilityModel::Epsilon); // the paper's (disc: the default)
  visibility.setEpsilon((argc > 5 ? std::strtod(argv[5], nullptr) : 2.0) * M_PI / 180.0);
  pcl::Indices visible;
  visibility.filter(visible);

  std::printf("%zu of %zu points are epsilon-visible from (%s, %s, %s)\n", visible.size(),
              cloud->size(), argv[2], argv[3], argv[4]);
  return visible.empty() ? 1 : 0;
}
