/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Writes data/box_set.pcd, the small bundled input: 6000 samples (fixed seed) with outward
 * normals on the boundary of four boxes: a central cube with three arms.
 * Build target: pcl_astar_generate_sample (tests option), run from the project root.
 */
#include "shapes.h"

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cstdio>

int
main(int argc, char** argv)
{
  using pcl_astar::test::Box;
  const std::vector<Box> boxes = {Box{{0, 0, 0}, {4, 4, 4}}, Box{{4, 1, 1}, {8, 3, 3}},
                                  Box{{1, 4, 0}, {3, 7, 2}}, Box{{1, 1, 4}, {3, 3, 7}}};
  const auto s = pcl_astar::test::sampleBoxUnion(boxes, 6800, 2024);
  pcl::PointCloud<pcl::PointNormal> cloud;
  for (std::size_t k = 0; k < s.size() && cloud.size() < 6000; ++k) {
    pcl::PointNormal p;
    p.x = s.pos[3 * k];
    p.y = s.pos[3 * k + 1];
    p.z = s.pos[3 * k + 2];
    p.normal_x = s.nrm[3 * k];
    p.normal_y = s.nrm[3 * k + 1];
    p.normal_z = s.nrm[3 * k + 2];
    p.curvature = 0.f;
    cloud.push_back(p);
  }
  const std::string out = argc > 1 ? argv[1] : "data/box_set.pcd";
  if (pcl::io::savePCDFileBinaryCompressed(out, cloud) < 0)
    return 1;
  std::printf("wrote %zu points to %s\n", cloud.size(), out.c_str());
  return 0;
}
