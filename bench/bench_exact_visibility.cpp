/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * epsilon-visibility against exact visibility on the shared meshes, and the true star-ness of
 * the decomposition. "x truly sees vertex p" when the segment from x to p (stopped 1e-6 of the
 * diagonal short of p, which lies on its own triangles) crosses no triangle: VTK's vtkOBBTree.
 *
 * For each model: the estimated epsilon, a decomposition (seed 1, limited expansion), then
 *  - precision / recall of epsilon-visibility from interior viewpoints (the first guards and
 *    random points inside the mesh, by vtkOBBTree::InsideOrOutside), at 0.5, 1 and 2 times the
 *    estimated epsilon, over every k-th point (at most ~12,000 per viewpoint);
 *  - the fraction of points truly visible from the guard they were assigned to, overall and
 *    for the worst component (components of at least 20 points).
 * Prints a Markdown table.
 *
 *   bench_exact_visibility [--models a.obj,...] [--data DIR] [--views N] [--random N]
 *                          [--dump DIR] [--expand none|limited|full] [--visibility disc|epsilon]
 *                          [--sample N] [--disc-scales s,...] [--touch t] [--occluders back|all]
 *                          [--resolution R] [--near-front k] [--decomp-near-front k]
 *                          [--subpixel 0|1]
 *                          [--refine none|prune|cover|exact]
 *                          [--start surface|deep|medial] [--seed-order farthest|random]
 * --refine, --start, --seed-order: the decomposition's refinement, starts and seed order
 * (defaults: the library's, exact with CBC, medial and farthest).
 * --visibility: the decomposition's model (default disc). --sample N: N points uniform on the
 * triangles (face normals) instead of the vertices. --disc-scales: the disc radius scales whose
 * precision / recall go to stderr (0, the default: from the sampling; the table shows the
 * first). --touch, --occluders, --resolution, --near-front (median radii; 0: back discs only),
 * --subpixel (DiscModel::setSubpixel):
 * the DiscModel settings of the precision / recall columns (the decomposition, whose first
 * guards are viewpoints, keeps its defaults: the same viewpoints for every setting).
 * --decomp-near-front: the decomposition's near front reach. With the environment
 * variable PERVIEW set, precision and recall per viewpoint go to stderr too; with FPDIAG set,
 * the misses per viewpoint by viewing angle and, for false positives, by how far in front of
 * the point the mesh blocks it.
 * --dump writes, per model, DIR/<model>.pcd (the points, x y z) and DIR/<model>_eval.txt (the
 * viewpoints, the targets, exact visibility and our prediction at the estimated epsilon, and
 * our time per query), for bench/hpr_compare.py to run Open3D's hidden point removal on the
 * same queries. Also reports how many guards lie outside the mesh (vtkOBBTree::InsideOrOutside)
 * and the true star-ness of the components whose guard is inside.
 */
#include "bench_common.h"
#include "exact_visibility.h"
#include "mesh_sampling.h"
#include "vtk_mesh.h"

#include <pcl_astar/io/cloud_io.h>
#include <pcl_astar/io/mesh_io.h>

#include <pcl_astar/core/disc_visibility.h>
#include <pcl_astar/core/neighbours.h>
#include <pcl_astar/core/visibility.h>
#include <pcl_astar/star_decomposition.h>

#include <pcl/io/pcd_io.h>

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace {

using pcl_astar::bench::Cloud;
using pcl_astar::bench::enumOr;
using pcl_astar::bench::ExactVisibility;
using Viewpoints = std::vector<std::array<double, 3>>;

struct PR {
  std::size_t tp = 0, fp = 0, fn = 0;
  double
  precision() const
  {
    return tp + fp ? static_cast<double>(tp) / static_cast<double>(tp + fp) : 1.0;
  }
  double
  recall() const
  {
    return tp + fn ? static_cast<double>(tp) / static_cast<double>(tp + fn) : 1.0;
  }
  /** Adds the counts of \a o (another viewpoint's). */
  void
  add(const PR& o)
  {
    tp += o.tp;
    fp += o.fp;
    fn += o.fn;
  }
};

/** The command line; see the comment at the top. */
struct Settings {
  std::string data = PCL_ASTAR_SHARED_DATA_DIR, models = pcl_astar::bench::kModels;
  int views = 10, randoms = 10;
  std::string dump, expand = "limited", scales_arg = "0", occluders = "back", visibility = "disc",
              refine = pcl_astar::core::toString(pcl_astar::core::defaultRefinement()), start = "medial";
  double touch = pcl_astar::core::DiscModel<3>::kDefaultTouch;
  int resolution = 0;
  int subpixel = -1; // the model's default
  double near_front = -1.0, decomp_near_front = -1.0; // the model's default
  std::size_t sample = 0; // 0: the mesh vertices; else this many points uniform on the triangles
  std::string seed_order = pcl_astar::core::toString(pcl_astar::core::DecompositionOptions{}.seed_order);
  std::vector<double> scales; ///< of --disc-scales

  bool
  parse(int argc, char** argv)
  {
    pcl_astar::bench::Options o;
    o.add("--models", models).add("--data", data).add("--views", views).add("--random", randoms);
    o.add("--dump", dump).add("--expand", expand).add("--disc-scales", scales_arg).add("--touch", touch);
    o.add("--visibility", visibility).add("--sample", sample).add("--occluders", occluders);
    o.add("--resolution", resolution).add("--near-front", near_front).add("--subpixel", subpixel);
    o.add("--decomp-near-front", decomp_near_front).add("--refine", refine).add("--start", start);
    o.add("--seed-order", seed_order);
    if (!o.parse(argc, argv, __FILE__))
      return false;
    for (const auto& t : pcl_astar::bench::split(scales_arg))
      scales.push_back(std::stod(t));
    return true;
  }
};

void
printHeader(const Settings& s)
{
  std::printf("Exact visibility by vtkOBBTree; viewpoints per model: up to %d guards + %d random "
              "interior points\n\n",
              s.views, s.randoms);
  std::printf("Decomposition: %s visibility, %s expansion, %s refinement, seed 1\n\n", s.visibility.c_str(),
              s.expand.c_str(), s.refine.c_str());
  std::printf("| model | points | eps (deg) | viewpoints | P / R at 0.5 eps | P / R at eps | "
              "P / R at 2 eps | disc P / R (scale) | ms per disc query | guards | truly seen from "
              "own guard | worst component | guards outside the mesh | coherence | seconds "
              "(decomposition) |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
}

/** A shared mesh and its points: the vertices (area-weighted normals) or, with --sample, points
 * uniform on the triangles (face normals). */
struct Model {
  std::vector<std::array<double, 3>> v;
  std::vector<std::vector<long>> faces;
  Cloud::Ptr cloud{new Cloud};
};

/** \a name's mesh and points; false, after its table row says why, when it cannot be read. */
bool
loadModel(const Settings& s, const std::string& name, Model& m)
{
  const std::string path = s.data + "/" + name;
  const std::string ext = name.substr(name.find_last_of('.') + 1);
  std::string error;
  if (!std::ifstream(path) || !pcl_astar::io::readMesh(path, ext, m.v, m.faces, error)) {
    std::printf("| %s | (not available: %s) |\n", name.c_str(), error.c_str());
    return false;
  }
  pcl_astar::MeshReport report;
  if (s.sample > 0 ? !pcl_astar::bench::sampleMesh(m.v, m.faces, s.sample, 1, *m.cloud, error)
                   : !pcl_astar::meshToPointNormals(m.v, m.faces, *m.cloud, report, error)) {
    std::printf("| %s | %s |\n", name.c_str(), error.c_str());
    return false;
  }
  return true;
}

/** The decomposition of a model (seed 1) and the epsilon its epsilon-visibility is measured at. */
struct Decomposed {
  std::vector<pcl::PointIndices> comps;
  pcl_astar::StarDecompositionStatistics stats;
  pcl::PointCloud<pcl::PointXYZ>::Ptr guards;
  double eps = 0.0, seconds = 0.0;
};

Decomposed
decompose(const Settings& s, const Cloud::Ptr& cloud)
{
  pcl::StarDecomposition<pcl::PointNormal> astar;
  astar.setInputCloud(cloud);
  astar.setSeed(1);
  astar.setExpansion(enumOr(s.expand, pcl_astar::core::Expansion::Limited));
  astar.setVisibilityModel(enumOr(s.visibility, pcl_astar::core::VisibilityModel::Disc));
  astar.setRefinement(enumOr(s.refine, pcl_astar::core::Refinement::Cover));
  if (s.decomp_near_front >= 0.0) {
    auto options = astar.getOptions();
    options.disc_near_front = s.decomp_near_front;
    astar.setOptions(options);
  }
  astar.setSeedOrder(enumOr(s.seed_order, pcl_astar::core::SeedOrder::Farthest));
  astar.setStart(enumOr(s.start, pcl_astar::core::Start::Medial));
  Decomposed d;
  const auto d0 = std::chrono::steady_clock::now();
  astar.extract(d.comps);
  d.seconds = pcl_astar::bench::secondsSince(d0);
  d.stats = astar.getStatistics();
  // Disc visibility uses no epsilon; epsilon-visibility is still measured at the one the data
  // call for.
  d.eps = astar.usesEpsilon()
              ? astar.getEpsilon()
              : pcl_astar::estimateEpsilon(pcl_astar::toCloudArrays(*cloud, *cloud, nullptr, 3),
                                           pcl_astar::EpsilonRule::Robust)
                    .epsilon;
  d.guards = astar.getGuards();
  return d;
}

/** The viewpoints: the first --views guards, and --random random points inside the mesh. */
Viewpoints
viewpoints(const Settings& s, const pcl::PointCloud<pcl::PointXYZ>& guards, const ExactVisibility& exact)
{
  Viewpoints vps;
  for (std::size_t g = 0; g < guards.size() && static_cast<int>(vps.size()) < s.views; ++g)
    vps.push_back({guards[g].x, guards[g].y, guards[g].z});
  const auto& b = exact.bounds;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(b.lo[0], b.hi[0]), uy(b.lo[1], b.hi[1]), uz(b.lo[2], b.hi[2]);
  for (int k = 0, tries = 0; k < s.randoms && tries < 100000; ++tries) {
    double x[3] = {ux(rng), uy(rng), uz(rng)};
    if (exact.inside(x)) {
      vps.push_back({x[0], x[1], x[2]});
      ++k;
    }
  }
  return vps;
}

/** The points with a normal as the core's arrays, and the queries' models on them: epsilon
 * visibility by flat scan, discs (one model per radius scale) on the box tree. Precision and
 * recall are counted on every stride-th of them (at most ~12,000 targets per viewpoint): exact
 * segment tests cost about 0.3 ms each on these meshes. */
struct Queries {
  Queries(const Settings& s, const Cloud& cloud)
  {
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const auto& p = cloud[i];
      if (p.normal_x == 0.f && p.normal_y == 0.f && p.normal_z == 0.f)
        continue;
      pos.insert(pos.end(), {p.x, p.y, p.z});
      nrm.insert(nrm.end(), {p.normal_x, p.normal_y, p.normal_z});
      valid.push_back(static_cast<std::uint32_t>(i));
    }
    pd = std::make_unique<pcl_astar::core::PointData<3>>(pos.data(), nrm.data(), valid.size(), false);
    pdt = std::make_unique<pcl_astar::core::PointData<3>>(pos.data(), nrm.data(), valid.size(), true);
    nb = pcl_astar::core::nearestNeighbours(*pdt, 8);
    for (const double sc : s.scales) {
      discs.push_back(std::make_unique<pcl_astar::core::DiscModel<3>>(*pdt, nb, sc));
      auto& d = *discs.back();
      d.setTouch(s.touch);
      d.setOccluders(s.occluders == "all" ? pcl_astar::core::DiscOccluders::All : pcl_astar::core::DiscOccluders::Back);
      if (s.resolution > 0)
        d.setResolution(s.resolution);
      if (s.near_front >= 0.0)
        d.setNearFront(s.near_front);
      if (s.subpixel >= 0)
        d.setSubpixel(s.subpixel != 0);
    }
    stride = (valid.size() + 11999) / 12000;
    for (std::size_t j = 0; j < valid.size(); j += stride)
      targets.push_back(static_cast<pcl::index_t>(valid[j]));
  }
  /** Precision and recall of \a mask (over the arrays) against \a truth (over the cloud), on
   * the targets. */
  PR
  tally(const std::uint8_t* mask, const std::vector<std::uint8_t>& truth) const
  {
    PR pr;
    for (std::size_t j = 0; j < valid.size(); j += stride) {
      const bool predicted = mask[j] != 0, real = truth[valid[j]] != 0;
      pr.tp += predicted && real;
      pr.fp += predicted && !real;
      pr.fn += !predicted && real;
    }
    return pr;
  }

  std::vector<float> pos, nrm;
  std::vector<std::uint32_t> valid; ///< cloud index of each array point
  std::unique_ptr<pcl_astar::core::PointData<3>> pd, pdt;
  pcl_astar::core::Neighbours nb;
  std::vector<std::unique_ptr<pcl_astar::core::DiscModel<3>>> discs;
  std::size_t stride = 1;
  pcl::Indices targets;
};

/** With --dump: the points (DIR/<stem>.pcd), and DIR/<stem>_eval.txt opened on its first line. */
void
openDump(const Settings& s, const std::string& name, const Cloud& cloud, const Queries& q, double eps,
         std::ofstream& eval)
{
  if (s.dump.empty())
    return;
  const std::string stem = name.substr(0, name.find('.'));
  pcl::PointCloud<pcl::PointXYZ> xyz;
  for (const auto i : q.valid)
    xyz.push_back(pcl::PointXYZ(cloud[i].x, cloud[i].y, cloud[i].z));
  pcl::io::savePCDFileBinary(s.dump + "/" + stem + ".pcd", xyz);
  eval.open(s.dump + "/" + stem + "_eval.txt");
  eval << "points " << q.valid.size() << " stride " << q.stride << " targets " << q.targets.size()
       << " epsilon_degrees " << eps * 180.0 / M_PI << "\n";
}

/** FPDIAG: the misses of one disc query by how squarely the point is seen (the cosine of its
 * normal with the view direction; below 0 it is a back point), and for the false positives the
 * distance from the point to the nearest mesh hit in front of it, in 6th neighbour distances
 * (small: the point's own surface bends in front of it; large: a leak through a far wall). */
void
missesByAngle(const Cloud& cloud, const Queries& q, ExactVisibility& exact, const std::vector<std::uint8_t>& truth,
              const std::uint8_t* mask, const double* x)
{
  std::size_t tp[4] = {}, fp[4] = {}, fn[4] = {}, near[3] = {}, from_view[3] = {};
  const double diag = exact.bounds.diag;
  vtkNew<vtkPoints> hits;
  for (std::size_t j = 0; j < q.valid.size(); j += q.stride) {
    const auto& pt = cloud[q.valid[j]];
    const double pp[3] = {pt.x, pt.y, pt.z}, d[3] = {pp[0] - x[0], pp[1] - x[1], pp[2] - x[2]};
    const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    const double c = (pt.normal_x * d[0] + pt.normal_y * d[1] + pt.normal_z * d[2]) / len;
    const int bin = c < 0.0 ? 0 : c < 0.05 ? 1 : c < 0.2 ? 2 : 3;
    const bool predicted = mask[j] != 0, real = truth[q.valid[j]] != 0;
    (predicted ? (real ? tp : fp) : fn)[bin] += predicted || real;
    if (!predicted || real)
      continue;
    const double stop = 1.0 - 1e-6 * diag / len;
    double xv[3] = {x[0], x[1], x[2]}, qv[3] = {x[0] + stop * d[0], x[1] + stop * d[1], x[2] + stop * d[2]};
    exact.tree()->IntersectWithLine(xv, qv, hits, nullptr);
    double best = 1e300, first = 1e300;
    for (vtkIdType h = 0; h < hits->GetNumberOfPoints(); ++h) {
      double hp[3];
      hits->GetPoint(h, hp);
      best = std::min(best, std::sqrt((hp[0] - pp[0]) * (hp[0] - pp[0]) + (hp[1] - pp[1]) * (hp[1] - pp[1]) +
                                      (hp[2] - pp[2]) * (hp[2] - pp[2])));
      first = std::min(first, std::sqrt((hp[0] - x[0]) * (hp[0] - x[0]) + (hp[1] - x[1]) * (hp[1] - x[1]) +
                                        (hp[2] - x[2]) * (hp[2] - x[2])));
    }
    const double spacing = std::max(1e-12, double(q.nb.kth(j, 6)));
    near[best < 2.0 * spacing ? 0 : best < 8.0 * spacing ? 1 : 2]++;
    from_view[first < 4.0 * spacing ? 0 : first < 16.0 * spacing ? 1 : 2]++;
  }
  std::fprintf(stderr, "  cos < 0: fn %zu; [0, 0.05): tp %zu fp %zu fn %zu; [0.05, 0.2): tp %zu fp %zu fn %zu; "
               ">= 0.2: tp %zu fp %zu fn %zu; fp blocker within 2 / 2 to 8 / beyond 8 spacings: %zu / %zu / %zu; "
               "first mesh hit within 4 / 4 to 16 / beyond 16 spacings of the viewpoint: %zu / %zu / %zu\n",
               fn[0], tp[1], fp[1], fn[1], tp[2], fp[2], fn[2], tp[3], fp[3], fn[3], near[0], near[1], near[2],
               from_view[0], from_view[1], from_view[2]);
}

/** Precision and recall of the queries over all viewpoints, and the times of our queries. */
struct Scores {
  explicit Scores(std::size_t scales) : disc_pr(scales), disc_seconds(scales, 0.0) {}
  std::vector<PR> disc_pr;
  std::vector<double> disc_seconds;
  PR pr[3]; ///< epsilon-visibility at 0.5, 1 and 2 times eps
  double ours_seconds = 0.0;
  std::size_t ours_queries = 0;
};

/** --dump: our query alone from \a x, one thread, timed (the same query as at 1 eps below), and
 * its line of the eval file. */
void
dumpViewpoint(const Queries& q, double eps, const double* x, const std::vector<std::uint8_t>& truth,
              std::ofstream& eval, Scores& sc)
{
  pcl_astar::core::EpsilonVisibilityQuery<3> query(*q.pd, eps);
  query.compute(x); // warm
  const int reps = 5;
  const auto q0 = std::chrono::steady_clock::now();
  for (int r = 0; r < reps; ++r)
    query.compute(x);
  sc.ours_seconds += pcl_astar::bench::secondsSince(q0) / reps;
  ++sc.ours_queries;
  eval << "view " << x[0] << " " << x[1] << " " << x[2] << " ";
  for (std::size_t j = 0; j < q.valid.size(); j += q.stride)
    eval << static_cast<int>(truth[q.valid[j]] != 0);
  eval << " ";
  for (std::size_t j = 0; j < q.valid.size(); j += q.stride)
    eval << static_cast<int>(query.visibleMask()[j] != 0);
  eval << "\n";
}

/** Each disc model's query from \a x, timed and scored (PERVIEW, FPDIAG: to stderr). */
void
scoreDiscs(const Settings& s, const Cloud& cloud, const Queries& q, ExactVisibility& exact,
           const std::vector<std::uint8_t>& truth, const double* x, Scores& sc)
{
  for (std::size_t m = 0; m < q.discs.size(); ++m) {
    pcl_astar::core::DiscVisibilityQuery<3> query(*q.discs[m]);
    const auto q0 = std::chrono::steady_clock::now();
    query.compute(x);
    sc.disc_seconds[m] += pcl_astar::bench::secondsSince(q0);
    const PR one = q.tally(query.visibleMask().data(), truth);
    if (std::getenv("FPDIAG"))
      missesByAngle(cloud, q, exact, truth, query.visibleMask().data(), x);
    if (std::getenv("PERVIEW"))
      std::fprintf(stderr, "  view %.4f %.4f %.4f scale %.2f: P / R %.3f / %.3f (tp %zu fp %zu fn %zu) nearest %.4f\n", x[0], x[1], x[2], s.scales[m], one.precision(), one.recall(), one.tp, one.fp, one.fn, query.nearestDistance());
    sc.disc_pr[m].add(one);
  }
}

/** The queries from every viewpoint against exact visibility. */
Scores
scoreViewpoints(const Settings& s, const Cloud& cloud, const Queries& q, ExactVisibility& exact,
                const Viewpoints& vps, double eps, std::ofstream& eval)
{
  Scores sc(q.discs.size());
  const double factors[3] = {0.5, 1.0, 2.0};
  std::vector<std::uint8_t> truth;
  for (const auto& x : vps) {
    exact.see(x.data(), truth, &q.targets);
    if (eval.is_open())
      dumpViewpoint(q, eps, x.data(), truth, eval, sc);
    scoreDiscs(s, cloud, q, exact, truth, x.data(), sc);
    for (int f = 0; f < 3; ++f) {
      pcl_astar::core::EpsilonVisibilityQuery<3> query(*q.pd, std::min(M_PI / 2, factors[f] * eps));
      query.compute(x.data());
      sc.pr[f].add(q.tally(query.visibleMask().data(), truth));
    }
  }
  if (eval.is_open())
    eval << "ours_seconds_per_query " << sc.ours_seconds / std::max<std::size_t>(1, sc.ours_queries) << "\n";
  return sc;
}

/** Where a guard outside the mesh is: its nearest point, the distance, and which side of that
 * point's tangent plane it is on (negative: behind the normal, i.e. inside locally). */
void
reportOutsideGuard(const std::string& name, const Cloud& cloud, const pcl::PointIndices& comp, std::size_t c,
                   const double* x, double diag)
{
  std::size_t best = 0;
  double bd = HUGE_VAL;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud[i];
    const double d = (p.x - x[0]) * (p.x - x[0]) + (p.y - x[1]) * (p.y - x[1]) + (p.z - x[2]) * (p.z - x[2]);
    if (d < bd) {
      bd = d;
      best = i;
    }
  }
  const auto& p = cloud[best];
  const double side = (p.normal_x * (x[0] - p.x) + p.normal_y * (x[1] - p.y) + p.normal_z * (x[2] - p.z)) / std::sqrt(bd);
  std::fprintf(stderr, "[%s] guard %zu outside: nearest vertex %zu at %.2e diag, side %.2f, "
               "in its component: %s\n", name.c_str(), c, best, std::sqrt(bd) / diag, side,
               std::binary_search(comp.indices.begin(), comp.indices.end(), static_cast<pcl::index_t>(best)) ? "yes" : "no");
}

/** True star-ness: each component against its own guard. */
struct Starness {
  std::size_t truly = 0, total = 0, outside = 0;
  double worst = 1.0; ///< the least fraction truly seen, over components of at least 20 points
};

Starness
trueStarness(const std::string& name, const Cloud& cloud, const Decomposed& d, ExactVisibility& exact)
{
  Starness st;
  std::vector<std::uint8_t> truth;
  for (std::size_t c = 0; c < d.comps.size(); ++c) {
    const auto& comp = d.comps[c];
    double x[3] = {(*d.guards)[c].x, (*d.guards)[c].y, (*d.guards)[c].z};
    const bool inside = exact.inside(x);
    st.outside += !inside;
    exact.see(x, truth, &comp.indices);
    std::size_t t = 0;
    for (const auto i : comp.indices)
      t += truth[static_cast<std::size_t>(i)];
    st.truly += t;
    st.total += comp.indices.size();
    if (!inside)
      reportOutsideGuard(name, cloud, comp, c, x, exact.bounds.diag);
    if (comp.indices.size() >= 20) {
      const double frac = static_cast<double>(t) / comp.indices.size();
      if (frac < 0.5)
        std::fprintf(stderr, "[%s] component %zu: %zu points, %.3f truly seen, guard %s\n",
                     name.c_str(), c, comp.indices.size(), frac, inside ? "inside" : "OUTSIDE the mesh");
      st.worst = std::min(st.worst, frac);
    }
  }
  return st;
}

/** The model's row (flushed, for a long run read as it goes), after each disc scale's figures
 * to stderr. */
void
printRow(const Settings& s, const std::string& name, const Cloud& cloud, const Decomposed& d, const Queries& q,
         const Viewpoints& vps, const Scores& sc, const Starness& st)
{
  const std::size_t views = std::max<std::size_t>(1, vps.size());
  for (std::size_t m = 0; m < q.discs.size(); ++m)
    std::fprintf(stderr, "[%s] disc scale %.2f (resolution %d, touch %.1f, subpixel %d): P / R "
                 "%.4f / %.4f (tp %zu fp %zu fn %zu), %.2f ms per query\n", name.c_str(),
                 s.scales[m], q.discs[m]->resolution(), s.touch, q.discs[m]->subpixel() ? 1 : 0,
                 sc.disc_pr[m].precision(), sc.disc_pr[m].recall(), sc.disc_pr[m].tp, sc.disc_pr[m].fp,
                 sc.disc_pr[m].fn, 1e3 * sc.disc_seconds[m] / views);
  std::printf("| %s | %zu | %.2f | %zu | %.3f / %.3f | %.3f / %.3f | %.3f / %.3f | %.3f / %.3f "
              "(%.2f) | %.2f | %zu | %.3f | %.3f | %zu | %.3f | %.2f |\n",
              name.c_str(), cloud.size(), d.eps * 180.0 / M_PI, vps.size(), sc.pr[0].precision(),
              sc.pr[0].recall(), sc.pr[1].precision(), sc.pr[1].recall(), sc.pr[2].precision(),
              sc.pr[2].recall(), sc.disc_pr[0].precision(), sc.disc_pr[0].recall(), q.discs[0]->scale(),
              1e3 * sc.disc_seconds[0] / views, d.comps.size(),
              st.total ? static_cast<double>(st.truly) / st.total : 0.0, st.worst, st.outside,
              d.stats.coherence, d.seconds);
  std::fflush(stdout);
}

/** One model: the decomposition, then the queries and the components against exact visibility. */
void
benchModel(const Settings& s, const std::string& name)
{
  Model m;
  if (!loadModel(s, name, m))
    return;
  ExactVisibility exact(m.v, m.faces, *m.cloud);
  const Decomposed d = decompose(s, m.cloud);
  const auto t0 = std::chrono::steady_clock::now();
  const Viewpoints vps = viewpoints(s, *d.guards, exact);
  const Queries q(s, *m.cloud);
  std::ofstream eval;
  openDump(s, name, *m.cloud, q, d.eps, eval);
  const Scores sc = scoreViewpoints(s, *m.cloud, q, exact, vps, d.eps, eval);
  const Starness st = trueStarness(name, *m.cloud, d, exact);
  const double secs = pcl_astar::bench::secondsSince(t0);
  printRow(s, name, *m.cloud, d, q, vps, sc, st);
  if (d.stats.uncovered_undecided > 0)
    std::fprintf(stderr, "[%s] %zu point(s) left uncovered: normals against their neighbours', "
                 "seen only from an undecided guard, dropped\n", name.c_str(),
                 d.stats.uncovered_undecided);
  std::fprintf(stderr, "[%s] exact tests: %.1f s (%zu segments)\n", name.c_str(), secs, exact.tests);
}

} // namespace

int
main(int argc, char** argv)
{
  Settings s;
  if (!s.parse(argc, argv))
    return 1;
  printHeader(s);
  for (const std::string& name : pcl_astar::bench::split(s.models))
    benchModel(s, name);
  return 0;
}
