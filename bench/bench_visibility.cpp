/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Query time of the flat scan against the box tree, for 10k, 100k and 1M points sampled on a
 * torus (shape 0: guard inside the tube) and on a staircase of boxes (shape 1: guard in the
 * first box), and on the same two shapes from 16 guards just under sampled points (shapes 2, 3),
 * as in the decomposition loop. Counters: visible and examined are fractions of the points. Prints ns per point and, at the end, the box tree's
 * speedup measured side by side in this run.
 */
#include "shapes.h"

#include <pcl_astar/core/disc_visibility.h>
#include <pcl_astar/core/neighbours.h>

#include <pcl_astar/core/visibility.h>

#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <tuple>
#include <memory>
#include <string>

using namespace pcl_astar::core;

namespace {

struct Fixture {
  pcl_astar::test::Samples samples;
  std::unique_ptr<PointData<3>> data;
};

/** A staircase of ten overlapping boxes: from inside the first, most of the rest is hidden. */
std::vector<pcl_astar::test::Box>
staircase()
{
  std::vector<pcl_astar::test::Box> boxes;
  for (int k = 0; k < 10; ++k)
    boxes.push_back({{double(k), double(k), 0.0}, {k + 1.5, k + 1.5, 1.0}});
  return boxes;
}

/** id 0: torus (R 1, r 0.3); id 1: staircase of boxes. */
const Fixture&
shape(int id, std::size_t n)
{
  static std::map<std::pair<int, std::size_t>, Fixture> cache;
  auto it = cache.find({id, n});
  if (it == cache.end()) {
    Fixture f;
    f.samples = id == 0 ? pcl_astar::test::sampleTorus(n, 1.0, 0.3, 42)
                        : pcl_astar::test::sampleBoxUnion(staircase(), n, 42);
    f.data = std::make_unique<PointData<3>>(f.samples.pos.data(), f.samples.nrm.data(),
                                            f.samples.size(), true, 16);
    it = cache.emplace(std::make_pair(id, n), std::move(f)).first;
  }
  return it->second;
}

/** The guards of a shape: shape 0/1 one interior point; shapes 2/3 (torus / staircase again)
 * 16 samples of the cloud moved 1e-3 inward along their normal, as the decomposition loop does
 * (Algorithm 6.1 starts every guard at a point of P). */
std::vector<std::array<double, 3>>
guardsOf(int id, const Fixture& f)
{
  std::vector<std::array<double, 3>> guards;
  if (id == 0)
    guards.push_back({1.0, 0.05, 0.1});
  else if (id == 1)
    guards.push_back({0.7, 0.6, 0.5});
  else
    for (std::size_t k = 0; k < 16; ++k) {
      const std::size_t i = (k * 7919u) % f.samples.size();
      std::array<double, 3> g;
      for (int j = 0; j < 3; ++j)
        g[j] = f.samples.pos[3 * i + j] - 1e-3 * f.samples.nrm[3 * i + j];
      guards.push_back(g);
    }
  return guards;
}

void
query(benchmark::State& state, QueryMethod method)
{
  const auto n = static_cast<std::size_t>(state.range(0));
  const double eps = static_cast<double>(state.range(1)) * M_PI / 180.0;
  const int id = static_cast<int>(state.range(2));
  const Fixture& f = shape(id % 2, n);
  EpsilonVisibilityQuery<3> q(*f.data, eps);
  const std::vector<std::array<double, 3>> guards = guardsOf(id, f);
  std::size_t visible = 0, examined = 0, k = 0;
  for (const auto& g : guards) { // warm the scratch buffers and count
    visible += q.compute(g.data(), method);
    examined += q.stats().points_examined;
  }
  for (auto _ : state) {
    benchmark::DoNotOptimize(q.compute(guards[k].data(), method));
    k = (k + 1) % guards.size();
  }
  state.counters["ns_per_point"] = benchmark::Counter(
      static_cast<double>(f.data->size()) * 1e-9, benchmark::Counter::kIsIterationInvariantRate |
                                                      benchmark::Counter::kInvert);
  const double total = static_cast<double>(f.data->size() * guards.size());
  state.counters["visible"] = static_cast<double>(visible) / total;
  state.counters["examined"] = static_cast<double>(examined) / total;
}

void
BM_FlatScan(benchmark::State& state)
{
  query(state, QueryMethod::FlatScan);
}
void
BM_BoxTree(benchmark::State& state)
{
  query(state, QueryMethod::BoxTree);
}

/** The memory-bound limit: one plain pass over the same position and normal arrays, with the
 * back-point test and squared distance per point reduced to two numbers (no buckets, no
 * output). Same arguments as the queries, so the ratio is read off one run. */
void
BM_StreamingPass(benchmark::State& state)
{
  const Fixture& f = shape(static_cast<int>(state.range(2)) % 2, static_cast<std::size_t>(state.range(0)));
  const std::size_t n = f.data->size(); // the staircase's sampler keeps fewer than asked for
  const float* pos = f.data->position(0);
  const float* nrm = f.data->normal(0);
  const double x[3] = {0.7, 0.6, 0.5};
  for (auto _ : state) {
    double sum = 0.0;
    std::size_t backs = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double d0 = pos[3 * i] - x[0], d1 = pos[3 * i + 1] - x[1], d2 = pos[3 * i + 2] - x[2];
      const double dot = nrm[3 * i] * d0 + nrm[3 * i + 1] * d1 + nrm[3 * i + 2] * d2;
      backs += dot < 0.0;
      sum += d0 * d0 + d1 * d1 + d2 * d2;
    }
    benchmark::DoNotOptimize(sum);
    benchmark::DoNotOptimize(backs);
  }
  state.counters["ns_per_point"] = benchmark::Counter(
      static_cast<double>(n) * 1e-9, benchmark::Counter::kIsIterationInvariantRate |
                                          benchmark::Counter::kInvert);
}

/** One disc-visibility query (DiscVisibilityQuery) on the same shapes and guards: its cost
 * against one epsilon query of the same run. The disc model (neighbours, radii) is built once,
 * outside the timing, as the decomposition does. eps_deg is not used (kept so the rows line up
 * with the epsilon queries'). */
void
discQuery(benchmark::State& state, bool near_front, bool subpixel = DiscModel<3>::kDefaultSubpixel)
{
  const auto n = static_cast<std::size_t>(state.range(0));
  const int id = static_cast<int>(state.range(2));
  const Fixture& f = shape(id % 2, n);
  static std::map<std::tuple<int, std::size_t, bool, bool>, std::unique_ptr<DiscModel<3>>> models;
  auto& model = models[{id % 2, n, near_front, subpixel}];
  if (!model) {
    model = std::make_unique<DiscModel<3>>(*f.data, nearestNeighbours(*f.data, 8));
    if (!near_front)
      model->setNearFront(0.0);
    model->setSubpixel(subpixel);
  }
  DiscVisibilityQuery<3> q(*model);
  const std::vector<std::array<double, 3>> guards = guardsOf(id, f);
  std::size_t visible = 0, k = 0;
  for (const auto& g : guards)
    visible += q.compute(g.data());
  for (auto _ : state) {
    benchmark::DoNotOptimize(q.compute(guards[k].data()));
    k = (k + 1) % guards.size();
  }
  state.counters["ns_per_point"] = benchmark::Counter(
      static_cast<double>(n) * 1e-9, benchmark::Counter::kIsIterationInvariantRate |
                                          benchmark::Counter::kInvert);
  state.counters["visible"] = static_cast<double>(visible) / static_cast<double>(n * guards.size());
  state.counters["resolution"] = model->resolution();
}

void
BM_DiscQuery(benchmark::State& state)
{
  discQuery(state, true);
}

/** The same without the near front discs (DiscModel::setNearFront(0)), side by side. */
void
BM_DiscQueryBackOnly(benchmark::State& state)
{
  discQuery(state, false);
}

/** The same with the pixel-centre depth test (DiscModel::setSubpixel(false)), side by side. */
void
BM_DiscQueryCentre(benchmark::State& state)
{
  discQuery(state, true, false);
}

void
BM_BuildTree(benchmark::State& state)
{
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto s = pcl_astar::test::sampleTorus(n, 1.0, 0.3, 42);
  for (auto _ : state) {
    PointData<3> d(s.pos.data(), s.nrm.data(), s.size(), true, 16);
    benchmark::DoNotOptimize(d.nodes().size());
  }
}

void
args(benchmark::internal::Benchmark* b)
{
  for (long id : {0L, 1L, 2L, 3L})
    for (long n : {10000L, 100000L, 1000000L})
      for (long eps : {1L, 2L, 4L})
        b->Args({n, eps, id});
  b->ArgNames({"points", "eps_deg", "shape"})->Unit(benchmark::kMicrosecond);
}

BENCHMARK(BM_FlatScan)->Apply(args);
BENCHMARK(BM_BoxTree)->Apply(args);
BENCHMARK(BM_StreamingPass)->Apply(args);
BENCHMARK(BM_DiscQuery)->Apply(args);
BENCHMARK(BM_DiscQueryBackOnly)->Apply(args);
BENCHMARK(BM_DiscQueryCentre)->Apply(args);
BENCHMARK(BM_BuildTree)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond);

/** Console output plus a closing table of flat / tree time ratios from this same run. */
class SpeedupReporter : public benchmark::ConsoleReporter {
public:
  void
  ReportRuns(const std::vector<Run>& runs) override
  {
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.error_occurred)
        continue;
      const std::string name = r.benchmark_name();
      const auto slash = name.find('/');
      if (slash == std::string::npos)
        continue;
      times_[name.substr(slash)][name.substr(0, slash)] = r.GetAdjustedRealTime();
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void
  Finalize() override
  {
    ConsoleReporter::Finalize();
    std::printf("\nBox tree speedup over the flat scan (same run, same guard):\n");
    forBoth("BM_FlatScan", "BM_BoxTree", [](const std::string& args, double f, double b) {
      std::printf("  %-36s flat %10.1f us  tree %10.1f us  speedup %.2fx\n", args.c_str(), f, b, f / b);
    });
    std::printf("\nThroughput, one thread (points per second per core), against a plain "
                "streaming pass over the same arrays:\n");
    forBoth("BM_FlatScan", "BM_StreamingPass", [](const std::string& args, double f, double st) {
      const auto at = args.find("points:");
      if (at == std::string::npos)
        return;
      const double n = std::stod(args.substr(at + 7));
      std::printf("  %-36s flat scan %7.1f M/s  streaming %7.1f M/s  flat / streaming time "
                  "%.1fx\n",
                  args.c_str(), n / f, n / st, f / st);
    });
    std::printf("\nDisc query against the epsilon flat scan (same run, same guards):\n");
    forBoth("BM_FlatScan", "BM_DiscQuery", [](const std::string& args, double f, double d) {
      std::printf("  %-36s disc %10.1f us  flat %10.1f us  disc / flat time %.2fx\n", args.c_str(), d, f, d / f);
    });
    std::printf("\nDisc query, bilinear depth test against the pixel centre's (same run):\n");
    forBoth("BM_DiscQuery", "BM_DiscQueryCentre", [](const std::string& args, double d, double c) {
      std::printf("  %-36s subpixel %10.1f us  centre %10.1f us  ratio %.2fx\n", args.c_str(), d, c, d / c);
    });
  }

private:
  /** Calls print(arguments, time of \a first, time of \a second) for every set of arguments
   * both benchmarks ran with. */
  template <typename Print>
  void
  forBoth(const char* first, const char* second, Print print) const
  {
    for (const auto& [args, t] : times_) {
      const auto a = t.find(first), b = t.find(second);
      if (a != t.end() && b != t.end())
        print(args, a->second, b->second);
    }
  }

  std::map<std::string, std::map<std::string, double>> times_;
};

} // namespace

int
main(int argc, char** argv)
{
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv))
    return 1;
  SpeedupReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
