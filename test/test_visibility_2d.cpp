/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * epsilon-visibility on points sampled along real 2D polygons (../shared/data/models/2d)
 * against exact segment-polygon visibility.
 */
#include "shapes.h"

#include <pcl_astar/core/decomposition.h>
#include <pcl_astar/core/visibility.h>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

using namespace pcl_astar::core;

namespace {

struct Polygon {
  std::vector<std::vector<std::array<double, 2>>> rings;
  double minx = INFINITY, miny = INFINITY, maxx = -INFINITY, maxy = -INFINITY;
};

bool
readPoly(const std::string& path, Polygon& poly)
{
  std::ifstream in(path);
  if (!in)
    return false;
  std::string line;
  std::stringstream body;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#')
      body << line << '\n';
  std::size_t rings = 0;
  body >> rings;
  for (std::size_t r = 0; r < rings; ++r) {
    std::size_t count = 0;
    body >> count;
    std::vector<std::array<double, 2>> ring(count);
    for (auto& p : ring) {
      body >> p[0] >> p[1];
      poly.minx = std::min(poly.minx, p[0]);
      poly.maxx = std::max(poly.maxx, p[0]);
      poly.miny = std::min(poly.miny, p[1]);
      poly.maxy = std::max(poly.maxy, p[1]);
    }
    poly.rings.push_back(ring);
  }
  return static_cast<bool>(body) && !poly.rings.empty();
}

struct Edge {
  std::array<double, 2> a, b;
};

std::vector<Edge>
edges(const Polygon& poly)
{
  std::vector<Edge> out;
  for (const auto& ring : poly.rings)
    for (std::size_t k = 0; k < ring.size(); ++k)
      out.push_back({ring[k], ring[(k + 1) % ring.size()]});
  return out;
}

double
cross(const std::array<double, 2>& o, const std::array<double, 2>& a, const std::array<double, 2>& b)
{
  return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

/** Whether segments pq and ab share a point (closed segments, collinear overlap included). */
bool
segmentsMeet(const std::array<double, 2>& p, const std::array<double, 2>& q, const Edge& e)
{
  const double d1 = cross(e.a, e.b, p), d2 = cross(e.a, e.b, q);
  const double d3 = cross(p, q, e.a), d4 = cross(p, q, e.b);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return true;
  auto on = [](const std::array<double, 2>& o, const std::array<double, 2>& a,
               const std::array<double, 2>& b, double c) {
    return c == 0 && std::min(o[0], a[0]) <= b[0] && b[0] <= std::max(o[0], a[0]) &&
           std::min(o[1], a[1]) <= b[1] && b[1] <= std::max(o[1], a[1]);
  };
  return on(e.a, e.b, p, d1) || on(e.a, e.b, q, d2) || on(p, q, e.a, d3) || on(p, q, e.b, d4);
}

bool
insidePolygon(const std::vector<Edge>& es, double x, double y)
{
  bool in = false;
  for (const auto& e : es)
    if ((e.a[1] > y) != (e.b[1] > y)) {
      const double xi = e.a[0] + (y - e.a[1]) / (e.b[1] - e.a[1]) * (e.b[0] - e.a[0]);
      if (xi > x)
        in = !in;
    }
  return in;
}

double
distanceToEdge(const Edge& e, double x, double y)
{
  const double ex = e.b[0] - e.a[0], ey = e.b[1] - e.a[1];
  double t = ((x - e.a[0]) * ex + (y - e.a[1]) * ey) / (ex * ex + ey * ey);
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(e.a[0] + t * ex - x, e.a[1] + t * ey - y);
}

struct Sampled {
  pcl_astar::test::Samples s;
  std::vector<std::size_t> edge_of; // edge index of each sample
  double spacing = 0.0;
};

/** Samples at a regular spacing along every edge (at edge-interior positions), with the outward
 * normal (dy, -dx): outward for the counter-clockwise outer ring and the clockwise holes. */
Sampled
sampleEdges(const std::vector<Edge>& es, std::size_t n_target)
{
  double perimeter = 0.0;
  for (const auto& e : es)
    perimeter += std::hypot(e.b[0] - e.a[0], e.b[1] - e.a[1]);
  Sampled out;
  out.s.dim = 2;
  out.spacing = perimeter / static_cast<double>(n_target);
  for (std::size_t k = 0; k < es.size(); ++k) {
    const Edge& e = es[k];
    const double len = std::hypot(e.b[0] - e.a[0], e.b[1] - e.a[1]);
    const auto count = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(len / out.spacing)));
    const double nrm[2] = {(e.b[1] - e.a[1]) / len, -(e.b[0] - e.a[0]) / len};
    for (std::size_t i = 0; i < count; ++i) {
      const double t = (static_cast<double>(i) + 0.5) / static_cast<double>(count);
      const double p[2] = {e.a[0] + t * (e.b[0] - e.a[0]), e.a[1] + t * (e.b[1] - e.a[1])};
      out.s.add(p, nrm);
      out.edge_of.push_back(k);
    }
  }
  return out;
}

struct Result {
  pcl_astar::test::PrecisionRecall pr;
  std::size_t viewpoints = 0;
};

Result
measure(const std::string& file, std::size_t n_samples, double eps, int viewpoints, unsigned seed)
{
  Polygon poly;
  EXPECT_TRUE(readPoly(file, poly)) << file;
  const auto es = edges(poly);
  const Sampled smp = sampleEdges(es, n_samples);
  const PointData<2> data(smp.s.pos.data(), smp.s.nrm.data(), smp.s.size());
  EpsilonVisibilityQuery<2> q(data, eps);
  const double diag = std::hypot(poly.maxx - poly.minx, poly.maxy - poly.miny);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(poly.minx, poly.maxx), uy(poly.miny, poly.maxy);
  Result r;
  int tries = 0;
  while (static_cast<int>(r.viewpoints) < viewpoints && ++tries < 1000000) {
    const double x = ux(rng), y = uy(rng);
    if (!insidePolygon(es, x, y))
      continue;
    double clearance = INFINITY;
    for (const auto& e : es)
      clearance = std::min(clearance, distanceToEdge(e, x, y));
    if (clearance < 1e-3 * diag)
      continue; // guards on the boundary are a separate question
    ++r.viewpoints;
    const double g[2] = {x, y};
    q.compute(g);
    // Exact visibility: the segment from the guard to the sample meets no edge but its own.
    const std::array<double, 2> gp{x, y};
    for (std::size_t k = 0; k < smp.s.size(); ++k) {
      const std::array<double, 2> p{smp.s.pos[2 * k], smp.s.pos[2 * k + 1]};
      bool visible = true;
      for (std::size_t e = 0; e < es.size() && visible; ++e)
        if (e != smp.edge_of[k] && segmentsMeet(gp, p, es[e]))
          visible = false;
      r.pr.add(q.visibleMask()[k] != 0, visible);
    }
  }
  return r;
}

std::string
polyPath(const char* name)
{
  return std::string(PCL_ASTAR_SHARED_DATA_DIR) + "/2d/" + name;
}

bool
haveData()
{
  return static_cast<bool>(std::ifstream(polyPath("dude.poly")));
}

/** Of the decomposed samples \a smp of \a poly, the fraction truly visible (exact segment
 * tests against the edges \a es) from their component's guard; \a worst gets the least such
 * fraction of one component. Every guard must be inside, or on the boundary (a seed that only
 * sees itself from its own position). */
double
trulySeenFraction(const Polygon& poly, const std::vector<Edge>& es, const Sampled& smp,
                  const DecompositionResult<2>& r, const char* file, double& worst)
{
  std::size_t truly = 0, total = 0;
  for (std::size_t g = 0; g < r.guards.size(); ++g) {
    const std::array<double, 2> gp{r.guards[g][0], r.guards[g][1]};
    double clearance = INFINITY;
    for (const auto& e : es)
      clearance = std::min(clearance, distanceToEdge(e, gp[0], gp[1]));
    const double diag = std::hypot(poly.maxx - poly.minx, poly.maxy - poly.miny);
    EXPECT_TRUE(insidePolygon(es, gp[0], gp[1]) || clearance < 1e-9 * diag)
        << file << ": guard " << g << " at " << gp[0] << ", " << gp[1] << " is outside";
    std::size_t t = 0, n = 0;
    for (std::size_t k = 0; k < smp.s.size(); ++k) {
      if (r.label[k] != static_cast<std::int32_t>(g))
        continue;
      ++n;
      const std::array<double, 2> p{smp.s.pos[2 * k], smp.s.pos[2 * k + 1]};
      bool visible = true;
      for (std::size_t e = 0; e < es.size() && visible; ++e)
        if (e != smp.edge_of[k] && segmentsMeet(gp, p, es[e]))
          visible = false;
      t += visible;
    }
    truly += t;
    total += n;
    if (n > 0)
      worst = std::min(worst, static_cast<double>(t) / static_cast<double>(n));
  }
  return static_cast<double>(truly) / static_cast<double>(total);
}

} // namespace

TEST(EpsilonVisibility2D, PolygonsAgainstExactVisibility)
{
  if (!haveData())
    GTEST_SKIP() << "shared 2D polygons not found under " << PCL_ASTAR_SHARED_DATA_DIR
                 << "/2d (set PCL_ASTAR_SHARED_DATA_DIR)";
  // Per polygon: samples, epsilon (degrees) and the bounds asserted. The run is deterministic
  // (fixed seeds), so the bounds sit just under the measured figures and catch regressions:
  // measured with this code, precision / recall at 0.5, 1, 2, 4 degrees were
  //   dude     0.993/0.995  0.998/0.989  1.000/0.974  1.000/0.950
  //   eberly3  1.000/0.985  1.000/0.975  1.000/0.942  1.000/0.891
  //   hilbert  0.875/0.921  0.978/0.855  0.995/0.795  0.998/0.670
  //   eberly6  1.000/0.955  1.000/0.923  1.000/0.869  1.000/0.795
  // Larger epsilon trades recall for precision, as the paper says. The Hilbert outline is a maze
  // of unit-wide corridors seen along their length: walls are grazed at shallow angles, so one
  // bucket either holds no wall sample (false visible) or too many (false hidden).
  struct Case {
    const char* file;
    std::size_t samples;
    double eps_deg;
    double min_precision, min_recall;
  };
  const Case cases[] = {
      {"dude.poly", 20000, 1.0, 0.99, 0.98},
      {"eberly3.poly", 20000, 0.5, 0.99, 0.97},
      {"hilbert.poly", 40000, 1.0, 0.96, 0.83},
      {"eberly6.poly", 40000, 0.5, 0.99, 0.94},
  };
  for (const Case& c : cases) {
    const Result r = measure(polyPath(c.file), c.samples, c.eps_deg * M_PI / 180.0, 10, 5);
    std::printf("[ info ] %-13s %zu samples, eps %.1f deg, %zu viewpoints: precision %.4f recall "
                "%.4f (tp %zu fp %zu fn %zu)\n",
                c.file, c.samples, c.eps_deg, r.viewpoints, r.pr.precision(), r.pr.recall(),
                r.pr.tp, r.pr.fp, r.pr.fn);
    EXPECT_EQ(r.viewpoints, 10u);
    EXPECT_GE(r.pr.precision(), c.min_precision) << c.file;
    EXPECT_GE(r.pr.recall(), c.min_recall) << c.file;
  }
}

TEST(StarDecomposition2D, PolygonsAreCoveredByTrulyStarShapedComponents)
{
  if (!haveData())
    GTEST_SKIP() << "shared 2D polygons not found under " << PCL_ASTAR_SHARED_DATA_DIR << "/2d";
  // Decompose the sampled polygons in 2D and measure, with exact segment tests, the fraction of
  // each component's points that its guard truly sees (what a user placing cameras needs).
  struct Case {
    const char* file;
    std::size_t samples;
    double eps_deg;
    double min_true_fraction;
  };
  // Measured with the default candidate pull of 0.2 (fraction, worst component): dude 0.999
  // (0.98), eberly3 1.000 (1.00), hilbert 0.959 (0.63), eberly6 0.926 (0.48). With the pull at
  // 0 (guards on the kernel's border, on some wall's line) hilbert fell to 0.07: that is why
  // candidates are pulled inward. Before guards were kept inside the shape (candidates and
  // starts whose nearest sample faces them are refused), eberly6 had a guard in a hole (0.86).
  // Eberly6's guards near its small holes see walls at grazing angles where buckets hold no
  // back sample; the bounds sit just under the measurements.
  const Case cases[] = {{"dude.poly", 10000, 1.0, 0.99},
                        {"eberly3.poly", 10000, 1.0, 0.99},
                        {"hilbert.poly", 20000, 1.0, 0.94},
                        {"eberly6.poly", 20000, 0.5, 0.91}};
  for (const Case& c : cases) {
    Polygon poly;
    ASSERT_TRUE(readPoly(polyPath(c.file), poly));
    const auto es = edges(poly);
    const Sampled smp = sampleEdges(es, c.samples);
    const PointData<2> data(smp.s.pos.data(), smp.s.nrm.data(), smp.s.size());
    DecompositionOptions opt;
    opt.epsilon = c.eps_deg * M_PI / 180.0;
    opt.seed = 1;
    StarDecomposer<2> dec(data, opt);
    const auto r = dec.run();
    EXPECT_EQ(r.covered, smp.s.size()) << c.file;
    EXPECT_GE(r.guards.size(), r.lower_bound) << c.file;
    double worst = 1.0;
    const double fraction = trulySeenFraction(poly, es, smp, r, c.file, worst);
    std::printf("[ info ] %-13s %zu samples, eps %.1f deg: %zu guards, lower bound %zu, truly "
                "visible from own guard %.4f (worst component %.4f)\n",
                c.file, smp.s.size(), c.eps_deg, r.guards.size(), r.lower_bound, fraction, worst);
    EXPECT_GE(fraction, c.min_true_fraction) << c.file;
  }
}
