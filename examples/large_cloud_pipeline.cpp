// SPDX-License-Identifier: BSD-3-Clause
//
// The large-cloud pipeline of pcl_astar_decomp, in C++ with installed headers: the tool's input
// policy (pcl_astar::prepareInput: a spread subsample, normals estimated and oriented outward on
// it and carried to every point), then the decomposition of the subsample and the labels of
// every point.
//
//   large_cloud_pipeline cloud.pcd [max_points] [labelled.pcd]
//
// cloud.pcd needs x y z only (its normals, if any, are not used). max_points defaults to the
// tool's (pcl_astar::InputOptions::kDefaultMaxPoints, 250,000).
#include <pcl_astar/prepare_input.h>
#include <pcl_astar/star_decomposition.h>

#include <pcl/common/io.h>
#include <pcl/io/pcd_io.h>

#include <cstdio>
#include <cstdlib>
#include <exception>

int
main(int argc, char** argv)
{
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s cloud.pcd [max_points] [labelled.pcd]\n", argv[0]);
    return 2;
  }
  pcl::PointCloud<pcl::PointXYZ> xyz;
  if (pcl::io::loadPCDFile(argv[1], xyz) < 0)
    return 1;

  // ---- the pipeline ----
  pcl_astar::InputCloud in;                                    // 1. the input, without normals
  in.points.reset(new pcl::PointCloud<pcl::PointNormal>);
  pcl::copyPointCloud(xyz, *in.points);
  in.name = argv[1];
  pcl_astar::InputOptions options;                             // 2. the tool's input policy
  options.normals = pcl_astar::NormalRule::Estimate;
  if (argc > 2)
    options.max_points = std::strtoul(argv[2], nullptr, 10);
  pcl_astar::PreparedInput prepared;
  try {
    prepared = pcl_astar::prepareInput(in, options);
  }
  catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  pcl::StarDecomposition<pcl::PointNormal> astar;              // 3. decompose the subsample
  astar.setInputCloud(prepared.work);
  astar.setDimension(prepared.dim);
  std::vector<pcl::PointIndices> components;
  astar.extract(components);
  std::vector<std::uint32_t> labels;                           // 4. label every point
  pcl::StarDecomposition<pcl::PointNormal>::LabelReport report; // (points no guard sees get
  if (!astar.labelCloud(prepared.cloud, nullptr, labels, &report, {}, //  guards of their own)
                        prepared.nearest_work.empty() ? nullptr : &prepared.nearest_work))
    return 1;
  // ---- end of the pipeline ----
  const auto& all = prepared.cloud;
  const auto& small = prepared.work;

  std::size_t labelled = 0;
  for (const auto l : labels)
    labelled += l > 0;
  std::printf("%zu points, subsample %zu, %zu components, %zu guards added by the labelling, "
              "%zu points labelled\n",
              all->size(), small->size(), components.size(), report.added_guards.size(),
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
