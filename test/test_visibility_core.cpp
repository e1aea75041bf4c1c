/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Tests of the PCL-free visibility core: bucket grid, box tree, flat scan and box-tree query.
 */
#include "shapes.h"

#include <pcl_astar/core/visibility.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

using namespace pcl_astar::core;
using namespace pcl_astar::test;

namespace {

/** A random point inside one of the boxes, away from its faces. */
std::vector<double>
randomInteriorPoint(const std::vector<Box>& boxes, std::mt19937& rng)
{
  std::uniform_int_distribution<std::size_t> pick(0, boxes.size() - 1);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  const Box& b = boxes[pick(rng)];
  std::vector<double> x(b.lo.size());
  for (std::size_t j = 0; j < x.size(); ++j)
    x[j] = b.lo[j] + u(rng) * (b.hi[j] - b.lo[j]);
  return x;
}

} // namespace

TEST(BucketGrid, SizeFollowsEpsilon)
{
  BucketGrid<3> g3(1.0 * kDeg);
  EXPECT_EQ(g3.cellsPerAxis(), 90);
  EXPECT_EQ(g3.size(), 6 * 90 * 90);
  BucketGrid<2> g2(M_PI / 2.0);
  EXPECT_EQ(g2.cellsPerAxis(), 1);
  EXPECT_EQ(g2.size(), 4);
  BucketGrid<4> g4(10.0 * kDeg);
  EXPECT_EQ(g4.size(), 8 * 9 * 9 * 9);
}

TEST(BucketGrid, RejectsNonsenseEpsilon)
{
  EXPECT_THROW(BucketGrid<3>(0.0), std::invalid_argument);
  EXPECT_THROW(BucketGrid<3>(-0.1), std::invalid_argument);
  EXPECT_THROW(BucketGrid<3>(M_PI), std::invalid_argument);
  EXPECT_THROW(BucketGrid<3>(std::nan("")), std::invalid_argument);
  EXPECT_THROW(BucketGrid<3>(1e-6), std::invalid_argument); // far too many buckets
}

TEST(BucketGrid, OppositeDirectionsAndFaces)
{
  BucketGrid<3> g(5.0 * kDeg);
  const double px[3] = {1, 0.1, -0.2}, nx[3] = {-1, 0.1, -0.2};
  EXPECT_NE(g.bucketOf(px), g.bucketOf(nx));
  const double zero[3] = {0, 0, 0};
  EXPECT_EQ(g.bucketOf(zero), -1);
  // Scaling a direction does not change its bucket.
  const double far[3] = {10, 1, -2};
  EXPECT_EQ(g.bucketOf(px), g.bucketOf(far));
}

template <int D>
void
checkBoxFitIsSound(unsigned seed)
{
  // Whenever boxBucket accepts a box, every point of it must map to that bucket.
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> c(-3.0, 3.0), s(0.0, 0.2), u(0.0, 1.0);
  BucketGrid<D> grid(3.0 * kDeg);
  int accepted = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    double lo[D], hi[D];
    for (int j = 0; j < D; ++j) {
      lo[j] = c(rng);
      hi[j] = lo[j] + s(rng) * s(rng);
    }
    const auto b = grid.boxBucket(lo, hi);
    if (b < 0)
      continue;
    ++accepted;
    for (int k = 0; k < 20; ++k) {
      double p[D];
      for (int j = 0; j < D; ++j)
        p[j] = lo[j] + u(rng) * (hi[j] - lo[j]);
      ASSERT_EQ(grid.bucketOf(p), b);
    }
    // The corners too.
    for (int mask = 0; mask < (1 << D); ++mask) {
      double p[D];
      for (int j = 0; j < D; ++j)
        p[j] = (mask >> j & 1) ? hi[j] : lo[j];
      ASSERT_EQ(grid.bucketOf(p), b);
    }
  }
  EXPECT_GT(accepted, 100);
}

TEST(BucketGrid, BoxFitIsSound2D) { checkBoxFitIsSound<2>(1); }
TEST(BucketGrid, BoxFitIsSound3D) { checkBoxFitIsSound<3>(2); }
TEST(BucketGrid, BoxFitIsSound4D) { checkBoxFitIsSound<4>(3); }

template <int D>
void
checkTreeInvariants(const Samples& s, std::size_t leaf)
{
  const PointData<D> data = makeData<D>(s, true, leaf);
  const auto& nodes = data.nodes();
  ASSERT_FALSE(nodes.empty());
  EXPECT_EQ(nodes[0].begin, 0u);
  EXPECT_EQ(nodes[0].end, s.size());
  std::vector<int> seen(s.size(), 0);
  for (std::size_t i = 0; i < data.size(); ++i)
    ++seen[data.originalIndex(i)];
  for (int v : seen)
    ASSERT_EQ(v, 1); // a permutation
  for (const auto& node : nodes) {
    // Tight box.
    for (int j = 0; j < D; ++j) {
      float lo = INFINITY, hi = -INFINITY;
      for (auto i = node.begin; i < node.end; ++i) {
        lo = std::min(lo, data.position(i)[j]);
        hi = std::max(hi, data.position(i)[j]);
      }
      ASSERT_EQ(lo, node.lo[j]);
      ASSERT_EQ(hi, node.hi[j]);
    }
    if (node.isLeaf()) {
      ASSERT_LE(node.end - node.begin, leaf);
      continue;
    }
    ASSERT_LE(node.num_children, 1u << D);
    auto at = node.begin;
    for (auto c = node.first_child; c < node.first_child + node.num_children; ++c) {
      ASSERT_EQ(nodes[c].begin, at);
      at = nodes[c].end;
    }
    ASSERT_EQ(at, node.end);
  }
  // Positions follow the permutation.
  for (std::size_t i = 0; i < data.size(); ++i)
    for (int j = 0; j < D; ++j)
      ASSERT_EQ(data.position(i)[j], s.pos[data.originalIndex(i) * D + j]);
}

TEST(BoxTree, InvariantsHold)
{
  checkTreeInvariants<2>(pcl_astar::test::sampleSphere(2, 3000, 1.0, 4), 16);
  checkTreeInvariants<3>(pcl_astar::test::sampleTorus(5000, 1.0, 0.3, 5), 16);
  checkTreeInvariants<3>(pcl_astar::test::sampleTorus(5000, 1.0, 0.3, 5), 3);
  checkTreeInvariants<4>(pcl_astar::test::sampleSphere(4, 4000, 1.0, 6), 16);
}

TEST(BoxTree, CoincidentPointsStayInOneLeaf)
{
  Samples s;
  s.dim = 3;
  const double p[3] = {1, 2, 3}, n[3] = {0, 0, 1};
  for (int k = 0; k < 100; ++k)
    s.add(p, n);
  const auto data = makeData<3>(s);
  ASSERT_EQ(data.nodes().size(), 1u);
  EXPECT_EQ(data.nodes()[0].end, 100u);
}

TEST(BoxTree, PointsOutsideTheScalesOfFloatsAreRefused)
{
  // The bounds of scaleProblem(): a coordinate up to 1e18, a span down to 1e-12, one position
  // (span 0) at any scale; and a non-finite coordinate, which the PCL adaptors drop first.
  auto data = [](float scale, float offset) {
    std::vector<float> pos, nrm;
    for (int k = 0; k < 8; ++k) {
      for (int j = 0; j < 3; ++j) {
        pos.push_back(offset + scale * static_cast<float>((k >> j) & 1));
        nrm.push_back(j == 2 ? 1.f : 0.f);
      }
    }
    return PointData<3>(pos.data(), nrm.data(), 8);
  };
  EXPECT_NO_THROW(data(1e-11f, 0.f));
  EXPECT_NO_THROW(data(1e17f, 0.f));
  EXPECT_NO_THROW(data(0.f, 1e-30f));
  try {
    data(1e-13f, 0.f);
    ADD_FAILURE() << "a span of 1.7e-13 was accepted";
  }
  catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("span only 1.73e-13"), std::string::npos) << e.what();
  }
  try {
    data(1.f, 2e18f);
    ADD_FAILURE() << "a coordinate of 2e18 was accepted";
  }
  catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("reaches 2e+18"), std::string::npos) << e.what();
  }
  EXPECT_THROW(data(std::numeric_limits<float>::infinity(), 0.f), std::invalid_argument);
  EXPECT_EQ(scaleProblem(nullptr, 0, 3), "");
}

template <int D>
void
checkSphere(std::size_t n, double eps_deg, unsigned seed)
{
  const Samples s = pcl_astar::test::sampleSphere(D, n, 2.0, seed);
  const auto data = makeData<D>(s);
  EpsilonVisibilityQuery<D> q(data, eps_deg * kDeg);
  const double centre[D] = {};
  // From far outside, the near cap (back points) hides the rest. Close to the sphere the cap
  // subtends a wide cone holding few samples per bucket, and points of the far side leak through
  // where a bucket holds no cap sample: that is the sampling-density condition of Lemma 6.1,
  // not a property of the code, so only the far viewpoint is asserted exactly.
  double outside[D] = {};
  outside[0] = 20.0;
  for (auto m : {QueryMethod::FlatScan, QueryMethod::BoxTree}) {
    EXPECT_EQ(q.compute(centre, m), n) << "every point of a sphere is visible from its centre";
    EXPECT_EQ(q.compute(outside, m), 0u) << "nothing is visible from outside a sphere";
  }
}

TEST(EpsilonVisibilityQuery, SphereCentreSeesAllOutsideSeesNone2D) { checkSphere<2>(2000, 2.0, 7); }
TEST(EpsilonVisibilityQuery, SphereCentreSeesAllOutsideSeesNone3D) { checkSphere<3>(20000, 2.0, 8); }
TEST(EpsilonVisibilityQuery, SphereCentreSeesAllOutsideSeesNone4D) { checkSphere<4>(20000, 5.0, 9); }

TEST(EpsilonVisibilityQuery, NonFiniteGuardThrows)
{
  const Samples s = pcl_astar::test::sampleSphere(3, 100, 1.0, 1);
  const auto data = makeData<3>(s);
  EpsilonVisibilityQuery<3> q(data, 2.0 * kDeg);
  const double bad[3] = {0.0, std::nan(""), 0.0};
  EXPECT_THROW(q.compute(bad), std::invalid_argument);
  const auto flat = makeData<3>(s, false);
  EpsilonVisibilityQuery<3> q2(flat, 2.0 * kDeg);
  const double x[3] = {0, 0, 0};
  EXPECT_THROW(q2.compute(x, QueryMethod::BoxTree), std::logic_error);
  EXPECT_EQ(q2.compute(x, QueryMethod::FlatScan), 100u);
}

TEST(EpsilonVisibilityQuery, EmptyDataSeesNothing)
{
  const PointData<3> data(nullptr, nullptr, 0);
  EpsilonVisibilityQuery<3> q(data, 2.0 * kDeg);
  const double x[3] = {0, 0, 0};
  EXPECT_EQ(q.compute(x), 0u);
  EXPECT_TRUE(q.visibleIndices().empty());
}

template <int D>
void
checkFlatAndTreeAgree(unsigned seed, int shapes, int guards_per_shape)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> eps_deg(0.5, 30.0);
  std::uniform_int_distribution<int> leaf(1, 40);
  std::size_t compared = 0, visible_total = 0, skipped = 0;
  for (int shape = 0; shape < shapes; ++shape) {
    const auto boxes = pcl_astar::test::randomBoxUnion(D, 3 + shape % 4, seed * 100 + shape);
    const std::size_t n = D == 4 ? 6000 : 4000 + 2000 * (shape % 3);
    const Samples s = pcl_astar::test::sampleBoxUnion(boxes, n, seed * 31 + shape);
    const auto data = makeData<D>(s, true, static_cast<std::size_t>(leaf(rng)));
    for (int g = 0; g < guards_per_shape; ++g) {
      double eps = eps_deg(rng) * kDeg;
      if (D == 4)
        eps = std::max(eps, 3.0 * kDeg); // keep the 4D grid small
      EpsilonVisibilityQuery<D> flat(data, eps), tree(data, eps);
      std::vector<double> x = randomInteriorPoint(boxes, rng);
      if (g % 5 == 4) // sometimes a guard outside or exactly on a sample
        for (int j = 0; j < D; ++j)
          x[j] = g % 10 == 4 ? x[j] * 3.0 - 1.0 : s.pos[(g * 7 % s.size()) * D + j];
      flat.compute(x.data(), QueryMethod::FlatScan);
      tree.compute(x.data(), QueryMethod::BoxTree);
      ASSERT_EQ(flat.numVisible(), tree.numVisible()) << "shape " << shape << " guard " << g;
      ASSERT_EQ(flat.visibleMask(), tree.visibleMask()) << "shape " << shape << " guard " << g;
      for (std::int64_t b = 0; b < flat.grid().size(); ++b)
        ASSERT_EQ(flat.closestBackDistance(b), tree.closestBackDistance(b)) << "bucket " << b;
      ++compared;
      visible_total += flat.numVisible();
      skipped += tree.stats().boxes_skipped;
    }
  }
  EXPECT_GT(visible_total, 0u);
  EXPECT_GT(skipped, 0u) << "the box tree never skipped a hidden box: the test exercises nothing";
  std::printf("[ info ] D=%d: %zu queries compared, %zu visible points in all, %zu boxes skipped\n",
              D, compared, visible_total, skipped);
}

TEST(EpsilonVisibilityQuery, FlatScanAndBoxTreeAgree2D) { checkFlatAndTreeAgree<2>(11, 12, 20); }
TEST(EpsilonVisibilityQuery, FlatScanAndBoxTreeAgree3D) { checkFlatAndTreeAgree<3>(12, 12, 15); }
TEST(EpsilonVisibilityQuery, FlatScanAndBoxTreeAgree4D) { checkFlatAndTreeAgree<4>(13, 6, 8); }

TEST(EpsilonVisibilityQuery, QueryObjectIsReusableAcrossEpsilons)
{
  const auto boxes = pcl_astar::test::lShape();
  const Samples s = pcl_astar::test::sampleBoxUnion(boxes, 5000, 3);
  const auto data = makeData<3>(s);
  EpsilonVisibilityQuery<3> q(data, 1.0 * kDeg);
  const double x[3] = {1.8, 0.5, 0.5};
  const std::size_t a = q.compute(x);
  q.setEpsilon(10.0 * kDeg);
  q.compute(x);
  q.setEpsilon(1.0 * kDeg);
  EXPECT_EQ(q.compute(x), a);
  EpsilonVisibilityQuery<3> fresh(data, 1.0 * kDeg);
  fresh.compute(x);
  EXPECT_EQ(fresh.visibleMask(), q.visibleMask());
}

template <int D>
pcl_astar::test::PrecisionRecall
compareWithExact(const std::vector<Box>& boxes, const Samples& s, const double* x, double eps)
{
  const auto data = makeData<D>(s);
  EpsilonVisibilityQuery<D> q(data, eps);
  q.compute(x);
  pcl_astar::test::PrecisionRecall pr;
  for (std::size_t k = 0; k < s.size(); ++k)
    pr.add(q.visibleMask()[k] != 0,
           pcl_astar::test::segmentInBoxUnion(boxes, x, s.pos.data() + k * D));
  return pr;
}

TEST(EpsilonVisibilityQuery, LShapeKernelPointSeesEverything)
{
  // (0.5, 0.5, 0.5) lies in both arms' common column, so the L is star-shaped from it: no
  // sample is a back point and all are visible, exactly.
  const auto boxes = pcl_astar::test::lShape();
  const Samples s = pcl_astar::test::sampleBoxUnion(boxes, 20000, 21);
  const double x[3] = {0.5, 0.5, 0.5};
  const auto pr = compareWithExact<3>(boxes, s, x, 2.0 * kDeg);
  EXPECT_EQ(pr.fn + pr.fp + pr.tn, 0u);
  EXPECT_EQ(pr.tp, s.size());
}

TEST(EpsilonVisibilityQuery, LShapeFromTheFarEndOfAnArm)
{
  // From the far end of the x arm, the y arm is mostly hidden behind the inner corner. The
  // exact answer comes from clipping segments against the two boxes.
  const auto boxes = pcl_astar::test::lShape();
  const Samples s = pcl_astar::test::sampleBoxUnion(boxes, 40000, 22);
  const double x[3] = {1.8, 0.5, 0.5};
  // Bounds just under the figures measured with this fixed seed (see the printout). At 1 degree
  // a bucket at the inner wall's distance is narrower than the sample spacing seen at a grazing
  // angle, so hidden points leak (Lemma 6.1 ties epsilon to the sampling density).
  const struct {
    double eps_deg, min_precision, min_recall;
  } cases[] = {{1.0, 0.90, 0.99}, {2.0, 0.985, 0.985}, {4.0, 0.999, 0.97}};
  for (const auto& c : cases) {
    const auto pr = compareWithExact<3>(boxes, s, x, c.eps_deg * kDeg);
    std::printf("[ info ] L shape, 40k samples, eps %.0f deg: precision %.4f recall %.4f\n",
                c.eps_deg, pr.precision(), pr.recall());
    EXPECT_GE(pr.precision(), c.min_precision);
    EXPECT_GE(pr.recall(), c.min_recall);
  }
  // At 4 degrees: the samples of the x arm away from the corner column are found, and no sample
  // of the far wall of the y arm (hidden behind the inner corner) is.
  const auto data = makeData<3>(s);
  EpsilonVisibilityQuery<3> q(data, 4.0 * kDeg);
  q.compute(x);
  std::size_t in_a = 0, found = 0, far_wall = 0, far_wall_seen = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const float* p = s.pos.data() + 3 * k;
    if (p[1] <= 1.0f && p[0] >= 1.0f) { // the part of A away from the corner column
      ++in_a;
      found += q.visibleMask()[k];
    }
    if (p[1] == 2.0f) { // far wall of the y arm: hidden from x by the inner corner
      ++far_wall;
      far_wall_seen += q.visibleMask()[k];
    }
  }
  // A few samples of A's top face right at the inner corner edge share a 4-degree bucket with a
  // slightly closer back point of the y arm's inner wall: at most 0.2% of them may be missed.
  EXPECT_GE(found * 500, in_a * 499);
  EXPECT_GT(far_wall, 100u);
  EXPECT_EQ(far_wall_seen, 0u);
}

TEST(EpsilonVisibilityQuery, StarShapedBoxUnionsIn4D)
{
  // randomBoxUnion's boxes all contain the centre box, so the union is star-shaped from the
  // centre: everything is visible from there, in 4D as in 3D.
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const auto boxes = pcl_astar::test::randomBoxUnion(4, 4, seed);
    const Samples s = pcl_astar::test::sampleBoxUnion(boxes, 20000, seed);
    const double x[4] = {0.5, 0.5, 0.5, 0.5};
    const auto pr = compareWithExact<4>(boxes, s, x, 5.0 * kDeg);
    EXPECT_EQ(pr.tp, s.size());
    // From a random interior point, measure against exact visibility.
    std::mt19937 rng(seed);
    pcl_astar::test::PrecisionRecall all;
    for (int g = 0; g < 5; ++g) {
      const auto y = randomInteriorPoint(boxes, rng);
      const auto pr2 = compareWithExact<4>(boxes, s, y.data(), 5.0 * kDeg);
      all.tp += pr2.tp;
      all.fp += pr2.fp;
      all.fn += pr2.fn;
    }
    std::printf("[ info ] 4D box union %u, 20k samples, eps 5 deg, 5 interior guards: precision "
                "%.4f recall %.4f\n",
                seed, all.precision(), all.recall());
    // 20k samples on a 3-dimensional boundary are sparse (spacing ~ (area/n)^(1/3)), so hidden
    // points leak through buckets that hold no back point: measured 0.87 to 0.91 / 0.97 to 0.99.
    EXPECT_GE(all.precision(), 0.85);
    EXPECT_GE(all.recall(), 0.95);
  }
}
