/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The PCL contract of pcl::VisibilityFilter: negative mode, removed indices, indices honoured,
 * empty cloud, bad input, separate normals, agreement with the core, under both models; and its
 * former names, pcl::EpsilonVisibility and pcl::DiscVisibility, still the same filter.
 */
#include "pcl_shapes.h"

#include <pcl_astar/core/disc_visibility.h>
#include <pcl_astar/core/neighbours.h>
#include <pcl_astar/epsilon_visibility.h>
#include <pcl_astar/visibility_filter.h>

#include <pcl/exceptions.h>
#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

using pcl_astar::test::kDeg;

namespace {

/** The L, 8000 points unless asked for more or fewer. */
pcl::PointCloud<pcl::PointNormal>::Ptr
lCloud(std::size_t n = 8000)
{
  return pcl_astar::test::lShapeCloud(n, 77);
}

/** The filter on epsilon-visibility (the model whose epsilon and box tree these tests set). */
pcl::Indices
run(const pcl::PointCloud<pcl::PointNormal>::ConstPtr& cloud,
    bool negative = false,
    bool tree = false,
    const pcl::IndicesPtr& indices = nullptr)
{
  pcl::VisibilityFilter<pcl::PointNormal> vis;
  vis.setVisibilityModel(pcl_astar::core::VisibilityModel::Epsilon);
  vis.setInputCloud(cloud);
  if (indices)
    vis.setIndices(indices);
  vis.setViewPoint(1.8f, 0.5f, 0.5f);
  vis.setEpsilon(2.0 * kDeg);
  vis.setNegative(negative);
  vis.setUseBoxTree(tree);
  pcl::Indices out;
  vis.filter(out);
  return out;
}

} // namespace

TEST(VisibilityFilter, KeepsWhatTheCoreSees)
{
  const auto cloud = lCloud();
  const pcl::Indices kept = run(cloud);
  ASSERT_FALSE(kept.empty());
  ASSERT_LT(kept.size(), cloud->size());
  EXPECT_TRUE(std::is_sorted(kept.begin(), kept.end()));
  // Every kept point is in front of the viewpoint (not a back point).
  for (const auto i : kept) {
    const auto& p = (*cloud)[i];
    const double nd = p.normal_x * (p.x - 1.8) + p.normal_y * (p.y - 0.5) + p.normal_z * (p.z - 0.5);
    EXPECT_GE(nd, 0.0);
  }
  EXPECT_EQ(run(cloud, false, true), kept) << "flat scan and box tree must agree";
}

TEST(VisibilityFilter, NegativeIsTheComplement)
{
  const auto cloud = lCloud();
  const pcl::Indices kept = run(cloud), removed = run(cloud, true);
  EXPECT_EQ(kept.size() + removed.size(), cloud->size());
  std::vector<int> seen(cloud->size(), 0);
  for (auto i : kept)
    ++seen[i];
  for (auto i : removed)
    ++seen[i];
  for (int v : seen)
    EXPECT_EQ(v, 1);
}

TEST(VisibilityFilter, RemovedIndicesAndCloudOutput)
{
  const auto cloud = lCloud();
  pcl::VisibilityFilter<pcl::PointNormal> vis(true);
  vis.setInputCloud(cloud);
  vis.setViewPoint(1.8f, 0.5f, 0.5f);
  pcl::Indices kept;
  vis.filter(kept);
  const auto removed = vis.getRemovedIndices();
  EXPECT_EQ(kept.size() + removed->size(), cloud->size());
  pcl::PointCloud<pcl::PointNormal> out;
  vis.filter(out);
  EXPECT_EQ(out.size(), kept.size());
  // keep organized: same size, removed points become NaN.
  vis.setKeepOrganized(true);
  vis.filter(out);
  ASSERT_EQ(out.size(), cloud->size());
  EXPECT_TRUE(std::isnan(out[(*removed)[0]].x));
  EXPECT_EQ(out[kept[0]].x, (*cloud)[kept[0]].x);
}

TEST(VisibilityFilter, IndicesAreHonoured)
{
  const auto cloud = lCloud();
  const pcl::Indices all = run(cloud);
  pcl::IndicesPtr even(new pcl::Indices);
  for (std::size_t i = 0; i < cloud->size(); i += 2)
    even->push_back(static_cast<pcl::index_t>(i));
  const pcl::Indices sub = run(cloud, false, true, even); // box tree
  for (auto i : sub)
    EXPECT_EQ(i % 2, 0);
  // A subset can only see more (fewer occluders), never fewer of its own points.
  std::size_t even_in_all = 0;
  for (auto i : all)
    even_in_all += (i % 2 == 0);
  EXPECT_GE(sub.size(), even_in_all);
  const pcl::Indices sub_neg = run(cloud, true, false, even); // flat scan
  EXPECT_EQ(sub.size() + sub_neg.size(), even->size());
}

TEST(VisibilityFilter, EmptyCloudGivesEmptyOutput)
{
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
  EXPECT_TRUE(run(cloud).empty());
  EXPECT_TRUE(run(cloud, true).empty());
}

TEST(VisibilityFilter, InvalidPointsAreNeverKeptAndCounted)
{
  auto cloud = lCloud(2000);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  (*cloud)[0].x = nan;
  (*cloud)[1].normal_x = (*cloud)[1].normal_y = (*cloud)[1].normal_z = 0.f;
  (*cloud)[2].normal_y = std::numeric_limits<float>::infinity();
  (*cloud)[3].z = -std::numeric_limits<float>::infinity();
  // A non-unit normal is normalised, not dropped.
  (*cloud)[4].normal_x *= 5.f;
  (*cloud)[4].normal_y *= 5.f;
  (*cloud)[4].normal_z *= 5.f;
  for (bool negative : {false, true}) {
    pcl::VisibilityFilter<pcl::PointNormal> vis(true);
    vis.setInputCloud(cloud);
    vis.setViewPoint(0.5f, 0.5f, 0.5f); // sees every valid point of the L
    vis.setNegative(negative);
    pcl::Indices out;
    vis.filter(out);
    EXPECT_EQ(vis.getNumInvalidPoints(), 4u);
    EXPECT_EQ(vis.getNumRenormalised(), 1u);
    for (auto i : out)
      EXPECT_GE(i, 4);
    if (!negative) {
      EXPECT_EQ(out.size(), cloud->size() - 4);
    }
    else {
      EXPECT_TRUE(out.empty());
      EXPECT_EQ(vis.getRemovedIndices()->size(), cloud->size());
    }
  }
}

TEST(VisibilityFilter, SeparateNormals)
{
  const auto with = lCloud(3000);
  const pcl_astar::test::SplitCloud split(*with);
  const auto& normals = split.normals;
  pcl::VisibilityFilter<pcl::PointXYZ, pcl::Normal> vis;
  vis.setVisibilityModel(pcl_astar::core::VisibilityModel::Epsilon); // as run()
  vis.setInputCloud(split.xyz);
  vis.setViewPoint(1.8f, 0.5f, 0.5f);
  pcl::Indices out;
  vis.filter(out);
  EXPECT_TRUE(out.empty()) << "no normals set: empty output and a PCL_ERROR";
  vis.setInputNormals(normals);
  vis.filter(out);
  EXPECT_EQ(out, run(with));
  // Normals of the wrong size: empty output, no crash.
  pcl::PointCloud<pcl::Normal>::Ptr short_normals(new pcl::PointCloud<pcl::Normal>(*normals));
  short_normals->resize(10);
  vis.setInputNormals(short_normals);
  vis.filter(out);
  EXPECT_TRUE(out.empty());
}

TEST(VisibilityFilter, NonsenseParametersThrow)
{
  pcl::VisibilityFilter<pcl::PointNormal> vis;
  EXPECT_THROW(vis.setEpsilon(0.0), pcl::PCLException);
  EXPECT_THROW(vis.setEpsilon(-1.0), pcl::PCLException);
  EXPECT_THROW(vis.setEpsilon(2.0), pcl::PCLException);
  EXPECT_THROW(vis.setEpsilon(std::nan("")), pcl::PCLException);
  EXPECT_NO_THROW(vis.setEpsilon(M_PI / 2.0));
  EXPECT_THROW(vis.setViewPoint(0.f, std::numeric_limits<float>::quiet_NaN(), 0.f),
               pcl::PCLException);
  EXPECT_THROW(vis.setViewPoint(std::numeric_limits<float>::infinity(), 0.f, 0.f),
               pcl::PCLException);
  EXPECT_THROW(vis.setLeafSize(0), pcl::PCLException);
  // A rejected value leaves the previous one in place.
  EXPECT_DOUBLE_EQ(vis.getEpsilon(), M_PI / 2.0);
}

TEST(VisibilityFilter, OtherPointTypes)
{
  const auto base = lCloud(3000);
  pcl::PointCloud<pcl::PointXYZRGBNormal>::Ptr rgb(new pcl::PointCloud<pcl::PointXYZRGBNormal>);
  pcl::copyPointCloud(*base, *rgb);
  pcl::VisibilityFilter<pcl::PointXYZRGBNormal> vis;
  vis.setVisibilityModel(pcl_astar::core::VisibilityModel::Epsilon); // as run()
  vis.setInputCloud(rgb);
  vis.setViewPoint(1.8f, 0.5f, 0.5f);
  vis.setEpsilon(2.0 * kDeg);
  pcl::Indices out;
  vis.filter(out);
  EXPECT_EQ(out, run(base));
}

TEST(VisibilityFilterDisc, KeepsWhatTheCoreDiscQuerySeesAndHonoursTheFilterContract)
{
  const auto cloud = lCloud();
  pcl::VisibilityFilter<pcl::PointNormal> vis(true);
  vis.setVisibilityModel(pcl_astar::core::VisibilityModel::Disc);
  EXPECT_EQ(vis.getVisibilityModel(), pcl_astar::core::VisibilityModel::Disc);
  vis.setInputCloud(cloud);
  vis.setViewPoint(1.8f, 0.5f, 0.5f);
  pcl::Indices kept;
  vis.filter(kept);
  // The same set as the core's disc query on the same points.
  const std::vector<float> pos = pcl_astar::test::flat(*cloud, false), nrm = pcl_astar::test::flat(*cloud, true);
  const pcl_astar::core::PointData<3> data(pos.data(), nrm.data(), cloud->size(), true);
  const pcl_astar::core::DiscModel<3> discs(data, pcl_astar::core::nearestNeighbours(data, 8));
  pcl_astar::core::DiscVisibilityQuery<3> q(discs);
  const double x[3] = {1.8, 0.5, 0.5};
  q.compute(x);
  const auto expect = q.visibleIndices();
  ASSERT_EQ(kept.size(), expect.size());
  for (std::size_t i = 0; i < kept.size(); ++i)
    EXPECT_EQ(static_cast<std::uint32_t>(kept[i]), expect[i]);
  // From inside the L's long arm, the short arm's far wall is hidden: some points removed.
  EXPECT_LT(kept.size(), cloud->size());
  EXPECT_EQ(kept.size() + vis.getRemovedIndices()->size(), cloud->size());
  // Negative mode: the complement.
  vis.setNegative(true);
  pcl::Indices hidden;
  vis.filter(hidden);
  EXPECT_EQ(hidden.size() + kept.size(), cloud->size());
  EXPECT_THROW(vis.setDiscScale(-1.0), pcl::PCLException);
  EXPECT_THROW(vis.setDiscNearFront(-1.0), pcl::PCLException);
  EXPECT_THROW(vis.setDiscNearFront(std::numeric_limits<double>::infinity()), pcl::PCLException);
  EXPECT_THROW(vis.setDiscScale(std::nan("")), pcl::PCLException);
  // The pixel-centre test, asked of the filter, is the core's with subpixel off; the default
  // is the core's default (on).
  EXPECT_TRUE(vis.getDiscSubpixel());
  vis.setNegative(false);
  vis.setDiscSubpixel(false);
  pcl::Indices centre;
  vis.filter(centre);
  pcl_astar::core::DiscModel<3> off(data, pcl_astar::core::nearestNeighbours(data, 8));
  off.setSubpixel(false);
  pcl_astar::core::DiscVisibilityQuery<3> q_off(off);
  q_off.compute(x);
  const auto expect_off = q_off.visibleIndices();
  ASSERT_EQ(centre.size(), expect_off.size());
  for (std::size_t i = 0; i < centre.size(); ++i)
    EXPECT_EQ(static_cast<std::uint32_t>(centre[i]), expect_off[i]);
  // The default model is disc visibility.
  pcl::VisibilityFilter<pcl::PointNormal> disc;
  EXPECT_EQ(disc.getVisibilityModel(), pcl_astar::core::VisibilityModel::Disc);
}

// The former names, deprecated for one release, must still compile and give what they gave:
// EpsilonVisibility a VisibilityFilter that starts on epsilon-visibility (as that name always
// did; VisibilityFilter starts on discs), DiscVisibility one that starts on discs. Their deprecation warnings are what users see; here
// they are silenced.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
namespace {

/** The L of lCloud() filtered by \a vis from (1.8, 0.5, 0.5). */
pcl::Indices
filteredL(pcl::VisibilityFilter<pcl::PointNormal>& vis, bool negative)
{
  static const auto cloud = lCloud();
  vis.setInputCloud(cloud);
  vis.setViewPoint(1.8f, 0.5f, 0.5f);
  vis.setNegative(negative);
  pcl::Indices out;
  vis.filter(out);
  return out;
}

} // namespace

TEST(VisibilityFilterFormerNames, CompileAndGiveTheSameResults)
{
  static_assert(std::is_base_of_v<pcl::VisibilityFilter<pcl::PointNormal>,
                                  pcl::EpsilonVisibility<pcl::PointNormal>>);
  static_assert(std::is_base_of_v<pcl::VisibilityFilter<pcl::PointXYZ, pcl::Normal>,
                                  pcl::EpsilonVisibility<pcl::PointXYZ, pcl::Normal>>);
  static_assert(std::is_base_of_v<pcl::VisibilityFilter<pcl::PointNormal>,
                                  pcl::DiscVisibility<pcl::PointNormal>>);
  for (const bool negative : {false, true}) {
    // The old epsilon name and the new filter on epsilon-visibility.
    pcl::EpsilonVisibility<pcl::PointNormal> old_eps(true);
    pcl::VisibilityFilter<pcl::PointNormal> new_eps(true);
    new_eps.setVisibilityModel(pcl_astar::core::VisibilityModel::Epsilon);
    EXPECT_EQ(old_eps.getVisibilityModel(), pcl_astar::core::VisibilityModel::Epsilon);
    const pcl::Indices eps_kept = filteredL(old_eps, negative);
    EXPECT_FALSE(eps_kept.empty());
    EXPECT_EQ(eps_kept, filteredL(new_eps, negative));
    EXPECT_EQ(*old_eps.getRemovedIndices(), *new_eps.getRemovedIndices());
    // The old disc name and the new filter with its defaults (discs).
    pcl::DiscVisibility<pcl::PointNormal> old_disc(true);
    pcl::VisibilityFilter<pcl::PointNormal> new_disc(true);
    EXPECT_EQ(new_disc.getVisibilityModel(), pcl_astar::core::VisibilityModel::Disc);
    EXPECT_EQ(old_disc.getVisibilityModel(), pcl_astar::core::VisibilityModel::Disc);
    EXPECT_EQ(old_disc.getDiscNearFront(), new_disc.getDiscNearFront());
    EXPECT_EQ(old_disc.getDiscSubpixel(), new_disc.getDiscSubpixel());
    EXPECT_EQ(old_disc.getDiscScale(), new_disc.getDiscScale());
    const pcl::Indices disc_kept = filteredL(old_disc, negative);
    EXPECT_FALSE(disc_kept.empty());
    EXPECT_EQ(disc_kept, filteredL(new_disc, negative));
    EXPECT_EQ(*old_disc.getRemovedIndices(), *new_disc.getRemovedIndices());
    EXPECT_NE(disc_kept, eps_kept) << "the two models differ on the L: the test tells them apart";
  }
}

TEST(VisibilityFilterFormerNames, KeepTheirOwnNamesInMessages)
{
  const auto message = [](auto&& vis) {
    try {
      vis.setDiscScale(-1.0);
    }
    catch (const pcl::PCLException& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(pcl::EpsilonVisibility<pcl::PointNormal>()).find("[pcl::EpsilonVisibility::"),
            std::string::npos);
  EXPECT_NE(message(pcl::DiscVisibility<pcl::PointNormal>()).find("[pcl::DiscVisibility::"),
            std::string::npos);
}

TEST(VisibilityFilterFormerNames, TakeSeparateNormalsAndKeepTheirInstantiation)
{
  const pcl_astar::test::SplitCloud split(*lCloud());
  pcl::DiscVisibility<pcl::PointXYZ, pcl::Normal> old_split;
  old_split.setInputCloud(split.xyz);
  old_split.setInputNormals(split.normals);
  old_split.setViewPoint(1.8f, 0.5f, 0.5f);
  pcl::Indices split_kept;
  old_split.filter(split_kept);
  pcl::VisibilityFilter<pcl::PointNormal> whole;
  whole.setVisibilityModel(pcl_astar::core::VisibilityModel::Disc);
  EXPECT_EQ(split_kept, filteredL(whole, false));
  // The former instantiation of the library still links: a pointer of the old type.
  pcl::EpsilonVisibility<pcl::PointXYZRGBNormal>::Ptr ptr(
      new pcl::EpsilonVisibility<pcl::PointXYZRGBNormal>);
  EXPECT_EQ(ptr->getVisibilityModel(), pcl_astar::core::VisibilityModel::Epsilon);
}
#pragma GCC diagnostic pop
