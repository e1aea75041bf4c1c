/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The input policy as a library call (pcl_astar::prepareInput): which normal rule it takes and
 * why, what it refuses, the dimension, the subsample and the normals it gives, checked against
 * shapes whose outward normals are known.
 */
#include "pcl_shapes.h"

#include <pcl_astar/prepare_input.h>
#include <pcl_astar/star_decomposition.h>


#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace pcl_astar;
using Cloud = pcl::PointCloud<pcl::PointNormal>;

namespace {

/** A sphere of radius 1 about the origin (outward normals: the positions). */
Cloud::Ptr
sphere(std::size_t n)
{
  return test::toCloud(test::sampleSphere(3, n, 1.0, 7));
}

InputCloud
inputOf(const Cloud::Ptr& cloud, bool has_normals)
{
  InputCloud in;
  in.points = cloud;
  in.has_normals = has_normals;
  in.name = "the sphere";
  return in;
}

/** The fraction of \a cloud's normals that point away from the origin (outward on a sphere). */
double
outwardFraction(const Cloud& cloud)
{
  std::size_t out = 0;
  for (const auto& p : cloud)
    out += p.x * p.normal_x + p.y * p.normal_y + p.z * p.normal_z > 0.f;
  return static_cast<double>(out) / static_cast<double>(cloud.size());
}

Cloud::Ptr
withoutNormals(Cloud::Ptr cloud)
{
  for (auto& p : *cloud)
    p.normal_x = p.normal_y = p.normal_z = 0.f;
  return cloud;
}

using PrepareInput = pcl_astar::test::QuietConsole;

} // namespace

TEST_F(PrepareInput, GivenOutwardNormalsAreKept)
{
  const auto cloud = sphere(3000);
  const Cloud before = *cloud;
  const PreparedInput p = prepareInput(inputOf(cloud, true), InputOptions{});
  EXPECT_EQ(p.normals, NormalRule::Keep);
  EXPECT_EQ(p.reason, NormalReason::Default);
  EXPECT_EQ(p.dim, 3);
  EXPECT_FALSE(p.subsampled());
  ASSERT_EQ(p.work->size(), before.size());
  for (std::size_t i = 0; i < before.size(); ++i)
    ASSERT_EQ((*p.work)[i].normal_x, before[i].normal_x) << "a kept normal changed";
}

TEST_F(PrepareInput, InwardNormalsAreFlippedByDefaultAndRefusedWhenKept)
{
  const auto cloud = sphere(3000);
  for (auto& p : *cloud) {
    p.normal_x = -p.normal_x;
    p.normal_y = -p.normal_y;
    p.normal_z = -p.normal_z;
  }
  InputOptions keep;
  keep.normals = NormalRule::Keep;
  try {
    prepareInput(inputOf(Cloud::Ptr(new Cloud(*cloud)), true), keep);
    ADD_FAILURE() << "inward normals were kept";
  }
  catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("look inward"), std::string::npos) << e.what();
  }
  const PreparedInput p = prepareInput(inputOf(cloud, true), InputOptions{});
  EXPECT_EQ(p.normals, NormalRule::Flip);
  EXPECT_EQ(p.reason, NormalReason::LookedInward);
  EXPECT_DOUBLE_EQ(outwardFraction(*p.work), 1.0);
}

TEST_F(PrepareInput, MissingNormalsAreEstimatedOutward)
{
  const PreparedInput p = prepareInput(inputOf(withoutNormals(sphere(4000)), false), InputOptions{});
  EXPECT_EQ(p.normals, NormalRule::Estimate);
  EXPECT_EQ(p.reason, NormalReason::NoNormals);
  EXPECT_TRUE(p.estimating);
  EXPECT_TRUE(p.mst_ran);
  EXPECT_TRUE(p.view_checked) << "the automatic rule checks for a single view";
  EXPECT_GE(outwardFraction(*p.work), 0.999);
}

TEST_F(PrepareInput, AnOrganizedCloudWithoutNormalsIsOneViewFromItsSensor)
{
  // The half of the sphere that faces a sensor at (0, 0, 5), as a 2-row organized cloud.
  const auto all = sphere(6000);
  Cloud::Ptr view(new Cloud);
  for (const auto& p : *all)
    if (p.z > 0.3f)
      view->push_back(p);
  view->width = view->size() / 2;
  view->height = 2;
  view->resize(std::size_t(view->width) * 2);
  InputCloud in = inputOf(withoutNormals(view), false);
  in.organized = true;
  in.origin = Eigen::Vector4f(0.f, 0.f, 5.f, 0.f);
  const PreparedInput p = prepareInput(in, InputOptions{});
  EXPECT_EQ(p.normals, NormalRule::Viewpoint);
  EXPECT_EQ(p.reason, NormalReason::Organized);
  EXPECT_FALSE(p.mst_ran);
  std::size_t toward = 0;
  for (const auto& q : *p.work)
    toward += (0.f - q.x) * q.normal_x + (0.f - q.y) * q.normal_y + (5.f - q.z) * q.normal_z > 0.f;
  EXPECT_EQ(toward, p.work->size()) << "every normal faces the sensor";
}

TEST_F(PrepareInput, PlanarCloudsAreTwoDimensional)
{
  const auto circle = test::toCloud(test::sampleSphere(2, 500, 1.0, 3));
  const PreparedInput p = prepareInput(inputOf(circle, true), InputOptions{});
  EXPECT_EQ(p.dim, 2);
  InputOptions three;
  three.dim = 3;
  EXPECT_EQ(prepareInput(inputOf(circle, true), three).dim, 3);
  // Without normals a planar cloud cannot be estimated in 2D.
  try {
    prepareInput(inputOf(withoutNormals(circle), false), InputOptions{});
    ADD_FAILURE() << "normals estimated in 2D";
  }
  catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot be estimated for a 2D"), std::string::npos);
  }
}

TEST_F(PrepareInput, LargeCloudsAreSubsampledAndEveryPointGetsANormal)
{
  InputOptions small;
  small.max_points = 1000;
  const PreparedInput p = prepareInput(inputOf(withoutNormals(sphere(5000)), false), small);
  ASSERT_TRUE(p.subsampled());
  EXPECT_EQ(p.work->size(), 1000u);
  EXPECT_EQ(p.cloud->size(), 5000u);
  EXPECT_EQ(p.nearest_work.size(), 5000u) << "the labelling reuses the nearest subsample points";
  EXPECT_GE(outwardFraction(*p.work), 0.999);
  EXPECT_GE(outwardFraction(*p.cloud), 0.999) << "the normals carried to every point";
}

TEST_F(PrepareInput, WhatCannotBePreparedIsRefusedWithTheReason)
{
  // Points at one position.
  Cloud::Ptr same(new Cloud);
  for (int i = 0; i < 50; ++i) {
    pcl::PointNormal q;
    q.x = q.y = q.z = 1.f;
    q.normal_x = q.normal_y = q.normal_z = 0.f;
    same->push_back(q);
  }
  EXPECT_THROW(prepareInput(inputOf(same, false), InputOptions{}), InputError);
  // A rule that needs given normals, without them.
  InputOptions orient;
  orient.normals = NormalRule::Orient;
  EXPECT_THROW(prepareInput(inputOf(withoutNormals(sphere(500)), false), orient), InputError);
  // A subsample too small to decompose.
  InputOptions voxel;
  voxel.voxel = 100.0;
  EXPECT_THROW(prepareInput(inputOf(sphere(500), true), voxel), InputError);
  // Options out of range.
  const auto refused = [](auto set) {
    InputOptions o;
    set(o);
    EXPECT_THROW(o.validate(), std::invalid_argument);
  };
  refused([](InputOptions& o) { o.normal_k = 2; });
  refused([](InputOptions& o) { o.dim = 4; });
  refused([](InputOptions& o) { o.voxel = std::nan(""); });
  refused([](InputOptions& o) { o.max_points = 50; });
  refused([](InputOptions& o) { o.threads = -1; });
  EXPECT_THROW(prepareInput(InputCloud{}, InputOptions{}), InputError) << "no points";
}

TEST_F(PrepareInput, TheRuleNamesRoundTrip)
{
  for (auto r : {NormalRule::Auto, NormalRule::Keep, NormalRule::Flip, NormalRule::Orient,
                 NormalRule::Estimate, NormalRule::Viewpoint}) {
    NormalRule back = NormalRule::Auto;
    EXPECT_TRUE(fromString(toString(r), back));
    EXPECT_EQ(back, r);
  }
  NormalRule r = NormalRule::Keep;
  EXPECT_FALSE(fromString("inward", r));
  EXPECT_EQ(r, NormalRule::Keep);
}

TEST_F(PrepareInput, ThePreparedSphereNeedsOneGuard)
{
  // From raw points to a decomposition through the library alone: a convex shape, one guard.
  const PreparedInput p = prepareInput(inputOf(withoutNormals(sphere(3000)), false), InputOptions{});
  pcl::StarDecomposition<pcl::PointNormal> astar;
  astar.setInputCloud(p.work);
  astar.setDimension(p.dim);
  std::vector<pcl::PointIndices> components;
  astar.extract(components);
  EXPECT_EQ(components.size(), 1u);
  EXPECT_DOUBLE_EQ(astar.getCoverageReached(), 1.0);
}
