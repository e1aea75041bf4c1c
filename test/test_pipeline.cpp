/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The pipeline pieces of the library on their own: StarSubsample, GridNearest,
 * transferNormals, meshToPointNormals.
 */
#include <pcl_astar/core/threads.h>
#include <pcl_astar/mesh_points.h>
#include <pcl_astar/normal_orientation.h>
#include <pcl_astar/normal_transfer.h>
#include <pcl_astar/subsample.h>

#include <pcl/conversions.h>
#include <pcl/exceptions.h>
#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <map>
#include <set>
#include <thread>

namespace {

/** n points in the unit cube (seeded), every 17th one NaN. */
pcl::PointCloud<pcl::PointXYZ>::Ptr
cubeCloud(std::size_t n)
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr c(new pcl::PointCloud<pcl::PointXYZ>);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (std::size_t i = 0; i < n; ++i)
    c->push_back(i % 17 == 5 ? pcl::PointXYZ(NAN, NAN, NAN) : pcl::PointXYZ(u(rng), u(rng), u(rng)));
  return c;
}

std::array<long, 3>
voxelOf(const pcl::PointXYZ& p, const double lo[3], double s)
{
  return {static_cast<long>(std::floor((p.x - lo[0]) / s)),
          static_cast<long>(std::floor((p.y - lo[1]) / s)),
          static_cast<long>(std::floor((p.z - lo[2]) / s))};
}

} // namespace

TEST(StarSubsample, RandomSubsetIsSeededSortedFiniteAndExact)
{
  const auto cloud = cubeCloud(5000);
  pcl::StarSubsample<pcl::PointXYZ> sub(true);
  sub.setInputCloud(cloud);
  sub.setMaxPoints(700);
  sub.setRule(pcl::StarSubsampleRule::Random);
  sub.setSeed(11);
  pcl::Indices a, b, c;
  sub.filter(a);
  EXPECT_TRUE(sub.getError().empty());
  ASSERT_EQ(a.size(), 700u);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_EQ(std::set<pcl::index_t>(a.begin(), a.end()).size(), a.size());
  for (const auto i : a)
    EXPECT_TRUE(std::isfinite((*cloud)[i].x)) << i;
  // Removed: every other index, once.
  const auto removed = *sub.getRemovedIndices();
  EXPECT_EQ(a.size() + removed.size(), cloud->size());
  for (const auto i : removed)
    EXPECT_FALSE(std::binary_search(a.begin(), a.end(), i));
  sub.filter(b);
  EXPECT_EQ(a, b); // same seed, same subset
  sub.setSeed(12);
  sub.filter(c);
  EXPECT_NE(a, c);
  // Fewer finite points than asked: all of them.
  sub.setMaxPoints(100000);
  sub.filter(c);
  EXPECT_EQ(c.size(), cloud->size() - (cloud->size() + 11) / 17);
}

/** The octree cell of side extent / 2^level holding \a p (the cells the Morton curve walks
 * through one after another), from the bounding cube's corner \a lo and \a scale as
 * mortonOrder computes them. */
std::array<long, 3>
mortonCellOf(const pcl::PointXYZ& p, const double lo[3], double scale, int level)
{
  const double v[3] = {p.x, p.y, p.z};
  std::array<long, 3> c{};
  for (int j = 0; j < 3; ++j)
    c[j] = static_cast<long>(static_cast<std::uint64_t>((v[j] - lo[j]) * scale) >> (21 - level));
  return c;
}

/** Every octree cell (levels 1 to 3) the curve walks through holds its share of the subset
 * \a kept of \a cloud's finite points, to within one point: n/m consecutive points along the
 * curve give one. */
void
expectEvenInEveryOctreeCell(const pcl::PointCloud<pcl::PointXYZ>& cloud, const pcl::Indices& kept)
{
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  std::size_t n = 0;
  for (const auto& p : cloud)
    if (std::isfinite(p.x)) {
      ++n;
      const double v[3] = {p.x, p.y, p.z};
      for (int j = 0; j < 3; ++j) {
        lo[j] = std::min(lo[j], v[j]);
        hi[j] = std::max(hi[j], v[j]);
      }
    }
  const double scale =
      2097151.0 / std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  const std::size_t m = kept.size();
  for (const int level : {1, 2, 3}) {
    std::map<std::array<long, 3>, std::pair<double, double>> cells; // all, kept
    for (const auto& p : cloud)
      if (std::isfinite(p.x))
        cells[mortonCellOf(p, lo, scale, level)].first += 1.0;
    for (const auto i : kept)
      cells[mortonCellOf(cloud[i], lo, scale, level)].second += 1.0;
    for (const auto& [cell, count] : cells)
      EXPECT_LE(std::abs(count.second - count.first * m / n), 1.0)
          << "level " << level << ": " << count.second << " kept of " << count.first;
  }
}

TEST(StarSubsample, SpreadSubsetIsEvenAlongTheCurveAndTheSameForAnySeedOrStorageOrder)
{
  const auto cloud = cubeCloud(20000);
  pcl::StarSubsample<pcl::PointXYZ> sub;
  EXPECT_EQ(sub.getRule(), pcl::StarSubsampleRule::Spread); // the default
  sub.setInputCloud(cloud);
  const std::size_t m = 1500;
  sub.setMaxPoints(m);
  pcl::Indices a, b;
  sub.filter(a);
  ASSERT_EQ(a.size(), m);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_EQ(std::set<pcl::index_t>(a.begin(), a.end()).size(), m);
  for (const auto i : a)
    EXPECT_TRUE(std::isfinite((*cloud)[i].x)) << i;
  sub.setSeed(99);
  sub.filter(b);
  EXPECT_EQ(a, b); // the seed does not enter

  expectEvenInEveryOctreeCell(*cloud, a);

  // The same points when the cloud is stored in another order.
  pcl::PointCloud<pcl::PointXYZ>::Ptr reversed(new pcl::PointCloud<pcl::PointXYZ>);
  reversed->points.assign(cloud->points.rbegin(), cloud->points.rend());
  reversed->width = static_cast<std::uint32_t>(reversed->size());
  reversed->height = 1;
  sub.setInputCloud(reversed);
  pcl::Indices c;
  sub.filter(c);
  ASSERT_EQ(c.size(), m);
  std::set<std::array<float, 3>> kept_a, kept_c;
  for (const auto i : a)
    kept_a.insert({(*cloud)[i].x, (*cloud)[i].y, (*cloud)[i].z});
  for (const auto i : c)
    kept_c.insert({(*reversed)[i].x, (*reversed)[i].y, (*reversed)[i].z});
  EXPECT_EQ(kept_a, kept_c);
}

TEST(MortonOrder, SortsByInterleavedBitsThenIndexWithNonFinitePointsLast)
{
  // The bucketed sort against the definition, bit by bit, on both of its paths (below and above
  // 65,536 points), with duplicates, NaNs, and 2D.
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-3.f, 7.f);
  for (const std::size_t n : {std::size_t{1000}, std::size_t{200000}})
    for (const int dim : {2, 3}) {
      std::vector<float> pos(n * dim);
      for (auto& v : pos)
        v = u(rng);
      for (std::size_t i = 0; i < n; i += 97)
        pos[i * dim + 1] = NAN;
      for (std::size_t i = 5; i < n; i += 101) // exact duplicates of the previous point
        std::copy_n(pos.data() + (i - 1) * dim, dim, pos.data() + i * dim);
      double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
      for (std::size_t i = 0; i < n; ++i)
        if (!std::isnan(pos[i * dim + 1]))
          for (int j = 0; j < dim; ++j) {
            lo[j] = std::min<double>(lo[j], pos[i * dim + j]);
            hi[j] = std::max<double>(hi[j], pos[i * dim + j]);
          }
      double ext = 0.0;
      for (int j = 0; j < dim; ++j)
        ext = std::max(ext, hi[j] - lo[j]);
      std::vector<std::pair<std::uint64_t, std::uint32_t>> want(n);
      for (std::size_t i = 0; i < n; ++i) {
        std::uint64_t key = ~std::uint64_t{0};
        if (!std::isnan(pos[i * dim + 1])) {
          std::uint64_t c[3] = {0, 0, 0};
          for (int j = 0; j < dim; ++j)
            c[j] = static_cast<std::uint64_t>((pos[i * dim + j] - lo[j]) * (2097151.0 / ext));
          key = 0;
          for (int b = 20; b >= 0; --b)
            for (int j = 0; j < 3; ++j)
              key = (key << 1) | ((c[j] >> b) & 1u);
        }
        want[i] = {key, static_cast<std::uint32_t>(i)};
      }
      std::sort(want.begin(), want.end());
      const auto got = pcl_astar::mortonOrder(pos.data(), n, dim);
      ASSERT_EQ(got.size(), n);
      for (std::size_t k = 0; k < n; ++k)
        ASSERT_EQ(got[k], want[k].second) << "n " << n << ", dim " << dim << ", position " << k;
    }
}

TEST(StarSubsample, VoxelModeKeepsTheFirstPointOfEachVoxel)
{
  const auto cloud = cubeCloud(4000);
  const double s = 0.1;
  pcl::StarSubsample<pcl::PointXYZ> sub;
  sub.setInputCloud(cloud);
  sub.setVoxelSize(s);
  pcl::Indices keep;
  sub.filter(keep);
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL};
  for (const auto& p : *cloud)
    if (std::isfinite(p.x)) {
      lo[0] = std::min<double>(lo[0], p.x);
      lo[1] = std::min<double>(lo[1], p.y);
      lo[2] = std::min<double>(lo[2], p.z);
    }
  std::set<std::array<long, 3>> first;
  std::vector<pcl::index_t> expected;
  for (std::size_t i = 0; i < cloud->size(); ++i)
    if (std::isfinite((*cloud)[i].x) && first.insert(voxelOf((*cloud)[i], lo, s)).second)
      expected.push_back(static_cast<pcl::index_t>(i));
  EXPECT_EQ(keep, expected);
  EXPECT_GT(keep.size(), 500u); // most of the 1000 voxels are occupied
}

TEST(StarSubsample, HonoursIndicesNegativeAndCloudOutput)
{
  const auto cloud = cubeCloud(3000);
  pcl::IndicesPtr half(new pcl::Indices);
  for (pcl::index_t i = 0; i < 3000; i += 2)
    half->push_back(i);
  pcl::StarSubsample<pcl::PointXYZ> sub(true);
  sub.setInputCloud(cloud);
  sub.setIndices(half);
  sub.setMaxPoints(300);
  pcl::Indices keep;
  sub.filter(keep);
  ASSERT_EQ(keep.size(), 300u);
  for (const auto i : keep)
    EXPECT_EQ(i % 2, 0) << "index " << i << " is not among the given indices";
  EXPECT_EQ(keep.size() + sub.getRemovedIndices()->size(), half->size());
  sub.setNegative(true);
  pcl::Indices rest;
  sub.filter(rest);
  EXPECT_EQ(rest.size(), half->size() - 300);
  for (const auto i : rest)
    EXPECT_FALSE(std::binary_search(keep.begin(), keep.end(), i));
  sub.setNegative(false);
  pcl::PointCloud<pcl::PointXYZ> out;
  sub.filter(out);
  ASSERT_EQ(out.size(), keep.size());
  for (std::size_t k = 0; k < keep.size(); ++k)
    EXPECT_EQ(out[k].x, (*cloud)[keep[k]].x);
}

TEST(StarSubsample, RefusesNonsense)
{
  pcl::StarSubsample<pcl::PointXYZ> sub;
  EXPECT_THROW(sub.setVoxelSize(-1.0), pcl::PCLException);
  EXPECT_THROW(sub.setVoxelSize(NAN), pcl::PCLException);
  // A voxel far too small for the extent: empty output and a reason, not a wrong answer.
  sub.setInputCloud(cubeCloud(100));
  sub.setVoxelSize(1e-9);
  pcl::Indices keep{1, 2, 3};
  sub.filter(keep);
  EXPECT_TRUE(keep.empty());
  EXPECT_NE(sub.getError().find("too small"), std::string::npos) << sub.getError();
}

TEST(GridNearest, IsExactOrDefers)
{
  std::mt19937 rng(5);
  std::normal_distribution<float> g(0.f, 1.f);
  pcl::PointCloud<pcl::PointXYZ> pts;
  for (int i = 0; i < 3000; ++i) {
    float v[3] = {g(rng), g(rng), g(rng)};
    const float len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    pts.push_back(pcl::PointXYZ(v[0] / len, v[1] / len, v[2] / len));
  }
  const pcl_astar::GridNearest grid(pts, 0.08);
  std::size_t answered = 0;
  for (int q = 0; q < 2000; ++q) {
    // Near the sphere mostly, some far off (those must defer or still be exact).
    const float r = q % 10 == 0 ? 3.f : 1.f + 0.02f * g(rng);
    float v[3] = {g(rng), g(rng), g(rng)};
    const float len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    const float x = r * v[0] / len, y = r * v[1] / len, z = r * v[2] / len;
    double best = HUGE_VAL;
    long arg = -1;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const double d = (pts[i].x - x) * (pts[i].x - x) + (pts[i].y - y) * (pts[i].y - y) +
                       (pts[i].z - z) * (pts[i].z - z);
      if (d < best) {
        best = d;
        arg = static_cast<long>(i);
      }
    }
    const long got = grid.nearest(x, y, z);
    if (got >= 0) {
      ++answered;
      EXPECT_EQ(got, arg) << "query " << q;
    }
  }
  EXPECT_GT(answered, 1500u); // the grid answers the near queries itself
}

TEST(TransferNormals, CopiesTheNearestNormalOrItsSign)
{
  std::mt19937 rng(9);
  std::normal_distribution<float> g(0.f, 1.f);
  pcl::PointCloud<pcl::PointNormal> sub, full;
  auto onSphere = [&](float r) {
    float v[3] = {g(rng), g(rng), g(rng)};
    const float len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    pcl::PointNormal p;
    p.x = r * v[0] / len, p.y = r * v[1] / len, p.z = r * v[2] / len;
    p.normal_x = v[0] / len, p.normal_y = v[1] / len, p.normal_z = v[2] / len;
    p.curvature = 0.5f;
    return p;
  };
  for (int i = 0; i < 2000; ++i)
    sub.push_back(onSphere(1.f));
  for (int i = 0; i < 20000; ++i) {
    auto p = onSphere(1.f + 0.01f * g(rng));
    if (i % 2) { // half of them inward, to be flipped by SignOnly
      p.normal_x = -p.normal_x, p.normal_y = -p.normal_y, p.normal_z = -p.normal_z;
    }
    full.push_back(p);
  }
  full[7].x = NAN;
  auto copied = full, signed_only = full, copied1 = full;
  EXPECT_EQ(pcl_astar::transferNormals(sub, copied, pcl_astar::NormalTransfer::Copy, 2),
            full.size() - 1);
  pcl_astar::transferNormals(sub, copied1, pcl_astar::NormalTransfer::Copy, 1);
  pcl_astar::transferNormals(sub, signed_only, pcl_astar::NormalTransfer::SignOnly);
  for (std::size_t i = 0; i < full.size(); i += 97) {
    if (i == 7)
      continue;
    // Brute-force nearest subsample point.
    std::size_t best = 0;
    double bd = HUGE_VAL;
    for (std::size_t j = 0; j < sub.size(); ++j) {
      const double d = (sub[j].getVector3fMap() - full[i].getVector3fMap()).squaredNorm();
      if (d < bd)
        bd = d, best = j;
    }
    EXPECT_EQ(copied[i].normal_x, sub[best].normal_x) << i;
    EXPECT_EQ(copied[i].normal_z, sub[best].normal_z) << i;
    EXPECT_EQ(copied[i].curvature, 0.5f);
    // SignOnly: the own normal, now outward.
    EXPECT_EQ(std::abs(signed_only[i].normal_x), std::abs(full[i].normal_x));
    EXPECT_GT(signed_only[i].getNormalVector3fMap().dot(signed_only[i].getVector3fMap()), 0.f);
  }
  for (std::size_t i = 0; i < full.size(); ++i)
    ASSERT_EQ(copied[i].normal_y, copied1[i].normal_y) << "thread count changed point " << i;
  EXPECT_TRUE(std::isnan(copied[7].x));
  EXPECT_EQ(copied[7].normal_x, full[7].normal_x); // left as it was
}

namespace {

/** A unit cube as a PolygonMesh: 8 vertices, 6 quads wound counter-clockwise from outside, and
 * a ninth vertex in no face. */
pcl::PolygonMesh
cubeMesh()
{
  pcl::PointCloud<pcl::PointXYZ> v;
  for (int i = 0; i < 8; ++i)
    v.push_back(pcl::PointXYZ(i & 1 ? 1.f : -1.f, i & 2 ? 1.f : -1.f, i & 4 ? 1.f : -1.f));
  v.push_back(pcl::PointXYZ(5.f, 5.f, 5.f));
  pcl::PolygonMesh mesh;
  pcl::toPCLPointCloud2(v, mesh.cloud);
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    pcl::Vertices f;
    f.vertices.assign(q, q + 4);
    mesh.polygons.push_back(f);
  }
  return mesh;
}

} // namespace

TEST(MeshToPointNormals, CubeCornersGetOutwardDiagonals)
{
  pcl::PointCloud<pcl::PointNormal> out;
  pcl_astar::MeshReport report;
  ASSERT_TRUE(pcl_astar::meshToPointNormals(cubeMesh(), out, &report));
  ASSERT_EQ(out.size(), 9u);
  EXPECT_EQ(report.faces, 6u);
  EXPECT_EQ(report.isolated_vertices, 1u);
  EXPECT_EQ(report.degenerate_faces, 0u);
  for (std::size_t i = 0; i < 8; ++i) {
    const Eigen::Vector3f n = out[i].getNormalVector3fMap();
    const Eigen::Vector3f d = out[i].getVector3fMap().normalized();
    EXPECT_NEAR(n.dot(d), 1.0, 1e-6) << "corner " << i; // the outward diagonal
  }
  EXPECT_EQ(out[8].getNormalVector3fMap().norm(), 0.f); // in no face: no normal
}

TEST(MeshToPointNormals, RefusesBadFacesAndMissingFields)
{
  auto mesh = cubeMesh();
  pcl::Vertices bad;
  bad.vertices = {0, 1, 42};
  mesh.polygons.push_back(bad);
  pcl::PointCloud<pcl::PointNormal> out;
  out.resize(3);
  EXPECT_FALSE(pcl_astar::meshToPointNormals(mesh, out));
  EXPECT_TRUE(out.empty());
  pcl::PolygonMesh no_xyz;
  pcl::PointCloud<pcl::Normal> normals_only(4, 1);
  pcl::toPCLPointCloud2(normals_only, no_xyz.cloud);
  EXPECT_FALSE(pcl_astar::meshToPointNormals(no_xyz, out));
}

TEST(Threads, OneRuleEverywhere)
{
  EXPECT_EQ(pcl_astar::core::resolveThreads(1), 1);
  EXPECT_EQ(pcl_astar::core::resolveThreads(7), 7);
  EXPECT_GE(pcl_astar::core::resolveThreads(0), 1);
  EXPECT_EQ(pcl_astar::core::resolveThreads(0),
            static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
}
