/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The outlier policy of prepareInput and pcl_astar_decomp: a sphere of 20,000 points with 1% of
 * uniform outliers in its box is decomposed with one guard inside it, as the clean sphere; the
 * outliers are left out of the decomposition, written with label 0 and counted, with or
 * without normals, with or without a subsample; -outliers off decomposes them.
 */
#include "bad_input.h"

#include <pcl_astar/prepare_input.h>

#include <algorithm>
#include <random>
#include <regex>

namespace {

constexpr std::size_t kSurface = 20000, kOutliers = 200;

/** The unit sphere's 20,000 samples with outward normals, then 200 points drawn uniformly in
 * its box [-1, 1]^3 with random unit normals. */
pcl::PointCloud<pcl::PointNormal>::Ptr
sphereWithOutliers()
{
  auto cloud = pcl_astar::test::toCloud(pcl_astar::test::sampleSphere(3, kSurface, 1.0, 1));
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::normal_distribution<float> g;
  for (std::size_t k = 0; k < kOutliers; ++k) {
    pcl::PointNormal q;
    q.x = u(rng);
    q.y = u(rng);
    q.z = u(rng);
    Eigen::Vector3f n(g(rng), g(rng), g(rng));
    q.getNormalVector3fMap() = n.normalized();
    q.curvature = 0.f;
    cloud->push_back(q);
  }
  return cloud;
}

pcl_astar::InputCloud
inputOf(const pcl::PointCloud<pcl::PointNormal>& cloud, bool normals)
{
  pcl_astar::InputCloud in;
  in.points.reset(new pcl::PointCloud<pcl::PointNormal>(cloud));
  if (!normals)
    for (auto& q : *in.points)
      q.normal_x = q.normal_y = q.normal_z = 0.f;
  in.has_normals = normals;
  return in;
}

/** The decomposition of \a p's points (two threads), and every input point's label. */
struct Decomposed {
  pcl::StarDecomposition<pcl::PointNormal> astar;
  std::vector<pcl::PointIndices> components;
  std::vector<std::uint32_t> labels;
  pcl::StarDecomposition<pcl::PointNormal>::LabelReport report;
};

void
decompose(const pcl_astar::PreparedInput& p, Decomposed& run)
{
  run.astar.setInputCloud(p.work);
  run.astar.setNumberOfThreads(2);
  run.astar.extract(run.components);
  ASSERT_FALSE(run.components.empty());
  ASSERT_TRUE(pcl_astar::labelInput(p, run.astar, run.labels, &run.report));
  ASSERT_EQ(run.labels.size(), p.cloud->size());
}

/** The outliers found are among the 200 drawn (none of the sphere's points), at least 95% of
 * them, each labelled 0 and the others labelled. */
void
expectOutliersLabelledZero(const pcl_astar::PreparedInput& p, const Decomposed& run)
{
  EXPECT_GE(p.outliers.size(), kOutliers * 95 / 100);
  for (const auto i : p.outliers) {
    EXPECT_GE(i, kSurface) << "a point of the sphere was taken for an outlier";
    EXPECT_EQ(run.labels[i], 0u);
  }
  std::size_t labelled = 0;
  for (const auto l : run.labels)
    labelled += l > 0;
  EXPECT_EQ(labelled, p.cloud->size() - p.outliers.size());
}

TEST(OutlierPolicy, ASphereWithOnePercentOutliersHasOneGuardInsideAndTheOutliersGetLabelZero)
{
  const auto cloud = sphereWithOutliers();
  pcl_astar::InputOptions options;
  options.threads = 2;
  const pcl_astar::PreparedInput p = pcl_astar::prepareInput(inputOf(*cloud, false), options);
  ASSERT_TRUE(p.outliers_checked);
  EXPECT_FALSE(p.subsampled());
  EXPECT_EQ(p.work->size(), p.cloud->size() - p.outliers.size());
  EXPECT_EQ(p.work_index.size(), p.work->size());
  Decomposed run;
  decompose(p, run);
  EXPECT_EQ(run.components.size(), 1u); // as the clean sphere
  for (const auto& g : run.astar.getGuardPositions())
    EXPECT_LT(g.norm(), 1.0) << "a guard outside the sphere";
  expectOutliersLabelledZero(p, run);
  for (const auto i : p.outliers) // estimated normals: the outliers have none
    EXPECT_EQ((*p.cloud)[i].getNormalVector3fMap().norm(), 0.f);
  // Given normals: the same points found (by position), their normals kept.
  const pcl_astar::PreparedInput given = pcl_astar::prepareInput(inputOf(*cloud, true), options);
  EXPECT_EQ(given.outliers, p.outliers);
  for (const auto i : given.outliers)
    EXPECT_EQ((*given.cloud)[i].getNormalVector3fMap(), (*cloud)[i].getNormalVector3fMap());
}

TEST(OutlierPolicy, ASubsampleIsDrawnFromTheOtherPointsAndTheOutliersGetNoGuard)
{
  const auto cloud = sphereWithOutliers();
  pcl_astar::InputOptions options;
  options.threads = 2;
  options.max_points = 5000;
  for (const bool normals : {false, true}) {
    SCOPED_TRACE(normals ? "given normals" : "no normals");
    const pcl_astar::PreparedInput p = pcl_astar::prepareInput(inputOf(*cloud, normals), options);
    ASSERT_TRUE(p.subsampled());
    EXPECT_EQ(p.work->size(), 5000u);
    Decomposed run;
    decompose(p, run);
    EXPECT_EQ(run.components.size() + run.report.added_guards.size(), 1u);
    expectOutliersLabelledZero(p, run);
    const auto& r = run.report;
    EXPECT_EQ(r.invalid, 0u);
    EXPECT_EQ(r.by_guard + r.by_added_guard + r.fallback + r.invalid + p.outliers.size(),
              p.cloud->size());
  }
}

TEST(OutlierPolicy, OffDecomposesEveryPoint)
{
  pcl_astar::InputOptions options;
  options.threads = 2;
  options.outliers = false;
  const pcl_astar::PreparedInput p = pcl_astar::prepareInput(inputOf(*sphereWithOutliers(), false), options);
  EXPECT_FALSE(p.outliers_checked);
  EXPECT_TRUE(p.outliers.empty());
  EXPECT_EQ(p.work, p.cloud);
}

/** The integer field \a name of the JSON text \a js, or -1. */
long
jsonInteger(const std::string& js, const std::string& name)
{
  std::smatch m;
  return std::regex_search(js, m, std::regex("\"" + name + "\": ([0-9]+)")) ? std::stol(m[1]) : -1;
}

TEST_F(BadInput, TheToolWritesOutliersWithLabelZeroCountsThemAndSaysSo)
{
  const auto cloud = sphereWithOutliers();
  save("sphere.pcd", positionsOf(*cloud));
  const auto r = decomp(path("sphere.pcd"), "-threads 2 -json '" + path("s.json") + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  expectSays(r, "isolated points");
  expectSays(r, "label 0 (-outliers off decomposes them)");
  EXPECT_EQ(guardsIn(r.output), 1) << r.output;
  pcl::PointCloud<pcl::PointXYZL> out;
  ASSERT_EQ(pcl::io::loadPCDFile(path("out.pcd"), out), 0);
  ASSERT_EQ(out.size(), cloud->size()); // every point written, none dropped
  std::size_t zero = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    zero += out[i].label == 0;
    if (i < kSurface)
      EXPECT_GE(out[i].label, 1u) << i;
  }
  const std::string js = slurpFile(path("s.json"));
  EXPECT_GE(zero, kOutliers * 95 / 100);
  EXPECT_EQ(jsonInteger(js, "outlier_points"), static_cast<long>(zero));
  EXPECT_EQ(jsonInteger(js, "found"), static_cast<long>(zero));
  EXPECT_EQ(jsonInteger(js, "invalid_points"), 0);
  EXPECT_EQ(jsonInteger(js, "valid_points"), static_cast<long>(out.size() - zero));
  EXPECT_EQ(jsonInteger(js, "labelled_points"), static_cast<long>(out.size() - zero));
  EXPECT_EQ(jsonInteger(js, "decomposed_points"), static_cast<long>(out.size() - zero));
  // -outliers off: every point decomposed; the outliers spoil the normals and take guards.
  const auto off = decomp(path("sphere.pcd"), "-threads 2 -outliers off");
  ASSERT_EQ(off.code, 0) << off.output;
  EXPECT_EQ(off.output.find("isolated"), std::string::npos) << off.output;
  EXPECT_GT(guardsIn(off.output), 1) << off.output;
  const auto bad = decomp(path("sphere.pcd"), "-outliers maybe");
  EXPECT_NE(bad.code, 0);
  expectSays(bad, "-outliers must be on or off, got 'maybe'");
}

} // namespace
