// SPDX-License-Identifier: BSD-3-Clause
// Uses the installed library: a sampled cube must be one component covering every point, and
// every point must be visible from its centre.
#include <pcl_astar/epsilon_visibility.h>
#include <pcl_astar/star_decomposition.h>

#include <cmath>
#include <cstdio>
#include <random>

int
main()
{
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  // Faces of the unit cube [0,1]^3, outward normals.
  for (int face = 0; face < 6; ++face)
    for (int k = 0; k < 500; ++k) {
      pcl::PointNormal p;
      const int axis = face / 2;
      const float side = face % 2 ? 1.f : 0.f;
      float c[3] = {u(rng), u(rng), u(rng)};
      c[axis] = side;
      p.x = c[0];
      p.y = c[1];
      p.z = c[2];
      float n[3] = {0, 0, 0};
      n[axis] = face % 2 ? 1.f : -1.f;
      p.normal_x = n[0];
      p.normal_y = n[1];
      p.normal_z = n[2];
      cloud->push_back(p);
    }
  pcl::StarDecomposition<pcl::PointNormal> astar;
  astar.setInputCloud(cloud);
  std::vector<pcl::PointIndices> components;
  astar.extract(components);
  pcl::EpsilonVisibility<pcl::PointNormal> vis;
  vis.setInputCloud(cloud);
  vis.setViewPoint(0.5f, 0.5f, 0.5f);
  pcl::Indices visible;
  vis.filter(visible);
  std::printf("consumer: %zu component(s), coverage %.3f, %zu of %zu visible from the centre\n",
              components.size(), astar.getCoverageReached(), visible.size(), cloud->size());
  return components.size() == 1 && astar.getCoverageReached() == 1.0 &&
                 visible.size() == cloud->size()
             ? 0
             : 1;
}
