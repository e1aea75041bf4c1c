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
#include "mesh_sampling.h"

#include <pcl_astar/io/cloud_io.h>
#include <pcl_astar/io/mesh_io.h>

#include <pcl_astar/core/disc_visibility.h>
#include <pcl_astar/core/neighbours.h>
#include <pcl_astar/core/visibility.h>
#include <pcl_astar/star_decomposition.h>

#include <pcl/io/pcd_io.h>

#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkOBBTree.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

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
};

} // namespace

int
main(int argc, char** argv)
{
  std::string data = PCL_ASTAR_SHARED_DATA_DIR;
  std::string models = "cubes.obj,horse.obj,bunny.ply,venus.ply,david.obj,skull.obj,armadillo.obj";
  int views = 10, randoms = 10;
  std::string dump, expand = "limited", scales_arg = "0", occluders = "back", visibility = "disc",
              refine = pcl_astar::core::toString(pcl_astar::core::defaultRefinement()), start = "medial";
  double touch = pcl_astar::core::DiscModel<3>::kDefaultTouch;
  int resolution = 0;
  int subpixel = -1; // the model's default
  double near_front = -1.0, decomp_near_front = -1.0; // the model's default
  std::size_t sample = 0; // 0: the mesh vertices; else this many points uniform on the triangles
  std::string seed_order = pcl_astar::core::toString(pcl_astar::core::DecompositionOptions{}.seed_order);
  if (argc % 2 == 0) {
    std::fprintf(stderr, "options come in pairs (--name value); see the comment at the top of %s\n", __FILE__);
    return 1;
  }
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--models")
      models = v;
    else if (a == "--data")
      data = v;
    else if (a == "--views")
      views = std::stoi(v);
    else if (a == "--random")
      randoms = std::stoi(v);
    else if (a == "--dump")
      dump = v;
    else if (a == "--expand")
      expand = v;
    else if (a == "--disc-scales")
      scales_arg = v;
    else if (a == "--touch")
      touch = std::stod(v);
    else if (a == "--visibility")
      visibility = v;
    else if (a == "--sample")
      sample = std::stoul(v);
    else if (a == "--occluders")
      occluders = v;
    else if (a == "--resolution")
      resolution = std::stoi(v);
    else if (a == "--near-front")
      near_front = std::stod(v);
    else if (a == "--subpixel")
      subpixel = std::stoi(v);
    else if (a == "--decomp-near-front")
      decomp_near_front = std::stod(v);
    else if (a == "--refine")
      refine = v;
    else if (a == "--start")
      start = v;
    else if (a == "--seed-order")
      seed_order = v;
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 1;
    }
  }
  std::printf("Exact visibility by vtkOBBTree; viewpoints per model: up to %d guards + %d random "
              "interior points\n\n",
              views, randoms);
  std::printf("Decomposition: %s visibility, %s expansion, %s refinement, seed 1\n\n", visibility.c_str(),
              expand.c_str(), refine.c_str());
  std::printf("| model | points | eps (deg) | viewpoints | P / R at 0.5 eps | P / R at eps | "
              "P / R at 2 eps | disc P / R (scale) | ms per disc query | guards | truly seen from "
              "own guard | worst component | guards outside the mesh | coherence | seconds "
              "(decomposition) |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<double> scales;
  {
    std::stringstream sl(scales_arg);
    std::string t;
    while (std::getline(sl, t, ','))
      scales.push_back(std::stod(t));
  }
  std::stringstream list(models);
  std::string name;
  while (std::getline(list, name, ',')) {
    const std::string path = data + "/" + name;
    const std::string ext = name.substr(name.find_last_of('.') + 1);
    std::vector<std::array<double, 3>> v;
    std::vector<std::vector<long>> faces;
    std::string error;
    if (!std::ifstream(path) || !pcl_astar::io::readMesh(path, ext, v, faces, error)) {
      std::printf("| %s | (not available: %s) |\n", name.c_str(), error.c_str());
      continue;
    }
    pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
    pcl_astar::MeshReport report;
    if (sample > 0 ? !pcl_astar::bench::sampleMesh(v, faces, sample, 1, *cloud, error)
                   : !pcl_astar::meshToPointNormals(v, faces, *cloud, report, error)) {
      std::printf("| %s | %s |\n", name.c_str(), error.c_str());
      continue;
    }
    // The mesh for VTK.
    vtkNew<vtkPoints> points;
    for (const auto& p : v)
      points->InsertNextPoint(p[0], p[1], p[2]);
    vtkNew<vtkCellArray> cells;
    for (const auto& f : faces) {
      if (f.size() < 3)
        continue;
      cells->InsertNextCell(static_cast<vtkIdType>(f.size()));
      for (long id : f)
        cells->InsertCellPoint(static_cast<vtkIdType>(id));
    }
    vtkNew<vtkPolyData> mesh;
    mesh->SetPoints(points);
    mesh->SetPolys(cells);
    // One tree per thread: VTK's locators keep scratch state, so threads do not share one.
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (const auto& p : v)
      for (int j = 0; j < 3; ++j) {
        lo[j] = std::min(lo[j], p[j]);
        hi[j] = std::max(hi[j], p[j]);
      }
    const double diag = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) +
                                  (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                  (hi[2] - lo[2]) * (hi[2] - lo[2]));
    // One tree per thread: VTK's locators keep scratch state, so threads do not share one. The
    // tolerance is relative to the model (VTK's default, 0.001, is absolute).
    const int threads = std::max(1, omp_get_max_threads());
    std::vector<vtkSmartPointer<vtkOBBTree>> trees;
    for (int t = 0; t < threads; ++t) {
      trees.push_back(vtkSmartPointer<vtkOBBTree>::New());
      trees.back()->SetDataSet(mesh);
      trees.back()->SetTolerance(1e-7 * diag);
      trees.back()->BuildLocator();
    }
    vtkOBBTree* tree = trees[0];
    // The decomposition (estimated epsilon).
    pcl::StarDecomposition<pcl::PointNormal> astar;
    astar.setInputCloud(cloud);
    astar.setSeed(1);
    astar.setExpansion(expand == "none"   ? pcl_astar::core::Expansion::None
                       : expand == "full" ? pcl_astar::core::Expansion::Full
                                          : pcl_astar::core::Expansion::Limited);
    astar.setVisibilityModel(visibility == "epsilon" ? pcl_astar::core::VisibilityModel::Epsilon
                                                     : pcl_astar::core::VisibilityModel::Disc);
    astar.setRefinement(refine == "none"    ? pcl_astar::core::Refinement::None
                        : refine == "prune" ? pcl_astar::core::Refinement::Prune
                        : refine == "exact" ? pcl_astar::core::Refinement::Exact
                                            : pcl_astar::core::Refinement::Cover);
    if (decomp_near_front >= 0.0) {
      auto options = astar.getOptions();
      options.disc_near_front = decomp_near_front;
      astar.setOptions(options);
    }
    astar.setSeedOrder(seed_order == "random" ? pcl_astar::core::SeedOrder::Random
                                              : pcl_astar::core::SeedOrder::Farthest);
    astar.setStart(start == "surface" ? pcl_astar::core::Start::Surface
                   : start == "deep"  ? pcl_astar::core::Start::Deep
                                      : pcl_astar::core::Start::Medial);
    std::vector<pcl::PointIndices> comps;
    const auto d0 = std::chrono::steady_clock::now();
    astar.extract(comps);
    const double decomposition_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - d0).count();
    const auto stats = astar.getStatistics();
    // Disc visibility uses no epsilon; epsilon-visibility is still measured below at the one
    // the data call for.
    const double eps = astar.usesEpsilon()
                           ? astar.getEpsilon()
                           : pcl_astar::estimateEpsilon(pcl_astar::toCloudArrays(*cloud, *cloud, nullptr, 3),
                                                        pcl_astar::EpsilonRule::Robust)
                                 .epsilon;
    const auto guards = astar.getGuards();
    // Exact visibility of every vertex from x.
    const auto t0 = std::chrono::steady_clock::now();
    std::size_t tests = 0;
    // Exact visibility from x of the given vertices (all when \a which is null).
    auto exact = [&](const double* x, std::vector<std::uint8_t>& seen,
                     const pcl::Indices* which = nullptr) {
      seen.assign(cloud->size(), 0);
      const long count = which ? static_cast<long>(which->size()) : static_cast<long>(cloud->size());
#pragma omp parallel num_threads(threads)
      {
        vtkNew<vtkPoints> hits;
        vtkOBBTree* mine = trees[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(dynamic, 256)
        for (long k = 0; k < count; ++k) {
          const std::size_t i = which ? static_cast<std::size_t>((*which)[static_cast<std::size_t>(k)])
                                      : static_cast<std::size_t>(k);
          const double p[3] = {(*cloud)[i].x, (*cloud)[i].y, (*cloud)[i].z};
          const double d[3] = {p[0] - x[0], p[1] - x[1], p[2] - x[2]};
          const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
          if (len < 1e-9 * diag) {
            seen[i] = 1;
            continue;
          }
          const double stop = 1.0 - 1e-6 * diag / len;
          const double q[3] = {x[0] + stop * d[0], x[1] + stop * d[1], x[2] + stop * d[2]};
          seen[i] = mine->IntersectWithLine(x, q, hits, nullptr) == 0;
        }
      }
      tests += static_cast<std::size_t>(count);
    };
    // Viewpoints: the first guards, and random interior points.
    std::vector<std::array<double, 3>> vps;
    for (std::size_t g = 0; g < guards->size() && static_cast<int>(vps.size()) < views; ++g)
      vps.push_back({(*guards)[g].x, (*guards)[g].y, (*guards)[g].z});
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> ux(lo[0], hi[0]), uy(lo[1], hi[1]), uz(lo[2], hi[2]);
    for (int k = 0, tries = 0; k < randoms && tries < 100000; ++tries) {
      double x[3] = {ux(rng), uy(rng), uz(rng)};
      if (tree->InsideOrOutside(x) == -1) {
        vps.push_back({x[0], x[1], x[2]});
        ++k;
      }
    }
    // epsilon-visibility of the same viewpoints, at three epsilons.
    std::vector<float> pos, nrm;
    std::vector<std::uint32_t> valid; // cloud index of each array point
    for (std::size_t i = 0; i < cloud->size(); ++i) {
      const auto& p = (*cloud)[i];
      if (p.normal_x == 0.f && p.normal_y == 0.f && p.normal_z == 0.f)
        continue;
      pos.insert(pos.end(), {p.x, p.y, p.z});
      nrm.insert(nrm.end(), {p.normal_x, p.normal_y, p.normal_z});
      valid.push_back(static_cast<std::uint32_t>(i));
    }
    pcl_astar::core::PointData<3> pd(pos.data(), nrm.data(), valid.size(), false);
    // Disc visibility, at each radius scale: the same points, with their box tree.
    pcl_astar::core::PointData<3> pdt(pos.data(), nrm.data(), valid.size(), true);
    const auto nb = pcl_astar::core::nearestNeighbours(pdt, 8);
    std::vector<std::unique_ptr<pcl_astar::core::DiscModel<3>>> discs;
    for (const double sc : scales) {
      discs.push_back(std::make_unique<pcl_astar::core::DiscModel<3>>(pdt, nb, sc));
      discs.back()->setTouch(touch);
      discs.back()->setOccluders(occluders == "all" ? pcl_astar::core::DiscOccluders::All
                                                    : pcl_astar::core::DiscOccluders::Back);
      if (resolution > 0)
        discs.back()->setResolution(resolution);
      if (near_front >= 0.0)
        discs.back()->setNearFront(near_front);
      if (subpixel >= 0)
        discs.back()->setSubpixel(subpixel != 0);
    }
    std::vector<PR> disc_pr(scales.size());
    std::vector<double> disc_seconds(scales.size(), 0.0);
    PR pr[3];
    const double factors[3] = {0.5, 1.0, 2.0};
    std::vector<std::uint8_t> truth;
    // Precision and recall are estimated on every stride-th point (at most ~12,000 targets per
    // viewpoint): exact segment tests cost about 0.3 ms each on these meshes.
    const std::size_t stride = (valid.size() + 11999) / 12000;
    pcl::Indices targets;
    for (std::size_t j = 0; j < valid.size(); j += stride)
      targets.push_back(static_cast<pcl::index_t>(valid[j]));
    std::ofstream eval;
    double ours_seconds = 0.0;
    std::size_t ours_queries = 0;
    std::string stem = name.substr(0, name.find('.'));
    if (!dump.empty()) {
      pcl::PointCloud<pcl::PointXYZ> xyz;
      for (const auto i : valid)
        xyz.push_back(pcl::PointXYZ((*cloud)[i].x, (*cloud)[i].y, (*cloud)[i].z));
      pcl::io::savePCDFileBinary(dump + "/" + stem + ".pcd", xyz);
      eval.open(dump + "/" + stem + "_eval.txt");
      eval << "points " << valid.size() << " stride " << stride << " targets " << targets.size()
           << " epsilon_degrees " << eps * 180.0 / M_PI << "\n";
    }
    // FPDIAG: the misses of one disc query by how squarely the point is seen (the cosine of
    // its normal with the view direction; below 0 it is a back point), and for the false
    // positives the distance from the point to the nearest mesh hit in front of it, in 6th
    // neighbour distances (small: the point's own surface bends in front of it; large: a leak
    // through a far wall).
    auto missesByAngle = [&](const std::uint8_t* mask, const double* x) {
      std::size_t tp[4] = {}, fp[4] = {}, fn[4] = {}, near[3] = {}, from_view[3] = {};
      vtkNew<vtkPoints> hits;
      for (std::size_t j = 0; j < valid.size(); j += stride) {
        const auto& pt = (*cloud)[valid[j]];
        const double pp[3] = {pt.x, pt.y, pt.z}, d[3] = {pp[0] - x[0], pp[1] - x[1], pp[2] - x[2]};
        const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        const double c = (pt.normal_x * d[0] + pt.normal_y * d[1] + pt.normal_z * d[2]) / len;
        const int bin = c < 0.0 ? 0 : c < 0.05 ? 1 : c < 0.2 ? 2 : 3;
        const bool predicted = mask[j] != 0, real = truth[valid[j]] != 0;
        (predicted ? (real ? tp : fp) : fn)[bin] += predicted || real;
        if (!predicted || real)
          continue;
        const double stop = 1.0 - 1e-6 * diag / len;
        double xv[3] = {x[0], x[1], x[2]}, qv[3] = {x[0] + stop * d[0], x[1] + stop * d[1], x[2] + stop * d[2]};
        trees[0]->IntersectWithLine(xv, qv, hits, nullptr);
        double best = 1e300, first = 1e300;
        for (vtkIdType h = 0; h < hits->GetNumberOfPoints(); ++h) {
          double hp[3];
          hits->GetPoint(h, hp);
          best = std::min(best, std::sqrt((hp[0] - pp[0]) * (hp[0] - pp[0]) + (hp[1] - pp[1]) * (hp[1] - pp[1]) +
                                          (hp[2] - pp[2]) * (hp[2] - pp[2])));
          first = std::min(first, std::sqrt((hp[0] - x[0]) * (hp[0] - x[0]) + (hp[1] - x[1]) * (hp[1] - x[1]) +
                                            (hp[2] - x[2]) * (hp[2] - x[2])));
        }
        const double spacing = std::max(1e-12, double(nb.kth(j, 6)));
        near[best < 2.0 * spacing ? 0 : best < 8.0 * spacing ? 1 : 2]++;
        from_view[first < 4.0 * spacing ? 0 : first < 16.0 * spacing ? 1 : 2]++;
      }
      std::fprintf(stderr, "  cos < 0: fn %zu; [0, 0.05): tp %zu fp %zu fn %zu; [0.05, 0.2): tp %zu fp %zu fn %zu; "
                   ">= 0.2: tp %zu fp %zu fn %zu; fp blocker within 2 / 2 to 8 / beyond 8 spacings: %zu / %zu / %zu; "
                   "first mesh hit within 4 / 4 to 16 / beyond 16 spacings of the viewpoint: %zu / %zu / %zu\n",
                   fn[0], tp[1], fp[1], fn[1], tp[2], fp[2], fn[2], tp[3], fp[3], fn[3], near[0], near[1], near[2],
                   from_view[0], from_view[1], from_view[2]);
    };
    for (const auto& x : vps) {
      exact(x.data(), truth, &targets);
      if (eval.is_open()) {
        // Our query alone, one thread, timed (the same query as f = 1 below).
        pcl_astar::core::EpsilonVisibilityQuery<3> q(pd, eps);
        q.compute(x.data()); // warm
        const int reps = 5;
        const auto q0 = std::chrono::steady_clock::now();
        for (int r = 0; r < reps; ++r)
          q.compute(x.data());
        ours_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - q0).count() / reps;
        ++ours_queries;
        eval << "view " << x[0] << " " << x[1] << " " << x[2] << " ";
        for (std::size_t j = 0; j < valid.size(); j += stride)
          eval << static_cast<int>(truth[valid[j]] != 0);
        eval << " ";
        for (std::size_t j = 0; j < valid.size(); j += stride)
          eval << static_cast<int>(q.visibleMask()[j] != 0);
        eval << "\n";
      }
      for (std::size_t m = 0; m < discs.size(); ++m) {
        pcl_astar::core::DiscVisibilityQuery<3> q(*discs[m]);
        const auto q0 = std::chrono::steady_clock::now();
        q.compute(x.data());
        disc_seconds[m] += std::chrono::duration<double>(std::chrono::steady_clock::now() - q0).count();
        PR one;
        for (std::size_t j = 0; j < valid.size(); j += stride) {
          const bool predicted = q.visibleMask()[j] != 0, real = truth[valid[j]] != 0;
          one.tp += predicted && real;
          one.fp += predicted && !real;
          one.fn += !predicted && real;
        }
        if (getenv("FPDIAG"))
          missesByAngle(q.visibleMask().data(), x.data());
        if (getenv("PERVIEW"))
          std::fprintf(stderr, "  view %.4f %.4f %.4f scale %.2f: P / R %.3f / %.3f (tp %zu fp %zu fn %zu) nearest %.4f\n", x[0], x[1], x[2], scales[m], one.precision(), one.recall(), one.tp, one.fp, one.fn, q.nearestDistance());
        for (std::size_t j = 0; j < valid.size(); j += stride) {
          const bool predicted = q.visibleMask()[j] != 0, real = truth[valid[j]] != 0;
          disc_pr[m].tp += predicted && real;
          disc_pr[m].fp += predicted && !real;
          disc_pr[m].fn += !predicted && real;
        }
      }
      for (int f = 0; f < 3; ++f) {
        pcl_astar::core::EpsilonVisibilityQuery<3> q(pd, std::min(M_PI / 2, factors[f] * eps));
        q.compute(x.data());
        for (std::size_t j = 0; j < valid.size(); j += stride) {
          const bool predicted = q.visibleMask()[j] != 0, real = truth[valid[j]] != 0;
          pr[f].tp += predicted && real;
          pr[f].fp += predicted && !real;
          pr[f].fn += !predicted && real;
        }
      }
    }
    if (eval.is_open())
      eval << "ours_seconds_per_query " << ours_seconds / std::max<std::size_t>(1, ours_queries)
           << "\n";
    // True star-ness: each component against its own guard.
    std::size_t truly = 0, total = 0, outside = 0;
    double worst = 1.0;
    for (std::size_t c = 0; c < comps.size(); ++c) {
      double x[3] = {(*guards)[c].x, (*guards)[c].y, (*guards)[c].z};
      const bool inside = tree->InsideOrOutside(x) == -1;
      outside += !inside;
      exact(x, truth, &comps[c].indices);
      std::size_t t = 0;
      for (const auto i : comps[c].indices)
        t += truth[static_cast<std::size_t>(i)];
      truly += t;
      total += comps[c].indices.size();
      if (!inside) {
        // Where the guard is: its nearest vertex, the distance, and which side of that
        // vertex's tangent plane it is on (negative: behind the normal, i.e. inside locally).
        std::size_t best = 0;
        double bd = HUGE_VAL;
        for (std::size_t i = 0; i < cloud->size(); ++i) {
          const auto& p = (*cloud)[i];
          const double d = (p.x - x[0]) * (p.x - x[0]) + (p.y - x[1]) * (p.y - x[1]) + (p.z - x[2]) * (p.z - x[2]);
          if (d < bd) {
            bd = d;
            best = i;
          }
        }
        const auto& p = (*cloud)[best];
        const double side = (p.normal_x * (x[0] - p.x) + p.normal_y * (x[1] - p.y) + p.normal_z * (x[2] - p.z)) / std::sqrt(bd);
        std::fprintf(stderr, "[%s] guard %zu outside: nearest vertex %zu at %.2e diag, side %.2f, "
                     "in its component: %s\n", name.c_str(), c, best, std::sqrt(bd) / diag, side,
                     std::binary_search(comps[c].indices.begin(), comps[c].indices.end(), static_cast<pcl::index_t>(best)) ? "yes" : "no");
      }
      if (comps[c].indices.size() >= 20) {
        const double frac = static_cast<double>(t) / comps[c].indices.size();
        if (frac < 0.5)
          std::fprintf(stderr, "[%s] component %zu: %zu points, %.3f truly seen, guard %s\n",
                       name.c_str(), c, comps[c].indices.size(), frac,
                       inside ? "inside" : "OUTSIDE the mesh");
        worst = std::min(worst, frac);
      }
    }
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (std::size_t m = 0; m < discs.size(); ++m)
      std::fprintf(stderr, "[%s] disc scale %.2f (resolution %d, touch %.1f, subpixel %d): P / R "
                   "%.4f / %.4f (tp %zu fp %zu fn %zu), %.2f ms per query\n", name.c_str(),
                   scales[m], discs[m]->resolution(), touch, discs[m]->subpixel() ? 1 : 0,
                   disc_pr[m].precision(), disc_pr[m].recall(), disc_pr[m].tp, disc_pr[m].fp,
                   disc_pr[m].fn,
                   1e3 * disc_seconds[m] / std::max<std::size_t>(1, vps.size()));
    std::printf("| %s | %zu | %.2f | %zu | %.3f / %.3f | %.3f / %.3f | %.3f / %.3f | %.3f / %.3f "
                "(%.2f) | %.2f | %zu | %.3f | %.3f | %zu | %.3f | %.2f |\n",
                name.c_str(), cloud->size(), eps * 180.0 / M_PI, vps.size(), pr[0].precision(),
                pr[0].recall(), pr[1].precision(), pr[1].recall(), pr[2].precision(),
                pr[2].recall(), disc_pr[0].precision(), disc_pr[0].recall(), discs[0]->scale(),
                1e3 * disc_seconds[0] / std::max<std::size_t>(1, vps.size()), comps.size(),
                total ? static_cast<double>(truly) / total : 0.0, worst, outside,
                stats.coherence, decomposition_seconds);
    if (stats.uncovered_undecided > 0)
      std::fprintf(stderr, "[%s] %zu point(s) left uncovered: normals against their neighbours', "
                   "seen only from an undecided guard, dropped\n", name.c_str(),
                   stats.uncovered_undecided);
    std::fprintf(stderr, "[%s] exact tests: %.1f s (%zu segments)\n", name.c_str(), secs, tests);
    std::fflush(stdout);
  }
  return 0;
}
