/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The grid k-nearest-neighbour search against brute force: exact lists, nearest first, ties to
 * the lower index, on even, uneven, clustered and degenerate point sets in 2D, 3D and 4D.
 */
#include "shapes.h"

#include <pcl_astar/core/huge_pages.h>
#include <pcl_astar/core/neighbours.h>
#include <pcl_astar/core/point_data.h>
#include <pcl_astar/core/sort_keys.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <random>
#include <vector>

using namespace pcl_astar::core;

namespace {

/** Brute force: for each point the k nearest others by (squared distance in double, index). */
template <int D>
Neighbours
bruteForce(const std::vector<float>& pos, std::size_t k)
{
  const std::size_t n = pos.size() / D;
  Neighbours nb;
  nb.count = std::min(k, n - 1);
  std::vector<std::pair<double, std::uint32_t>> all;
  for (std::size_t i = 0; i < n; ++i) {
    all.clear();
    for (std::size_t t = 0; t < n; ++t) {
      if (t == i)
        continue;
      double d2 = 0.0;
      for (int j = 0; j < D; ++j) {
        const double v = static_cast<double>(pos[t * D + j]) - pos[i * D + j];
        d2 += v * v;
      }
      all.emplace_back(d2, static_cast<std::uint32_t>(t));
    }
    std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(nb.count), all.end());
    for (std::size_t j = 0; j < nb.count; ++j) {
      nb.index.push_back(all[j].second);
      nb.distance.push_back(static_cast<float>(std::sqrt(all[j].first)));
    }
  }
  return nb;
}

template <int D>
void
expectSameAsBruteForce(const std::vector<float>& pos, std::size_t k, const char* what)
{
  const std::size_t n = pos.size() / D;
  const Neighbours want = bruteForce<D>(pos, k);
  for (const int threads : {1, 2}) {
    const Neighbours got = nearestNeighbours<D>(pos.data(), n, k, threads);
    ASSERT_EQ(got.count, want.count) << what;
    EXPECT_EQ(got.index, want.index) << what << ", " << threads << " thread(s)";
    EXPECT_EQ(got.distance, want.distance) << what;
  }
  // Through PointData (storage order differs from input order): the same rows in input order.
  std::vector<float> nrm(pos.size(), 0.f);
  for (std::size_t i = 0; i < n; ++i)
    nrm[i * D] = 1.f;
  const PointData<D> data(pos.data(), nrm.data(), n, true, 16);
  const Neighbours via = nearestNeighbours(data, k, 2);
  EXPECT_EQ(via.index, want.index) << what << " (PointData)";
}

std::vector<float>
uniformCube(std::size_t n, int dim, unsigned seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<float> pos(n * static_cast<std::size_t>(dim));
  for (auto& v : pos)
    v = u(rng);
  return pos;
}

} // namespace

TEST(Neighbours, GridSearchIsExactOnATorusSurface)
{
  const auto s = pcl_astar::test::sampleTorus(3000, 1.0, 0.3, 7);
  expectSameAsBruteForce<3>(s.pos, 16, "torus, k 16");
  expectSameAsBruteForce<3>(s.pos, 1, "torus, k 1");
}

TEST(Neighbours, GridSearchIsExactOnUnevenAndClusteredSets)
{
  // A dense ball beside a sparse shell, and a few far outliers: the search must widen.
  std::mt19937 rng(3);
  std::normal_distribution<float> g(0.f, 1.f);
  std::vector<float> pos;
  for (int i = 0; i < 2000; ++i)
    for (int j = 0; j < 3; ++j)
      pos.push_back(0.01f * g(rng));
  for (int i = 0; i < 300; ++i) {
    float v[3] = {g(rng), g(rng), g(rng)};
    const float l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (float c : v)
      pos.push_back(5.f * c / l);
  }
  for (const float far : {100.f, -250.f, 1000.f})
    pos.insert(pos.end(), {far, 0.5f * far, 0.f});
  expectSameAsBruteForce<3>(pos, 16, "cluster, shell and outliers");
  expectSameAsBruteForce<3>(pos, 40, "cluster, shell and outliers, k 40");
}

TEST(Neighbours, GridSearchBreaksTiesByTheLowerIndex)
{
  // An integer lattice: many equal distances, and repeated positions.
  std::vector<float> pos;
  for (int x = 0; x < 12; ++x)
    for (int y = 0; y < 12; ++y)
      for (int z = 0; z < 3; ++z)
        pos.insert(pos.end(), {static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)});
  pos.insert(pos.end(), pos.begin(), pos.begin() + 60); // 20 points twice
  expectSameAsBruteForce<3>(pos, 8, "lattice with repeats");
}

TEST(Neighbours, GridSearchInTwoAndFourDimensionsAndDegenerateSets)
{
  expectSameAsBruteForce<2>(uniformCube(1500, 2, 1), 10, "2D square");
  expectSameAsBruteForce<4>(uniformCube(1500, 4, 2), 10, "4D cube");
  // A flat set in 3D (z = 0), a line, and every point at one position.
  auto flat = uniformCube(1000, 3, 4);
  for (std::size_t i = 2; i < flat.size(); i += 3)
    flat[i] = 0.f;
  expectSameAsBruteForce<3>(flat, 12, "plane in 3D");
  std::vector<float> line;
  for (int i = 0; i < 500; ++i)
    line.insert(line.end(), {0.37f * static_cast<float>(i), 0.f, 0.f});
  expectSameAsBruteForce<3>(line, 6, "line in 3D");
  const std::vector<float> same(3 * 50, 2.5f);
  expectSameAsBruteForce<3>(same, 7, "one position");
  // Fewer points than k: every other point.
  expectSameAsBruteForce<3>(uniformCube(5, 3, 5), 16, "five points");
  EXPECT_EQ(nearestNeighbours<3>(same.data(), 1, 4).count, 0u);
  EXPECT_EQ(nearestNeighbours<3>(nullptr, 0, 4).count, 0u);
}

TEST(Neighbours, NearestIndicesOfOutsidePointsAreExact)
{
  // Queries near the fixed points, far outside their box, exactly on them, and on a lattice of
  // ties: the index of the nearest fixed point, ties to the lower index, as brute force.
  const auto torus = pcl_astar::test::sampleTorus(2000, 1.0, 0.3, 5);
  std::vector<float> fixed(torus.pos.begin(), torus.pos.end());
  for (int x = 0; x < 5; ++x)
    for (int y = 0; y < 5; ++y)
      fixed.insert(fixed.end(), {3.f + x, 3.f + y, 0.f});
  fixed.insert(fixed.end(), {3.f, 3.f, 0.f}); // a repeat: the lower index wins
  std::vector<float> queries = uniformCube(3000, 3, 9);
  for (auto& v : queries)
    v *= 1.6f;
  queries.insert(queries.end(), {100.f, -50.f, 7.f, -1e4f, 0.f, 0.f, 3.5f, 3.5f, 0.f, 4.f, 5.f, 0.f});
  queries.insert(queries.end(), fixed.begin(), fixed.begin() + 30); // on fixed points
  const std::size_t nf = fixed.size() / 3, nq = queries.size() / 3;
  std::vector<std::uint32_t> want(nq);
  for (std::size_t q = 0; q < nq; ++q) {
    std::pair<double, std::uint32_t> best(std::numeric_limits<double>::infinity(), 0);
    for (std::size_t f = 0; f < nf; ++f) {
      double d2 = 0.0;
      for (int j = 0; j < 3; ++j) {
        const double v = static_cast<double>(fixed[3 * f + j]) - queries[3 * q + j];
        d2 += v * v;
      }
      best = std::min(best, std::make_pair(d2, static_cast<std::uint32_t>(f)));
    }
    want[q] = best.second;
  }
  for (const int threads : {1, 2})
    EXPECT_EQ(nearestIndices<3>(fixed.data(), nf, queries.data(), nq, threads), want);
  // The same queries read in place from records of 5 floats (x y z and two others).
  std::vector<float> records(5 * nq, -7.f);
  for (std::size_t q = 0; q < nq; ++q)
    std::copy_n(queries.data() + 3 * q, 3, records.data() + 5 * q);
  EXPECT_EQ(nearestIndices<3>(fixed.data(), nf, records.data(), nq, 2, 5), want);
  records[5 * 7 + 1] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(nearestIndices<3>(fixed.data(), nf, records.data(), nq, 1, 5), std::invalid_argument);
  EXPECT_EQ(nearestIndices<3>(fixed.data(), 0, queries.data(), 2),
            std::vector<std::uint32_t>(2, 0xffffffffu));
  const float bad[3] = {0.f, std::numeric_limits<float>::quiet_NaN(), 0.f};
  EXPECT_THROW(nearestIndices<3>(fixed.data(), nf, bad, 1), std::invalid_argument);
  const float two_bad[6] = {0.f, 0.f, 0.f, 1.f, std::numeric_limits<float>::infinity(), 0.f};
  EXPECT_THROW(nearestNeighbours<3>(two_bad, 2, 1), std::invalid_argument);
}

TEST(HugePages, ResizeAssignAndReserveBehaveAsTheVectorCallsTheyReplace)
{
  // Big enough (24 MB) for the advice to be given, and small ones where it is not: the same
  // sizes, values and contents as resize, assign and reserve.
  for (const std::size_t n : {std::size_t(0), std::size_t(10), std::size_t(3) << 20}) {
    std::vector<std::uint64_t> a;
    pcl_astar::core::resizeHuge(a, n);
    ASSERT_EQ(a.size(), n);
    EXPECT_TRUE(std::all_of(a.begin(), a.end(), [](std::uint64_t v) { return v == 0; }));
    std::vector<float> b;
    pcl_astar::core::assignHuge(b, n, 2.5f);
    ASSERT_EQ(b.size(), n);
    EXPECT_TRUE(std::all_of(b.begin(), b.end(), [](float v) { return v == 2.5f; }));
    std::vector<int> c = {4, 5, 6};
    pcl_astar::core::reserveHuge(c, n);
    EXPECT_GE(c.capacity(), n);
    EXPECT_EQ(c, (std::vector<int>{4, 5, 6}));
    // resize keeps the elements there are.
    std::vector<int> d = {1, 2};
    pcl_astar::core::resizeHuge(d, n + 2);
    ASSERT_EQ(d.size(), n + 2);
    EXPECT_EQ(d[0], 1);
    EXPECT_EQ(d[1], 2);
    // A vector already large enough keeps its storage.
    const std::uint64_t* before = a.data();
    pcl_astar::core::resizeHuge(a, n / 2);
    EXPECT_EQ(a.data(), before);
    EXPECT_EQ(a.size(), n / 2);
  }
  pcl_astar::core::adviseHugePages(nullptr, std::size_t(1) << 30); // ignored
}

TEST(SortKeyed, SortsAsStdSortDoesWhenTheIndicesAscend)
{
  // Both paths (std::stable_sort below 65,536 pairs, the radix sort above), many equal keys,
  // keys that differ only in their low or only in their high digits (skipped passes), and the
  // largest key.
  std::mt19937_64 rng(9);
  for (const std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{5000}, std::size_t{300000}})
    for (const int kind : {0, 1, 2}) {
      std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(n);
      for (std::size_t i = 0; i < n; ++i) {
        std::uint64_t k = rng();
        if (kind == 0)
          k %= 1000; // many ties, high digits all zero
        else if (kind == 1)
          k = (k % 7) << 48; // only the top digit varies
        if (i % 50 == 3)
          k = ~std::uint64_t{0};
        keyed[i] = {k, static_cast<std::uint32_t>(i)};
      }
      auto want = keyed;
      std::sort(want.begin(), want.end());
      pcl_astar::core::sortKeyed(keyed);
      ASSERT_EQ(keyed, want) << "n " << n << ", kind " << kind;
    }
}
