// SPDX-License-Identifier: BSD-3-Clause
// Uses the installed library: a sampled cube must be one component covering every point, and
// every point must be visible from its centre.
#include <pcl_astar/core/decomposition.h>
#include <pcl_astar/epsilon_estimation.h>
#include <pcl_astar/outward_normal_estimation.h>
#include <pcl_astar/star_decomposition.h>
#include <pcl_astar/visibility_filter.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace {

/** 500 random points on each face of the unit cube [0,1]^3, with outward normals. */
pcl::PointCloud<pcl::PointNormal>::Ptr
sampledCube()
{
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0.f, 1.f);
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
  return cloud;
}

/** The usual RGB-D point type links too (an instantiation of the installed library): the cube's
 * points as PointXYZRGBA, normals estimated, decomposed into one component. */
bool
rgbaCubeIsOneComponent(const pcl::PointCloud<pcl::PointNormal>& cloud)
{
  pcl::PointCloud<pcl::PointXYZRGBA>::Ptr rgba(new pcl::PointCloud<pcl::PointXYZRGBA>);
  for (const auto& p : cloud) {
    pcl::PointXYZRGBA q;
    q.x = p.x;
    q.y = p.y;
    q.z = p.z;
    rgba->push_back(q);
  }
  pcl::OutwardNormalEstimation<pcl::PointXYZRGBA, pcl::Normal> ne;
  ne.setInputCloud(rgba);
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  const bool estimated = ne.compute(*normals);
  pcl::StarDecomposition<pcl::PointXYZRGBA, pcl::Normal> rgba_astar;
  rgba_astar.setInputCloud(rgba);
  rgba_astar.setInputNormals(normals);
  std::vector<pcl::PointIndices> rgba_components;
  rgba_astar.extract(rgba_components);
  std::printf("consumer: PointXYZRGBA with estimated normals: %zu component(s)\n",
              rgba_components.size());
  return estimated && rgba_components.size() == 1;
}

} // namespace

int
main()
{
  const auto cloud = sampledCube();
  pcl::StarDecomposition<pcl::PointNormal> astar;
  astar.setInputCloud(cloud);
  std::vector<pcl::PointIndices> components;
  astar.extract(components);
  pcl::VisibilityFilter<pcl::PointNormal> vis;
  vis.setInputCloud(cloud);
  vis.setViewPoint(0.5f, 0.5f, 0.5f);
  pcl::Indices visible;
  vis.filter(visible);
  if (!rgbaCubeIsOneComponent(*cloud))
    return 1;
  // Functions the installed headers declare must be exported (they once were hidden).
  pcl_astar::core::DecompositionOptions options;
  options.validate();
  std::printf("consumer: %s expansion, %s epsilon rule\n",
              pcl_astar::core::toString(pcl_astar::core::Expansion::Limited),
              pcl_astar::toString(pcl_astar::EpsilonRule::Robust));
  std::printf("consumer: %zu component(s), coverage %.3f, %zu of %zu visible from the centre\n",
              components.size(), astar.getCoverageReached(), visible.size(), cloud->size());
  return components.size() == 1 && astar.getCoverageReached() == 1.0 &&
                 visible.size() == cloud->size()
             ? 0
             : 1;
}
