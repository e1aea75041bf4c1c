/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Generated samples (shapes.h) as PCL clouds, for the tests of the PCL classes.
 */
#pragma once

#include "shapes.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace pcl_astar {
namespace test {

/** Samples of dimension 2 or 3 as a PointNormal cloud (z = 0 and normal_z = 0 in 2D). */
inline pcl::PointCloud<pcl::PointNormal>::Ptr
toCloud(const Samples& s)
{
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
  for (std::size_t k = 0; k < s.size(); ++k) {
    pcl::PointNormal p;
    p.x = s.pos[s.dim * k];
    p.y = s.pos[s.dim * k + 1];
    p.z = s.dim == 3 ? s.pos[3 * k + 2] : 0.f;
    p.normal_x = s.nrm[s.dim * k];
    p.normal_y = s.nrm[s.dim * k + 1];
    p.normal_z = s.dim == 3 ? s.nrm[3 * k + 2] : 0.f;
    p.curvature = 0.f;
    cloud->push_back(p);
  }
  return cloud;
}

} // namespace test
} // namespace pcl_astar
