/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * How the decomposition holds up on realistic scans: each shared mesh sampled uniformly (face
 * normals, the truth), then spoilt one way per case, and decomposed the way pcl_astar_decomp
 * decomposes a cloud with its default options (pcl_astar::prepareInput with NormalRule::Auto,
 * then pcl::StarDecomposition with the default DecompositionOptions, seed 1). Every point
 * keeps its clean position on the mesh and its true normal, and is scored there:
 *
 *   clean-true   clean positions, true normals given
 *   clean-est    clean positions, x y z only (normals estimated and oriented)
 *   noiseS       x y z only, Gaussian noise of sigma S % of the bbox diagonal (S: 0.1, 0.2, 0.5)
 *   flipP        clean positions, true normals given with P % of their signs flipped (1, 2, 5)
 *   outliers1    clean x y z and 1 % more points uniform in the bbox (scored on the inliers)
 *   density10    x y z only, each point kept with a probability from 1 to 0.1 along the
 *                longest bbox axis
 *   hole5        x y z only, the 5 % of the points nearest a random sample point removed
 *   scan         x y z only: 8 sensors at the vertices of a cube around the model (1.5
 *                diagonals from its centre) each cast a regular grid of rays (first hit),
 *                about N hits in all; depth noise along the ray of sigma k * range^2, k such
 *                that sigma is --scan-noise % of the diagonal at the median range
 *
 * Per case, one Markdown row: guards (and their ratio to clean-true's), the fraction of the
 * (inlier) points whose clean position their component's guard truly sees (vtkOBBTree; label 0
 * counts as not seen), the points labelled 0, the fraction of points in components whose guard
 * truly sees less than 90 % of them ("weak"), the guards inside the mesh, the normals the
 * decomposition used that point outward (dot with the true normal > 0), the library's
 * coherence, and the seconds of prepareInput and extract (wall, all threads).
 *
 *   bench_robustness [--models a.obj,...] [--data DIR] [--sizes 20000,50000] [--cases c,...]
 *                    [--seed S] [--scan-noise PERCENT] [--dump DIR]
 * --seed: the samples' and the spoiling's seed (default 1; the decomposition's stays 1).
 * --dump DIR: the x-y-z-only cases as DIR/<model>_<N>_<case>.pcd, the positions given and the
 * true normals as the normal fields (zero for outliers), for bench/open3d_orientation.py.
 * Progress on stderr.
 */
#include "bench_common.h"
#include "exact_visibility.h"
#include "mesh_sampling.h"
#include "vtk_mesh.h"

#include <pcl_astar/io/cloud_io.h>
#include <pcl_astar/io/mesh_io.h>
#include <pcl_astar/prepare_input.h>
#include <pcl_astar/star_decomposition.h>

#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <vtkGenericCell.h>
#include <vtkStaticCellLocator.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <vector>

namespace {

using pcl_astar::bench::Cloud;
using pcl_astar::bench::ExactVisibility;

const char* const kCases =
    "clean-true,clean-est,noise0.1,noise0.2,noise0.5,flip1,flip2,flip5,outliers1,density10,hole5,scan";

/** The command line; see the comment at the top. */
struct Settings {
  std::string data = PCL_ASTAR_SHARED_DATA_DIR, models = pcl_astar::bench::kModels, sizes = "20000,50000",
              cases = kCases, dump;
  std::size_t seed = 1;
  double scan_noise = 0.3; ///< percent of the diagonal at the scan's median range

  bool
  parse(int argc, char** argv)
  {
    pcl_astar::bench::Options o;
    o.add("--models", models).add("--data", data).add("--sizes", sizes).add("--cases", cases);
    o.add("--seed", seed).add("--scan-noise", scan_noise).add("--dump", dump);
    return o.parse(argc, argv, __FILE__);
  }
};

/** A shared mesh: its vertices and faces, its box, and the unit normal of each face VTK sees
 * (faces of at least three vertices, in order: vtkOBBTree's cell ids). */
struct Mesh {
  std::vector<std::array<double, 3>> v;
  std::vector<std::vector<long>> faces;
  pcl_astar::bench::Bounds box;
  std::vector<std::array<float, 3>> cell_normal;
};

bool
loadMesh(const std::string& path, Mesh& m, std::string& error)
{
  if (!pcl_astar::io::readMesh(path, pcl_astar::io::lowerExtension(path), m.v, m.faces, error))
    return false;
  m.box = pcl_astar::bench::boundsOf(m.v);
  for (const auto& f : m.faces) {
    if (f.size() < 3)
      continue;
    double n[3] = {0.0, 0.0, 0.0}; // Newell's normal: the cross product for a triangle
    for (std::size_t k = 0; k < f.size(); ++k) {
      const auto& a = m.v[static_cast<std::size_t>(f[k])];
      const auto& b = m.v[static_cast<std::size_t>(f[(k + 1) % f.size()])];
      n[0] += (a[1] - b[1]) * (a[2] + b[2]);
      n[1] += (a[2] - b[2]) * (a[0] + b[0]);
      n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    const double s = len > 0.0 ? 1.0 / len : 0.0;
    m.cell_normal.push_back({static_cast<float>(n[0] * s), static_cast<float>(n[1] * s), static_cast<float>(n[2] * s)});
  }
  return true;
}

/** One case's cloud: what the decomposition is given (normals zero without normals), and per
 * point its clean position on the mesh and true normal (zero for an outlier). */
struct Case {
  std::string name;
  Cloud::Ptr given{new Cloud}, clean{new Cloud};
  std::vector<std::uint8_t> inlier;
  bool has_normals = false;
  std::string note; ///< what the spoiling did, for the row
};

/** A seed for one case of one size, from --seed. */
std::uint64_t
caseSeed(std::size_t seed, std::size_t n, const std::string& name)
{
  std::uint64_t h = 1469598103934665603ull; // FNV-1a of the name, mixed with the seed and size
  for (const char c : name)
    h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  h ^= 0x9e3779b97f4a7c15ull * (static_cast<std::uint64_t>(seed) + 1) + static_cast<std::uint64_t>(n);
  h ^= h >> 31;
  h *= 0xbf58476d1ce4e5b9ull;
  return h ^ (h >> 29);
}

/** Adds a point given at \a at (with \a normal when the case gives normals), clean \a truth. */
void
add(Case& c, const pcl::PointNormal& truth, const float* at, const float* normal, bool inlier = true)
{
  pcl::PointNormal g;
  g.x = at[0];
  g.y = at[1];
  g.z = at[2];
  g.normal_x = normal ? normal[0] : 0.f;
  g.normal_y = normal ? normal[1] : 0.f;
  g.normal_z = normal ? normal[2] : 0.f;
  g.curvature = 0.f;
  c.given->push_back(g);
  c.clean->push_back(truth);
  c.inlier.push_back(inlier ? 1 : 0);
}

void
addClean(Case& c, const pcl::PointNormal& p, bool with_normal)
{
  const float at[3] = {p.x, p.y, p.z}, n[3] = {p.normal_x, p.normal_y, p.normal_z};
  add(c, p, at, with_normal ? n : nullptr);
}

/** The scan case: the sensors' rays, first hits, depth noise. */
class Scanner {
public:
  Scanner(const Mesh& m, int threads) : m_(m), mesh_(pcl_astar::bench::polyData(m.v, m.faces))
  {
    const auto& b = m.box;
    // First hits by a bin locator, which walks the bins along the ray and stops at the first
    // hit: vtkOBBTree's all-hits query costs about 0.6 ms per ray through the model.
    for (int t = 0; t < threads; ++t) {
      locators_.push_back(vtkSmartPointer<vtkStaticCellLocator>::New());
      locators_.back()->SetDataSet(mesh_);
      locators_.back()->BuildLocator();
    }
    for (int j = 0; j < 3; ++j)
      centre_[j] = 0.5 * (b.lo[j] + b.hi[j]);
    range_ = 1.5 * b.diag;
    // The half-angle under which the bounding sphere is seen, a little wider.
    const double r = 0.5 * b.diag;
    half_ = 1.02 * r / std::sqrt(range_ * range_ - r * r);
    for (int s = 0; s < 8; ++s) {
      Sensor sn;
      const double d[3] = {s & 1 ? 1.0 : -1.0, s & 2 ? 1.0 : -1.0, s & 4 ? 1.0 : -1.0};
      for (int j = 0; j < 3; ++j) {
        sn.f[j] = -d[j] / std::sqrt(3.0);
        sn.o[j] = centre_[j] - range_ * sn.f[j];
      }
      const double up[3] = {0.0, 0.0, 1.0};
      cross(sn.f, up, sn.r);
      normalize(sn.r);
      cross(sn.r, sn.f, sn.u);
      sensors_.push_back(sn);
    }
  }

  /** About \a n hits from the 8 sensors, with depth noise \a percent of the diagonal at the
   * median range (sigma proportional to range squared). */
  void
  scan(std::size_t n, double percent, std::uint64_t seed, Case& c)
  {
    const int coarse = 64;
    const std::size_t h0 = cast(coarse).size();
    const int grid = std::max(
        8, static_cast<int>(std::lround(coarse * std::sqrt(static_cast<double>(n) / std::max<std::size_t>(1, h0)))));
    std::vector<Hit> hits = cast(grid);
    std::vector<double> ranges;
    for (const auto& h : hits)
      ranges.push_back(h.range);
    double median = range_;
    if (!ranges.empty()) {
      std::nth_element(ranges.begin(), ranges.begin() + static_cast<long>(ranges.size() / 2), ranges.end());
      median = ranges[ranges.size() / 2];
    }
    const double k = percent / 100.0 * m_.box.diag / (median * median);
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> gauss(0.0, 1.0);
    double sum_sigma = 0.0;
    std::size_t back = 0; // hits on a face turned away from the ray: none on a closed mesh
    for (const auto& h : hits) {
      const Sensor& sn = sensors_[static_cast<std::size_t>(h.sensor)];
      const double sigma = k * h.range * h.range;
      sum_sigma += sigma;
      const double r = h.range + sigma * gauss(rng);
      const float at[3] = {static_cast<float>(sn.o[0] + r * h.dir[0]), static_cast<float>(sn.o[1] + r * h.dir[1]),
                           static_cast<float>(sn.o[2] + r * h.dir[2])};
      pcl::PointNormal truth;
      truth.x = static_cast<float>(sn.o[0] + h.range * h.dir[0]);
      truth.y = static_cast<float>(sn.o[1] + h.range * h.dir[1]);
      truth.z = static_cast<float>(sn.o[2] + h.range * h.dir[2]);
      const auto& nn = m_.cell_normal[static_cast<std::size_t>(h.cell)];
      truth.normal_x = nn[0];
      truth.normal_y = nn[1];
      truth.normal_z = nn[2];
      truth.curvature = 0.f;
      back += nn[0] * h.dir[0] + nn[1] * h.dir[1] + nn[2] * h.dir[2] > 0.0;
      add(c, truth, at, nullptr);
    }
    char note[200];
    std::snprintf(note, sizeof note, "8 views of %dx%d rays, depth sigma %.2f%% of diag at median range (mean %.2f%%)%s",
                  grid, grid, percent, hits.empty() ? 0.0 : 100.0 * sum_sigma / hits.size() / m_.box.diag,
                  back ? (", " + std::to_string(back) + " hits on back faces").c_str() : "");
    c.note = note;
  }

private:
  struct Sensor {
    double o[3], f[3], r[3], u[3];
  };
  struct Hit {
    int sensor;
    long cell;
    double range, dir[3];
  };

  static void
  cross(const double* a, const double* b, double* c)
  {
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
  }
  static void
  normalize(double* a)
  {
    const double l = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    for (int j = 0; j < 3; ++j)
      a[j] /= l;
  }

  /** The first hits of a grid x grid raster per sensor, in sensor and raster order. */
  std::vector<Hit>
  cast(int grid)
  {
    const long rays = static_cast<long>(grid) * grid;
    std::vector<Hit> out;
    for (std::size_t s = 0; s < sensors_.size(); ++s) {
      const Sensor& sn = sensors_[s];
      std::vector<Hit> hit(static_cast<std::size_t>(rays));
      std::vector<std::uint8_t> got(static_cast<std::size_t>(rays), 0);
#pragma omp parallel num_threads(static_cast<int>(locators_.size()))
      {
        vtkNew<vtkGenericCell> cell;
        vtkStaticCellLocator* locator = locators_[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(dynamic, 64)
        for (long q = 0; q < rays; ++q) {
          const double a = half_ * (2.0 * ((q % grid) + 0.5) / grid - 1.0);
          const double b = half_ * (2.0 * ((q / grid) + 0.5) / grid - 1.0);
          Hit& h = hit[static_cast<std::size_t>(q)];
          for (int j = 0; j < 3; ++j)
            h.dir[j] = sn.f[j] + a * sn.r[j] + b * sn.u[j];
          normalize(h.dir);
          double end[3], o[3] = {sn.o[0], sn.o[1], sn.o[2]};
          for (int j = 0; j < 3; ++j)
            end[j] = o[j] + 2.0 * range_ * h.dir[j];
          double t = 0.0, x[3], pcoords[3];
          int sub = 0;
          vtkIdType id = -1;
          if (!locator->IntersectWithLine(o, end, 1e-9 * m_.box.diag, t, x, pcoords, sub, id, cell) || id < 0)
            continue;
          h.cell = static_cast<long>(id);
          h.range = t * 2.0 * range_;
          h.sensor = static_cast<int>(s);
          got[static_cast<std::size_t>(q)] = 1;
        }
      }
      for (long q = 0; q < rays; ++q)
        if (got[static_cast<std::size_t>(q)])
          out.push_back(hit[static_cast<std::size_t>(q)]);
    }
    return out;
  }

  const Mesh& m_;
  vtkSmartPointer<vtkPolyData> mesh_;
  std::vector<vtkSmartPointer<vtkStaticCellLocator>> locators_;
  double centre_[3], range_, half_;
  std::vector<Sensor> sensors_;
};

using Rng = std::mt19937_64;

/** noiseP: Gaussian noise of P% of the diagonal on the positions, x y z only. */
void
caseNoise(const std::string& name, const Cloud& s, double diag, Rng& rng, Case& c)
{
  const double sigma = std::stod(name.substr(5)) / 100.0 * diag;
  std::normal_distribution<double> gauss(0.0, sigma);
  for (const auto& p : s) {
    const float at[3] = {static_cast<float>(p.x + gauss(rng)), static_cast<float>(p.y + gauss(rng)),
                         static_cast<float>(p.z + gauss(rng))};
    add(c, p, at, nullptr);
  }
}

/** flipP: the true normals, P% of their signs flipped at random. */
std::string
caseFlip(const std::string& name, const Cloud& s, Rng& rng, Case& c)
{
  c.has_normals = true;
  const std::size_t n = s.size();
  const double percent = std::stod(name.substr(4));
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<std::uint8_t> flip(n, 0);
  const auto flips = static_cast<std::size_t>(std::lround(percent / 100.0 * n));
  for (std::size_t k = 0; k < flips; ++k)
    flip[order[k]] = 1;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = s[i];
    const float sg = flip[i] ? -1.f : 1.f;
    const float at[3] = {p.x, p.y, p.z}, nn[3] = {sg * p.normal_x, sg * p.normal_y, sg * p.normal_z};
    add(c, p, at, nn);
  }
  return std::to_string(flips) + " normals flipped";
}

/** outliersP: x y z and P% more points uniform in the box. */
void
caseOutliers(const std::string& name, const Cloud& s, const Mesh& m, Rng& rng, Case& c)
{
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double percent = std::stod(name.substr(8));
  for (const auto& p : s)
    addClean(c, p, false);
  const auto extra = static_cast<std::size_t>(std::lround(percent / 100.0 * s.size()));
  const auto& b = m.box;
  for (std::size_t k = 0; k < extra; ++k) {
    pcl::PointNormal o;
    o.x = static_cast<float>(b.lo[0] + u01(rng) * (b.hi[0] - b.lo[0]));
    o.y = static_cast<float>(b.lo[1] + u01(rng) * (b.hi[1] - b.lo[1]));
    o.z = static_cast<float>(b.lo[2] + u01(rng) * (b.hi[2] - b.lo[2]));
    o.normal_x = o.normal_y = o.normal_z = o.curvature = 0.f;
    const float at[3] = {o.x, o.y, o.z};
    add(c, o, at, nullptr, false);
  }
}

/** densityR: points kept with a probability falling linearly from 1 to 1/R along the box's
 * longest axis. */
std::string
caseDensity(const std::string& name, const Cloud& s, const Mesh& m, Rng& rng, Case& c)
{
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double ratio = std::stod(name.substr(7));
  const auto& b = m.box;
  int axis = 0;
  for (int j = 1; j < 3; ++j)
    if (b.hi[j] - b.lo[j] > b.hi[axis] - b.lo[axis])
      axis = j;
  for (const auto& p : s) {
    const double t = ((&p.x)[axis] - b.lo[axis]) / (b.hi[axis] - b.lo[axis]);
    if (u01(rng) < 1.0 - (1.0 - 1.0 / ratio) * t)
      addClean(c, p, false);
  }
  char note[160];
  std::snprintf(note, sizeof note, "kept %zu of %zu (along %c)", c.given->size(), s.size(), "xyz"[axis]);
  return note;
}

/** holeP: the P% of the points nearest a random sample point removed. */
std::string
caseHole(const std::string& name, const Cloud& s, double diag, Rng& rng, Case& c)
{
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const std::size_t n = s.size();
  const double percent = std::stod(name.substr(4));
  const auto& centre = s[static_cast<std::size_t>(u01(rng) * n) % n];
  std::vector<std::pair<double, std::size_t>> d(n);
  for (std::size_t i = 0; i < n; ++i)
    d[i] = {std::pow(s[i].x - centre.x, 2) + std::pow(s[i].y - centre.y, 2) + std::pow(s[i].z - centre.z, 2), i};
  const auto cut = static_cast<std::size_t>(std::lround(percent / 100.0 * n));
  std::nth_element(d.begin(), d.begin() + static_cast<long>(cut), d.end());
  std::vector<std::uint8_t> gone(n, 0);
  for (std::size_t k = 0; k < cut; ++k)
    gone[d[k].second] = 1;
  for (std::size_t i = 0; i < n; ++i)
    if (!gone[i])
      addClean(c, s[i], false);
  char note[160];
  std::snprintf(note, sizeof note, "%zu removed, ball radius %.3f diag", cut, std::sqrt(d[cut].first) / diag);
  return note;
}

/** Case \a name of the sample \a s; false for a name that is no case. */
bool
makeCase(const std::string& name, const Settings& st, const Mesh& m, ExactVisibility& exact, const Cloud& s,
         Case& c)
{
  c.name = name;
  Rng rng(caseSeed(st.seed, s.size(), name));
  const auto starts = [&name](const char* prefix) { return name.rfind(prefix, 0) == 0; };
  std::string note;
  if (name == "clean-true" || name == "clean-est") {
    c.has_normals = name == "clean-true";
    for (const auto& p : s)
      addClean(c, p, c.has_normals);
  }
  else if (starts("noise"))
    caseNoise(name, s, m.box.diag, rng, c);
  else if (starts("flip"))
    note = caseFlip(name, s, rng, c);
  else if (starts("outliers"))
    caseOutliers(name, s, m, rng, c);
  else if (starts("density"))
    note = caseDensity(name, s, m, rng, c);
  else if (starts("hole"))
    note = caseHole(name, s, m.box.diag, rng, c);
  else if (name == "scan") {
    Scanner(m, exact.threads()).scan(s.size(), st.scan_noise, caseSeed(st.seed, s.size(), name), c);
    return true;
  }
  else
    return false;
  c.note = note;
  return true;
}

/** What the decomposition of one case gave, as pcl_astar_decomp would give it. */
struct Run {
  pcl_astar::PreparedInput prepared;
  std::vector<std::uint32_t> labels;        ///< per given point, component + 1 (0: none)
  std::vector<Eigen::Vector3d> guards;      ///< label L's guard is guards[L - 1]
  double seconds = 0.0, coherence = -1.0;
};

/** pcl_astar_decomp's default path (tools/pcl_astar_decomp.cpp: prepareNormals, decompose,
 * labelAll) on the case's cloud. */
Run
decompose(const Case& c)
{
  Run r;
  pcl_astar::InputCloud in;
  in.points.reset(new Cloud(*c.given)); // prepareInput may turn the normals in place
  in.has_normals = c.has_normals;
  in.name = c.name;
  pcl_astar::InputOptions options; // the tool's defaults: -normals auto, seed 1, all threads
  pcl_astar::core::DecompositionOptions dec;
  options.seed = dec.seed;
  options.threads = dec.threads;
  const auto t0 = std::chrono::steady_clock::now();
  r.prepared = pcl_astar::prepareInput(in, options);
  const auto& p = r.prepared;
  pcl::StarDecomposition<pcl::PointNormal> astar;
  astar.setInputCloud(p.work);
  dec.dim = p.dim;
  astar.setOptions(dec);
  std::vector<pcl::PointIndices> comps;
  astar.extract(comps);
  r.guards = astar.getGuardPositions();
  if (p.subsampled()) {
    pcl::StarDecomposition<pcl::PointNormal>::LabelReport report;
    astar.labelCloud(p.cloud, nullptr, r.labels, &report, {}, p.nearest_work.empty() ? nullptr : &p.nearest_work);
    r.guards.insert(r.guards.end(), report.added_guards.begin(), report.added_guards.end());
  }
  else
    r.labels = astar.getLabels();
  r.seconds = pcl_astar::bench::secondsSince(t0);
  r.coherence = astar.getStatistics().coherence;
  return r;
}

/** A run against the truth. */
struct Score {
  std::size_t inliers = 0, seen = 0, unlabelled = 0, weak = 0, inside = 0, outward = 0, outliers = 0,
              outliers_labelled = 0;
};

Score
score(const Case& c, const Run& r, ExactVisibility& exact)
{
  Score sc;
  const std::size_t k = r.guards.size();
  std::vector<pcl::Indices> members(k + 1);
  const auto& used = *r.prepared.cloud;
  for (std::size_t i = 0; i < c.given->size(); ++i) {
    const std::uint32_t label = i < r.labels.size() && r.labels[i] <= k ? r.labels[i] : 0;
    if (!c.inlier[i]) {
      ++sc.outliers;
      sc.outliers_labelled += label != 0;
      continue;
    }
    ++sc.inliers;
    members[label].push_back(static_cast<pcl::index_t>(i));
    const auto& t = (*c.clean)[i];
    const auto& u = used[i];
    sc.outward += u.normal_x * t.normal_x + u.normal_y * t.normal_y + u.normal_z * t.normal_z > 0.f;
  }
  sc.unlabelled = members[0].size();
  exact.setPoints(*c.clean);
  std::vector<std::uint8_t> seen;
  for (std::size_t g = 0; g < k; ++g) {
    const double x[3] = {r.guards[g].x(), r.guards[g].y(), r.guards[g].z()};
    sc.inside += exact.inside(x);
    const auto& mine = members[g + 1];
    if (mine.empty())
      continue;
    exact.see(x, seen, &mine);
    std::size_t t = 0;
    for (const auto i : mine)
      t += seen[static_cast<std::size_t>(i)];
    sc.seen += t;
    if (t < 0.9 * mine.size())
      sc.weak += mine.size();
  }
  return sc;
}

std::string
percent(std::size_t part, std::size_t whole)
{
  char s[32];
  std::snprintf(s, sizeof s, "%.2f%%", whole ? 100.0 * part / whole : 0.0);
  return s;
}

/** --dump: an x-y-z-only case as DIR/<stem>_<N>_<case>.pcd, the positions given with the true
 * normals as normal fields. */
void
dump(const Settings& st, const std::string& model, std::size_t n, const Case& c)
{
  if (st.dump.empty() || c.has_normals)
    return;
  Cloud out;
  for (std::size_t i = 0; i < c.given->size(); ++i) {
    pcl::PointNormal p = (*c.given)[i];
    const auto& t = (*c.clean)[i];
    p.normal_x = t.normal_x;
    p.normal_y = t.normal_y;
    p.normal_z = t.normal_z;
    out.push_back(p);
  }
  const std::string stem = model.substr(0, model.find('.'));
  pcl::io::savePCDFileBinary(st.dump + "/" + stem + "_" + std::to_string(n) + "_" + c.name + ".pcd", out);
}

/** One model at one size: every case, a row each. */
void
benchSize(const Settings& st, const std::string& model, const Mesh& m, ExactVisibility& exact, std::size_t n)
{
  Cloud sample;
  std::string error;
  if (!pcl_astar::bench::sampleMesh(m.v, m.faces, n, static_cast<unsigned>(caseSeed(st.seed, n, "sample")), sample,
                                    error)) {
    std::printf("| %s | %zu | (sampling failed: %s) |\n", model.c_str(), n, error.c_str());
    return;
  }
  std::size_t reference = 0; // clean-true's guards
  for (const std::string& name : pcl_astar::bench::split(st.cases)) {
    Case c;
    const auto t0 = std::chrono::steady_clock::now();
    if (!makeCase(name, st, m, exact, sample, c)) {
      std::fprintf(stderr, "unknown case %s (cases: %s)\n", name.c_str(), kCases);
      continue;
    }
    dump(st, model, n, c);
    Run r;
    try {
      r = decompose(c);
    }
    catch (const std::exception& e) {
      std::printf("| %s | %zu | %s | %zu | (failed: %s) |\n", model.c_str(), n, name.c_str(), c.given->size(), e.what());
      std::fflush(stdout);
      continue;
    }
    const Score sc = score(c, r, exact);
    const std::size_t guards = r.guards.size();
    if (name == "clean-true")
      reference = guards;
    char ratio[32] = "-";
    if (reference > 0)
      std::snprintf(ratio, sizeof ratio, "%.2fx", static_cast<double>(guards) / reference);
    std::string notes = r.prepared.reason_text;
    if (!c.note.empty())
      notes += "; " + c.note;
    if (sc.outliers > 0)
      notes += "; outliers labelled " + std::to_string(sc.outliers_labelled) + " of " + std::to_string(sc.outliers);
    if (r.prepared.subsampled())
      notes += "; decomposed through " + std::to_string(r.prepared.work->size()) + " points";
    char coherence[32] = "-";
    if (r.coherence >= 0.0)
      std::snprintf(coherence, sizeof coherence, "%.3f", r.coherence);
    std::printf("| %s | %zu | %s | %zu | %zu | %s | %s | %zu | %s | %s | %s | %s | %.2f | %s |\n", model.c_str(), n,
                name.c_str(), c.given->size(), guards, ratio, percent(sc.seen, sc.inliers).c_str(), sc.unlabelled,
                percent(sc.weak, sc.inliers).c_str(), percent(sc.inside, guards).c_str(),
                percent(sc.outward, sc.inliers).c_str(), coherence, r.seconds, notes.c_str());
    std::fflush(stdout);
    std::fprintf(stderr, "[%s %zu %s] %zu points (%s), %zu guards, truly seen %s, %.2f s decomposing, %.2f s in all\n",
                 model.c_str(), n, name.c_str(), c.given->size(), r.prepared.reason_text.c_str(), guards,
                 percent(sc.seen, sc.inliers).c_str(), r.seconds, pcl_astar::bench::secondsSince(t0));
  }
}

} // namespace

int
main(int argc, char** argv)
{
  Settings st;
  if (!st.parse(argc, argv))
    return 1;
  pcl::console::setVerbosityLevel(pcl::console::L_WARN); // prepareInput's notes stay off the table
  std::printf("Robustness: each model sampled uniformly (face normals), spoilt per case, decomposed as "
              "pcl_astar_decomp does by default (prepareInput, NormalRule::Auto; default options, seed 1); "
              "scored on the clean positions by exact visibility (vtkOBBTree). Sample seed %zu, scan noise "
              "%.2f%% of the diagonal at the median range.\n\n",
              st.seed, st.scan_noise);
  std::printf("| model | N | case | points | guards | guards / clean-true | truly seen | labelled 0 | weak | "
              "guards inside | outward | coherence | seconds | notes |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<std::size_t> sizes;
  for (const auto& s : pcl_astar::bench::split(st.sizes))
    sizes.push_back(static_cast<std::size_t>(std::stoul(s)));
  int missing = 0;
  for (const std::string& model : pcl_astar::bench::split(st.models)) {
    Mesh m;
    std::string error;
    const std::string path = st.data + "/" + model;
    if (!std::ifstream(path) || !loadMesh(path, m, error)) {
      std::printf("| %s | (not available under %s%s%s) |\n", model.c_str(), st.data.c_str(), error.empty() ? "" : ": ",
                  error.c_str());
      ++missing;
      continue;
    }
    Cloud none;
    ExactVisibility exact(m.v, m.faces, none);
    for (const std::size_t n : sizes)
      benchSize(st, model, m, exact, n);
  }
  if (missing > 0)
    std::printf("\n%d model(s) not found: set --data or PCL_ASTAR_SHARED_DATA_DIR.\n", missing);
  return 0;
}
