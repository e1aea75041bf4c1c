/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The point-cloud winding number: inside and outside of a sphere, a torus and a thin plate at
 * several distances, "undecided" rather than a guess near the surface, and its checks.
 */
#include "shapes.h"

#include <pcl_astar/core/winding_number.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

using pcl_astar::core::Inside;
using pcl_astar::core::WindingNumber;
using pcl_astar::test::makeData;

namespace {

/** Each sample's area when \a n samples cover \a total uniformly. */
std::vector<float>
uniformAreas(std::size_t n, double total)
{
  return std::vector<float>(n, static_cast<float>(total / static_cast<double>(n)));
}

} // namespace

TEST(WindingNumber, SphereInsideOutsideAndUndecidedNearTheSurface)
{
  const double r = 1.0;
  const std::size_t n = 8000;
  const auto s = pcl_astar::test::sampleSphere(3, n, r, 7);
  const auto data = makeData<3>(s);
  const WindingNumber<3> wn(data, uniformAreas(n, 4.0 * M_PI * r * r));
  const double spacing = std::sqrt(4.0 * M_PI * r * r / n); // about 0.04
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int q = 0; q < 300; ++q) {
    double v[3] = {g(rng), g(rng), g(rng)};
    const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (const double off : {-10.0, -3.0, -2.0, 2.0, 3.0, 10.0, 40.0}) { // spacings from the surface
      const double rad = r + off * spacing;
      const double x[3] = {rad * v[0] / len, rad * v[1] / len, rad * v[2] / len};
      EXPECT_EQ(wn.classify(x), off < 0 ? Inside::Yes : Inside::No) << "offset " << off;
    }
    // On the surface itself: never a confident wrong answer; mostly undecided.
    const double on[3] = {r * v[0] / len, r * v[1] / len, r * v[2] / len};
    EXPECT_NEAR(wn(on), 0.5, 0.35);
  }
  const double centre[3] = {0.0, 0.0, 0.0};
  EXPECT_NEAR(wn(centre), 1.0, 0.05); // order-0 far field: about 2% here
}

TEST(WindingNumber, TorusHoleIsOutside)
{
  const double R = 1.0, r = 0.3;
  const std::size_t n = 12000;
  const auto s = pcl_astar::test::sampleTorus(n, R, r, 5);
  const auto data = makeData<3>(s);
  const WindingNumber<3> wn(data, uniformAreas(n, 4.0 * M_PI * M_PI * R * r));
  const double in_tube[3] = {R, 0.0, 0.0}, in_hole[3] = {0.0, 0.0, 0.0}, above[3] = {R, 0.0, 0.5};
  const double inner_wall[3] = {R - 0.2, 0.0, 0.0}, outside[3] = {R + r + 0.2, 0.0, 0.0};
  EXPECT_EQ(wn.classify(in_tube), Inside::Yes);
  EXPECT_EQ(wn.classify(inner_wall), Inside::Yes);
  EXPECT_EQ(wn.classify(in_hole), Inside::No);
  EXPECT_EQ(wn.classify(above), Inside::No);
  EXPECT_EQ(wn.classify(outside), Inside::No);
}

TEST(WindingNumber, ThinPlateAndTwoDimensions)
{
  // A plate 1 x 1 x 0.1 sampled on its six faces: its mid-plane is inside, just above is not.
  const std::vector<pcl_astar::test::Box> plate{{{0.0, 0.0, 0.0}, {1.0, 1.0, 0.1}}};
  const auto s = pcl_astar::test::sampleBoxUnion(plate, 20000, 9);
  const auto data = makeData<3>(s);
  const WindingNumber<3> wn(data, uniformAreas(s.size(), 2.0 * (1.0 + 0.1 + 0.1)));
  const double mid[3] = {0.5, 0.5, 0.05}, above[3] = {0.5, 0.5, 0.2}, far[3] = {0.5, 0.5, 1.0};
  EXPECT_EQ(wn.classify(mid), Inside::Yes);
  EXPECT_EQ(wn.classify(above), Inside::No);
  EXPECT_EQ(wn.classify(far), Inside::No);
  // 2D: a circle of radius 1.
  const auto c = pcl_astar::test::sampleSphere(2, 2000, 1.0, 4);
  const auto data2 = makeData<2>(c);
  const WindingNumber<2> wn2(data2, uniformAreas(c.size(), 2.0 * M_PI));
  const double o[2] = {0.1, -0.2}, out2[2] = {1.5, 0.0};
  EXPECT_NEAR(wn2(o), 1.0, 0.01);
  EXPECT_EQ(wn2.classify(out2), Inside::No);
}

TEST(WindingNumber, RefusesNonsense)
{
  const auto s = pcl_astar::test::sampleSphere(3, 100, 1.0, 1);
  const auto tree = makeData<3>(s);
  const auto flat = makeData<3>(s, false);
  EXPECT_THROW(WindingNumber<3>(flat, uniformAreas(100, 1.0)), std::invalid_argument);
  EXPECT_THROW(WindingNumber<3>(tree, uniformAreas(99, 1.0)), std::invalid_argument);
  EXPECT_THROW(WindingNumber<3>(tree, uniformAreas(100, 1.0), 0.0), std::invalid_argument);
  auto bad = uniformAreas(100, 1.0);
  bad[3] = -1.f;
  EXPECT_THROW(WindingNumber<3>(tree, bad), std::invalid_argument);
  const WindingNumber<3> wn(tree, uniformAreas(100, 4.0 * M_PI));
  const double x[3] = {0.0, 0.0, 0.0};
  EXPECT_THROW(wn.classify(x, 0.5), std::invalid_argument);
}
