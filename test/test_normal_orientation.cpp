/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Outward orientation of normals on generated shapes whose outward normals are known.
 */
#include "pcl_shapes.h"
#include "shapes.h"

#include <pcl/exceptions.h>

#include <pcl_astar/normal_orientation.h>
#include <pcl_astar/outward_normal_estimation.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace pcl_astar;
using namespace pcl_astar::test;

namespace {

Samples
translated(Samples s, double dx, double dy, double dz)
{
  for (std::size_t k = 0; k < s.size(); ++k) {
    s.pos[3 * k] += static_cast<float>(dx);
    s.pos[3 * k + 1] += static_cast<float>(dy);
    s.pos[3 * k + 2] += static_cast<float>(dz);
  }
  return s;
}

Samples
joined(Samples a, const Samples& b)
{
  a.pos.insert(a.pos.end(), b.pos.begin(), b.pos.end());
  a.nrm.insert(a.nrm.end(), b.nrm.begin(), b.nrm.end());
  return a;
}

/** A thin plate [0,1] x [0,1] x [0,t] sampled uniformly on its boundary. */
Samples
plate(double t, std::size_t n, unsigned seed)
{
  return sampleBoxUnion({Box{{0, 0, 0}, {1, 1, t}}}, n, seed);
}

/** Fraction of points whose normal has a positive dot with the true one. */
double
agreement(const std::vector<float>& normals, const Samples& truth)
{
  std::size_t good = 0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    double d = 0.0;
    for (int j = 0; j < 3; ++j)
      d += normals[3 * k + j] * truth.nrm[3 * k + j];
    good += d > 0.0;
  }
  return static_cast<double>(good) / static_cast<double>(truth.size());
}

/** Orient the true normals after flipping a random half of them. */
double
orientScrambled(const Samples& s, OrientationReport* report = nullptr, unsigned seed = 3)
{
  std::vector<float> n = s.nrm;
  std::mt19937 rng(seed);
  for (std::size_t k = 0; k < s.size(); ++k)
    if (rng() & 1u)
      for (int j = 0; j < 3; ++j)
        n[3 * k + j] = -n[3 * k + j];
  const OrientationReport r = orientNormals(s.pos, n, 3);
  if (report)
    *report = r;
  return agreement(n, s);
}

/** Estimate normals with PCA (no normals given) and orient them. */
double
estimateAndOrient(const Samples& s, OrientationReport* report = nullptr, int k = 16)
{
  pcl::OutwardNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(positionsCloud(s));
  ne.setKSearch(k);
  pcl::PointCloud<pcl::Normal> out;
  EXPECT_TRUE(ne.compute(out));
  EXPECT_EQ(out.size(), s.size());
  std::vector<float> n(3 * s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    n[3 * i] = out[i].normal_x;
    n[3 * i + 1] = out[i].normal_y;
    n[3 * i + 2] = out[i].normal_z;
  }
  if (report)
    *report = ne.getReport();
  return agreement(n, s);
}

} // namespace

TEST(NormalOrientation, SphereScrambledSignsAllRestored)
{
  const Samples s = sampleSphere(3, 5000, 1.0, 1);
  OrientationReport r;
  EXPECT_EQ(orientScrambled(s, &r), 1.0);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.disagreeing_edges, 0u);
  EXPECT_TRUE(r.trustworthy()) << r.summary();
  EXPECT_GT(r.weakest_sign_vote, 0.99);
}

TEST(NormalOrientation, InwardNormalsAreAllFlipped)
{
  Samples s = sampleSphere(3, 3000, 2.0, 2);
  std::vector<float> inward = s.nrm;
  for (float& v : inward)
    v = -v;
  const OrientationReport r = orientNormals(s.pos, inward, 3);
  EXPECT_EQ(r.flipped, s.size());
  EXPECT_EQ(agreement(inward, s), 1.0);
}

TEST(NormalOrientation, EstimatedOnSphereTorusAndBoxSet)
{
  OrientationReport r;
  EXPECT_GE(estimateAndOrient(sampleSphere(3, 10000, 1.0, 4), &r), 0.999) << r.summary();
  EXPECT_TRUE(r.trustworthy()) << r.summary();
  EXPECT_GE(estimateAndOrient(sampleTorus(20000, 1.0, 0.3, 5), &r), 0.999) << r.summary();
  EXPECT_TRUE(r.trustworthy()) << r.summary();
  // Sharp convex and concave edges: PCA normals are ambiguous within about one spacing of an
  // edge, so a few points there may be wrong; the faces must all be right.
  const Samples boxes = sampleBoxUnion(randomBoxUnion(3, 5, 11), 30000, 6);
  EXPECT_GE(estimateAndOrient(boxes, &r), 0.995) << r.summary();
  // The true normals with random signs: all but a handful at concave corners, where a
  // point's nearest neighbours lie on the perpendicular face at grazing angles.
  EXPECT_GE(orientScrambled(boxes, &r), 0.9995) << r.summary();
}

TEST(NormalOrientation, TwoSeparateSpheresEachOutward)
{
  const Samples s = joined(sampleSphere(3, 4000, 1.0, 7),
                           translated(sampleSphere(3, 2000, 0.5, 8), 4.0, 0.0, 0.0));
  OrientationReport r;
  EXPECT_EQ(orientScrambled(s, &r), 1.0);
  EXPECT_EQ(r.components, 2u);
  EXPECT_GE(estimateAndOrient(s, &r), 0.999);
  EXPECT_EQ(r.components, 2u);
}

TEST(NormalOrientation, NestedSpheresGetTheirOwnSigns)
{
  // A hollow ball: outer sphere outward, inner sphere (a cavity) pointing into the cavity,
  // i.e. toward the centre. Each part is oriented on its own by its hull, so the cavity comes
  // out pointing away from the centre: documented as a limitation (docs/normals.md).
  const Samples outer = sampleSphere(3, 4000, 2.0, 9);
  const Samples inner = sampleSphere(3, 2000, 1.0, 10);
  Samples both = joined(outer, inner);
  std::vector<float> n = both.nrm;
  const OrientationReport r = orientNormals(both.pos, n, 3);
  EXPECT_EQ(r.components, 2u);
  EXPECT_EQ(agreement(n, both), 1.0); // both samples' "truth" here points away from the centre
}

TEST(NormalOrientation, ThinPlateDownToAFewSpacings)
{
  // 40k samples on a unit plate: spacing about 1/sqrt(20000) = 0.007 on each face.
  for (const double t : {0.2, 0.05, 0.02}) {
    const Samples s = plate(t, 40000, 12);
    OrientationReport r;
    EXPECT_EQ(orientScrambled(s, &r), 1.0) << "thickness " << t << ": " << r.summary();
    EXPECT_GE(estimateAndOrient(s, &r), 0.99) << "thickness " << t << ": " << r.summary();
  }
}

TEST(NormalOrientation, TwoDimensionalCircle)
{
  Samples s = sampleSphere(2, 2000, 1.0, 13);
  std::vector<float> n = s.nrm;
  for (std::size_t k = 0; k < s.size(); k += 3) {
    n[2 * k] = -n[2 * k];
    n[2 * k + 1] = -n[2 * k + 1];
  }
  const OrientationReport r = orientNormals(s.pos, n, 2);
  std::size_t good = 0;
  for (std::size_t k = 0; k < s.size(); ++k)
    good += n[2 * k] * s.nrm[2 * k] + n[2 * k + 1] * s.nrm[2 * k + 1] > 0.f;
  EXPECT_EQ(good, s.size()) << r.summary();
}

TEST(NormalOrientation, InvalidPointsAreSkippedAndKept)
{
  Samples s = sampleSphere(3, 500, 1.0, 14);
  std::vector<float> pos = s.pos, n = s.nrm;
  pos[0] = std::nanf("");
  n[3] = n[4] = n[5] = 0.f;
  const OrientationReport r = orientNormals(pos, n, 3);
  EXPECT_EQ(r.skipped, 2u);
  EXPECT_EQ(r.points, 498u);
  EXPECT_EQ(n[3], 0.f);
}

TEST(NormalOrientation, BadArgumentsThrow)
{
  std::vector<float> p(9, 0.f), n(6, 0.f);
  EXPECT_THROW(orientNormals(p, n, 3), std::invalid_argument);
  std::vector<float> n9(9, 1.f);
  EXPECT_THROW(orientNormals(p, n9, 4), std::invalid_argument);
  OrientationOptions o;
  o.neighbours = 0;
  EXPECT_THROW(orientNormals(p, n9, 3, o), std::invalid_argument);
  std::vector<float> empty;
  const OrientationReport none = orientNormals(empty, empty, 3);
  EXPECT_EQ(none.points, 0u);
  EXPECT_FALSE(none.trustworthy()); // nothing oriented is nothing to trust
  EXPECT_EQ(none.confidence(), 0.0);
}

TEST(OutwardNormalEstimation, RejectsBadSettingsAndInputs)
{
  pcl::OutwardNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  // Setters throw on nonsense (as every pcl_astar class); compute() logs and returns false.
  EXPECT_THROW(ne.setKSearch(2), pcl::PCLException);
  EXPECT_THROW(ne.setRadiusSearch(-1.0), pcl::PCLException);
  EXPECT_THROW(ne.setRadiusSearch(std::nan("")), pcl::PCLException);
  EXPECT_THROW(ne.setOrientationNeighbours(0), pcl::PCLException);
  EXPECT_THROW(ne.setNumberOfThreads(-1), pcl::PCLException);
  EXPECT_EQ(ne.getKSearch(), 16); // unchanged
  pcl::PointCloud<pcl::Normal> out;
  EXPECT_FALSE(ne.compute(out)); // no input
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  ne.setInputCloud(cloud);
  EXPECT_FALSE(ne.compute(out)); // empty input
  cloud->push_back(pcl::PointXYZ(0, 0, 0));
  pcl::PointCloud<pcl::Normal>::Ptr wrong(new pcl::PointCloud<pcl::Normal>);
  wrong->resize(3);
  ne.setInputNormals(wrong);
  EXPECT_FALSE(ne.compute(out)); // normals of the wrong size
}

TEST(OutwardNormalEstimation, OrientsGivenNormalsAndCopiesCoordinates)
{
  const Samples s = sampleSphere(3, 3000, 1.0, 15);
  const auto cloud = positionsCloud(s);
  pcl::OutwardNormalEstimation<pcl::PointXYZ, pcl::PointNormal> ne;
  ne.setInputCloud(cloud);
  ne.setInputNormals(normalsCloud(s, 2)); // every odd one inward
  pcl::PointCloud<pcl::PointNormal> out;
  ASSERT_TRUE(ne.compute(out));
  ASSERT_EQ(out.size(), s.size());
  EXPECT_EQ(ne.getReport().flipped, s.size() / 2);
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(out[i].x, (*cloud)[i].x);
    EXPECT_GT(out[i].normal_x * s.nrm[3 * i] + out[i].normal_y * s.nrm[3 * i + 1] +
                  out[i].normal_z * s.nrm[3 * i + 2],
              0.99f);
  }
}

TEST(OutwardNormalEstimation, IndicesAndRadiusSearch)
{
  const Samples s = sampleSphere(3, 6000, 1.0, 16);
  const auto cloud = positionsCloud(s);
  // Every other point, by indices: one output normal per index, in index order.
  pcl::IndicesPtr half(new pcl::Indices);
  for (std::size_t i = 0; i < s.size(); i += 2)
    half->push_back(static_cast<pcl::index_t>(i));
  pcl::OutwardNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(cloud);
  ne.setIndices(half);
  ne.setRadiusSearch(0.15);
  EXPECT_EQ(ne.getRadiusSearch(), 0.15);
  pcl::PointCloud<pcl::Normal> out;
  ASSERT_TRUE(ne.compute(out));
  ASSERT_EQ(out.size(), half->size());
  for (std::size_t k = 0; k < half->size(); ++k) {
    const std::size_t i = static_cast<std::size_t>((*half)[k]);
    EXPECT_GT(out[k].normal_x * s.nrm[3 * i] + out[k].normal_y * s.nrm[3 * i + 1] +
                  out[k].normal_z * s.nrm[3 * i + 2],
              0.9f)
        << "index " << i;
  }
  EXPECT_TRUE(ne.getReport().trustworthy()) << ne.getReport().summary();
  // setKSearch goes back to k.
  ne.setKSearch(12);
  EXPECT_EQ(ne.getRadiusSearch(), 0.0);
}

TEST(NormalOrientation, SameResultForAnyThreadCount)
{
  const Samples s = sampleBoxUnion(randomBoxUnion(3, 4, 21), 20000, 22);
  std::vector<float> a = s.nrm, b = s.nrm;
  for (std::size_t k = 0; k < s.size(); k += 2)
    for (int j = 0; j < 3; ++j) {
      a[3 * k + j] = -a[3 * k + j];
      b[3 * k + j] = -b[3 * k + j];
    }
  OrientationOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const OrientationReport ra = orientNormals(s.pos, a, 3, one);
  const OrientationReport rb = orientNormals(s.pos, b, 3, two);
  EXPECT_EQ(a, b);
  EXPECT_EQ(ra.flipped, rb.flipped);
  EXPECT_EQ(ra.disagreeing_edges, rb.disagreeing_edges);
}
