/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The same points in another order give the same decomposition: the same guards and, for
 * every point, the same label; with given normals, and with normals estimated by prepareInput.
 */
#include "pcl_shapes.h"

#include <pcl_astar/prepare_input.h>
#include <pcl_astar/star_decomposition.h>

#include <pcl/io/pcd_io.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <random>
#include <tuple>

using Cloud = pcl::PointCloud<pcl::PointNormal>;

namespace {

struct Decomposition {
  std::vector<Eigen::Vector3f> guards;
  std::map<std::tuple<float, float, float>, std::uint32_t> label_at; ///< by position
};

Decomposition
decompose(const Cloud::Ptr& cloud)
{
  pcl::StarDecomposition<pcl::PointNormal> astar;
  astar.setInputCloud(cloud);
  std::vector<pcl::PointIndices> parts;
  astar.extract(parts);
  Decomposition d;
  const auto guards = astar.getGuards(); // (a temporary would end before the loop)
  for (const auto& g : *guards)
    d.guards.push_back(g.getVector3fMap());
  const auto& labels = astar.getLabels();
  for (std::size_t i = 0; i < cloud->size(); ++i)
    d.label_at[{(*cloud)[i].x, (*cloud)[i].y, (*cloud)[i].z}] = labels[i];
  return d;
}

Cloud::Ptr
shuffled(const Cloud& cloud, unsigned seed)
{
  std::vector<std::size_t> order(cloud.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), std::mt19937(seed));
  Cloud::Ptr out(new Cloud);
  for (const auto i : order)
    out->push_back(cloud[i]);
  return out;
}

void
expectSame(const Decomposition& a, const Decomposition& b)
{
  ASSERT_EQ(a.guards.size(), b.guards.size());
  for (std::size_t g = 0; g < a.guards.size(); ++g)
    EXPECT_LT((a.guards[g] - b.guards[g]).norm(), 1e-6f) << "guard " << g;
  ASSERT_EQ(a.label_at.size(), b.label_at.size());
  std::size_t differ = 0;
  for (const auto& [at, label] : a.label_at)
    differ += b.label_at.at(at) != label;
  EXPECT_EQ(differ, 0u) << "of " << a.label_at.size() << " points";
}

/** Normals estimated and oriented by prepareInput, as pcl_astar_decomp does without normals. */
Cloud::Ptr
estimated(const Cloud& positions)
{
  Cloud::Ptr cloud(new Cloud(positions));
  for (auto& p : *cloud)
    p.normal_x = p.normal_y = p.normal_z = 0.f;
  pcl_astar::InputCloud in;
  in.points = cloud;
  return pcl_astar::prepareInput(in, {}).work;
}

using PointOrder = pcl_astar::test::QuietConsole;

} // namespace

TEST_F(PointOrder, ATorusInAnyOrderGivesTheSameDecomposition)
{
  const Cloud::Ptr torus = pcl_astar::test::toCloud(pcl_astar::test::sampleTorus(8000, 1.0, 0.3, 4));
  const Decomposition first = decompose(torus);
  EXPECT_GE(first.guards.size(), 3u);
  for (const unsigned seed : {1u, 2u})
    expectSame(first, decompose(shuffled(*torus, seed)));
}

TEST_F(PointOrder, TheCombInAnyOrderGivesTheSameDecompositionAndBound)
{
  Cloud::Ptr comb(new Cloud);
  ASSERT_EQ(pcl::io::loadPCDFile(std::string(PCL_ASTAR_SOURCE_DIR) + "/data/comb.pcd", *comb), 0);
  pcl::StarDecomposition<pcl::PointNormal> a, b;
  a.setInputCloud(comb);
  b.setInputCloud(shuffled(*comb, 3));
  std::vector<pcl::PointIndices> parts;
  a.extract(parts);
  b.extract(parts);
  EXPECT_EQ(a.getLowerBound(), b.getLowerBound()); // the shuffled comb's bound fell from 2 to 1
  expectSame(decompose(comb), decompose(shuffled(*comb, 3)));
}

TEST_F(PointOrder, EstimatedNormalsDoNotDependOnTheOrder)
{
  const Cloud::Ptr torus = pcl_astar::test::toCloud(pcl_astar::test::sampleTorus(6000, 1.0, 0.3, 9));
  expectSame(decompose(estimated(*torus)), decompose(estimated(*shuffled(*torus, 5))));
}
