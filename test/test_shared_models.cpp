/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The default decomposition on real meshes of ../shared/data/models (skipped with a message
 * when that folder is absent): every point lies in its guard's visible set, components are
 * coherent patches, and the coherent labelling never does worse than the paper's rule.
 */
#include <pcl_astar/io/mesh_io.h>
#include <pcl_astar/star_decomposition.h>

#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <string>

namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;

/** The shared model \a name as points with face normals; null when it is not there. */
Cloud::Ptr
sharedModel(const std::string& name)
{
  const std::string path = std::string(PCL_ASTAR_SHARED_DATA_DIR) + "/" + name;
  if (!std::ifstream(path))
    return nullptr;
  Cloud::Ptr cloud(new Cloud);
  pcl_astar::MeshReport report;
  std::string error;
  if (!pcl_astar::io::loadMeshAsPoints(path, name.substr(name.rfind('.') + 1), *cloud, report, error))
    ADD_FAILURE() << path << ": " << error;
  return cloud;
}

struct Decomposition {
  std::vector<pcl::PointIndices> components;
  std::vector<std::vector<int>> visible;
  pcl_astar::StarDecompositionStatistics stats;
};

Decomposition
decompose(const Cloud::Ptr& cloud, std::size_t coherence_sweeps)
{
  pcl::StarDecomposition<pcl::PointNormal> astar;
  astar.setInputCloud(cloud);
  astar.setCoherenceSweeps(coherence_sweeps);
  auto options = astar.getOptions();
  options.lower_bound_samples = 0;
  astar.setOptions(options);
  Decomposition run;
  astar.extract(run.components);
  run.visible = astar.getGuardVisibleSets();
  run.stats = astar.getStatistics();
  return run;
}

class SharedModel : public ::testing::TestWithParam<const char*> {};

TEST_P(SharedModel, CoherentComponentsStaySeenByTheirGuards)
{
  const Cloud::Ptr cloud = sharedModel(GetParam());
  if (!cloud)
    GTEST_SKIP() << GetParam() << " not found under " << PCL_ASTAR_SHARED_DATA_DIR
                 << " (set PCL_ASTAR_SHARED_DATA_DIR)";
  const Decomposition coherent = decompose(cloud, 8), paper = decompose(cloud, 0);
  std::printf("[ info ] %s: %zu guards, coherence %.4f (paper's rule %.4f), %zu labels changed\n",
              GetParam(), coherent.components.size(), coherent.stats.coherence,
              paper.stats.coherence, coherent.stats.relabelled);
  ASSERT_EQ(coherent.components.size(), coherent.visible.size());
  std::size_t labelled = 0;
  for (std::size_t g = 0; g < coherent.components.size(); ++g)
    for (const int i : coherent.components[g].indices) {
      ++labelled;
      EXPECT_TRUE(std::binary_search(coherent.visible[g].begin(), coherent.visible[g].end(), i))
          << "point " << i << " is not in the visible set of its guard " << g;
    }
  EXPECT_EQ(labelled, coherent.stats.covered);
  // Every guard decidedly inside; at most a few points (samples whose normal faces away from all
  // their neighbours', as one of david's) left uncovered for want of a guard decidedly inside.
  EXPECT_EQ(coherent.stats.guards_undecided, 0u);
  EXPECT_EQ(coherent.stats.guards_outside, 0u);
  EXPECT_EQ(coherent.stats.covered + coherent.stats.uncovered_undecided, cloud->size());
  EXPECT_LE(coherent.stats.uncovered_undecided, cloud->size() / 10000);
  // The same guards (and those added for stray pieces), labelled coherently: at least as
  // coherent as the paper's rule, and most points in the main piece of their component.
  EXPECT_EQ(coherent.components.size(), paper.components.size() + coherent.stats.piece_guards);
  EXPECT_GE(coherent.stats.coherence, paper.stats.coherence);
  EXPECT_GE(coherent.stats.coherence, 0.97);
}

// Two models with pockets that the growth alone leaves unreached (david: 14% of its points).
INSTANTIATE_TEST_SUITE_P(Meshes, SharedModel, ::testing::Values("david.obj", "skull.obj"));

} // namespace
