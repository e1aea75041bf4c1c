/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The PCL contract of pcl::StarDecomposition: outputs, indices, separate normals, errors.
 */
#include "pcl_shapes.h"

#include <pcl_astar/core/visibility.h>
#include <pcl_astar/epsilon_estimation.h>
#include <pcl_astar/core/disc_visibility.h>
#include <pcl_astar/core/neighbours.h>
#include <pcl_astar/normal_transfer.h>
#include <pcl_astar/star_decomposition.h>

#include <pcl/exceptions.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <pcl/impl/pcl_base.hpp>
#include <pcl/register_point_struct.h>
#include <pcl_astar/impl/star_decomposition.hpp>

#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <set>

/** A point type whose coordinates (and normal components) are not side by side. */
struct ScatteredPoint {
  float x = 0.f, gap0 = 0.f, y = 0.f, gap1 = 0.f, z = 0.f;
  float normal_x = 0.f, gap2 = 0.f, normal_y = 0.f, normal_z = 0.f;
};
POINT_CLOUD_REGISTER_POINT_STRUCT(ScatteredPoint, (float, x, x)(float, y, y)(float, z, z)(
                                                      float, normal_x, normal_x)(float, normal_y, normal_y)(float, normal_z, normal_z))
// Not one of the library's instantiations: as a user of another point type would (README).
template class pcl::PCLBase<ScatteredPoint>;
template class pcl::StarDecomposition<ScatteredPoint, ScatteredPoint>;

using pcl_astar::test::flat;
using pcl_astar::test::kDeg;
using pcl_astar::test::toCloud;

namespace {

/** The L, 6000 points unless asked for more or fewer. */
pcl::PointCloud<pcl::PointNormal>::Ptr
lCloud(std::size_t n = 6000)
{
  return pcl_astar::test::lShapeCloud(n, 31);
}

/** A decomposed subsample's discs, as labelCloud tests dense points against them. */
struct SubsampleDiscs {
  explicit SubsampleDiscs(const pcl::PointCloud<pcl::PointNormal>& c)
  : pos(flat(c, false)), nrm(flat(c, true)), data(pos.data(), nrm.data(), c.size(), true),
    discs(data, pcl_astar::core::nearestNeighbours(data, 8))
  {
    // the decomposition's disc model (the filter's default hides more near the viewpoint)
    discs.setNearFront(pcl_astar::core::DecompositionOptions{}.disc_near_front);
  }
  std::vector<float> pos, nrm;
  pcl_astar::core::PointData<3> data;
  pcl_astar::core::DiscModel<3> discs;
};

} // namespace

TEST(StarDecomposition, OutputsAreConsistent)
{
  const auto cloud = toCloud(pcl_astar::test::sampleTorus(8000, 1.0, 0.3, 4));
  pcl::StarDecomposition<pcl::PointNormal> astar;
  astar.setInputCloud(cloud);
  astar.setEpsilon(2.0 * kDeg);
  std::vector<pcl::PointIndices> comps;
  astar.extract(comps);
  ASSERT_GE(comps.size(), 3u);
  const auto guards = astar.getGuards();
  ASSERT_EQ(guards->size(), comps.size());
  ASSERT_EQ(astar.getGuardVisibleSets().size(), comps.size());
  EXPECT_DOUBLE_EQ(astar.getCoverageReached(), 1.0);
  EXPECT_GE(comps.size(), astar.getLowerBound());
  // Components partition the cloud; each lies in its guard's visible set.
  std::vector<int> owner(cloud->size(), -1);
  for (std::size_t c = 0; c < comps.size(); ++c) {
    EXPECT_FALSE(comps[c].indices.empty());
    const auto& vis = astar.getGuardVisibleSets()[c];
    for (auto i : comps[c].indices) {
      EXPECT_EQ(owner[i], -1);
      owner[i] = static_cast<int>(c);
      EXPECT_TRUE(std::binary_search(vis.begin(), vis.end(), i));
    }
  }
  for (int o : owner)
    EXPECT_GE(o, 0);
  // Each guard really sees its visible set (an independent query from the guard).
  const std::vector<float> pos = flat(*cloud, false), nrm = flat(*cloud, true);
  pcl_astar::core::PointData<3> data(pos.data(), nrm.data(), cloud->size(), false);
  pcl_astar::core::EpsilonVisibilityQuery<3> q(data, 2.0 * kDeg);
  for (std::size_t c = 0; c < comps.size(); ++c) {
    const double x[3] = {(*guards)[c].x, (*guards)[c].y, (*guards)[c].z};
    q.compute(x);
    std::size_t seen = 0;
    for (auto i : comps[c].indices)
      seen += q.visibleMask()[i];
    // Guards are reported as floats: allow the odd point right at a bucket border.
    EXPECT_GE(seen * 100, comps[c].indices.size() * 99);
  }
  // Labelled and coloured clouds.
  const auto labelled = astar.getLabeledCloud();
  ASSERT_EQ(labelled->size(), cloud->size());
  for (std::size_t i = 0; i < cloud->size(); ++i)
    EXPECT_EQ((*labelled)[i].label, static_cast<std::uint32_t>(owner[i] + 1));
  const auto coloured = astar.getColoredCloud();
  ASSERT_EQ(coloured->size(), cloud->size());
  std::set<std::uint32_t> colours;
  for (const auto& p : *coloured)
    colours.insert(p.rgba & 0xffffffu);
  EXPECT_EQ(colours.size(), comps.size()) << "one colour per component";
  const auto again = astar.getColoredCloud();
  for (std::size_t i = 0; i < cloud->size(); i += 97)
    EXPECT_EQ((*again)[i].rgba, (*coloured)[i].rgba) << "colours are deterministic";
}

TEST(StarDecomposition, IndicesAreHonouredAndInvalidPointsGetLabelZero)
{
  auto cloud = lCloud();
  (*cloud)[4].x = std::numeric_limits<float>::quiet_NaN();
  (*cloud)[5].normal_x = (*cloud)[5].normal_y = (*cloud)[5].normal_z = 0.f;
  pcl::IndicesPtr half(new pcl::Indices);
  for (std::size_t i = 0; i < cloud->size(); i += 2)
    half->push_back(static_cast<pcl::index_t>(i));
  pcl::StarDecomposition<pcl::PointNormal> astar;
  astar.setInputCloud(cloud);
  astar.setIndices(half);
  astar.setEpsilon(3.0 * kDeg);
  std::vector<pcl::PointIndices> comps;
  astar.extract(comps);
  ASSERT_FALSE(comps.empty());
  EXPECT_EQ(astar.getNumInvalidPoints(), 1u); // 4 is in the subset, 5 is not
  std::size_t total = 0;
  for (const auto& c : comps)
    for (auto i : c.indices) {
      EXPECT_EQ(i % 2, 0) << "a point outside the given indices was labelled";
      ++total;
    }
  EXPECT_EQ(total, astar.getNumValidPoints());
  const auto& labels = astar.getLabels();
  for (std::size_t i = 1; i < cloud->size(); i += 2)
    EXPECT_EQ(labels[i], 0u);
  EXPECT_EQ(labels[4], 0u);
  // Without indices, the invalid points are counted and labelled 0.
  pcl::StarDecomposition<pcl::PointNormal> all;
  all.setInputCloud(cloud);
  all.setEpsilon(3.0 * kDeg);
  all.extract(comps);
  EXPECT_EQ(all.getNumInvalidPoints(), 2u);
  EXPECT_EQ(all.getLabels()[4], 0u);
  EXPECT_EQ(all.getLabels()[5], 0u);
}

TEST(StarDecomposition, SeparateNormalsAndOtherTypes)
{
  const auto with = lCloud(4000);
  const pcl_astar::test::SplitCloud split(*with);
  const auto& normals = split.normals;
  pcl::StarDecomposition<pcl::PointXYZ, pcl::Normal> sep;
  sep.setInputCloud(split.xyz);
  sep.setEpsilon(3.0 * kDeg);
  std::vector<pcl::PointIndices> comps;
  sep.extract(comps);
  EXPECT_TRUE(comps.empty()) << "no normals: empty output";
  sep.setInputNormals(normals);
  sep.extract(comps);
  pcl::StarDecomposition<pcl::PointNormal> same;
  same.setInputCloud(with);
  same.setEpsilon(3.0 * kDeg);
  std::vector<pcl::PointIndices> comps2;
  same.extract(comps2);
  ASSERT_EQ(comps.size(), comps2.size());
  for (std::size_t c = 0; c < comps.size(); ++c)
    EXPECT_EQ(comps[c].indices, comps2[c].indices);
  // Wrong-sized normals: empty output, no crash.
  pcl::PointCloud<pcl::Normal>::Ptr few(new pcl::PointCloud<pcl::Normal>(*normals));
  few->resize(10);
  sep.setInputNormals(few);
  sep.extract(comps);
  EXPECT_TRUE(comps.empty());
  EXPECT_TRUE(sep.getGuards()->empty());
}

TEST(StarDecomposition, AutomaticEpsilonAndSearchMethod)
{
  const auto cloud = lCloud(6000);
  pcl::StarDecomposition<pcl::PointNormal> a, b;
  a.setInputCloud(cloud);
  b.setInputCloud(cloud);
  a.setVisibilityModel(pcl_astar::core::VisibilityModel::Epsilon);
  b.setVisibilityModel(pcl_astar::core::VisibilityModel::Epsilon);
  EXPECT_TRUE(a.usesEpsilon());
  b.setSearchMethod(pcl::search::KdTree<pcl::PointNormal>::Ptr(new pcl::search::KdTree<pcl::PointNormal>));
  std::vector<pcl::PointIndices> ca, cb;
  a.extract(ca);
  b.extract(cb);
  EXPECT_TRUE(a.getAutomaticEpsilon());
  EXPECT_GT(a.getEpsilon(), 0.0);
  EXPECT_LE(a.getEpsilon(), 10.0 * kDeg);
  EXPECT_DOUBLE_EQ(a.getEpsilon(), b.getEpsilon()) << "same estimate with a user search";
  EXPECT_EQ(ca.size(), cb.size());
  EXPECT_GE(a.getEpsilonEstimate().literal_max, 0.0);
  EXPECT_GT(a.getStatistics().seconds_epsilon, 0.0);
  // Disc visibility (the default) uses no epsilon: nothing is estimated. With expansion
  // candidates scored by epsilon it is estimated again.
  pcl::StarDecomposition<pcl::PointNormal> disc;
  disc.setInputCloud(cloud);
  EXPECT_FALSE(disc.usesEpsilon());
  disc.extract(ca);
  EXPECT_FALSE(ca.empty());
  EXPECT_EQ(disc.getStatistics().seconds_epsilon, 0.0);
  EXPECT_EQ(disc.getEpsilonEstimate().epsilon, pcl_astar::EpsilonEstimate{}.epsilon);
  auto hybrid = disc.getOptions();
  hybrid.epsilon_candidates = true;
  disc.setOptions(hybrid);
  EXPECT_TRUE(disc.usesEpsilon());
  disc.extract(ca);
  EXPECT_DOUBLE_EQ(disc.getEpsilon(), a.getEpsilon());
}

TEST(EpsilonEstimation, PaperRuleIsFragileRobustRuleIsNot)
{
  // On a sampled torus the literal rule (max over points) is dominated by the points whose
  // neighbours are back points, the robust one by the gap across the hole.
  const auto s = pcl_astar::test::sampleTorus(20000, 1.0, 0.3, 3);
  const auto cloud = toCloud(s);
  const auto arrays = pcl_astar::toCloudArrays(*cloud, *cloud, nullptr, 3);
  const auto paper = pcl_astar::estimateEpsilon(arrays, pcl_astar::EpsilonRule::Paper);
  const auto robust = pcl_astar::estimateEpsilon(arrays, pcl_astar::EpsilonRule::Robust);
  std::printf("[ info ] torus 20k: paper epsilon %.2f deg, robust %.2f deg (delta median %.4f)\n",
              paper.epsilon / kDeg, robust.epsilon / kDeg, robust.delta_median);
  EXPECT_GT(paper.epsilon, 20.0 * kDeg);
  EXPECT_GE(robust.epsilon, 0.5 * kDeg);
  EXPECT_LE(robust.epsilon, 5.0 * kDeg);
  EXPECT_THROW(pcl_astar::estimateEpsilon(arrays, pcl_astar::EpsilonRule::Robust, 0.0),
               std::invalid_argument);
  pcl_astar::CloudArrays tiny;
  EXPECT_THROW(pcl_astar::estimateEpsilon(tiny, pcl_astar::EpsilonRule::Robust),
               std::invalid_argument);
}

TEST(StarDecomposition, TwoDimensional)
{
  // A 2D L as a planar cloud: decomposed in 2D it needs one or two guards.
  const std::vector<pcl_astar::test::Box> l2 = {{{0, 0}, {2, 1}}, {{0, 1}, {1, 2}}};
  const auto cloud = toCloud(pcl_astar::test::sampleBoxUnion(l2, 3000, 5));
  pcl::StarDecomposition<pcl::PointNormal> astar;
  astar.setInputCloud(cloud);
  astar.setDimension(2);
  std::vector<pcl::PointIndices> comps;
  astar.extract(comps);
  EXPECT_GE(comps.size(), 1u);
  EXPECT_LE(comps.size(), 2u);
  EXPECT_DOUBLE_EQ(astar.getCoverageReached(), 1.0);
  const auto guards = astar.getGuards();
  for (const auto& g : *guards)
    EXPECT_EQ(g.z, 0.f);
}

TEST(StarDecomposition, EmptyAndDegenerateInputs)
{
  pcl::StarDecomposition<pcl::PointNormal> astar;
  std::vector<pcl::PointIndices> comps;
  astar.extract(comps); // no input at all
  EXPECT_TRUE(comps.empty());
  pcl::PointCloud<pcl::PointNormal>::Ptr empty(new pcl::PointCloud<pcl::PointNormal>);
  astar.setInputCloud(empty);
  astar.extract(comps);
  EXPECT_TRUE(comps.empty());
  // All invalid.
  pcl::PointCloud<pcl::PointNormal>::Ptr bad(new pcl::PointCloud<pcl::PointNormal>);
  pcl::PointNormal p;
  p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
  p.normal_x = 1.f;
  bad->push_back(p);
  bad->push_back(p);
  astar.setInputCloud(bad);
  astar.extract(comps);
  EXPECT_TRUE(comps.empty());
  EXPECT_EQ(astar.getLabels().size(), 2u);
  // A single point: one guard, itself seen.
  pcl::PointCloud<pcl::PointNormal>::Ptr one(new pcl::PointCloud<pcl::PointNormal>);
  p.x = p.y = p.z = 0.f;
  p.normal_x = 0.f;
  p.normal_z = 1.f;
  one->push_back(p);
  astar.setInputCloud(one);
  astar.extract(comps);
  ASSERT_EQ(comps.size(), 1u);
  EXPECT_EQ(comps[0].indices.size(), 1u);
  // Duplicate points and all points coplanar in 3D.
  pcl::PointCloud<pcl::PointNormal>::Ptr plane(new pcl::PointCloud<pcl::PointNormal>);
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 30; ++j) {
      p.x = static_cast<float>(i);
      p.y = static_cast<float>(j);
      plane->push_back(p);
      if (i == j)
        plane->push_back(p);
    }
  astar.setInputCloud(plane);
  astar.extract(comps);
  ASSERT_FALSE(comps.empty());
  EXPECT_DOUBLE_EQ(astar.getCoverageReached(), 1.0);
  EXPECT_LE(comps.size(), 2u) << "a plane seen from its inner side is one component";
}

TEST(StarDecomposition, NonsenseParametersThrow)
{
  pcl::StarDecomposition<pcl::PointNormal> a;
  EXPECT_THROW(a.setEpsilon(0.0), pcl::PCLException);
  EXPECT_THROW(a.setEpsilon(M_PI), pcl::PCLException);
  EXPECT_THROW(a.setCoverage(0.0), pcl::PCLException);
  EXPECT_THROW(a.setCoverage(1.01), pcl::PCLException);
  EXPECT_THROW(a.setCoverage(std::nan("")), pcl::PCLException);
  EXPECT_THROW(a.setExpansionConstant(0.0), pcl::PCLException);
  EXPECT_THROW(a.setExpansionConstant(-1.0), pcl::PCLException);
  EXPECT_THROW(a.setNumberOfThreads(-2), pcl::PCLException);
  EXPECT_THROW(a.setNumberOfThreads(1025), pcl::PCLException);
  EXPECT_THROW(a.setDimension(4), pcl::PCLException);
  EXPECT_THROW(a.setPieceGuards(-0.5), pcl::PCLException);
  EXPECT_THROW(a.setPieceGuards(2.0), pcl::PCLException);
  EXPECT_THROW(a.setPieceGuards(std::nan("")), pcl::PCLException);
  EXPECT_THROW(a.setCoherenceSweeps(1001), pcl::PCLException);
  EXPECT_THROW(a.setAutomaticEpsilon(pcl_astar::EpsilonRule::Robust, 0.0), pcl::PCLException);
  EXPECT_DOUBLE_EQ(a.getCoverage(), 1.0) << "a rejected value leaves the old one";
  // The options without a setter of their own, through setOptions: the same checks.
  const auto refused = [&](auto set) {
    auto o = a.getOptions();
    set(o);
    EXPECT_THROW(a.setOptions(o), pcl::PCLException);
  };
  refused([](auto& o) { o.leaf_size = 0; });
  refused([](auto& o) { o.candidate_pull = 1.0; });
  refused([](auto& o) { o.disc_near_front = -1.0; });
  refused([](auto& o) { o.disc_near_front = std::nan(""); });
  refused([](auto& o) { o.refine_seconds = -1.0; });
  refused([](auto& o) { o.refine_seconds = std::nan(""); });
  refused([](auto& o) { o.pool_size = (std::size_t(1) << 24) + 1; });
  refused([](auto& o) { o.exact_nodes = 0; });
  EXPECT_EQ(a.getOptions().pool_size, 0u) << "a rejected value leaves the old one";
  // The message names the option and its range.
  auto o = a.getOptions();
  o.coverage = 2.0;
  try {
    a.setOptions(o);
    ADD_FAILURE() << "coverage 2 was taken";
  }
  catch (const pcl::PCLException& e) {
    EXPECT_NE(std::string(e.what()).find("coverage must be in (0, 1], got 2"), std::string::npos)
        << e.what();
  }
}

TEST(DecompositionOptions, EnumNamesRoundTrip)
{
  using namespace pcl_astar::core;
  const auto roundTrip = [](auto e) {
    decltype(e) back{};
    return fromString(toString(e), back) && back == e;
  };
  for (auto e : {Expansion::None, Expansion::Limited, Expansion::Full})
    EXPECT_TRUE(roundTrip(e)) << toString(e);
  for (auto e : {Refinement::None, Refinement::Prune, Refinement::Cover, Refinement::Exact})
    EXPECT_TRUE(roundTrip(e)) << toString(e);
  for (auto e : {Start::Surface, Start::Deep, Start::Medial})
    EXPECT_TRUE(roundTrip(e)) << toString(e);
  for (auto e : {SeedOrder::Farthest, SeedOrder::Random})
    EXPECT_TRUE(roundTrip(e)) << toString(e);
  for (auto e : {VisibilityModel::Disc, VisibilityModel::Epsilon})
    EXPECT_TRUE(roundTrip(e)) << toString(e);
  for (auto e : {EpsilonRule::Robust, EpsilonRule::Paper})
    EXPECT_TRUE(roundTrip(e)) << toString(e);
  Expansion e = Expansion::Full;
  EXPECT_FALSE(fromString("most", e));
  EXPECT_EQ(e, Expansion::Full) << "an unknown name leaves the value";
  EXPECT_EQ(choices<Refinement>(), "none, prune, cover or exact");
  EXPECT_EQ(choices<SeedOrder>(), "farthest or random");
}

TEST(StarDecomposition, SameSeedSameLabelsForOneAndTwoThreads)
{
  const auto cloud = toCloud(pcl_astar::test::sampleTorus(10000, 1.0, 0.3, 12));
  std::vector<std::uint32_t> labels[2];
  for (int t = 1; t <= 2; ++t) {
    pcl::StarDecomposition<pcl::PointNormal> a;
    a.setInputCloud(cloud);
    a.setSeed(7);
    a.setNumberOfThreads(t);
    std::vector<pcl::PointIndices> comps;
    a.extract(comps);
    labels[t - 1] = a.getLabels();
  }
  EXPECT_EQ(labels[0], labels[1]);
}

TEST(StarDecomposition, LabelCloudReusesTheNearestPointsOfTheNormalTransfer)
{
  // A dense torus whose normals are carried from every 8th point: the transfer's nearest points
  // are the true nearest ones, and labelling with them gives the labels of labelling without.
  const auto full = toCloud(pcl_astar::test::sampleTorus(24000, 1.0, 0.3, 4));
  pcl::PointCloud<pcl::PointNormal>::Ptr sub(new pcl::PointCloud<pcl::PointNormal>);
  for (std::size_t i = 0; i < full->size(); i += 8)
    sub->push_back((*full)[i]);
  (*full)[3].y = std::numeric_limits<float>::quiet_NaN(); // not carried to, not labelled
  std::vector<std::uint32_t> nearest;
  pcl::PointCloud<pcl::PointNormal> carried = *full;
  EXPECT_EQ(pcl_astar::transferNormals(*sub, carried, pcl_astar::NormalTransfer::Copy, 0, &nearest),
            full->size() - 1);
  ASSERT_EQ(nearest.size(), full->size());
  EXPECT_EQ(nearest[3], pcl_astar::kNoPoint);
  auto d2 = [](const pcl::PointNormal& a, const pcl::PointNormal& b) {
    return (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z);
  };
  for (std::size_t i = 0; i < full->size(); i += 97) {
    if (i == 3)
      continue;
    ASSERT_LT(nearest[i], sub->size());
    float best = std::numeric_limits<float>::infinity();
    for (const auto& q : *sub)
      best = std::min(best, d2(q, (*full)[i]));
    EXPECT_EQ(d2((*sub)[nearest[i]], (*full)[i]), best) << "point " << i;
    EXPECT_EQ(carried[i].normal_x, (*sub)[nearest[i]].normal_x);
  }
  pcl::StarDecomposition<pcl::PointNormal> astar;
  astar.setInputCloud(sub);
  std::vector<pcl::PointIndices> comps;
  astar.extract(comps);
  ASSERT_GE(comps.size(), 3u);
  std::vector<std::uint32_t> searched, reused, partly;
  ASSERT_TRUE(astar.labelCloud(full, nullptr, searched));
  ASSERT_TRUE(astar.labelCloud(full, nullptr, reused, nullptr, {}, &nearest));
  EXPECT_EQ(reused, searched);
  // Entries it cannot use (unknown, or out of range) are searched.
  std::vector<std::uint32_t> holes = nearest;
  for (std::size_t i = 0; i < holes.size(); i += 5)
    holes[i] = i % 2 ? pcl_astar::kNoPoint : static_cast<std::uint32_t>(sub->size() + i);
  ASSERT_TRUE(astar.labelCloud(full, nullptr, partly, nullptr, {}, &holes));
  EXPECT_EQ(partly, searched);
  const std::vector<std::uint32_t> short_list(full->size() - 1, 0);
  std::vector<std::uint32_t> refused;
  EXPECT_FALSE(astar.labelCloud(full, nullptr, refused, nullptr, {}, &short_list));
}

TEST(StarDecomposition, LabelCloudOfAPointTypeWithScatteredFieldsCopiesItsPoints)
{
  // x y z (and the normal's components) not side by side: labelCloud cannot read the points
  // in place and copies them; the labels are those of pcl::PointNormal.
  const auto full = toCloud(pcl_astar::test::sampleTorus(6000, 1.0, 0.3, 4));
  pcl::PointCloud<pcl::PointNormal>::Ptr sub(new pcl::PointCloud<pcl::PointNormal>);
  for (std::size_t i = 0; i < full->size(); i += 4)
    sub->push_back((*full)[i]);
  auto scattered = [](const pcl::PointCloud<pcl::PointNormal>& c) {
    pcl::PointCloud<ScatteredPoint>::Ptr out(new pcl::PointCloud<ScatteredPoint>);
    for (const auto& p : c) {
      ScatteredPoint q;
      q.x = p.x;
      q.y = p.y;
      q.z = p.z;
      q.normal_x = p.normal_x;
      q.normal_y = p.normal_y;
      q.normal_z = p.normal_z;
      out->push_back(q);
    }
    return out;
  };
  pcl::StarDecomposition<pcl::PointNormal> plain;
  pcl::StarDecomposition<ScatteredPoint> odd;
  plain.setInputCloud(sub);
  odd.setInputCloud(scattered(*sub));
  std::vector<pcl::PointIndices> a, b;
  plain.extract(a);
  odd.extract(b);
  ASSERT_GE(a.size(), 2u);
  ASSERT_EQ(a.size(), b.size());
  std::vector<std::uint32_t> la, lb;
  ASSERT_TRUE(plain.labelCloud(full, nullptr, la));
  ASSERT_TRUE(odd.labelCloud(scattered(*full), nullptr, lb));
  EXPECT_EQ(la, lb);
}

namespace {

/** Every 8th point of a torus decomposed, then all of it labelled (labelCloud): the torus has
 * an invalid position, an invalid normal and a normal not of unit length (valid). The valid
 * points are kept as the core's arrays, to check the labels with queries of their own. */
class LabelCloudOfASubsample : public ::testing::Test {
protected:
  /** Decomposes the subsample under \a model and labels the torus: its invalid points get 0. */
  void
  decomposeAndLabel(pcl_astar::core::VisibilityModel model)
  {
    full = toCloud(pcl_astar::test::sampleTorus(24000, 1.0, 0.3, 9));
    for (std::size_t i = 0; i < full->size(); i += 8)
      sub->push_back((*full)[i]);
    (*full)[5].x = std::numeric_limits<float>::quiet_NaN(); // an invalid position,
    (*full)[11].normal_x = (*full)[11].normal_y = (*full)[11].normal_z = 0.f; // an invalid normal,
    (*full)[13].getNormalVector3fMap() *= 3.f; // and one not of unit length (valid)
    std::vector<std::uint32_t> none;
    EXPECT_FALSE(astar.labelCloud(full, nullptr, none)); // before extract()
    astar.setInputCloud(sub);
    astar.setEpsilon(3.0 * kDeg);
    astar.setVisibilityModel(model);
    ASSERT_GE(pcl_astar::test::extracted(astar).size(), 3u);
    ASSERT_TRUE(astar.labelCloud(full, nullptr, labels, &report));
    ASSERT_EQ(labels.size(), full->size());
    EXPECT_EQ(report.invalid, 2u);
    EXPECT_EQ(labels[5], 0u);
    EXPECT_EQ(labels[11], 0u);
    EXPECT_GE(labels[13], 1u);
    EXPECT_EQ(report.by_guard + report.fallback + report.invalid, full->size());
    for (std::size_t i = 0; i < full->size(); ++i) {
      if (i == 5 || i == 11)
        continue;
      const auto& p = (*full)[i];
      pos.insert(pos.end(), {p.x, p.y, p.z});
      nrm.insert(nrm.end(), {p.normal_x, p.normal_y, p.normal_z});
      of.push_back(i);
    }
  }
  /** The squared distance from valid point \a k to \a x. */
  double
  d2(std::size_t k, const double* x) const
  {
    double d = 0.0;
    for (int j = 0; j < 3; ++j)
      d += (pos[3 * k + j] - x[j]) * (pos[3 * k + j] - x[j]);
    return d;
  }
  /** Per valid point, the closest guard (from 1; 0: none) that sees it by a query of the model
   * (\a disc or epsilon) on the valid points of the torus. */
  std::vector<std::uint32_t>
  closestSeeingGuard(bool disc) const
  {
    pcl_astar::core::PointData<3> data(pos.data(), nrm.data(), of.size(), true);
    pcl_astar::core::EpsilonVisibilityQuery<3> eq(data, 3.0 * kDeg);
    const pcl_astar::core::DiscModel<3> discs(data, pcl_astar::core::nearestNeighbours(data, 8));
    pcl_astar::core::DiscVisibilityQuery<3> dq(discs);
    const auto& guards = astar.getGuardPositions(); // double precision, as labelCloud uses
    std::vector<double> best(of.size(), std::numeric_limits<double>::infinity());
    std::vector<std::uint32_t> expect(of.size(), 0);
    for (std::size_t g = 0; g < guards.size(); ++g) {
      const double* x = guards[g].data();
      if (disc)
        dq.compute(x);
      else
        eq.compute(x);
      const auto& mask = disc ? dq.visibleMask() : eq.visibleMask();
      for (std::size_t k = 0; k < of.size(); ++k)
        if (mask[k] && d2(k, x) < best[k]) {
          best[k] = d2(k, x);
          expect[k] = static_cast<std::uint32_t>(g + 1);
        }
    }
    return expect;
  }
  /** Per valid point, the nearest point of the subsample whose coordinates are \a spos. */
  std::vector<std::size_t>
  nearestSubsamplePoints(const std::vector<float>& spos) const
  {
    std::vector<std::size_t> near(of.size());
    for (std::size_t k = 0; k < of.size(); ++k) {
      double bd = std::numeric_limits<double>::infinity();
      for (std::size_t t = 0; t < sub->size(); ++t) {
        double d = 0.0;
        for (int j = 0; j < 3; ++j)
          d += (static_cast<double>(spos[3 * t + j]) - pos[3 * k + j]) *
               (static_cast<double>(spos[3 * t + j]) - pos[3 * k + j]);
        if (d < bd) {
          bd = d;
          near[k] = t;
        }
      }
    }
    return near;
  }
  /** The disc labelling rule, by brute force: the guard of the nearest subsample point's
   * component when it sees the point (under the subsample's discs), else the closest of those
   * that see the nearest subsample point and the point; for a point none of those sees, the
   * closest of all the guards that see it. \a kept_own: the points where the first part differs
   * from the closest guard's; \a by_any: those only the last part labels. */
  std::vector<std::uint32_t>
  subsampleRule(const SubsampleDiscs& subsample, const std::vector<std::size_t>& near, std::size_t& kept_own,
                std::size_t& by_any) const
  {
    pcl_astar::core::DiscVisibilityQuery<3> sq(subsample.discs);
    std::vector<double> sbest(of.size(), std::numeric_limits<double>::infinity()), abest(sbest);
    std::vector<std::uint32_t> sexpect(of.size(), 0), own_sees(of.size(), 0), aexpect(of.size(), 0);
    const auto& guards = astar.getGuardPositions();
    const auto& sets = astar.getGuardVisibleSets();
    for (std::size_t g = 0; g < guards.size(); ++g) {
      const double* x = guards[g].data();
      sq.compute(x);
      for (std::size_t k = 0; k < of.size(); ++k) {
        if (!sq.seesPoint(&pos[3 * k], &nrm[3 * k], subsample.discs.radius(subsample.data.storageIndex(near[k]))))
          continue;
        const double d = d2(k, x);
        if (d < abest[k]) {
          abest[k] = d;
          aexpect[k] = static_cast<std::uint32_t>(g + 1);
        }
        if (!std::binary_search(sets[g].begin(), sets[g].end(), static_cast<pcl::index_t>(near[k])))
          continue;
        if (astar.getLabels()[near[k]] == g + 1)
          own_sees[k] = static_cast<std::uint32_t>(g + 1);
        if (d < sbest[k]) {
          sbest[k] = d;
          sexpect[k] = static_cast<std::uint32_t>(g + 1);
        }
      }
    }
    for (std::size_t k = 0; k < of.size(); ++k) {
      if (own_sees[k] > 0) {
        kept_own += own_sees[k] != sexpect[k];
        sexpect[k] = own_sees[k];
      }
      if (sexpect[k] == 0 && aexpect[k] > 0) {
        sexpect[k] = aexpect[k];
        ++by_any;
      }
    }
    return sexpect;
  }

  pcl::PointCloud<pcl::PointNormal>::Ptr full, sub{new pcl::PointCloud<pcl::PointNormal>};
  pcl::StarDecomposition<pcl::PointNormal> astar;
  std::vector<std::uint32_t> labels;
  pcl::StarDecomposition<pcl::PointNormal>::LabelReport report;
  std::vector<float> pos, nrm; ///< the valid points of the torus
  std::vector<std::size_t> of; ///< the torus index of each valid point
};

} // namespace

TEST_F(LabelCloudOfASubsample, EpsilonLabelsAreTheClosestGuardsThatSeeEachPoint)
{
  ASSERT_NO_FATAL_FAILURE(decomposeAndLabel(pcl_astar::core::VisibilityModel::Epsilon));
  // The rule, checked independently: per guard, a query of the model on the full cloud.
  const auto expect = closestSeeingGuard(false);
  std::size_t by_guard = 0;
  for (std::size_t k = 0; k < of.size(); ++k) {
    EXPECT_GE(labels[of[k]], 1u) << "point " << of[k] << " unlabelled";
    if (expect[k] > 0) {
      EXPECT_EQ(labels[of[k]], expect[k]) << "point " << of[k];
      ++by_guard;
    }
  }
  EXPECT_EQ(by_guard, report.by_guard);
  EXPECT_GT(static_cast<double>(report.by_guard) / of.size(), 0.95);
}

TEST_F(LabelCloudOfASubsample, DiscLabelsKeepTheSubsampleComponentsWhereTheirGuardsSee)
{
  ASSERT_NO_FATAL_FAILURE(decomposeAndLabel(pcl_astar::core::VisibilityModel::Disc));
  // Each point is tested, under the subsample's discs, against the guards that see its nearest
  // subsample point; checked by brute force here. The labels mostly agree with the full-cloud
  // rule (one query per guard over every point).
  const auto expect = closestSeeingGuard(true);
  const SubsampleDiscs subsample(*sub);
  const auto near = nearestSubsamplePoints(subsample.pos);
  std::size_t kept_own = 0, by_any = 0;
  const auto sexpect = subsampleRule(subsample, near, kept_own, by_any);
  std::printf("%zu points seen only by a guard that does not see their nearest subsample point\n", by_any);
  EXPECT_GT(kept_own, 0u); // the rule differs from the closest guard's somewhere here
  std::size_t by_guard = 0, agree = 0, both = 0, as_sub = 0;
  for (std::size_t k = 0; k < of.size(); ++k) {
    EXPECT_GE(labels[of[k]], 1u) << "point " << of[k] << " unlabelled";
    if (sexpect[k] > 0) {
      EXPECT_EQ(labels[of[k]], sexpect[k]) << "point " << of[k];
      ++by_guard;
    }
    if (sexpect[k] > 0 && expect[k] > 0) {
      ++both;
      agree += sexpect[k] == expect[k];
    }
    as_sub += labels[of[k]] == astar.getLabels()[near[k]];
  }
  EXPECT_EQ(by_guard, report.by_guard);
  EXPECT_GT(static_cast<double>(report.by_guard) / of.size(), 0.95);
  ASSERT_GT(both, 0u);
  // Nearly every point keeps its nearest subsample point's component (the coherent patches of
  // extract()); the full-cloud closest-guard rule, which scatters, agrees less.
  const double keep = static_cast<double>(as_sub) / static_cast<double>(of.size());
  std::printf("disc labels through the subsample: %.4f keep their nearest subsample point's "
              "component, %.4f agree with the full-cloud closest-guard rule\n",
              keep, static_cast<double>(agree) / static_cast<double>(both));
  EXPECT_GT(keep, 0.97);
}

TEST(StarDecomposition, LabelCloudGivesThePointsNoGuardSeesAGuardOfTheirOwn)
{
  // A sphere's subsample has one guard. The dense cloud has one more point whose normal faces
  // that guard (a back point: no guard sees it). Full coverage: it gets a guard of its own,
  // label 2, which sees it; partial coverage: it takes its nearest labelled point's label.
  const auto full = toCloud(pcl_astar::test::sampleSphere(3, 8000, 1.0, 3));
  pcl::PointCloud<pcl::PointNormal>::Ptr sub(new pcl::PointCloud<pcl::PointNormal>);
  for (std::size_t i = 0; i < full->size(); i += 4)
    sub->push_back((*full)[i]);
  pcl::PointNormal odd = (*full)[1];
  odd.getNormalVector3fMap() *= -1.f;
  full->push_back(odd);
  const std::size_t last = full->size() - 1;
  for (const double coverage : {1.0, 0.99}) {
    SCOPED_TRACE(coverage);
    pcl::StarDecomposition<pcl::PointNormal> astar;
    astar.setInputCloud(sub);
    astar.setCoverage(coverage);
    ASSERT_EQ(pcl_astar::test::extracted(astar).size(), 1u);
    std::vector<std::uint32_t> labels;
    pcl::StarDecomposition<pcl::PointNormal>::LabelReport report;
    ASSERT_TRUE(astar.labelCloud(full, nullptr, labels, &report));
    EXPECT_EQ(report.by_guard + report.by_added_guard + report.fallback + report.invalid, full->size());
    for (std::size_t i = 0; i < last; ++i)
      ASSERT_EQ(labels[i], 1u) << "point " << i;
    if (coverage < 1.0) {
      EXPECT_TRUE(report.added_guards.empty());
      EXPECT_EQ(report.fallback, 1u);
      EXPECT_EQ(labels[last], 1u); // its nearest labelled point's
      continue;
    }
    ASSERT_EQ(report.added_guards.size(), 1u);
    EXPECT_EQ(report.by_added_guard, 1u);
    EXPECT_EQ(report.fallback, 0u);
    EXPECT_EQ(labels[last], 2u);
    // The added guard sees the point under the subsample's discs, and lies one disc radius or
    // less from it, on the side its normal points away from.
    const SubsampleDiscs subsample(*sub);
    const auto& sdiscs = subsample.discs;
    pcl_astar::core::DiscVisibilityQuery<3> sq(sdiscs);
    const Eigen::Vector3d x = report.added_guards[0];
    sq.compute(x.data());
    EXPECT_TRUE(sq.seesPoint(odd.data, odd.normal, sdiscs.medianRadius()));
    const Eigen::Vector3d u = odd.getVector3fMap().cast<double>() - x;
    EXPECT_GT(u.dot(odd.getNormalVector3fMap().cast<double>()), 0.0);
    EXPECT_LT(u.norm(), 4.0 * sdiscs.medianRadius());
  }
}

TEST(StarDecomposition, ResultSurfaceIsInCloudIndicesAndResetByEachRun)
{
  const auto cloud = toCloud(pcl_astar::test::sampleTorus(8000, 1.0, 0.3, 4));
  // Only every other point: witnesses and sets must still be cloud indices.
  pcl::IndicesPtr half(new pcl::Indices);
  for (pcl::index_t i = 1; i < static_cast<pcl::index_t>(cloud->size()); i += 2)
    half->push_back(i);
  pcl::StarDecomposition<pcl::PointNormal> astar;
  astar.setInputCloud(cloud);
  astar.setIndices(half);
  auto comps = pcl_astar::test::extracted(astar);
  ASSERT_GE(comps.size(), 2u);
  const auto& stats = astar.getStatistics();
  EXPECT_EQ(stats.valid_points, half->size());
  EXPECT_EQ(stats.covered, half->size());
  EXPECT_GT(stats.queries, 0u);
  EXPECT_EQ(stats.seconds_epsilon, 0.0); // disc visibility: no epsilon estimated
  // Witnesses: as many as the bound, odd cloud indices, no two seen by one guard.
  const auto& w = astar.getLowerBoundWitnesses();
  ASSERT_EQ(w.size(), astar.getLowerBound());
  ASSERT_GE(w.size(), 1u);
  for (const auto i : w)
    EXPECT_EQ(i % 2, 1) << i;
  for (const auto& vis : astar.getGuardVisibleSets()) {
    std::size_t seen = 0;
    for (const auto i : w)
      seen += std::binary_search(vis.begin(), vis.end(), i);
    EXPECT_LE(seen, 1u);
  }
  // Guards in double precision; getGuards() is their float rounding.
  const auto& exact = astar.getGuardPositions();
  const auto rounded = astar.getGuards();
  ASSERT_EQ(exact.size(), comps.size());
  for (std::size_t g = 0; g < exact.size(); ++g)
    EXPECT_EQ((*rounded)[g].x, static_cast<float>(exact[g].x()));
  // A failing run leaves nothing of the last one behind.
  pcl::PointCloud<pcl::PointNormal>::Ptr empty_normals(new pcl::PointCloud<pcl::PointNormal>(*cloud));
  for (auto& p : *empty_normals)
    p.normal_x = p.normal_y = p.normal_z = 0.f;
  astar.setInputCloud(empty_normals);
  astar.extract(comps);
  EXPECT_TRUE(comps.empty());
  EXPECT_TRUE(astar.getGuardPositions().empty());
  EXPECT_TRUE(astar.getGuardVisibleSets().empty());
  EXPECT_TRUE(astar.getLowerBoundWitnesses().empty());
  EXPECT_EQ(astar.getStatistics().covered, 0u);
  EXPECT_EQ(astar.getEpsilonEstimate().epsilon, pcl_astar::EpsilonEstimate{}.epsilon);
  std::vector<std::uint32_t> labels;
  EXPECT_FALSE(astar.labelCloud(cloud, nullptr, labels)); // no successful extract() now
}
