/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Tests of the PCL-free kernel and decomposition: geometry, not just that it ran.
 */
#include "shapes.h"

#include <pcl_astar/core/decomposition.h>
#include <pcl_astar/core/disc_visibility.h>
#include <pcl_astar/core/neighbours.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace pcl_astar::core;
using namespace pcl_astar::test;

namespace {

template <int D>
DecompositionResult<D>
decompose(const Samples& s, DecompositionOptions opt)
{
  const PointData<D> data = makeData<D>(s);
  StarDecomposer<D> dec(data, opt);
  return dec.run();
}

/** Every covered point is visible from its guard; without coherence sweeps no closer guard
 * sees it (the paper's rule). */
template <int D>
void
checkAssignment(const Samples& s, const DecompositionResult<D>& r, bool closest = false)
{
  const std::size_t n = s.size();
  ASSERT_EQ(r.label.size(), n);
  ASSERT_EQ(r.visible.size(), r.guards.size());
  std::vector<std::vector<std::int32_t>> seen_by(n);
  for (std::size_t g = 0; g < r.visible.size(); ++g) {
    EXPECT_TRUE(std::is_sorted(r.visible[g].begin(), r.visible[g].end()));
    for (auto i : r.visible[g])
      seen_by[i].push_back(static_cast<std::int32_t>(g));
  }
  std::size_t covered = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (r.label[i] < 0) {
      EXPECT_TRUE(seen_by[i].empty()) << "point " << i << " is seen but has no label";
      continue;
    }
    ++covered;
    const auto& gs = seen_by[i];
    ASSERT_NE(std::find(gs.begin(), gs.end(), r.label[i]), gs.end())
        << "point " << i << " is labelled with a guard that does not see it";
    auto dist2 = [&](std::int32_t g) {
      double d2 = 0.0;
      for (int j = 0; j < D; ++j) {
        const double d = s.pos[i * D + j] - r.guards[static_cast<std::size_t>(g)][j];
        d2 += d * d;
      }
      return d2;
    };
    if (closest)
      for (auto g : gs)
        ASSERT_GE(dist2(g), dist2(r.label[i])) << "a closer guard sees point " << i;
  }
  EXPECT_EQ(covered, r.covered);
}

/** Each guard's set is its visible set under the model of \a opt, recomputed from scratch. */
template <int D>
void
checkVisibleSetsAreTrue(const Samples& s, const DecompositionResult<D>& r, const DecompositionOptions& opt)
{
  const PointData<D> data = makeData<D>(s);
  if (opt.visibility == VisibilityModel::Epsilon) {
    EpsilonVisibilityQuery<D> q(data, opt.epsilon);
    for (std::size_t g = 0; g < r.guards.size(); ++g) {
      q.compute(r.guards[g].data());
      EXPECT_EQ(q.visibleIndices(), r.visible[g]) << "guard " << g;
    }
    return;
  }
  if constexpr (D == 2 || D == 3) {
    DiscModel<D> model(data, nearestNeighbours(data, 8), opt.disc_scale);
    model.setTouch(opt.disc_touch);
    model.setNearFront(opt.disc_near_front);
    model.setSubpixel(opt.disc_subpixel);
    DiscVisibilityQuery<D> q(model);
    for (std::size_t g = 0; g < r.guards.size(); ++g) {
      q.compute(r.guards[g].data());
      EXPECT_EQ(q.visibleIndices(), r.visible[g]) << "guard " << g;
    }
  }
}

} // namespace

TEST(Kernel, ConvexBoxKernelIsTheBox)
{
  // From the centre of a box every sample is visible; the kernel is the box itself.
  const std::vector<Box> box = {Box{{0, 0, 0}, {2, 1, 1}}};
  const Samples s = pcl_astar::test::sampleBoxUnion(box, 3000, 1);
  std::vector<std::uint32_t> all(s.size());
  for (std::size_t i = 0; i < all.size(); ++i)
    all[i] = static_cast<std::uint32_t>(i);
  const double x[3] = {1.0, 0.5, 0.5}, lo[3] = {-1, -1, -1}, hi[3] = {3, 2, 2};
  const Kernel<3> k = computeKernel<3>(s.pos.data(), s.nrm.data(), all, x, lo, hi);
  ASSERT_TRUE(k.ok) << k.error;
  EXPECT_EQ(k.dropped, 0u);
  EXPECT_EQ(k.vertices.size(), 8u);
  for (const auto& v : k.vertices) {
    EXPECT_NEAR(std::min(std::abs(v[0]), std::abs(v[0] - 2)), 0.0, 1e-6);
    EXPECT_NEAR(std::min(std::abs(v[1]), std::abs(v[1] - 1)), 0.0, 1e-6);
  }
  EXPECT_NEAR(k.interior[0], 1.0, 1e-6);
}

TEST(Kernel, VerticesAreOnTheInnerSideOfEveryVisiblePoint)
{
  const auto boxes = pcl_astar::test::lShape();
  const Samples s = pcl_astar::test::sampleBoxUnion(boxes, 8000, 2);
  const auto data = makeData<3>(s);
  EpsilonVisibilityQuery<3> q(data, 2.0 * kDeg);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  const double lo[3] = {-0.5, -0.5, -0.5}, hi[3] = {2.5, 2.5, 1.5};
  for (int t = 0; t < 20; ++t) {
    const Box& b = boxes[t % 2];
    const double x[3] = {b.lo[0] + u(rng) * (b.hi[0] - b.lo[0]), b.lo[1] + u(rng) * (b.hi[1] - b.lo[1]),
                         b.lo[2] + u(rng) * (b.hi[2] - b.lo[2])};
    q.compute(x);
    const auto v = q.visibleIndices();
    const Kernel<3> k = computeKernel<3>(s.pos.data(), s.nrm.data(), v, x, lo, hi);
    ASSERT_TRUE(k.ok) << k.error;
    for (const auto& y : k.vertices)
      for (auto i : v) {
        double h = 0.0;
        for (int j = 0; j < 3; ++j)
          h += (y[j] - s.pos[3 * i + j]) * s.nrm[3 * i + j];
        ASSERT_LE(h, 1e-6) << "a kernel vertex is outside point " << i << "'s half-space";
      }
    // The interior point sees (epsilon-visibility) the whole set it came from.
    q.compute(k.interior.data());
    std::size_t kept = 0;
    for (auto i : v)
      kept += q.visibleMask()[i];
    EXPECT_GE(kept * 1000, v.size() * 995) << "interior point lost visible points";
  }
}

TEST(Kernel, DegenerateInputsDoNotCrash)
{
  const double lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
  // One visible point, guard on its plane: the guard is moved inside, the box is cut in two.
  const float p[3] = {0, 0, 0}, n[3] = {0, 0, 1};
  const double x[3] = {0, 0, 0};
  const Kernel<3> k = computeKernel<3>(p, n, {0}, x, lo, hi);
  ASSERT_TRUE(k.ok) << k.error;
  for (const auto& v : k.vertices)
    EXPECT_LE(v[2], 1e-9);
  EXPECT_GT(k.interior[2] * -1, 0.0);
  // Empty visible set: the kernel is the clipping box.
  const double y[3] = {0.1, 0.2, 0.3};
  const Kernel<3> box = computeKernel<3>(p, n, {}, y, lo, hi);
  ASSERT_TRUE(box.ok) << box.error;
  EXPECT_EQ(box.vertices.size(), 8u);
  // Repeated identical planes and a nearly parallel one.
  const float ps[9] = {0, 0, 0.5f, 0, 0, 0.5f, 0.1f, 0, 0.5f};
  const float ns[9] = {0, 0, 1, 0, 0, 1, 0, 1e-7f, 1};
  const Kernel<3> rep = computeKernel<3>(ps, ns, {0, 1, 2}, y, lo, hi);
  EXPECT_TRUE(rep.ok) << rep.error;
  // Guard outside the clipping box: a clear error, no crash.
  const double out[3] = {5, 0, 0};
  const Kernel<3> bad = computeKernel<3>(p, n, {0}, out, lo, hi);
  EXPECT_FALSE(bad.ok);
  EXPECT_FALSE(bad.error.empty());
  // Reflex corner: planes through the guard facing opposite ways leave no interior; they are
  // dropped and counted rather than crashing Qhull.
  const float pr[6] = {0, 0, 0, 0, 0, 0};
  const float nr[6] = {0, 0, 1, 0, 0, -1};
  const Kernel<3> flat = computeKernel<3>(pr, nr, {0, 1}, x, lo, hi);
  // Both planes are dropped: nothing is left to cut the clipping box, which is the kernel.
  ASSERT_TRUE(flat.ok) << flat.error;
  EXPECT_EQ(flat.dropped, 2u);
  ASSERT_EQ(flat.vertices.size(), 8u);
  for (const auto& v : flat.vertices)
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(std::abs(v[j]), 1.0, 1e-9) << "a kernel vertex off the box's corners";
}

TEST(StarDecomposer, ConvexShapesNeedOneGuard)
{
  DecompositionOptions opt;
  opt.epsilon = 2.0 * kDeg;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    opt.seed = seed;
    const Samples sphere = pcl_astar::test::sampleSphere(3, 5000, 1.0, seed);
    const auto r = decompose<3>(sphere, opt);
    EXPECT_EQ(r.guards.size(), 1u) << "sphere, seed " << seed;
    EXPECT_EQ(r.covered, sphere.size());
    EXPECT_EQ(r.lower_bound, 1u);
    const Samples box = pcl_astar::test::sampleBoxUnion({Box{{0, 0, 0}, {3, 1, 2}}}, 5000, seed);
    const auto rb = decompose<3>(box, opt);
    EXPECT_EQ(rb.guards.size(), 1u) << "box, seed " << seed;
    EXPECT_EQ(rb.covered, box.size());
  }
}

TEST(StarDecomposer, LShapeNeedsTwoGuards)
{
  const auto boxes = pcl_astar::test::lShape();
  const Samples s = pcl_astar::test::sampleBoxUnion(boxes, 10000, 5);
  DecompositionOptions opt;
  opt.epsilon = 3.0 * kDeg;
  std::size_t total = 0;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    opt.seed = seed;
    const auto r = decompose<3>(s, opt);
    // The L is star-shaped from its corner column, but a guard found from a random sample
    // reaches that column only by expansion; one or two guards are both correct answers.
    EXPECT_GE(r.guards.size(), 1u);
    EXPECT_LE(r.guards.size(), 2u) << "seed " << seed;
    EXPECT_EQ(r.covered, s.size());
    EXPECT_LE(r.lower_bound, r.guards.size());
    checkAssignment<3>(s, r);
    total += r.guards.size();
  }
  // Without expansion the random guards are worse.
  opt.expansion = Expansion::None;
  std::size_t total_none = 0;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    opt.seed = seed;
    total_none += decompose<3>(s, opt).guards.size();
  }
  EXPECT_GE(total_none, total);
  std::printf("[ info ] L shape: %zu guards over 5 seeds with limited expansion, %zu without\n",
              total, total_none);
}

TEST(StarDecomposer, TorusNeedsAFewGuards)
{
  // From a point inside the tube of a torus (R 1, r 0.3) at distance rho from the axis, the
  // line of sight stays in the solid torus over an arc of at most 2 acos(0.7 / rho) of the
  // ring, under 116 degrees even at rho = 1.3: at least 4 guards are needed to see all of it,
  // and a greedy method may need about twice that.
  const Samples s = pcl_astar::test::sampleTorus(20000, 1.0, 0.3, 6);
  DecompositionOptions opt;
  opt.epsilon = 2.0 * kDeg;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    opt.seed = seed;
    const auto r = decompose<3>(s, opt);
    std::printf("[ info ] torus 20k, seed %u: %zu guards, lower bound %zu, coverage %.4f\n", seed,
                r.guards.size(), r.lower_bound, r.coverage);
    EXPECT_GE(r.guards.size(), 4u);
    EXPECT_LE(r.guards.size(), 10u);
    EXPECT_GE(r.guards.size(), r.lower_bound);
    // From just inside a sample, a guard sees a third of the ring or more, so two such sets
    // rarely miss each other: the greedy bound is weak here (as the paper says of pockets).
    EXPECT_GE(r.lower_bound, 1u);
    EXPECT_EQ(r.covered, s.size());
    checkAssignment<3>(s, r);
    checkVisibleSetsAreTrue<3>(s, r, opt);
  }
}

TEST(StarDecomposer, PartialCoverage)
{
  const Samples s = pcl_astar::test::sampleTorus(20000, 1.0, 0.3, 7);
  DecompositionOptions opt;
  opt.epsilon = 2.0 * kDeg;
  opt.coverage = 0.9;
  const auto r = decompose<3>(s, opt);
  EXPECT_GE(r.covered, static_cast<std::size_t>(std::ceil(0.9 * s.size())));
  EXPECT_GE(r.coverage, 0.9);
  opt.coverage = 1.0;
  const auto full = decompose<3>(s, opt);
  EXPECT_LE(r.guards.size(), full.guards.size());
  checkAssignment<3>(s, r);
}

TEST(StarDecomposer, ExpansionNeverShrinksTheVisibleSet)
{
  const auto boxes = pcl_astar::test::randomBoxUnion(3, 5, 9);
  const Samples s = pcl_astar::test::sampleBoxUnion(boxes, 10000, 9);
  const auto data = makeData<3>(s);
  for (Expansion e : {Expansion::Limited, Expansion::Full}) {
    DecompositionOptions opt;
    opt.epsilon = 2.0 * kDeg;
    opt.expansion = e;
    opt.visibility = VisibilityModel::Epsilon;
    StarDecomposer<3> dec(data, opt);
    EpsilonVisibilityQuery<3> q(data, opt.epsilon);
    std::uint64_t rng = 11;
    for (int t = 0; t < 10; ++t) {
      const std::size_t i = (t * 997) % s.size();
      std::array<double, 3> x;
      for (int j = 0; j < 3; ++j)
        x[j] = s.pos[3 * i + j] - 1e-3 * s.nrm[3 * i + j];
      q.compute(x.data());
      std::vector<std::uint32_t> v = q.visibleIndices();
      const std::size_t before = v.size();
      dec.expand(x, v, rng);
      EXPECT_GE(v.size(), before);
      q.compute(x.data());
      EXPECT_EQ(q.visibleIndices(), v) << "the returned set is the guard's visible set";
    }
  }
}

TEST(StarDecomposer, SameSeedSameResultForAnyThreadCount)
{
  const Samples s = pcl_astar::test::sampleTorus(15000, 1.0, 0.3, 8);
  DecompositionOptions opt;
  opt.epsilon = 2.0 * kDeg;
  opt.seed = 42;
  for (Expansion e : {Expansion::Limited, Expansion::Full}) {
    opt.expansion = e;
    opt.threads = 1;
    const auto a = decompose<3>(s, opt);
    opt.threads = 2;
    const auto b = decompose<3>(s, opt);
    opt.threads = 3;
    const auto c = decompose<3>(s, opt);
    ASSERT_EQ(a.guards.size(), b.guards.size());
    ASSERT_EQ(a.guards.size(), c.guards.size());
    for (std::size_t g = 0; g < a.guards.size(); ++g) {
      EXPECT_EQ(a.guards[g], b.guards[g]);
      EXPECT_EQ(a.guards[g], c.guards[g]);
    }
    EXPECT_EQ(a.label, b.label);
    EXPECT_EQ(a.label, c.label);
    EXPECT_EQ(a.lower_bound, b.lower_bound);
  }
  // A different seed may differ, but is still a valid decomposition.
  opt.seed = 43;
  checkAssignment<3>(s, decompose<3>(s, opt));
  // The same with the paper's random seed order, whose guards the seed does change.
  opt.seed_order = SeedOrder::Random;
  opt.expansion = Expansion::Limited;
  opt.threads = 1;
  const auto r1 = decompose<3>(s, opt);
  opt.threads = 2;
  const auto r2 = decompose<3>(s, opt);
  EXPECT_EQ(r1.guards, r2.guards);
  EXPECT_EQ(r1.label, r2.label);
  checkAssignment<3>(s, r1);
}

TEST(StarDecomposer, FarthestSeedOrderGivesTheSameGuardsForEverySeed)
{
  // Farthest-point order draws nothing at random in the loop: seeds 1 to 3 place the same
  // guards on a random box union, where the paper's random order does not.
  const auto boxes = pcl_astar::test::randomBoxUnion(3, 6, 21);
  const Samples s = pcl_astar::test::sampleBoxUnion(boxes, 8000, 21);
  DecompositionOptions opt;
  ASSERT_EQ(opt.seed_order, SeedOrder::Farthest); // the default
  std::vector<std::vector<std::array<double, 3>>> farthest, random;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    opt.seed = seed;
    opt.seed_order = SeedOrder::Farthest;
    const auto r = decompose<3>(s, opt);
    checkAssignment<3>(s, r);
    farthest.push_back(r.guards);
    opt.seed_order = SeedOrder::Random;
    random.push_back(decompose<3>(s, opt).guards);
  }
  EXPECT_EQ(farthest[0], farthest[1]);
  EXPECT_EQ(farthest[0], farthest[2]);
  EXPECT_TRUE(random[0] != random[1] || random[0] != random[2]);
  EXPECT_STREQ(toString(SeedOrder::Farthest), "farthest");
  EXPECT_STREQ(toString(SeedOrder::Random), "random");
}

TEST(StarDecomposer, FullExpansionIsNotWorseThanNone)
{
  const auto boxes = pcl_astar::test::randomBoxUnion(3, 6, 21);
  const Samples s = pcl_astar::test::sampleBoxUnion(boxes, 8000, 21);
  DecompositionOptions opt;
  opt.epsilon = 3.0 * kDeg;
  std::size_t none = 0, limited = 0, full = 0;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    opt.seed = seed;
    opt.expansion = Expansion::None;
    none += decompose<3>(s, opt).guards.size();
    opt.expansion = Expansion::Limited;
    limited += decompose<3>(s, opt).guards.size();
    opt.expansion = Expansion::Full;
    full += decompose<3>(s, opt).guards.size();
  }
  std::printf("[ info ] random box union: guards over 4 seeds: none %zu, limited %zu, full %zu\n",
              none, limited, full);
  EXPECT_LE(full, none);
  EXPECT_LE(limited, none);
}

TEST(StarDecomposer, WorksIn2DAnd4D)
{
  DecompositionOptions opt;
  opt.epsilon = 3.0 * kDeg;
  const Samples circle = pcl_astar::test::sampleSphere(2, 2000, 1.0, 1);
  EXPECT_EQ(decompose<2>(circle, opt).guards.size(), 1u);
  // A 2D L.
  const std::vector<Box> l2 = {Box{{0, 0}, {2, 1}}, Box{{0, 1}, {1, 2}}};
  const Samples s2 = pcl_astar::test::sampleBoxUnion(l2, 3000, 2);
  const auto r2 = decompose<2>(s2, opt);
  EXPECT_GE(r2.guards.size(), 1u);
  EXPECT_LE(r2.guards.size(), 2u);
  checkAssignment<2>(s2, r2);
  // 4D: a union of boxes sharing a centre box is star-shaped; a few guards at most. Discs exist
  // in 2D and 3D only: asking for them in 4D is an error, not a silent switch.
  opt.epsilon = 6.0 * kDeg;
  const auto boxes4 = pcl_astar::test::randomBoxUnion(4, 3, 4);
  const Samples s4 = pcl_astar::test::sampleBoxUnion(boxes4, 15000, 4);
  EXPECT_THROW(decompose<4>(s4, opt), std::invalid_argument);
  opt.visibility = VisibilityModel::Epsilon;
  const auto r4 = decompose<4>(s4, opt);
  EXPECT_GE(r4.guards.size(), 1u);
  EXPECT_LE(r4.guards.size(), 6u);
  EXPECT_EQ(r4.covered, s4.size());
  EXPECT_GE(r4.guards.size(), r4.lower_bound);
  checkAssignment<4>(s4, r4);
}

TEST(StarDecomposer, RejectsNonsenseOptions)
{
  const Samples s = pcl_astar::test::sampleSphere(3, 100, 1.0, 1);
  const auto data = makeData<3>(s);
  auto bad = [&](auto change) {
    DecompositionOptions opt;
    change(opt);
    EXPECT_THROW(StarDecomposer<3>(data, opt), std::invalid_argument);
  };
  bad([](DecompositionOptions& o) { o.coverage = 0.0; });
  bad([](DecompositionOptions& o) { o.coverage = 1.5; });
  bad([](DecompositionOptions& o) { o.c = 0.0; });
  bad([](DecompositionOptions& o) { o.c = -3.0; });
  bad([](DecompositionOptions& o) { o.epsilon = 0.0; });
  bad([](DecompositionOptions& o) { o.epsilon = std::nan(""); });
  bad([](DecompositionOptions& o) { o.threads = -1; });
  bad([](DecompositionOptions& o) { o.disc_scale = -1.0; });
  bad([](DecompositionOptions& o) { o.disc_scale = std::nan(""); });
  bad([](DecompositionOptions& o) { o.disc_touch = -1.0; });
  bad([](DecompositionOptions& o) { o.disc_near_front = std::nan(""); });
  bad([](DecompositionOptions& o) { o.piece_guards = -0.1; });
  bad([](DecompositionOptions& o) { o.piece_guards = 1.5; });
  bad([](DecompositionOptions& o) { o.piece_guards = std::nan(""); });
  // Disc visibility on data without its box tree: a clear error, not the weaker model.
  const auto flat = makeData<3>(s, false);
  EXPECT_THROW(StarDecomposer<3>(flat, DecompositionOptions{}), std::invalid_argument);
  bad([](DecompositionOptions& o) { o.candidate_pull = 1.0; });
  bad([](DecompositionOptions& o) { o.max_rounds = 0; });
}

TEST(StarDecomposer, EmptyInputGivesEmptyResult)
{
  const PointData<3> data(nullptr, nullptr, 0);
  StarDecomposer<3> dec(data, DecompositionOptions{});
  const auto r = dec.run();
  EXPECT_TRUE(r.guards.empty());
  EXPECT_EQ(r.covered, 0u);
}

TEST(StarDecomposer, CoarseScoresMoveGuardsOnlyWhereTheFullModelSeesMore)
{
  // Expansion candidates scored on the coarse discs (the default from 8192 points on): the sets
  // are still the full model's, every point is covered and seen by its guard, and the guard
  // count stays near that of full-model scores. Off, small clouds and no expansion: no coarse
  // query.
  const Samples torus = pcl_astar::test::sampleTorus(20000, 1.0, 0.3, 5);
  DecompositionOptions opt;
  opt.seed = 7;
  const auto on = decompose<3>(torus, opt);
  opt.coarse_candidates = false;
  const auto off = decompose<3>(torus, opt);
  std::printf("[ info ] torus: %zu guards (%zu full and %zu coarse queries) with coarse scores, "
              "%zu (%zu queries) without\n",
              on.guards.size(), on.queries, on.coarse_queries, off.guards.size(), off.queries);
  EXPECT_GT(on.coarse_queries, 0u);
  EXPECT_EQ(off.coarse_queries, 0u);
  EXPECT_LT(on.queries, off.queries);
  EXPECT_EQ(on.covered, torus.size());
  EXPECT_LE(on.guards.size(), off.guards.size() + off.guards.size() / 2 + 1);
  opt.coarse_candidates = true;
  checkAssignment<3>(torus, on);
  checkVisibleSetsAreTrue<3>(torus, on, opt);
  opt.expansion = Expansion::None;
  EXPECT_EQ(decompose<3>(torus, opt).coarse_queries, 0u);
  opt.expansion = Expansion::Limited;
  const Samples small = pcl_astar::test::sampleTorus(6000, 1.0, 0.3, 5);
  EXPECT_EQ(decompose<3>(small, opt).coarse_queries, 0u);
}

TEST(StarDecomposer, PaperRuleAndEpsilonModelStayOneOptionAway)
{
  // Without coherence sweeps every point goes to the closest guard that sees it (Algorithm 6.1),
  // under either model; the epsilon model's sets are its epsilon-visible sets.
  const auto boxes = pcl_astar::test::lShape();
  const Samples s = pcl_astar::test::sampleBoxUnion(boxes, 8000, 3);
  for (const int variant : {0, 1, 2}) { // discs with epsilon candidates, discs alone, epsilon
    const VisibilityModel m = variant == 2 ? VisibilityModel::Epsilon : VisibilityModel::Disc;
    DecompositionOptions opt;
    opt.epsilon = 3.0 * kDeg;
    opt.visibility = m;
    opt.epsilon_candidates = variant == 0;
    opt.coherence_sweeps = 0;
    const auto r = decompose<3>(s, opt);
    EXPECT_EQ(r.covered, s.size()) << toString(m);
    EXPECT_EQ(r.relabelled, 0u);
    checkAssignment<3>(s, r, true);
    checkVisibleSetsAreTrue<3>(s, r, opt);
  }
}

TEST(StarDecomposer, CoherenceSweepsMakeConnectedComponentsAndKeepEveryPointSeen)
{
  // A comb of 5 teeth: with sweeps, components are at least as coherent, and each point is
  // still seen by its guard.
  std::vector<Box> comb = {Box{{0, 0, 0}, {9, 1, 1}}};
  for (int t = 0; t < 5; ++t)
    comb.push_back(Box{{2.0 * t, 1, 0}, {2.0 * t + 1, 4, 1}});
  const Samples s = pcl_astar::test::sampleBoxUnion(comb, 20000, 5);
  DecompositionOptions opt;
  opt.seed = 3;
  opt.coherence_sweeps = 0;
  const auto plain = decompose<3>(s, opt);
  opt.coherence_sweeps = 8;
  const auto swept = decompose<3>(s, opt);
  std::printf("[ info ] comb: %zu guards, coherence %.4f without sweeps, %.4f with (%zu relabelled)\n",
              swept.guards.size(), plain.coherence, swept.coherence, swept.relabelled);
  EXPECT_EQ(plain.guards, swept.guards); // the sweeps change labels only
  EXPECT_GE(swept.coherence, plain.coherence);
  EXPECT_GE(swept.coherence, 0.98);
  EXPECT_LE(swept.guards.size(), 10u);
  checkAssignment<3>(s, swept);
}

TEST(StarDecomposer, GuardsStayInsideTheShape)
{
  // The winding number refuses starts and moves outside: on a torus (whose kernel candidates
  // can reach through the hole) and a comb, no guard ends outside.
  const Samples torus = pcl_astar::test::sampleTorus(20000, 1.0, 0.3, 2);
  std::vector<Box> comb = {Box{{0, 0, 0}, {9, 1, 1}}};
  for (int t = 0; t < 5; ++t)
    comb.push_back(Box{{2.0 * t, 1, 0}, {2.0 * t + 1, 4, 1}});
  const Samples cs = pcl_astar::test::sampleBoxUnion(comb, 20000, 5);
  for (unsigned seed = 1; seed <= 3; ++seed) {
    DecompositionOptions opt;
    opt.seed = seed;
    const auto r = decompose<3>(torus, opt);
    EXPECT_EQ(r.guards_outside, 0u) << "torus, seed " << seed;
    for (const auto& g : r.guards) {
      const double rho = std::hypot(g[0], g[1]);
      EXPECT_LE(std::hypot(rho - 1.0, g[2]), 0.3 + 1e-9) << "a torus guard outside the tube";
    }
    const auto rc = decompose<3>(cs, opt);
    EXPECT_EQ(rc.guards_outside, 0u) << "comb, seed " << seed;
    for (const auto& g : rc.guards) {
      bool in = false;
      for (const auto& b : comb)
        in = in || b.containsClosed(g.data(), 1e-9);
      EXPECT_TRUE(in) << "a comb guard outside the comb";
    }
  }
}
