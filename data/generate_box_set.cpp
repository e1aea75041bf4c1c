/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Writes the small bundled inputs (fixed seeds, outward normals on the boundary of unions of
 * boxes), run from the project root:
 *   data/box_set.pcd: 6000 samples, a central cube with three arms (star-shaped from the cube's
 *                     centre; the visibility tool's example);
 *   data/comb.pcd:    8000 samples, a bar with three teeth (needs three guards; the
 *                     decomposition's example).
 * Build target: pcl_astar_generate_sample (tests option).
 */
#include "pcl_shapes.h"

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cstdio>

namespace {

int
write(const std::vector<pcl_astar::test::Box>& boxes, std::size_t n, unsigned seed,
      const std::string& out)
{
  const auto all = pcl_astar::test::toCloud(pcl_astar::test::sampleBoxUnion(boxes, n + n / 8, seed));
  pcl::PointCloud<pcl::PointNormal> cloud;
  for (std::size_t k = 0; k < all->size() && cloud.size() < n; ++k)
    cloud.push_back((*all)[k]);
  if (pcl::io::savePCDFileBinaryCompressed(out, cloud) < 0)
    return 1;
  std::printf("wrote %zu points to %s\n", cloud.size(), out.c_str());
  return 0;
}

} // namespace

int
main()
{
  using pcl_astar::test::Box;
  const std::vector<Box> box_set = {Box{{0, 0, 0}, {4, 4, 4}}, Box{{4, 1, 1}, {8, 3, 3}},
                                    Box{{1, 4, 0}, {3, 7, 2}}, Box{{1, 1, 4}, {3, 3, 7}}};
  const std::vector<Box> comb = {Box{{0, 0, 0}, {5, 1, 1}}, Box{{0, 1, 0}, {1, 4, 1}},
                                 Box{{2, 1, 0}, {3, 4, 1}}, Box{{4, 1, 0}, {5, 4, 1}}};
  return write(box_set, 6000, 2024, "data/box_set.pcd") | write(comb, 8000, 7, "data/comb.pcd");
}
