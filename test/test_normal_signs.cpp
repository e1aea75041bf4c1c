/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Normals as PCL's own tools write them: pcl_normal_estimation turns PCA normals toward the
 * origin, MLS leaves their signs as they fall. prepareInput's default rule must see that their
 * signs disagree and orient them (as -normals orient does), keep normals whose signs agree,
 * flip them only when they agree and all point inward, and keep given normals when a sensor is
 * given without -normals viewpoint. The torus (R 1, r 0.3) is the test: its hole holds the
 * origin, so normals toward the origin are right on the inner half and wrong on the outer.
 */
#include "pcl_shapes.h"

#include <pcl_astar/prepare_input.h>
#include <pcl_astar/star_decomposition.h>

#include <pcl/features/normal_3d.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace pcl_astar;
using Cloud = pcl::PointCloud<pcl::PointNormal>;

namespace {

Cloud::Ptr
torus()
{
  return test::toCloud(test::sampleTorus(8000, 1.0, 0.3, 11));
}

/** The true outward normal of the torus at \a p. */
Eigen::Vector3f
torusNormal(const pcl::PointNormal& p)
{
  const Eigen::Vector2f radial = Eigen::Vector2f(p.x, p.y).normalized();
  return (Eigen::Vector3f(p.x, p.y, p.z) - Eigen::Vector3f(radial[0], radial[1], 0.f))
      .normalized();
}

/** Fraction of the normals within 90 degrees of the torus's outward normal. */
double
outwardFraction(const Cloud& cloud)
{
  std::size_t out = 0;
  for (const auto& p : cloud)
    out += torusNormal(p).dot(p.getNormalVector3fMap()) > 0.f;
  return static_cast<double>(out) / static_cast<double>(cloud.size());
}

/** PCA normals turned toward the origin, as pcl_normal_estimation writes them. */
Cloud::Ptr
pcaTowardOrigin(const Cloud& in)
{
  Cloud::Ptr cloud(new Cloud(in));
  pcl::NormalEstimation<pcl::PointNormal, pcl::Normal> ne;
  ne.setInputCloud(cloud);
  ne.setKSearch(16);
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals); // viewpoint (0, 0, 0): PCL's default
  for (std::size_t i = 0; i < cloud->size(); ++i)
    (*cloud)[i].getNormalVector3fMap() = normals[i].getNormalVector3fMap();
  return cloud;
}

/** The true normals, each reversed with probability 1/2 (unoriented, as MLS leaves them). */
Cloud::Ptr
randomSigns(const Cloud& in)
{
  Cloud::Ptr cloud(new Cloud(in));
  std::mt19937 rng(5);
  for (auto& p : *cloud)
    if (rng() & 1u)
      p.getNormalVector3fMap() *= -1.f;
  return cloud;
}

/** The margin rule alone (prepare_input.cpp: at least 0.1% of all pairs fixed by orienting). */
bool
signsMixedByMargin(const OrientationReport& c)
{
  return c.inputDisagreement() >= c.disagreement() + 0.001;
}

PreparedInput
prepare(const Cloud::Ptr& cloud, InputOptions options = {})
{
  InputCloud in;
  in.points = cloud;
  in.has_normals = true;
  in.name = "the torus";
  return prepareInput(in, options);
}

std::size_t
guardCount(const Cloud::Ptr& cloud)
{
  pcl::StarDecomposition<pcl::PointNormal> astar;
  astar.setInputCloud(cloud);
  std::vector<pcl::PointIndices> parts;
  astar.extract(parts);
  return astar.getGuards()->size();
}

using NormalSigns = pcl_astar::test::QuietConsole;

} // namespace

TEST_F(NormalSigns, TrueNormalsAreCheckedAndKeptUnchanged)
{
  const Cloud::Ptr cloud = torus();
  const Cloud before = *cloud;
  const PreparedInput p = prepare(cloud);
  EXPECT_TRUE(p.sign_checked);
  EXPECT_EQ(p.normals, NormalRule::Keep);
  EXPECT_EQ(p.reason, NormalReason::Default);
  EXPECT_LT(p.sign_check.inputDisagreement(), 0.001);
  for (std::size_t i = 0; i < cloud->size(); ++i)
    ASSERT_EQ((*p.cloud)[i].normal_x, before[i].normal_x) << "point " << i;
}

TEST_F(NormalSigns, NormalsTowardTheOriginAreOriented)
{
  const Cloud::Ptr cloud = pcaTowardOrigin(*torus());
  ASSERT_LT(outwardFraction(*cloud), 0.9); // the outer half points into the tube
  ASSERT_GT(outwardFraction(*cloud), 0.1);
  const PreparedInput p = prepare(cloud);
  EXPECT_EQ(p.normals, NormalRule::Orient);
  EXPECT_EQ(p.reason, NormalReason::MixedSigns);
  EXPECT_GT(p.sign_check.inputDisagreement(), 2.0 * p.sign_check.disagreement());
  EXPECT_GT(outwardFraction(*p.cloud), 0.99);
}

TEST_F(NormalSigns, UnorientedNormalsAreOriented)
{
  const Cloud::Ptr cloud = randomSigns(*torus());
  const PreparedInput p = prepare(cloud);
  EXPECT_EQ(p.reason, NormalReason::MixedSigns);
  EXPECT_GT(p.sign_check.inputDisagreement(), 0.3);
  EXPECT_GT(outwardFraction(*p.cloud), 0.99);
}

TEST_F(NormalSigns, MixedSignsGiveTheGuardsOfOrient)
{
  // A torus needs several guards; the normals toward the origin once gave one, in the hole.
  InputOptions orient;
  orient.normals = NormalRule::Orient;
  const std::size_t by_auto = guardCount(prepare(pcaTowardOrigin(*torus())).work);
  const std::size_t by_orient = guardCount(prepare(pcaTowardOrigin(*torus()), orient).work);
  EXPECT_EQ(by_auto, by_orient);
  EXPECT_GE(by_auto, 3u);
}

TEST_F(NormalSigns, ConsistentInwardNormalsAreFlipped)
{
  const Cloud::Ptr cloud = torus();
  for (auto& p : *cloud)
    p.getNormalVector3fMap() *= -1.f;
  const PreparedInput p = prepare(cloud);
  EXPECT_EQ(p.normals, NormalRule::Flip);
  EXPECT_EQ(p.reason, NormalReason::LookedInward);
  EXPECT_GT(outwardFraction(*p.cloud), 0.999);
}

TEST_F(NormalSigns, AViewpointDoesNotTurnGivenNormals)
{
  const Cloud::Ptr cloud = torus();
  InputOptions o;
  o.given_viewpoint = true;
  o.viewpoint = Eigen::Vector3f(1.f, 2.f, 3.f);
  const PreparedInput p = prepare(cloud, o);
  EXPECT_EQ(p.normals, NormalRule::Keep);
  EXPECT_GT(outwardFraction(*p.cloud), 0.999);
  o.normals = NormalRule::Viewpoint; // asked for: turned toward the sensor
  const PreparedInput q = prepare(torus(), o);
  EXPECT_EQ(q.normals, NormalRule::Viewpoint);
  EXPECT_LT(outwardFraction(*q.cloud), 0.9);
}

TEST_F(NormalSigns, TheInsideTestSaysWhereTheGuardsAre)
{
  // Closed: every guard placed inside by the winding number. Open (half the torus): the test
  // does not run, and no guard is counted inside.
  pcl::StarDecomposition<pcl::PointNormal> closed;
  closed.setInputCloud(torus());
  std::vector<pcl::PointIndices> parts;
  closed.extract(parts);
  EXPECT_TRUE(closed.getStatistics().inside_test_ran);
  EXPECT_EQ(closed.getStatistics().guards_inside, closed.getGuards()->size());
  Cloud::Ptr half(new Cloud);
  const Cloud::Ptr whole = torus(); // (a temporary would end before the loop)
  for (const auto& p : *whole)
    if (p.z > 0.f)
      half->push_back(p);
  pcl::StarDecomposition<pcl::PointNormal> open;
  open.setInputCloud(half);
  open.extract(parts);
  EXPECT_FALSE(open.getStatistics().inside_test_ran);
  EXPECT_EQ(open.getStatistics().guards_inside, 0u);
}

TEST_F(NormalSigns, NearlyAllInwardNormalsAreOrientedNotAllFlipped)
{
  // All reversed but three (PCA normals toward a point inside a nearly convex shape, as
  // venus's toward the origin, are inward but at its base): too few disagreeing pairs to call
  // the signs mixed (0.1%), but all reversed the three would end inward (venus then got 1
  // guard instead of the 3 of -normals orient). The orientation's signs are taken instead.
  const Cloud::Ptr cloud = torus();
  for (std::size_t i = 0; i < cloud->size(); ++i)
    if (i % 2667 != 0)
      (*cloud)[i].getNormalVector3fMap() *= -1.f;
  const PreparedInput p = prepare(cloud);
  EXPECT_FALSE(signsMixedByMargin(p.sign_check));
  EXPECT_EQ(p.normals, NormalRule::Orient);
  EXPECT_EQ(outwardFraction(*p.cloud), 1.0);
}
