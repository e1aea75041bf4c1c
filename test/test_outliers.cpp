/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * pcl_astar::findOutliers on plain arrays: uniform outliers in the bounding box of sampled
 * surfaces are found and the surfaces kept, a clean surface whose density varies 10:1 keeps
 * every point, small clusters far from everything are found, the clean shared models keep
 * (nearly) every vertex, and the result does not depend on the point order or the threads.
 */
#include "shapes.h"

#include <pcl_astar/io/mesh_io.h>
#include <pcl_astar/outliers.h>

#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <random>
#include <string>
#include <vector>

namespace {

using pcl_astar::findOutliers;
using pcl_astar::OutlierReport;
using pcl_astar::test::Samples;

/** \a s with \a count points drawn uniformly in its bounding box appended (its last points). */
Samples
withUniformOutliers(Samples s, std::size_t count, unsigned seed)
{
  const int d = s.dim;
  std::vector<double> lo(d, HUGE_VAL), hi(d, -HUGE_VAL);
  for (std::size_t i = 0; i < s.size(); ++i)
    for (int j = 0; j < d; ++j) {
      lo[j] = std::min(lo[j], static_cast<double>(s.pos[d * i + j]));
      hi[j] = std::max(hi[j], static_cast<double>(s.pos[d * i + j]));
    }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double zero[3] = {0, 0, 0};
  for (std::size_t k = 0; k < count; ++k) {
    double p[3];
    for (int j = 0; j < d; ++j)
      p[j] = lo[j] + u(rng) * (hi[j] - lo[j]);
    s.add(p, zero);
  }
  return s;
}

struct Found {
  std::size_t outliers = 0; ///< of the appended points, flagged
  std::size_t surface = 0;  ///< of the surface's points, flagged
};

Found
countFound(const std::vector<std::uint8_t>& flag, std::size_t surface_points)
{
  Found f;
  for (std::size_t i = 0; i < flag.size(); ++i)
    (i < surface_points ? f.surface : f.outliers) += flag[i];
  return f;
}

/** 20,000 samples of \a surface and 1% of outliers in its box: at least \a percent of them
 * found, at most 0.1% of the surface. The outliers missed lie within about a third of the
 * spacing of the surface. */
void
expectUniformOutliersFound(const char* name, const Samples& surface, std::size_t percent = 95)
{
  const std::size_t extra = surface.size() / 100;
  const Samples s = withUniformOutliers(surface, extra, 7);
  OutlierReport report;
  const auto flag = findOutliers(s.pos.data(), s.size(), s.dim, {}, &report);
  const Found f = countFound(flag, surface.size());
  std::printf("[ info ] %s: %zu of %zu outliers found (%.1f%%), %zu of %zu surface points "
              "(%zu sparse, %zu off the surface), %.3f s\n",
              name, f.outliers, extra, 100.0 * f.outliers / extra, f.surface, surface.size(),
              report.sparse, report.off_surface, report.seconds);
  EXPECT_TRUE(report.ran);
  EXPECT_GE(f.outliers, extra * percent / 100) << name;
  EXPECT_LE(f.surface, surface.size() / 1000) << name;
  EXPECT_EQ(report.found, f.outliers + f.surface);
}

TEST(Outliers, UniformOutliersInTheBoxOfASphereTorusAndBoxAreFound)
{
  using namespace pcl_astar::test;
  expectUniformOutliersFound("sphere", sampleSphere(3, 20000, 1.0, 1));
  expectUniformOutliersFound("torus", sampleTorus(20000, 1.0, 0.3, 2));
  expectUniformOutliersFound("box", sampleBoxUnion({Box{{0, 0, 0}, {2, 1, 0.5}}}, 20000, 3));
  // The L's inner edge and corners take more of the outliers close to a face (93.1%).
  expectUniformOutliersFound("L", sampleBoxUnion(lShape(), 20000, 4), 90);
  expectUniformOutliersFound("circle (2D)", sampleSphere(2, 20000, 1.0, 5));
}

/** The sphere sampled with a density that grows smoothly tenfold from its south pole to its
 * north pole. */
Samples
sphereOfVaryingDensity(std::size_t n, unsigned seed)
{
  const Samples dense = pcl_astar::test::sampleSphere(3, 4 * n, 1.0, seed);
  std::mt19937 rng(seed + 1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Samples s;
  for (std::size_t i = 0; i < dense.size() && s.size() < n; ++i) {
    const double z = dense.pos[3 * i + 2], keep = 0.1 + 0.9 * (z + 1.0) / 2.0;
    if (u(rng) < keep) {
      const double p[3] = {dense.pos[3 * i], dense.pos[3 * i + 1], z};
      const double nrm[3] = {dense.nrm[3 * i], dense.nrm[3 * i + 1], dense.nrm[3 * i + 2]};
      s.add(p, nrm);
    }
  }
  return s;
}

TEST(Outliers, ACleanSurfaceWhoseDensityVariesTenfoldKeepsEveryPoint)
{
  const Samples s = sphereOfVaryingDensity(20000, 11);
  OutlierReport report;
  findOutliers(s.pos.data(), s.size(), 3, {}, &report);
  std::printf("[ info ] density 10:1 sphere: %zu of %zu points flagged\n", report.found, s.size());
  EXPECT_EQ(report.found, 0u);
  // 2D: a circle whose density varies tenfold along it.
  const Samples c = pcl_astar::test::sampleSphere(2, 40000, 1.0, 12);
  Samples varying;
  varying.dim = 2;
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t i = 0; i < c.size(); ++i)
    if (u(rng) < 0.1 + 0.9 * (c.pos[2 * i + 1] + 1.0) / 2.0) {
      const double p[2] = {c.pos[2 * i], c.pos[2 * i + 1]}, nrm[2] = {c.nrm[2 * i], c.nrm[2 * i + 1]};
      varying.add(p, nrm);
    }
  findOutliers(varying.pos.data(), varying.size(), 2, {}, &report);
  std::printf("[ info ] density 10:1 circle: %zu of %zu points flagged\n", report.found,
              varying.size());
  EXPECT_EQ(report.found, 0u);
}

TEST(Outliers, SmallClustersFarFromEverythingAreFound)
{
  Samples s = pcl_astar::test::sampleSphere(3, 20000, 1.0, 21);
  const std::size_t surface = s.size();
  const double zero[3] = {0, 0, 0};
  // A pair, then clusters of 3, 4 and 5 points within 0.01 of each other (the sphere's
  // spacing is about 0.025), at 0.2 to 0.5 from the sphere, inside and outside it.
  const double centres[][3] = {{1.3, 0, 0}, {0, 0.6, 0}, {0, 0, -1.5}, {0.35, 0.35, 0.35}};
  std::size_t added = 0;
  for (int c = 0; c < 4; ++c)
    for (int k = 0; k < c + 2; ++k) {
      const double p[3] = {centres[c][0] + 0.01 * k, centres[c][1] + 0.004 * k * k,
                           centres[c][2] - 0.006 * k};
      s.add(p, zero);
      ++added;
    }
  const auto flag = findOutliers(s.pos.data(), s.size(), 3);
  const Found f = countFound(flag, surface);
  EXPECT_EQ(f.outliers, added);
  EXPECT_EQ(f.surface, 0u);
  // A point repeated five times is one position, far from everything: found, every copy.
  Samples copies = pcl_astar::test::sampleSphere(3, 5000, 1.0, 22);
  const double far[3] = {0, 0, 2};
  for (int k = 0; k < 5; ++k)
    copies.add(far, zero);
  const auto flag2 = findOutliers(copies.pos.data(), copies.size(), 3);
  EXPECT_EQ(countFound(flag2, 5000).outliers, 5u);
}

TEST(Outliers, TheResultDoesNotDependOnThePointOrderOrTheThreads)
{
  const Samples s = withUniformOutliers(pcl_astar::test::sampleTorus(20000, 1.0, 0.3, 31), 200, 32);
  pcl_astar::OutlierOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const auto flag = findOutliers(s.pos.data(), s.size(), 3, one);
  EXPECT_EQ(findOutliers(s.pos.data(), s.size(), 3, two), flag);
  std::vector<std::size_t> order(s.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::shuffle(order.begin(), order.end(), std::mt19937(33));
  std::vector<float> shuffled(s.pos.size());
  for (std::size_t t = 0; t < order.size(); ++t)
    std::copy_n(s.pos.begin() + 3 * order[t], 3, shuffled.begin() + 3 * t);
  const auto flag_shuffled = findOutliers(shuffled.data(), s.size(), 3, two);
  std::size_t differ = 0;
  for (std::size_t t = 0; t < order.size(); ++t)
    differ += flag_shuffled[t] != flag[order[t]];
  EXPECT_EQ(differ, 0u);
}

TEST(Outliers, StridedPointsAndNonFinitePointsAndSmallClouds)
{
  Samples s = withUniformOutliers(pcl_astar::test::sampleSphere(3, 5000, 1.0, 41), 50, 42);
  pcl::PointCloud<pcl::PointNormal> cloud;
  for (std::size_t i = 0; i < s.size(); ++i) {
    pcl::PointNormal q;
    q.x = s.pos[3 * i];
    q.y = s.pos[3 * i + 1];
    q.z = s.pos[3 * i + 2];
    cloud.push_back(q);
  }
  cloud[3].x = NAN;
  s.pos[9] = NAN;
  OutlierReport report;
  const auto flag = findOutliers(&cloud[0].x, cloud.size(), 3, {}, &report,
                                 sizeof(pcl::PointNormal) / sizeof(float));
  EXPECT_EQ(flag, findOutliers(s.pos.data(), s.size(), 3));
  EXPECT_EQ(flag[3], 0);
  EXPECT_EQ(report.examined, s.size() - 1);
  // Below min_positions distinct positions, nothing is examined.
  const auto few = findOutliers(s.pos.data(), 99, 3, {}, &report);
  EXPECT_FALSE(report.ran);
  EXPECT_EQ(std::count(few.begin(), few.end(), 1), 0);
  // Far from the origin, float32 rounds the sphere on a lattice of 0.25: not examined.
  std::vector<float> far = s.pos;
  for (float& v : far)
    v += 4e6f;
  const auto rounded = findOutliers(far.data(), s.size(), 3, {}, &report);
  EXPECT_FALSE(report.ran);
  EXPECT_EQ(std::count(rounded.begin(), rounded.end(), 1), 0);
  EXPECT_THROW(findOutliers(s.pos.data(), s.size(), 4), std::invalid_argument);
  pcl_astar::OutlierOptions bad;
  bad.sparse_ratio = 1.0;
  EXPECT_THROW(findOutliers(s.pos.data(), s.size(), 3, bad), std::invalid_argument);
}

/** The vertices of shared model \a name as positions; empty when it is not there. */
std::vector<float>
sharedModelVertices(const std::string& name)
{
  const std::string path = std::string(PCL_ASTAR_SHARED_DATA_DIR) + "/" + name;
  std::vector<float> pos;
  if (!std::ifstream(path))
    return pos;
  pcl::PointCloud<pcl::PointNormal> cloud;
  pcl_astar::MeshReport report;
  std::string error;
  if (!pcl_astar::io::loadMeshAsPoints(path, name.substr(name.rfind('.') + 1), cloud, report, error))
    ADD_FAILURE() << path << ": " << error;
  for (const auto& q : cloud)
    pos.insert(pos.end(), {q.x, q.y, q.z});
  return pos;
}

class CleanSharedModel : public ::testing::TestWithParam<const char*> {};

TEST_P(CleanSharedModel, KeepsNearlyEveryVertex)
{
  const std::vector<float> pos = sharedModelVertices(GetParam());
  if (pos.empty())
    GTEST_SKIP() << GetParam() << " not found under " << PCL_ASTAR_SHARED_DATA_DIR
                 << " (set PCL_ASTAR_SHARED_DATA_DIR)";
  OutlierReport report;
  findOutliers(pos.data(), pos.size() / 3, 3, {}, &report);
  std::printf("[ info ] %s: %zu of %zu vertices flagged (%zu sparse, %zu off the surface), "
              "%.3f s\n",
              GetParam(), report.found, pos.size() / 3, report.sparse, report.off_surface,
              report.seconds);
  // Measured: 0 on each but bunny.ply (2) and horse.obj (7 of 48,485).
  EXPECT_LE(report.found, pos.size() / 3 / 5000);
}

INSTANTIATE_TEST_SUITE_P(Meshes, CleanSharedModel,
                         ::testing::Values("armadillo.obj", "bunny.ply", "bunny_zipper.obj",
                                           "cubes.obj", "david.obj", "fandisk.obj", "horse.obj",
                                           "maxplanck.obj", "skull.obj", "spot.obj", "venus.ply"));

} // namespace
