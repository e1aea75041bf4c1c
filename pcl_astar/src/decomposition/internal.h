/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Private to the decomposition's sources: the disc model and winding number a
 * decomposition builds (Geometry, Models), the query of the chosen visibility model
 * (Viewer), the lower bound's queries made ahead (WitnessesAhead), two threads side by
 * side (sideBySide) and the constants the stages share.
 */
#pragma once

#include <pcl_astar/core/decomposition.h>
#include <pcl_astar/core/disc_visibility.h>
#include <pcl_astar/core/exact_cover.h>
#include <pcl_astar/core/guard_cover.h>
#include <pcl_astar/core/neighbours.h>
#include <pcl_astar/core/threads.h>
#include <pcl_astar/core/winding_number.h>

#include "../cover_sets.h"

#include <algorithm>
#include <chrono>
#include <functional>
#include <cmath>
#include <limits>
#include <cstring>
#include <exception>
#include <set>
#include <tuple>
#include <unordered_map>
#include <stdexcept>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

/** Applies \a M to each dimension the library compiles StarDecomposer for: each stage's file
 * defines its members' list as M and instantiates them so. */
#define PCL_ASTAR_FOR_EACH_DIMENSION(M) M(2) M(3) M(4)

namespace pcl_astar {
namespace core {

namespace detail {
using Clock = std::chrono::steady_clock;
/** The coarse discs of the expansion scores: every kCoarseStep-th point, from kCoarseMinPoints
 * points on (below, a query is cheap enough as it is). Above 4 * kCoarseMaxPoints points the
 * step grows so that the coarse discs stay about that many (1M points: every 8th; a coarse
 * query then costs about an eighth of a full one). */
constexpr std::size_t kCoarseStep = 4;
constexpr std::size_t kCoarseMaxPoints = 131072;
constexpr std::size_t kCoarseMinPoints = 8192;
/** Runs a() and b(), on two threads at once when \a parallel (OpenMP sections), else one after
 * the other. An exception from either is rethrown once both have ended: one that escaped a
 * section would end the program. */
template <typename A, typename B>
void
sideBySide(bool parallel, A&& a, B&& b)
{
  std::exception_ptr failed[2];
#pragma omp parallel sections num_threads(2) if (parallel)
  {
#pragma omp section
    try {
      a();
    }
    catch (...) {
      failed[0] = std::current_exception();
    }
#pragma omp section
    try {
      b();
    }
    catch (...) {
      failed[1] = std::current_exception();
    }
  }
  for (const auto& e : failed)
    if (e)
      std::rethrow_exception(e);
}

/** This thread's index in the current parallel region (0 outside one, or without OpenMP). */
inline int
threadIndex()
{
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}
/** Seconds since \a t. */
inline double
since(Clock::time_point t)
{
  return std::chrono::duration<double>(Clock::now() - t).count();
}

/** Per point, how many of \a sets hold it. */
inline std::vector<std::uint32_t>
seerCounts(const std::vector<std::vector<std::uint32_t>>& sets, std::size_t points)
{
  std::vector<std::uint32_t> count(points, 0);
  for (const auto& set : sets)
    for (const std::uint32_t i : set)
      ++count[i];
  return count;
}
/** The disc model and the winding number, where they exist (D = 2, 3). */
template <int D, bool = (D == 2 || D == 3)>
struct Geometry {
  static constexpr bool kSupported = false;
  static constexpr std::size_t coarse_step = kCoarseStep;
};
template <int D>
struct Geometry<D, true> {
  static constexpr bool kSupported = true;
  std::unique_ptr<DiscModel<D>> disc;
  std::unique_ptr<WindingNumber<D>> winding;
  /** Every coarse_step-th point in storage order (the box tree's, which keeps near points
   * together) as discs of the same scale, so about twice as wide: the expansion candidates'
   * scores (see StarDecomposer::evaluate). */
  std::unique_ptr<PointData<D>> coarse_data;
  std::unique_ptr<DiscModel<D>> coarse;
  std::size_t coarse_step = kCoarseStep; ///< coarse point k is point k * coarse_step
};

/** One disc query, where discs exist. */
template <int D, bool = (D == 2 || D == 3)>
struct DiscQueryHolder {
  explicit DiscQueryHolder(const Geometry<D>&) {}
  void
  setThreads(int)
  {}
  std::size_t
  compute(const double*)
  {
    throw std::logic_error("disc visibility is implemented in 2D and 3D");
  }
  const std::vector<std::uint8_t>&
  mask() const
  {
    throw std::logic_error("disc visibility is implemented in 2D and 3D");
  }
  std::vector<std::uint32_t>
  indices() const
  {
    return {};
  }
  bool
  nearestIsBackPoint() const
  {
    return false;
  }
  bool
  hasCoarse() const
  {
    return false;
  }
  std::size_t
  coarseCompute(const double*)
  {
    return 0;
  }
  std::size_t
  coarseComputeSplit(const double*, int)
  {
    return 0;
  }
  bool
  coarseSees(const float*, const float*, double) const
  {
    return false;
  }
  std::vector<std::uint32_t>
  coarseIndices() const
  {
    return {};
  }
};
template <int D>
struct DiscQueryHolder<D, true> {
  /** Points from which coarseComputeSplit splits: one 2,048-point chunk of a query per thread. */
  static constexpr std::size_t kSplitPoints = 4096;
  explicit DiscQueryHolder(const Geometry<D>& g) : q(*g.disc)
  {
    if (g.coarse)
      coarse = std::make_unique<DiscVisibilityQuery<D>>(*g.coarse);
  }
  DiscVisibilityQuery<D> q;
  std::unique_ptr<DiscVisibilityQuery<D>> coarse; ///< on Geometry::coarse, when there is one
  bool
  hasCoarse() const
  {
    return coarse != nullptr;
  }
  std::size_t
  coarseCompute(const double* x)
  {
    return coarse->compute(x);
  }
  /** The same, split over \a threads threads (the coarse model is small enough that a query
   * otherwise stays on one). */
  std::size_t
  coarseComputeSplit(const double* x, int threads)
  {
    coarse->setThreads(threads, kSplitPoints);
    const std::size_t size = coarse->compute(x);
    coarse->setThreads(1);
    return size;
  }
  bool
  coarseSees(const float* p, const float* n, double radius) const
  {
    return coarse->seesPoint(p, n, radius);
  }
  std::vector<std::uint32_t>
  coarseIndices() const
  {
    return coarse->visibleIndices();
  }
  void
  setThreads(int t)
  {
    q.setThreads(t);
  }
  std::size_t
  compute(const double* x)
  {
    return q.compute(x);
  }
  const std::vector<std::uint8_t>&
  mask() const
  {
    return q.visibleMask();
  }
  std::vector<std::uint32_t>
  indices() const
  {
    return q.visibleIndices();
  }
  bool
  nearestIsBackPoint() const
  {
    return q.nearestIsBackPoint();
  }
};

/** Geometry::coarse: every coarse_step-th point of \a data in storage order, as discs of
 * \a full's scale sized from their own spacing, with its resolution chosen as usual (so
 * about half \a full's). */
template <int D>
void
buildCoarse(const PointData<D>& data, const DiscModel<D>& full, const DecompositionOptions& opt, int threads, Geometry<D>& geo)
{
  if constexpr (Geometry<D>::kSupported) {
    const std::size_t step = std::max(kCoarseStep, (data.size() + kCoarseMaxPoints - 1) / kCoarseMaxPoints);
    const std::size_t m = data.size() / step;
    geo.coarse_step = step;
    std::vector<float> pos(m * D), nrm(m * D);
    for (std::size_t k = 0; k < m; ++k) {
      std::copy_n(data.position(k * step), D, pos.data() + k * D);
      std::copy_n(data.normal(k * step), D, nrm.data() + k * D);
    }
    geo.coarse_data = std::make_unique<PointData<D>>(std::move(pos), std::move(nrm), true);
    const Neighbours cnb = nearestNeighbours(*geo.coarse_data, 8, threads);
    geo.coarse = std::make_unique<DiscModel<D>>(*geo.coarse_data, cnb, full.scale(),
                                                DiscModel<D>::kDefaultNeighbour);
    geo.coarse->setTouch(opt.disc_touch);
    geo.coarse->setDepthSlack(full.depthSlack());
    geo.coarse->setNearFront(0.0); // scores only: the full model checks every move
    geo.coarse->setSubpixel(opt.disc_subpixel);
  }
  else
    (void)data, (void)full, (void)opt, (void)threads, (void)geo;
}

/** Whether a noise estimate calls for a depth tolerance: at least 12% of the median neighbour
 * distance. Below, it is (or may be) the curvature of a clean surface, which surfaceNoise's
 * plane residual reads as noise (3 to 10% on the shared models), and clean clouds keep the
 * visibility they had without one. */
inline bool
noisy(const Neighbours& nb, double noise)
{
  if (nb.distance.empty())
    return false;
  std::vector<float> d(nb.distance);
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return noise >= 0.12 * d[d.size() / 2];
}

/** Neighbours, discs and winding number of \a data for \a opt (what each needs and exists). */
template <int D>
void
buildGeometry(const PointData<D>& data,
              const DecompositionOptions& opt,
              int threads,
              Neighbours& nb,
              Geometry<D>& geo)
{
  const bool disc = opt.visibility == VisibilityModel::Disc;
  if (disc && !Geometry<D>::kSupported)
    throw std::invalid_argument("disc visibility is implemented in 2D and 3D: use the epsilon "
                                "visibility model in dimension " + std::to_string(D));
  if (disc && data.size() > 0 && !data.hasTree())
    throw std::invalid_argument("disc visibility needs PointData built with its box tree");
  if (!data.hasTree() || data.size() == 0)
    return;
  if (disc || (opt.inside_test && Geometry<D>::kSupported) || opt.coherence_sweeps > 0)
    nb = nearestNeighbours(data, 8, threads); // none for a single point: radius 0, area 0
  if constexpr (Geometry<D>::kSupported) {
    if (disc) {
      geo.disc = std::make_unique<DiscModel<D>>(data, nb, opt.disc_scale,
                                                DiscModel<D>::kDefaultNeighbour);
      geo.disc->setTouch(opt.disc_touch);
      const double noise = surfaceNoise(data, nb);
      if (noisy(nb, noise))
        geo.disc->setDepthSlack(opt.noise_slack * noise);
      geo.disc->setNearFront(opt.disc_near_front);
      geo.disc->setSubpixel(opt.disc_subpixel);
      if (opt.coarse_candidates && opt.expansion != Expansion::None && !opt.epsilon_candidates &&
          data.size() >= kCoarseMinPoints)
        buildCoarse(data, *geo.disc, opt, threads, geo);
    }
    if (opt.inside_test)
      geo.winding = std::make_unique<WindingNumber<D>>(data, pointAreas<D>(nb, data.size()));
  }
}
} // namespace detail

using namespace detail;

template <int D>
struct StarDecomposer<D>::Models {
  Neighbours nb;
  Geometry<D> geo;
  /** Whether the points enclose a volume the winding number sees (see closedSurface). */
  bool closed = false;
};

/** A query of the chosen model: epsilon-visibility (with its method) or discs; with discs and
 * epsilon candidates, both, the epsilon one for expansion candidates (candidate = true). */
template <int D>
struct StarDecomposer<D>::Viewer {
  std::unique_ptr<EpsilonVisibilityQuery<D>> eps;
  std::unique_ptr<DiscQueryHolder<D>> disc;
  QueryMethod method = QueryMethod::FlatScan;
  bool candidate = false; ///< the next calls are about an expansion candidate
  bool
  useEps() const
  {
    return eps && (!disc || candidate);
  }
  std::size_t
  compute(const double* x)
  {
    return useEps() ? eps->compute(x, method) : disc->compute(x);
  }
  const std::vector<std::uint8_t>&
  visibleMask() const
  {
    return useEps() ? eps->visibleMask() : disc->mask();
  }
  std::vector<std::uint32_t>
  visibleIndices() const
  {
    return useEps() ? eps->visibleIndices() : disc->indices();
  }
  bool
  nearestIsBackPoint() const
  {
    return useEps() ? eps->nearestIsBackPoint() : disc->nearestIsBackPoint();
  }
  /** Whether expansion candidates are scored on the coarse discs. */
  bool
  scoresCoarse() const
  {
    return !eps && disc && disc->hasCoarse();
  }
};

/** Queries of candidate witnesses made ahead of lowerBound(), per sample point: its coarse
 * visible set (coarse indices) and its full one, each when it was made. A query depends on its
 * point alone, so the bound takes them as they are, and the result is the same whether they
 * were made ahead or not. */
template <int D>
struct StarDecomposer<D>::WitnessesAhead {
  struct Sets {
    bool coarse_made = false, full_made = false;
    std::vector<std::uint32_t> coarse, full;
  };
  std::unordered_map<std::uint32_t, Sets> by_point;
  const Sets*
  find(std::uint32_t p) const
  {
    const auto it = by_point.find(p);
    return it == by_point.end() ? nullptr : &it->second;
  }
};

} // namespace core
} // namespace pcl_astar
