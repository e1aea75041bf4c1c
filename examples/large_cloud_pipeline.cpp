// SPDX-License-Identifier: BSD-3-Clause
//
// The large-cloud pipeline of pcl_astar_decomp -max-points, in C++ with installed headers:
// subsample, estimate and orient normals on the subsample, carry them to every point,
// decompose the subsample, label every point.
//
//   large_cloud_pipeline cloud.pcd [max_points] [labelled.pcd]
//
// cloud.pcd needs x y z only (its normals, if any, are not used). On 10M points, with
// max_points 200000, this is what docs/benchmarks.md measures for the tool.
#include <pcl_astar/normal_transfer.h>
#include <pcl_astar/outward_normal_estimation.h>
#include <pcl_astar/star_decomposition.h>
#include <pcl_astar/subsample.h>

#include <pcl/common/io.h>
#include <pcl/io/pcd_io.h>

#include <cstdio>
#include <cstdlib>

int
main(int argc, char** argv)
{
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s cloud.pcd [max_points] [labelled.pcd]\n", argv[0]);
    return 2;
  }
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  if (pcl::io::loadPCDFile(argv[1], *cloud) < 0)
    return 1;
  const std::size_t max_points = argc > 2 ? std::strtoul(argv[2], nullptr, 10) : 200000;

  // ---- the pipeline ----
  pcl::StarSubsample<pcl::PointXYZ> sub;                        // 1. a spread subsample
  sub.setInputCloud(cloud);
  sub.setMaxPoints(max_points);
  pcl::IndicesPtr keep(new pcl::Indices);
  sub.filter(*keep);
  pcl::OutwardNormalEstimation<pcl::PointXYZ, pcl::PointNormal> ne; // 2. outward normals
  ne.setInputCloud(cloud);
  ne.setIndices(keep);
  pcl::PointCloud<pcl::PointNormal>::Ptr small(new pcl::PointCloud<pcl::PointNormal>);
  ne.compute(*small);
  pcl::PointCloud<pcl::PointNormal>::Ptr all(new pcl::PointCloud<pcl::PointNormal>);
  pcl::copyPointCloud(*cloud, *all);                           // 3. normals for every point
  pcl_astar::transferNormals(*small, *all);
  pcl::StarDecomposition<pcl::PointNormal> astar;              // 4. decompose the subsample
  astar.setInputCloud(small);
  std::vector<pcl::PointIndices> components;
  astar.extract(components);
  std::vector<std::uint32_t> labels;                           // 5. label every point
  pcl::StarDecomposition<pcl::PointNormal>::LabelReport report; // (points no guard sees get
  if (!astar.labelCloud(all, nullptr, labels, &report))         //  guards of their own)
    return 1;
  // ---- end of the pipeline ----

  std::size_t labelled = 0;
  for (const auto l : labels)
    labelled += l > 0;
  std::printf("%zu points, subsample %zu, %zu components, %zu guards added by the labelling, "
              "%zu points labelled\n",
              cloud->size(), small->size(), components.size(), report.added_guards.size(),
              labelled);
  if (argc > 3) {
    pcl::PointCloud<pcl::PointXYZLNormal> out;
    pcl::copyPointCloud(*all, out);
    for (std::size_t i = 0; i < out.size(); ++i)
      out[i].label = labels[i];
    if (pcl::io::savePCDFileBinary(argv[3], out) < 0)
      return 1;
  }
  return components.empty() || labelled == 0 ? 1 : 0;
}
