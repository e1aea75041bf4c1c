/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Scans as they come: positions with Gaussian noise and no normals, or true normals with a few
 * signs wrong. The default input path (prepareInput's automatic rule, then the decomposition with
 * its defaults, as pcl_astar_decomp runs them) must give the parts of the clean shape: a noisy
 * sphere one guard, a noisy L one (it is star-shaped), a noisy U two, inside; a few flipped signs
 * must not move a guard outside or add guards. The noise level the orientation estimates must be the one added.
 */
#include "pcl_shapes.h"

#include <pcl_astar/prepare_input.h>
#include <pcl_astar/star_decomposition.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace pcl_astar;
using Cloud = pcl::PointCloud<pcl::PointNormal>;

namespace {

/** \a clean with Gaussian noise of \a sigma on each coordinate and no normals (a scan's x y z). */
Cloud::Ptr
noisy(const Cloud& clean, double sigma, unsigned seed)
{
  Cloud::Ptr out(new Cloud(clean));
  std::mt19937 rng(seed);
  std::normal_distribution<float> gauss(0.f, static_cast<float>(sigma));
  for (auto& p : *out) {
    p.x += gauss(rng);
    p.y += gauss(rng);
    p.z += gauss(rng);
    p.normal_x = p.normal_y = p.normal_z = 0.f;
  }
  return out;
}

/** \a clean with the normals of a fraction \a share of its points reversed, at random. */
Cloud::Ptr
flipped(const Cloud& clean, double share, unsigned seed)
{
  Cloud::Ptr out(new Cloud(clean));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (auto& p : *out)
    if (u(rng) < share)
      p.getNormalVector3fMap() *= -1.f;
  return out;
}

PreparedInput
prepare(const Cloud::Ptr& cloud, bool has_normals)
{
  InputCloud in;
  in.points = cloud;
  in.has_normals = has_normals;
  return prepareInput(in, InputOptions{});
}

/** The guards of the default decomposition of \a work. */
std::vector<Eigen::Vector3f>
guardsOf(const Cloud::Ptr& work)
{
  pcl::StarDecomposition<pcl::PointNormal> astar;
  astar.setInputCloud(work);
  std::vector<pcl::PointIndices> parts;
  astar.extract(parts);
  const auto cloud = astar.getGuards();
  std::vector<Eigen::Vector3f> guards;
  for (const auto& g : *cloud)
    guards.push_back(g.getVector3fMap());
  return guards;
}

bool
insideBoxes(const std::vector<test::Box>& boxes, const Eigen::Vector3f& g)
{
  for (const auto& b : boxes)
    if (g[0] > b.lo[0] && g[0] < b.hi[0] && g[1] > b.lo[1] && g[1] < b.hi[1] && g[2] > b.lo[2] &&
        g[2] < b.hi[2])
      return true;
  return false;
}

Cloud::Ptr
sphere()
{
  return test::toCloud(test::sampleSphere(3, 20000, 1.0, 3));
}

/** A U of three unit-deep boxes: no point sees the tops of both arms (the gap between them is
 * outside), so it needs two guards. (An L, two boxes that overlap, is star-shaped: any point
 * of their overlap sees both.) */
std::vector<test::Box>
uShape()
{
  return {test::Box{{0, 0, 0}, {3, 1, 1}}, test::Box{{0, 1, 0}, {1, 3, 1}}, test::Box{{2, 1, 0}, {3, 3, 1}}};
}

/** The diagonals of the unit sphere's box, of the L's and of the U's. */
const double kSphereDiagonal = 2.0 * std::sqrt(3.0), kLDiagonal = 3.0, kUDiagonal = std::sqrt(19.0);

using NoisyScans = test::QuietConsole;

} // namespace

TEST_F(NoisyScans, TheNoiseEstimateIsTheNoiseAdded)
{
  for (const double share : {0.001, 0.002, 0.005}) {
    const double sigma = share * kSphereDiagonal;
    const PreparedInput p = prepare(noisy(*sphere(), sigma, 1), false);
    ASSERT_TRUE(p.mst_ran);
    EXPECT_NEAR(p.orientation.noise, sigma, 0.3 * sigma) << "noise " << share << " of the diagonal";
  }
  // A clean sphere: the estimate is the curvature's offsets, far below the point spacing.
  const PreparedInput clean = prepare(noisy(*sphere(), 0.0, 1), false);
  EXPECT_LT(clean.orientation.noise, 0.05 * std::sqrt(4.0 * M_PI / 20000.0));
}

TEST_F(NoisyScans, ANoisySphereNeedsOneGuard)
{
  // (At 0.5% of the diagonal, 1.5 point spacings, it takes three: docs/robustness.md.)
  for (const double share : {0.001, 0.002}) {
    const PreparedInput p = prepare(noisy(*sphere(), share * kSphereDiagonal, 2), false);
    const auto guards = guardsOf(p.work);
    ASSERT_EQ(guards.size(), 1u) << "noise " << share << " of the diagonal";
    EXPECT_LT(guards[0].norm(), 1.f);
    EXPECT_GT(p.orientation.smoothed, 0u); // noisy: the directions were averaged
  }
}

TEST_F(NoisyScans, ANoisyLNeedsOneGuardAndANoisyUTwo)
{
  const PreparedInput l = prepare(noisy(*test::lShapeCloud(20000, 4), 0.001 * kLDiagonal, 5), false);
  const auto in_l = guardsOf(l.work);
  EXPECT_EQ(in_l.size(), 1u);
  for (const auto& g : in_l)
    EXPECT_TRUE(insideBoxes(test::lShape(), g)) << g.transpose();
  const Cloud::Ptr u = test::toCloud(test::sampleBoxUnion(uShape(), 20000, 4));
  for (const double share : {0.001, 0.002}) {
    const auto in_u = guardsOf(prepare(noisy(*u, share * kUDiagonal, 5), false).work);
    EXPECT_EQ(in_u.size(), 2u) << "U, noise " << share << " of the diagonal";
    for (const auto& g : in_u)
      EXPECT_TRUE(insideBoxes(uShape(), g)) << g.transpose();
  }
}

TEST_F(NoisyScans, CleanEstimatedNormalsAreNotSmoothed)
{
  const PreparedInput p = prepare(noisy(*sphere(), 0.0, 1), false);
  EXPECT_EQ(p.orientation.smoothed, 0u);
  EXPECT_EQ(guardsOf(p.work).size(), 1u);
}

TEST_F(NoisyScans, FlippedSignsKeepEveryGuardInside)
{
  const Cloud::Ptr u = test::toCloud(test::sampleBoxUnion(uShape(), 20000, 6));
  const std::size_t clean = guardsOf(prepare(u, true).work).size();
  ASSERT_EQ(clean, 2u);
  for (const double share : {0.02, 0.05}) {
    const PreparedInput p = prepare(flipped(*u, share, 7), true);
    EXPECT_EQ(p.reason, NormalReason::MixedSigns) << share;
    const auto guards = guardsOf(p.work);
    EXPECT_LE(static_cast<double>(guards.size()), 1.2 * static_cast<double>(clean)) << share;
    for (const auto& g : guards)
      EXPECT_TRUE(insideBoxes(uShape(), g)) << share << ": " << g.transpose();
  }
}

TEST_F(NoisyScans, FlippedSignsOnATorusKeepItsGuards)
{
  const Cloud::Ptr torus = test::toCloud(test::sampleTorus(20000, 1.0, 0.3, 8));
  const std::size_t clean = guardsOf(prepare(torus, true).work).size();
  for (const double share : {0.02, 0.05}) {
    const auto guards = guardsOf(prepare(flipped(*torus, share, 9), true).work);
    EXPECT_LE(static_cast<double>(guards.size()), 1.2 * static_cast<double>(clean)) << share;
    for (const auto& g : guards) { // inside the tube: within 0.3 of the circle of radius 1
      const float radial = std::hypot(g[0], g[1]) - 1.f;
      EXPECT_LT(std::hypot(radial, g[2]), 0.3f) << share << ": " << g.transpose();
    }
  }
}
