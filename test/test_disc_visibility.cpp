/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Disc visibility and the box-tree neighbour search: from inside a sphere (or a circle)
 * everything is visible; a wall a few spacings thick is never seen through; on box unions (2D
 * and 3D) the visible sets agree with exact segment tests; bad parameters are refused.
 */
#include "shapes.h"

#include <pcl_astar/core/disc_visibility.h>
#include <pcl_astar/core/neighbours.h>

#include <gtest/gtest.h>

#include <array>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

using pcl_astar::core::DiscModel;
using pcl_astar::core::DiscOccluders;
using pcl_astar::core::DiscVisibilityQuery;
using pcl_astar::core::nearestNeighbours;
using pcl_astar::test::Box;
using pcl_astar::test::makeData;
using pcl_astar::test::PrecisionRecall;
using pcl_astar::test::sampleBoxUnion;
using pcl_astar::test::segmentInBoxUnion;

TEST(Neighbours, MatchBruteForceWithTies)
{
  auto s = pcl_astar::test::sampleSphere(3, 3000, 1.0, 5);
  // Duplicates: a point at another's position lists it at distance 0.
  for (int j = 0; j < 3; ++j) {
    s.pos.push_back(s.pos[j]);
    s.nrm.push_back(s.nrm[j]);
  }
  const auto data = makeData<3>(s, true, 8);
  const auto nb = nearestNeighbours(data, 7, 2);
  ASSERT_EQ(nb.count, 7u);
  const std::size_t n = s.size();
  for (std::size_t k = 0; k < n; k += 37) {
    std::vector<std::pair<double, std::uint32_t>> all;
    for (std::size_t i = 0; i < n; ++i) {
      if (i == k)
        continue;
      double d2 = 0.0;
      for (int j = 0; j < 3; ++j) {
        const double e = static_cast<double>(s.pos[3 * i + j]) - s.pos[3 * k + j];
        d2 += e * e;
      }
      all.emplace_back(d2, static_cast<std::uint32_t>(i));
    }
    std::sort(all.begin(), all.end());
    for (std::size_t j = 0; j < 7; ++j) {
      EXPECT_EQ(nb.index[k * 7 + j], all[j].second) << "point " << k << " rank " << j;
      EXPECT_FLOAT_EQ(nb.kth(k, j + 1), static_cast<float>(std::sqrt(all[j].first)));
    }
  }
  EXPECT_EQ(nb.index[(n - 1) * 7], 0u); // the duplicate of point 0
  EXPECT_EQ(nb.kth(n - 1, 1), 0.f);
  // The same for any thread count.
  const auto one = nearestNeighbours(data, 7, 1);
  EXPECT_EQ(one.index, nb.index);
  EXPECT_EQ(one.distance, nb.distance);
  // Without a box tree (the grid search needs none): the same lists.
  const auto flat = makeData<3>(s, false);
  EXPECT_EQ(nearestNeighbours(flat, 7).index, nb.index);
}

TEST(DiscVisibility, InsideASphereOrCircleEverythingIsVisible)
{
  for (const int dim : {2, 3}) {
    const auto s = pcl_astar::test::sampleSphere(dim, dim == 2 ? 2000 : 20000, 1.0, 11);
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> u(-0.6, 0.6);
    for (int v = 0; v < 8; ++v) {
      double x[3] = {u(rng), u(rng), u(rng)};
      std::size_t seen = 0;
      if (dim == 2) {
        const auto data = makeData<2>(s);
        const DiscModel<2> model(data, nearestNeighbours(data, 8));
        DiscVisibilityQuery<2> q(model);
        seen = q.compute(x);
        EXPECT_FALSE(q.nearestIsBackPoint());
      }
      else {
        const auto data = makeData<3>(s);
        const DiscModel<3> model(data, nearestNeighbours(data, 8));
        DiscVisibilityQuery<3> q(model);
        seen = q.compute(x);
        EXPECT_FALSE(q.nearestIsBackPoint());
      }
      EXPECT_EQ(seen, s.size()) << "dimension " << dim << ", viewpoint " << v;
    }
  }
}

TEST(DiscVisibility, OutsideASphereOnlyBackPointsFaceTheViewpointSoNothingIsVisible)
{
  const auto s = pcl_astar::test::sampleSphere(3, 5000, 1.0, 3);
  const auto data = makeData<3>(s);
  const DiscModel<3> model(data, nearestNeighbours(data, 8));
  DiscVisibilityQuery<3> q(model);
  const double x[3] = {0.0, 0.0, 3.0};
  q.compute(x);
  EXPECT_TRUE(q.nearestIsBackPoint());
  // From outside, the near cap faces x (back points, never visible) and hides the far cap:
  // only points grazed at the silhouette (within a few spacings of it) may pass.
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!q.visibleMask()[i])
      continue;
    const float* p = &s.pos[3 * i];
    const double d[3] = {p[0] - x[0], p[1] - x[1], p[2] - x[2]};
    const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    const double cosine = (s.nrm[3 * i] * d[0] + s.nrm[3 * i + 1] * d[1] + s.nrm[3 * i + 2] * d[2]) / len;
    EXPECT_LT(cosine, 0.15) << "point " << i << " is far from the silhouette";
  }
  EXPECT_LT(q.numVisible(), s.size() / 100);
}

TEST(DiscVisibility, AFaceSeenEdgeOnIsNotSeenButAViewpointOnAPointSeesIt)
{
  // The box [0,2]^3: from (1, 1, 2), in the plane of the top face, the top face's points are
  // seen edge-on (n.u = 0 exactly) and are not visible; the other faces are seen from inside
  // (except the four side faces' points on their own top edge row, edge-on as well).
  const pcl_astar::test::Samples s = pcl_astar::test::sampleBoxUnion({pcl_astar::test::Box{{0, 0, 0}, {2, 2, 2}}}, 6000, 4);
  const auto data = makeData<3>(s);
  const DiscModel<3> model(data, nearestNeighbours(data, 8));
  DiscVisibilityQuery<3> q(model);
  const double x[3] = {1.0, 1.0, 2.0};
  q.compute(x);
  std::size_t top = 0, below = 0, seen_below = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const float* p = &s.pos[3 * i];
    if (p[2] == 2.0f && s.nrm[3 * i + 2] == 1.0f) {
      ++top;
      EXPECT_FALSE(q.visibleMask()[i]) << "top-face point " << i << " seen edge-on";
    }
    else if (p[2] < 1.9f) {
      ++below;
      seen_below += q.visibleMask()[i];
    }
  }
  EXPECT_GT(top, 500u);
  EXPECT_GT(seen_below, below * 99 / 100);
  // A viewpoint exactly on a sample sees that sample (the loop's last-resort start).
  for (const std::size_t i : {std::size_t(0), s.size() / 2}) {
    const double at[3] = {s.pos[3 * i], s.pos[3 * i + 1], s.pos[3 * i + 2]};
    q.compute(at);
    EXPECT_TRUE(q.visibleMask()[i]) << "point " << i << " from itself";
  }
}

TEST(DiscVisibility, AWallAFewSpacingsThickIsNotSeenThrough)
{
  // Two slabs with a gap of about three sample spacings (0.0135) between them, joined at one
  // end, sampled uniformly at random (whose gaps are the hardest case for discs).
  const double gap = 0.04;
  const std::vector<Box> shape = {Box{{0, 0, 0}, {1, 1, 0.2}},
                                  Box{{0, 1 + gap, 0}, {1, 2 + gap, 0.2}},
                                  Box{{1, 0, 0}, {1.3, 2 + gap, 0.2}}};
  const auto s = sampleBoxUnion(shape, 30000, 4);
  const auto data = makeData<3>(s);
  const auto nb = nearestNeighbours(data, 8);
  for (const DiscOccluders occ : {DiscOccluders::Back, DiscOccluders::All}) {
    DiscModel<3> model(data, nb);
    model.setOccluders(occ);
    DiscVisibilityQuery<3> q(model);
    std::mt19937 rng(8);
    std::uniform_real_distribution<double> u(0.05, 0.95);
    std::size_t across = 0, leaks = 0;
    for (int v = 0; v < 10; ++v) {
      const double x[3] = {u(rng), u(rng), 0.1}; // in the first slab
      q.compute(x);
      for (std::size_t i = 0; i < s.size(); ++i) {
        const float* p = &s.pos[3 * i];
        // Behind the far side of the gap, by a segment that crosses that wall at least 1.5
        // spacings inside its rim (points touching the discs that hide them, and rays grazing
        // the rim, are below what samples resolve).
        const double t = (1.0 + gap - x[1]) / (p[1] - x[1]);
        const double cx = x[0] + t * (p[0] - x[0]), cz = x[2] + t * (p[2] - x[2]);
        const bool clear = cx > 0.02 && cx < 0.98 && cz > 0.02 && cz < 0.18;
        if (p[1] > 1.0 + gap + 0.05 && clear) {
          ++across;
          leaks += q.visibleMask()[i];
        }
      }
    }
    std::printf("[ info ] %s occluders: %zu of %zu points behind the wall seen\n",
                occ == DiscOccluders::All ? "all" : "back", leaks, across);
    EXPECT_GT(across, 5000u);
    // Back discs alone: a hole between random samples may let a ray through, rarely; with the
    // other side's discs too, never.
    if (occ == DiscOccluders::All)
      EXPECT_EQ(leaks, 0u);
    else
      EXPECT_LE(leaks * 1000, across);
  }
}

namespace {

/** A random viewpoint inside box \a v (modulo their count) of \a shape, at least 0.05 inside it. */
template <int D>
std::array<double, D>
interiorViewpoint(const std::vector<Box>& shape, int v, std::mt19937& rng)
{
  const Box& b = shape[static_cast<std::size_t>(v) % shape.size()];
  std::array<double, D> x;
  for (int j = 0; j < D; ++j)
    x[j] = std::uniform_real_distribution<double>(b.lo[j] + 0.05, b.hi[j] - 0.05)(rng);
  return x;
}

/** Adds to \a pr the disc queries from six viewpoints inside \a shape (\a n samples) against
 * exact segment tests. */
template <int D>
void
addAgainstExact(const std::vector<Box>& shape, std::size_t n, PrecisionRecall& pr)
{
  const auto s = sampleBoxUnion(shape, n, 9);
  const auto data = makeData<D>(s);
  const DiscModel<D> model(data, nearestNeighbours(data, 8));
  DiscVisibilityQuery<D> q(model);
  std::mt19937 rng(4);
  for (int v = 0; v < 6; ++v) {
    const auto x = interiorViewpoint<D>(shape, v, rng);
    q.compute(x.data());
    for (std::size_t i = 0; i < s.size(); ++i)
      pr.add(q.visibleMask()[i] != 0, segmentInBoxUnion(shape, x.data(), &s.pos[D * i]));
  }
}

} // namespace

TEST(DiscVisibility, AgreesWithExactVisibilityOnBoxUnions)
{
  // Precision and recall against exact segment tests, over the L and random unions, 2D and 3D.
  PrecisionRecall pr3, pr2;
  addAgainstExact<3>(pcl_astar::test::lShape(), 20000, pr3);
  for (unsigned seed = 1; seed <= 3; ++seed)
    addAgainstExact<3>(pcl_astar::test::randomBoxUnion(3, 4, seed), 20000, pr3);
  for (unsigned seed = 1; seed <= 4; ++seed)
    addAgainstExact<2>(pcl_astar::test::randomBoxUnion(2, 4, seed), 4000, pr2);
  std::printf("3D: precision %.4f recall %.4f; 2D: precision %.4f recall %.4f\n", pr3.precision(),
              pr3.recall(), pr2.precision(), pr2.recall());
  EXPECT_GE(pr3.precision(), 0.98);
  EXPECT_GE(pr3.recall(), 0.97);
  EXPECT_GE(pr2.precision(), 0.98);
  EXPECT_GE(pr2.recall(), 0.97);
}

TEST(DiscVisibility, SubpixelDepthTestErrsLessThanThePixelCentre)
{
  // Against exact segment tests, the same queries with the bilinear depth test (the default)
  // and with the pixel centre's alone: fewer wrong answers in 3D (no more in 2D), with
  // precision and recall both as high.
  EXPECT_TRUE(DiscModel<3>::kDefaultSubpixel);
  PrecisionRecall centre[2], subpixel[2];
  for (unsigned seed = 1; seed <= 4; ++seed)
    for (const int dim : {2, 3}) {
      const auto shape = pcl_astar::test::randomBoxUnion(dim, 4, seed + 10);
      const auto s = sampleBoxUnion(shape, dim == 3 ? 20000 : 4000, 5);
      auto run = [&](auto dims) {
        constexpr int D = decltype(dims)::value;
        const auto data = makeData<D>(s);
        const auto nb = nearestNeighbours(data, 8);
        DiscModel<D> on(data, nb), off(data, nb);
        off.setSubpixel(false);
        ASSERT_TRUE(on.subpixel());
        DiscVisibilityQuery<D> q_on(on), q_off(off);
        std::mt19937 rng(seed);
        for (int v = 0; v < 6; ++v) {
          const auto x = interiorViewpoint<D>(shape, v, rng);
          q_on.compute(x.data());
          q_off.compute(x.data());
          for (std::size_t i = 0; i < s.size(); ++i) {
            const bool truth = segmentInBoxUnion(shape, x.data(), &s.pos[D * i]);
            subpixel[D - 2].add(q_on.visibleMask()[i] != 0, truth);
            centre[D - 2].add(q_off.visibleMask()[i] != 0, truth);
            // seesPoint asks the same test.
            if (i % 97 == 0)
              EXPECT_EQ(q_on.seesPoint(&s.pos[D * i], &s.nrm[D * i], on.radius(data.storageIndex(i))),
                        q_on.visibleMask()[i] != 0);
          }
        }
      };
      if (dim == 3)
        run(std::integral_constant<int, 3>{});
      else
        run(std::integral_constant<int, 2>{});
    }
  for (int d = 0; d < 2; ++d) {
    std::printf("[ info ] %dD: pixel centre P / R %.4f / %.4f (%zu wrong), subpixel %.4f / %.4f "
                "(%zu wrong)\n", d + 2, centre[d].precision(), centre[d].recall(),
                centre[d].fp + centre[d].fn, subpixel[d].precision(), subpixel[d].recall(),
                subpixel[d].fp + subpixel[d].fn);
    // (2D maps are fine enough that the two seldom differ: no more wrong answers there.)
    if (d == 1)
      EXPECT_LT(subpixel[d].fp + subpixel[d].fn, centre[d].fp + centre[d].fn) << "3D";
    else
      EXPECT_LE(subpixel[d].fp + subpixel[d].fn, centre[d].fp + centre[d].fn) << "2D";
    EXPECT_GE(subpixel[d].precision(), centre[d].precision() - 1e-3) << d + 2 << "D";
    EXPECT_GE(subpixel[d].recall(), centre[d].recall() - 1e-3) << d + 2 << "D";
  }
}

namespace {

/** One disc of the test below: its centre, its unit normal and its radius. */
struct OneDisc {
  std::vector<float> pos = std::vector<float>(3), nrm = std::vector<float>(3);
  double r = 0.0;
};

/** A random disc facing the origin, tilted: every fourth trial's direction next to the edge
 * between the faces of axes 0 and 1, every eighth also next to axis 2's (a corner). False for
 * one seen nearly edge-on (no footprint to speak of). */
bool
randomBackDisc(int trial, std::mt19937& rng, OneDisc& disc)
{
  std::uniform_real_distribution<double> uni(-1.0, 1.0), unit(0.0, 1.0);
  double dir[3], len = 0.0;
  for (double& c : dir)
    c = uni(rng);
  if (trial % 4 == 0)
    dir[1] = std::copysign(std::abs(dir[0]) * (1.0 + 0.02 * uni(rng)), dir[1]);
  if (trial % 8 == 0)
    dir[2] = std::copysign(std::abs(dir[0]) * (1.0 + 0.02 * uni(rng)), dir[2]);
  for (const double c : dir)
    len += c * c;
  len = std::sqrt(len);
  const double dist = 1.0 + 2.0 * unit(rng);
  double n[3], nlen = 0.0;
  for (int j = 0; j < 3; ++j) {
    disc.pos[j] = static_cast<float>(dir[j] / len * dist);
    n[j] = -dir[j] / len + 0.8 * uni(rng); // facing the viewpoint, tilted
  }
  for (const double c : n)
    nlen += c * c;
  for (int j = 0; j < 3; ++j)
    disc.nrm[j] = static_cast<float>(n[j] / std::sqrt(nlen));
  double nq = 0.0;
  for (int j = 0; j < 3; ++j)
    nq += static_cast<double>(disc.nrm[j]) * disc.pos[j];
  if (!(nq < -0.05 * dist))
    return false;
  disc.r = dist * (0.02 + 0.2 * unit(rng)); // under a quarter of the distance: kept whole
  return true;
}

/** The pixel centre rays from the origin of an R x R cube map that pass near the disc of centre
 * \a qp, unit normal \a qn and squared radius \a rr (rays grazing its rim, where either answer
 * rounds right, left out): each as a unit direction and whether it meets the disc. */
struct CentreRays {
  std::vector<std::pair<std::array<double, 3>, bool>> rays;
  std::size_t hits = 0, faces_hit = 0;

  CentreRays(const float* qp, const float* qn, double rr, int R)
  {
    for (int f = 0; f < 6; ++f) {
      const int a = f / 2, b0 = a == 0 ? 1 : 0, b1 = a == 2 ? 1 : 2;
      bool face_hit = false;
      for (int k1 = 0; k1 < R; ++k1)
        for (int k0 = 0; k0 < R; ++k0) {
          double w[3];
          w[a] = (f & 1) ? -1.0 : 1.0;
          w[b0] = (k0 + 0.5) * 2.0 / R - 1.0;
          w[b1] = (k1 + 0.5) * 2.0 / R - 1.0;
          face_hit = add(w, qp, qn, rr) || face_hit;
        }
      faces_hit += face_hit;
    }
  }

private:
  /** The ray through \a w, if near the disc; whether it meets it. */
  bool
  add(const double* w, const float* qp, const float* qn, double rr)
  {
    double nw = 0.0, nv = 0.0, w2 = 0.0, cosang = 0.0, q2 = 0.0;
    for (int j = 0; j < 3; ++j) {
      nw += static_cast<double>(qn[j]) * w[j];
      nv += static_cast<double>(qn[j]) * qp[j];
      w2 += w[j] * w[j];
      cosang += w[j] * qp[j];
      q2 += static_cast<double>(qp[j]) * qp[j];
    }
    // only the rays near the disc's direction
    if (cosang < std::cos(std::asin(std::min(1.0, std::sqrt(rr / q2))) + 0.2) * std::sqrt(w2 * q2))
      return false;
    const double t = nv / nw;
    double e2 = 0.0;
    for (int j = 0; j < 3; ++j)
      e2 += (t * w[j] - qp[j]) * (t * w[j] - qp[j]);
    if (std::abs(e2 / rr - 1.0) < 1e-6)
      return false; // on the rim: either answer rounds right
    const bool hit = t > 0.0 && e2 <= rr;
    hits += hit;
    rays.push_back({{w[0] / std::sqrt(w2), w[1] / std::sqrt(w2), w[2] / std::sqrt(w2)}, hit});
    return hit;
  }
};

} // namespace

TEST(DiscVisibility, ABackDiscHidesExactlyThePixelsWhoseCentreRaysMeetIt)
{
  // One back disc at a time (random direction, distance, radius and tilt; every fourth next to a
  // face's edge, every eighth at a corner of the cube map, so that both the footprint ellipse of
  // one face and the per-face paths run), and probes far behind it on every pixel centre ray
  // near it: with the pixel-centre test and no touch slack a probe is hidden exactly when its
  // pixel's centre ray meets the disc (brute force: ray against plane and radius).
  std::mt19937 rng(11);
  const int R = 48;
  const double x[3] = {0.0, 0.0, 0.0};
  std::size_t discs = 0, hidden = 0, probes = 0, across = 0;
  for (int trial = 0; trial < 400; ++trial) {
    OneDisc disc;
    if (!randomBackDisc(trial, rng, disc))
      continue;
    const auto data = pcl_astar::core::PointData<3>(disc.pos.data(), disc.nrm.data(), 1, true, 16);
    DiscModel<3> model(data, std::vector<float>{static_cast<float>(disc.r)});
    model.setResolution(R);
    model.setNearFront(0.0);
    model.setSubpixel(false);
    DiscVisibilityQuery<3> q(model);
    q.compute(x);
    const CentreRays near(data.position(0), data.normal(0),
                          static_cast<double>(model.radius(0)) * model.radius(0), R);
    if (near.hits == 0)
      continue; // between pixel centres: its own pixel is marked (AWallAFewSpacingsThick...)
    ++discs;
    across += near.faces_hit > 1;
    for (const auto& [w, hit] : near.rays) {
      const float p[3] = {static_cast<float>(50.0 * w[0]), static_cast<float>(50.0 * w[1]),
                          static_cast<float>(50.0 * w[2])};
      const float pn[3] = {static_cast<float>(w[0]), static_cast<float>(w[1]), static_cast<float>(w[2])};
      EXPECT_EQ(!q.seesPoint(p, pn, 0.0), hit) << "disc " << trial << " ray " << w[0] << " " << w[1] << " " << w[2];
      hidden += hit;
      ++probes;
    }
  }
  EXPECT_GT(discs, 200u);
  EXPECT_GT(across, 20u); // discs over a face's edge: the per-face path ran
  EXPECT_GT(hidden, 1000u);
  EXPECT_GT(probes, 2 * hidden);
}

TEST(DiscVisibility, AllOccludersNeverSeeMoreThanBackOnly)
{
  const auto shape = pcl_astar::test::randomBoxUnion(3, 5, 7);
  const auto s = sampleBoxUnion(shape, 15000, 2);
  const auto data = makeData<3>(s);
  DiscModel<3> back(data, nearestNeighbours(data, 8));
  DiscModel<3> all(data, nearestNeighbours(data, 8));
  all.setOccluders(DiscOccluders::All);
  DiscVisibilityQuery<3> qb(back), qa(all);
  const double x[3] = {0.5, 0.5, 0.5};
  qb.compute(x);
  qa.compute(x);
  for (std::size_t i = 0; i < s.size(); ++i)
    if (qa.visibleMask()[i])
      EXPECT_TRUE(qb.visibleMask()[i]) << i;
  // Deterministic: the same query twice gives the same set.
  const auto first = qb.visibleIndices();
  qb.compute(x);
  EXPECT_EQ(qb.visibleIndices(), first);
}

TEST(DiscVisibility, NearFrontDiscsHideWhatIsBehindTheWallNextToTheViewpoint)
{
  // Two parallel plates facing up (+z), a viewpoint just under the lower one: no disc is a back
  // disc, so back discs alone see both plates. The lower plate's discs near the viewpoint hide
  // the upper plate; the lower plate itself stays visible (its own discs are not in front of it).
  pcl_astar::test::Samples s;
  for (const double z : {0.0, 0.3})
    for (int i = 0; i < 60; ++i)
      for (int j = 0; j < 60; ++j) {
        const double p[3] = {i * 0.01, j * 0.01, z}, n[3] = {0.0, 0.0, 1.0};
        s.add(p, n);
      }
  const auto data = makeData<3>(s);
  const auto nb = nearestNeighbours(data, 8);
  DiscModel<3> back(data, nb), near(data, nb);
  back.setNearFront(0.0);
  near.setNearFront(40.0); // 40 median radii: 0.42, past the far corners of the lower plate
  DiscVisibilityQuery<3> qb(back), qn(near);
  const double x[3] = {0.3, 0.3, -0.06}; // far enough that the near discs keep their size
  EXPECT_EQ(qb.compute(x), s.size());
  qn.compute(x);
  std::size_t lower_seen = 0, upper_seen = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    (i < 3600 ? lower_seen : upper_seen) += qn.visibleMask()[i];
  EXPECT_EQ(lower_seen, 3600u);
  EXPECT_EQ(upper_seen, 0u);
}

TEST(DiscVisibility, FrontRadiusIsCutAtAValleyNotAtARidge)
{
  // A floor (z = 0) meeting a wall (x = 0.3) at a right angle. Seen from the side of the outward
  // normals (a valley: floor +z, wall -x) the wall's samples rise above the floor's plane on its
  // outer side, so the floor's discs next to the wall are cut; with the normals reversed (a
  // ridge seen from the other side) nothing rises and nothing is cut.
  for (const double sign : {1.0, -1.0}) {
    pcl_astar::test::Samples s;
    for (int i = 0; i < 30; ++i)
      for (int j = 0; j < 30; ++j) {
        const double floor_p[3] = {i * 0.01, j * 0.01, 0.0}, floor_n[3] = {0.0, 0.0, sign};
        s.add(floor_p, floor_n);
        const double wall_p[3] = {0.3, j * 0.01, 0.01 + i * 0.01}, wall_n[3] = {-sign, 0.0, 0.0};
        s.add(wall_p, wall_n);
      }
    const auto data = makeData<3>(s);
    const DiscModel<3> model(data, nearestNeighbours(data, 8));
    std::size_t cut_near_wall = 0, cut_far = 0;
    for (std::size_t i = 0; i < data.size(); ++i) {
      const float* p = data.position(i);
      EXPECT_LE(model.frontRadius(i), model.radius(i));
      if (p[2] != 0.f || p[1] < 0.05f || p[1] > 0.24f)
        continue; // floor samples away from the open ends only
      const bool cut = model.frontRadius(i) < model.radius(i);
      (p[0] > 0.275f ? cut_near_wall : cut_far) += cut;
    }
    if (sign > 0.0)
      EXPECT_EQ(cut_near_wall, 20u); // the row next to the wall, y from 0.05 to 0.24
    else
      EXPECT_EQ(cut_near_wall, 0u);
    EXPECT_EQ(cut_far, 0u) << "only the floor's row next to the wall rises to a neighbour";
  }
}

namespace {

/** The front discs that may stop a segment from \a x: those not seen nearly edge-on, within
 * \a limit of it. */
std::vector<std::size_t>
frontDiscsNear(const pcl_astar::core::PointData<3>& data, const double* x, double limit)
{
  std::vector<std::size_t> discs;
  for (std::size_t i = 0; i < data.size(); ++i) {
    double nu = 0.0, u2 = 0.0;
    for (int j = 0; j < 3; ++j) {
      const double u = data.position(i)[j] - x[j];
      nu += data.normal(i)[j] * u;
      u2 += u * u;
    }
    if (nu > DiscModel<3>::kNearFrontMinCos * std::sqrt(u2) && u2 < limit * limit)
      discs.push_back(i);
  }
  return discs;
}

/** Whether one of \a discs (each of its front radius, at most a quarter of its distance) meets
 * the segment from \a x to point \a i more than touch + 2 of its radii in front of it. */
bool
stoppedInFront(const pcl_astar::core::PointData<3>& data, const DiscModel<3>& near, const std::vector<std::size_t>& discs,
               const double* x, std::size_t i)
{
  double u[3], len = 0.0;
  for (int j = 0; j < 3; ++j) {
    u[j] = data.position(i)[j] - x[j];
    len += u[j] * u[j];
  }
  len = std::sqrt(len);
  const double front_limit = len - (near.touch() + 2.0) * near.radius(i);
  for (std::size_t d = 0; d < discs.size() && front_limit > 0.0; ++d) {
    const std::size_t o = discs[d];
    double v[3], nv = 0.0, nw = 0.0, v2 = 0.0;
    for (int j = 0; j < 3; ++j) {
      v[j] = data.position(o)[j] - x[j];
      nv += data.normal(o)[j] * v[j];
      nw += data.normal(o)[j] * u[j];
      v2 += v[j] * v[j];
    }
    if (!(nw > 0.0))
      continue;
    const double lambda = nv / nw, r = std::min<double>(near.frontRadius(o), 0.25 * std::sqrt(v2));
    double e2 = 0.0;
    for (int j = 0; j < 3; ++j)
      e2 += (lambda * u[j] - v[j]) * (lambda * u[j] - v[j]);
    if (lambda * len < front_limit && e2 <= r * r)
      return true;
  }
  return false;
}

} // namespace

TEST(DiscVisibility, NearFrontDiscsHideExactlyThePointsTheirDiscsStop)
{
  // The near front test is exact: a point is visible with it when it is visible by the back discs
  // and no front disc within the distance meets its segment more than touch + 2 of its radii in
  // front of it (brute force over the discs not seen nearly edge-on, each of its front radius, at
  // most a quarter of its distance).
  const auto shape = pcl_astar::test::randomBoxUnion(3, 5, 7);
  const auto s = sampleBoxUnion(shape, 15000, 2);
  const auto data = makeData<3>(s);
  const auto nb = nearestNeighbours(data, 8);
  DiscModel<3> back(data, nb), near(data, nb);
  back.setNearFront(0.0);
  const double k = 30.0;
  near.setNearFront(k);
  DiscVisibilityQuery<3> qb(back), qn(near);
  std::size_t hidden_by_near = 0;
  for (const auto& x : {std::array<double, 3>{0.5, 0.5, 0.5}, std::array<double, 3>{0.2, 0.7, 0.4}}) {
    qb.compute(x.data());
    qn.compute(x.data());
    const std::vector<std::size_t> discs = frontDiscsNear(data, x.data(), k * near.medianRadius());
    ASSERT_FALSE(discs.empty());
    for (std::size_t i = 0; i < data.size(); ++i) {
      const std::uint32_t in = data.originalIndex(i);
      const bool stopped = stoppedInFront(data, near, discs, x.data(), i);
      const bool expected = qb.visibleMask()[in] && !stopped;
      EXPECT_EQ(qn.visibleMask()[in] != 0, expected) << "point " << in;
      hidden_by_near += qb.visibleMask()[in] && stopped;
    }
  }
  EXPECT_GT(hidden_by_near, 0u); // the test would pass with the rule off otherwise
}

namespace {

/** Queries each viewpoint with \a one and with \a two and \a three (set to split): the same
 * counts, masks and nearest sample. Returns what \a one saw over all viewpoints. */
std::size_t
expectAsOneThread(DiscVisibilityQuery<3>& one, DiscVisibilityQuery<3>& two, DiscVisibilityQuery<3>& three,
                  const std::vector<std::array<double, 3>>& viewpoints)
{
  std::size_t seen = 0;
  for (const auto& x : viewpoints) {
    const std::size_t n1 = one.compute(x.data());
    seen += n1;
    EXPECT_EQ(two.compute(x.data()), n1);
    EXPECT_EQ(three.compute(x.data()), n1);
    EXPECT_EQ(two.visibleMask(), one.visibleMask());
    EXPECT_EQ(three.visibleMask(), one.visibleMask());
    EXPECT_EQ(two.nearestIsBackPoint(), one.nearestIsBackPoint());
    EXPECT_EQ(three.nearestDistance(), one.nearestDistance());
  }
  return seen;
}

} // namespace

TEST(DiscVisibility, OneQueryOnSeveralThreadsGivesTheSequentialResult)
{
  // Above 16,384 points a query splits its passes over threads (maps merged by their minimum):
  // masks, counts and the nearest-sample test must be those of one thread, for both occluder
  // rules, from inside and from outside.
  const auto shape = pcl_astar::test::randomBoxUnion(3, 5, 11);
  const auto s = sampleBoxUnion(shape, 40000, 3);
  ASSERT_GT(s.size(), 16384u);
  const auto data = makeData<3>(s);
  const pcl_astar::core::Neighbours nb = nearestNeighbours(data, 8);
  for (const DiscOccluders rule : {DiscOccluders::Back, DiscOccluders::All}) {
    DiscModel<3> model(data, nb);
    model.setOccluders(rule);
    model.setNearFront(rule == DiscOccluders::Back ? 30.0 : 0.0);
    DiscVisibilityQuery<3> one(model), two(model), three(model);
    two.setThreads(2);
    three.setThreads(3);
    expectAsOneThread(one, two, three, {{0.5, 0.5, 0.5}, {0.2, 0.7, 0.4}, {5.0, -3.0, 2.0}});
  }
}

TEST(DiscVisibility, ASmallQuerySplitOnRequestGivesTheSequentialResult)
{
  // setThreads(t, parallel_points) splits queries below kParallelPoints (the decomposition's
  // coarse scores do when no other candidate is left for the other threads): the result must be
  // one thread's, whatever the split.
  const auto shape = pcl_astar::test::randomBoxUnion(3, 4, 5);
  const auto s = sampleBoxUnion(shape, 6000, 9);
  ASSERT_LT(s.size(), DiscVisibilityQuery<3>::kParallelPoints);
  const auto data = makeData<3>(s);
  DiscModel<3> model(data, nearestNeighbours(data, 8));
  DiscVisibilityQuery<3> one(model), two(model), three(model);
  two.setThreads(2, 0);
  three.setThreads(3, 4096);
  EXPECT_GT(expectAsOneThread(one, two, three, {{0.5, 0.5, 0.5}, {0.3, 0.6, 0.2}, {-4.0, 2.0, 3.0}}), 0u);
}

TEST(DiscVisibility, RadiusScaleFollowsTheSampling)
{
  // Uniform random samples need larger discs than a regular grid of the same spacing.
  const auto random = sampleBoxUnion({Box{{0, 0, 0}, {1, 1, 1}}}, 20000, 3);
  const auto rdata = makeData<3>(random);
  EXPECT_NEAR(DiscModel<3>::scaleFromSampling(nearestNeighbours(rdata, 8)), 1.0, 1e-9);
  pcl_astar::test::Samples grid;
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 100; ++j) {
      const double p[3] = {i * 0.01, j * 0.01, 0.0}, n[3] = {0.0, 0.0, -1.0};
      grid.add(p, n);
    }
  const auto gdata = makeData<3>(grid);
  EXPECT_NEAR(DiscModel<3>::scaleFromSampling(nearestNeighbours(gdata, 8)),
              DiscModel<3>::kDefaultScale, 1e-9);
  const DiscModel<3> model(gdata, nearestNeighbours(gdata, 8));
  EXPECT_NEAR(model.scale(), DiscModel<3>::kDefaultScale, 1e-9);
  // d6 on a square grid: the diagonal, sqrt(2) spacings.
  EXPECT_NEAR(model.medianRadius(), DiscModel<3>::kDefaultScale * std::sqrt(2.0) * 0.01, 1e-6);
}

TEST(DiscVisibility, RefusesBadParameters)
{
  const auto s = pcl_astar::test::sampleSphere(3, 500, 1.0, 3);
  const auto data = makeData<3>(s);
  const auto nb = nearestNeighbours(data, 8);
  EXPECT_THROW(DiscModel<3>(data, nb, -0.5), std::invalid_argument);
  EXPECT_THROW(DiscModel<3>(data, nb, std::nan("")), std::invalid_argument);
  EXPECT_THROW(DiscModel<3>(data, nb, 0.75, 0), std::invalid_argument);
  EXPECT_THROW(DiscModel<3>(data, std::vector<float>(3, 0.1f)), std::invalid_argument);
  std::vector<float> radii(s.size(), 0.1f);
  radii[7] = -1.f;
  EXPECT_THROW(DiscModel<3>(data, radii), std::invalid_argument);
  DiscModel<3> model(data, nb);
  EXPECT_THROW(model.setResolution(2), std::invalid_argument);
  EXPECT_THROW(model.setTouch(-1.0), std::invalid_argument);
  EXPECT_THROW(model.setNearFront(-1.0), std::invalid_argument);
  EXPECT_THROW(model.setNearFront(std::numeric_limits<double>::infinity()), std::invalid_argument);
  DiscVisibilityQuery<3> q(model);
  const double bad[3] = {0.0, std::numeric_limits<double>::infinity(), 0.0};
  EXPECT_THROW(q.compute(bad), std::invalid_argument);
}
