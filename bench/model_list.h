/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The shared models of a bench's --models list, loaded as mesh points (vertices, area-weighted
 * face normals), one at a time.
 */
#pragma once

#include <pcl_astar/io/mesh_io.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

namespace pcl_astar {
namespace bench {

/** Calls fn(name, cloud) for each model of the comma-separated \a models under \a data. A model
 * that is missing or unreadable gets a table row saying so instead; returns how many were
 * missing. */
inline int
forEachModel(const std::string& data, const std::string& models,
             const std::function<void(const std::string&, const pcl::PointCloud<pcl::PointNormal>::Ptr&)>& fn)
{
  std::stringstream list(models);
  std::string name;
  int missing = 0;
  while (std::getline(list, name, ',')) {
    const std::string path = data + "/" + name;
    if (!std::ifstream(path)) {
      std::printf("| %s | (not found under %s) |\n", name.c_str(), data.c_str());
      ++missing;
      continue;
    }
    pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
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

} // namespace bench
} // namespace pcl_astar
