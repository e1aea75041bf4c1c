/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Labelling points by the closest guard that sees them, outside the loop: a cloud in
 * input order (assignToGuards) and a dense cloud through a decomposition of its
 * subsample (assignThroughSubsample).
 */
#include "internal.h"

namespace pcl_astar {
namespace core {

void
pointsNear(const std::vector<std::uint32_t>& nearest, std::size_t ns,
           std::vector<std::uint32_t>& row, std::vector<std::uint32_t>& members)
{
  row.assign(ns + 1, 0);
  for (const auto s : nearest)
    if (s < ns)
      ++row[s + 1];
  for (std::size_t s = 0; s < ns; ++s)
    row[s + 1] += row[s];
  members.resize(row[ns]);
  std::vector<std::uint32_t> fill(row.begin(), row.end() - 1);
  for (std::size_t j = 0; j < nearest.size(); ++j)
    if (nearest[j] < ns)
      members[fill[nearest[j]]++] = static_cast<std::uint32_t>(j);
}

template <int D>
std::vector<std::int32_t>
assignToGuards(const PointData<D>& data,
               double epsilon,
               const std::vector<std::array<double, D>>& guards,
               int threads,
               const std::function<void(std::size_t, std::size_t)>& progress)
{
  const std::size_t n = data.size();
  std::vector<std::int32_t> label(n, -1);
  if (n == 0)
    return label;
  std::vector<double> best(n, std::numeric_limits<double>::infinity());
  EpsilonVisibilityQuery<D> query(data, epsilon);
  threads = std::max(1, threads);
  query.setThreads(threads);
  for (std::size_t g = 0; g < guards.size(); ++g) {
    query.compute(guards[g].data(), QueryMethod::FlatScan);
    const auto& mask = query.visibleMask();
    const std::array<double, D>& x = guards[g];
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(threads)
#endif
    for (std::int64_t ks = 0; ks < static_cast<std::int64_t>(n); ++ks) {
      const std::size_t k = static_cast<std::size_t>(ks);
      if (!mask[k])
        continue;
      const float* p = data.position(data.storageIndex(k));
      double d2 = 0.0;
      for (int j = 0; j < D; ++j) {
        const double d = p[j] - x[j];
        d2 += d * d;
      }
      if (d2 < best[k]) { // ties go to the earlier guard, as in the decomposition
        best[k] = d2;
        label[k] = static_cast<std::int32_t>(g);
      }
    }
    if (progress)
      progress(g + 1, guards.size());
  }
  return label;
}

namespace {

/** The closest guard that sees each of n points, gathered by several threads (guards in
 * parallel, each thread its own best per point) and merged by (distance, guard): the labels do
 * not depend on the threads. */
class ClosestSeers
{
public:
  ClosestSeers(std::size_t n, int threads) : n_(n), best_(static_cast<std::size_t>(threads)), who_(best_.size()) {}
  /** Called once by thread t before its offers. */
  void
  start(std::size_t t)
  {
    best_[t].assign(n_, std::numeric_limits<double>::infinity());
    who_[t].assign(n_, -1);
  }
  /** Thread t found guard g seeing point k at squared distance d2. */
  void
  offer(std::size_t t, std::size_t k, double d2, std::int32_t g)
  {
    if (d2 < best_[t][k] || (d2 == best_[t][k] && g < who_[t][k])) {
      best_[t][k] = d2;
      who_[t][k] = g;
    }
  }
  /** The closest seer per point (-1: none). */
  std::vector<std::int32_t>
  merge() const
  {
    std::vector<std::int32_t> label(n_, -1);
    for (std::size_t k = 0; k < n_; ++k) {
      double d2 = std::numeric_limits<double>::infinity();
      for (std::size_t t = 0; t < best_.size(); ++t)
        if (who_[t][k] >= 0 && (best_[t][k] < d2 || (best_[t][k] == d2 && who_[t][k] < label[k]))) {
          d2 = best_[t][k];
          label[k] = who_[t][k];
        }
    }
    return label;
  }

private:
  std::size_t n_;
  std::vector<std::vector<double>> best_;
  std::vector<std::vector<std::int32_t>> who_;
};

/** The discs of a labelling pass: no inside test, no coherence, no coarse discs; the neighbour
 * lists go once the radii are taken (at 1M points they are 64 MB). */
template <int D>
void
labellingGeometry(const PointData<D>& data, const DecompositionOptions& options, int threads, Geometry<D>& geo)
{
  DecompositionOptions opt = options;
  opt.inside_test = false;
  opt.coherence_sweeps = 0;
  opt.coarse_candidates = false;
  Neighbours nb;
  buildGeometry(data, opt, threads, nb, geo);
}

/** Squared distance from a float point to a guard. */
template <int D>
double
squaredDistance(const float* p, const std::array<double, D>& g)
{
  double d2 = 0.0;
  for (int j = 0; j < D; ++j) {
    const double d = p[j] - g[j];
    d2 += d * d;
  }
  return d2;
}

} // namespace

template <int D>
std::vector<std::int32_t>
assignToGuards(const PointData<D>& data,
               const DecompositionOptions& options,
               const std::vector<std::array<double, D>>& guards,
               const std::function<void(std::size_t, std::size_t)>& progress)
{
  options.validate();
  for (const auto& g : guards)
    for (int j = 0; j < D; ++j)
      if (!std::isfinite(g[j]))
        throw std::invalid_argument("assignToGuards: a guard is not finite");
  const int threads = resolveThreads(options.threads);
  if (options.visibility == VisibilityModel::Epsilon)
    return assignToGuards<D>(data, options.epsilon, guards, threads, progress);
  const std::size_t n = data.size();
  std::vector<std::int32_t> label(n, -1);
  if (n == 0)
    return label;
  Geometry<D> geo;
  labellingGeometry(data, options, threads, geo);
  const int t_count = std::max(1, std::min<int>(threads, static_cast<int>(guards.size())));
  ClosestSeers seers(n, t_count);
  std::size_t done = 0;
#pragma omp parallel num_threads(t_count)
  {
    const auto t = static_cast<std::size_t>(threadIndex());
    seers.start(t);
    DiscQueryHolder<D> q(geo);
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t gs = 0; gs < static_cast<std::int64_t>(guards.size()); ++gs) {
      const auto g = static_cast<std::size_t>(gs);
      q.compute(guards[g].data());
      const auto& mask = q.mask();
      for (std::size_t k = 0; k < n; ++k)
        if (mask[k])
          seers.offer(t, k, squaredDistance<D>(data.position(data.storageIndex(k)), guards[g]),
                      static_cast<std::int32_t>(g));
#pragma omp critical(pcl_astar_assign_progress)
      {
        ++done;
        if (progress)
          progress(done, guards.size());
      }
    }
  }
  return seers.merge();
}

namespace {

/** addGuardsForUnseen: the points no guard sees (label -1), in index order, each with its touch
 * radius (its nearest sub point's; \a row and \a members group the points by it). */
template <int D>
std::vector<std::pair<std::uint32_t, float>>
unseenPoints(const DiscModel<D>& discs,
             const std::vector<std::uint32_t>& row,
             const std::vector<std::uint32_t>& members,
             const std::vector<std::int32_t>& label)
{
  std::vector<std::pair<std::uint32_t, float>> unseen;
  for (std::size_t s = 0; s + 1 < row.size(); ++s)
    for (std::uint32_t k = row[s]; k < row[s + 1]; ++k)
      if (label[members[k]] < 0)
        unseen.emplace_back(members[k], discs.radius(discs.data().storageIndex(s)));
  std::sort(unseen.begin(), unseen.end());
  return unseen;
}

/** addGuardsForUnseen's guards by label: \a guards first, then those \a added. */
template <int D>
class GuardsByLabel
{
public:
  /** Labels below guards.size() name \a guards, the others \a added. */
  GuardsByLabel(const std::vector<std::array<double, D>>& guards,
                const std::vector<std::array<double, D>>& added)
    : guards_(guards), added_(added)
  {}
  /** The guard of label \a l. */
  const std::array<double, D>&
  at(std::int32_t l) const
  {
    const auto k = static_cast<std::size_t>(l);
    return k < guards_.size() ? guards_[k] : added_[k - guards_.size()];
  }

private:
  const std::vector<std::array<double, D>>& guards_;
  const std::vector<std::array<double, D>>& added_;
};

/** addGuardsForUnseen: guard \a l, just queried by \a q, labels the \a unseen points it sees
 * and is the closest of to those labelled so far; a label below \a keep (a guard of the
 * decomposition) is never displaced. */
template <int D>
void
offerUnseen(const DiscVisibilityQuery<D>& q,
            const std::vector<std::pair<std::uint32_t, float>>& unseen,
            const StridedPoints& points,
            const GuardsByLabel<D>& guard,
            std::int32_t l,
            std::int32_t keep,
            std::vector<std::int32_t>& label)
{
  for (const auto& [i, r] : unseen) {
    const float* pi = points.position(i);
    const std::int32_t now = label[i];
    if (now >= 0 && (now < keep || !(squaredDistance<D>(pi, guard.at(l)) <
                                     squaredDistance<D>(pi, guard.at(now)))))
      continue;
    if (q.seesPoint(pi, points.normal(i), r))
      label[i] = l;
  }
}

/** addGuardsForUnseen's new guard for point \a j of \a points (touch radius \a radius): below
 * it along its normal, a radius deep, or a quarter of the touch factor's radius when the first
 * does not see it; \a q holds the query of the one returned. */
template <int D>
std::array<double, D>
guardBelow(const DiscModel<D>& discs,
           DiscVisibilityQuery<D>& q,
           const StridedPoints& points,
           std::uint32_t j,
           float radius)
{
  const float* p = points.position(j);
  const float* n = points.normal(j);
  double len2 = 0.0;
  for (int c = 0; c < D; ++c)
    len2 += static_cast<double>(n[c]) * n[c];
  const double inv = 1.0 / std::sqrt(len2); // normals are of any length above 0
  std::array<double, D> x;
  for (const double depth : {static_cast<double>(radius), 0.25 * discs.touch() * radius}) {
    for (int c = 0; c < D; ++c)
      x[static_cast<std::size_t>(c)] = p[c] - depth * n[c] * inv;
    q.compute(x.data());
    if (q.seesPoint(p, n, radius))
      break;
  }
  return x;
}

/** assignThroughSubsample's tests of guard \a g, just queried by \a q, on \a threads threads:
 * the points whose nearest sub point it saw (\a seen; \a row and \a members group the points
 * by it) take g where it sees them and is the closest so far, or their sub point's guard. */
template <int D>
void
labelSeenBy(const DiscVisibilityQuery<D>& q,
            const DiscModel<D>& discs,
            const PointData<D>& sub,
            const std::vector<std::array<double, D>>& guards,
            std::size_t g,
            const std::vector<std::uint32_t>& seen,
            const std::vector<std::uint32_t>& row,
            const std::vector<std::uint32_t>& members,
            const StridedPoints& points,
            const std::vector<std::int32_t>* sub_label,
            int threads,
            std::vector<std::int32_t>& label)
{
  const std::size_t ns = sub.size();
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads) if (threads > 1)
  for (std::int64_t ks = 0; ks < static_cast<std::int64_t>(seen.size()); ++ks) {
    const std::uint32_t s = seen[static_cast<std::size_t>(ks)];
    if (s >= ns)
      continue;
    const double radius = discs.radius(sub.storageIndex(s));
    const std::int32_t own = sub_label ? (*sub_label)[s] : -1;
    const bool preferred = own == static_cast<std::int32_t>(g);
    for (std::uint32_t k = row[s]; k < row[s + 1]; ++k) {
      const std::uint32_t j = members[k];
      const float* p = points.position(j);
      if (own >= 0 && label[j] == own)
        continue; // its sub point's guard sees it
      // The distance first: a guard no closer than one that sees the point already needs no
      // visibility test.
      if (!preferred && label[j] >= 0 &&
          !(squaredDistance<D>(p, guards[g]) <
            squaredDistance<D>(p, guards[static_cast<std::size_t>(label[j])])))
        continue;
      if (q.seesPoint(p, points.normal(j), radius))
        label[j] = static_cast<std::int32_t>(g);
    }
  }
}

} // namespace

/** assignThroughSubsample's guards for the points no guard sees (label -1): see its
 * documentation. \a row and \a members: the points grouped by their nearest sub point. */
template <int D>
void
addGuardsForUnseen(const DiscModel<D>& discs,
                   DiscVisibilityQuery<D>& q,
                   const std::vector<std::array<double, D>>& guards,
                   const std::vector<std::uint32_t>& row,
                   const std::vector<std::uint32_t>& members,
                   const StridedPoints& points,
                   std::vector<std::int32_t>& label,
                   std::vector<std::array<double, D>>& added,
                   std::size_t max_added)
{
  const std::vector<std::pair<std::uint32_t, float>> unseen =
      unseenPoints<D>(discs, row, members, label);
  if (unseen.empty())
    return;
  const std::size_t first = guards.size();
  const GuardsByLabel<D> by_label(guards, added);
  // Each guard again, for these points against all of them: a guard may see a point although it
  // does not see the point's nearest sub point.
  for (std::size_t g = 0; g < first; ++g) {
    q.compute(guards[g].data());
    offerUnseen<D>(q, unseen, points, by_label, static_cast<std::int32_t>(g), 0, label);
  }
  for (const auto& [j, radius] : unseen) {
    if (label[j] >= 0)
      continue;
    if (added.size() >= max_added)
      break;
    added.push_back(guardBelow<D>(discs, q, points, j, radius));
    offerUnseen<D>(q, unseen, points, by_label,
                   static_cast<std::int32_t>(first + added.size() - 1),
                   static_cast<std::int32_t>(first), label);
  }
}

/** assignThroughSubsample's arguments, checked (std::invalid_argument). */
template <int D>
void
checkSubsampleArguments(std::size_t ns,
                        const DecompositionOptions& options,
                        const std::vector<std::array<double, D>>& guards,
                        const std::vector<std::vector<std::uint32_t>>& seen_by,
                        std::size_t m,
                        const std::vector<std::uint32_t>& nearest,
                        const std::vector<std::int32_t>* sub_label)
{
  options.validate();
  if (options.visibility != VisibilityModel::Disc || !Geometry<D>::kSupported)
    throw std::invalid_argument("assignThroughSubsample: disc visibility in 2D or 3D only");
  if (seen_by.size() != guards.size() || nearest.size() != m)
    throw std::invalid_argument("assignThroughSubsample: one visible set per guard and one "
                                "nearest sub point per point are needed");
  for (const auto& g : guards)
    for (int j = 0; j < D; ++j)
      if (!std::isfinite(g[j]))
        throw std::invalid_argument("assignThroughSubsample: a guard is not finite");
  for (const auto s : nearest)
    if (s >= ns && s != kNotLabelled)
      throw std::invalid_argument("assignThroughSubsample: a nearest index is not of sub");
  if (sub_label && (sub_label->size() != ns ||
                    std::any_of(sub_label->begin(), sub_label->end(), [&](std::int32_t l) {
                      return l < -1 || l >= static_cast<std::int32_t>(guards.size());
                    })))
    throw std::invalid_argument("assignThroughSubsample: one label in [-1, guards) per sub "
                                "point is needed");
}

template <int D>
std::vector<std::int32_t>
assignThroughSubsample(const PointData<D>& sub,
                       const DecompositionOptions& options,
                       const std::vector<std::array<double, D>>& guards,
                       const std::vector<std::vector<std::uint32_t>>& seen_by,
                       const StridedPoints& points,
                       std::vector<std::uint32_t> nearest,
                       const std::function<void(std::size_t, std::size_t)>& progress,
                       std::vector<std::array<double, D>>* added,
                       std::size_t max_added,
                       const std::vector<std::int32_t>* sub_label)
{
  const std::size_t m = points.size;
  checkSubsampleArguments<D>(sub.size(), options, guards, seen_by, m, nearest, sub_label);
  std::vector<std::int32_t> label(m, -1);
  if constexpr (Geometry<D>::kSupported) {
    const std::size_t ns = sub.size();
    if (m == 0 || ns == 0 || guards.empty())
      return label;
    const int threads = resolveThreads(options.threads);
    Geometry<D> geo;
    labellingGeometry(sub, options, threads, geo);
    std::vector<std::uint32_t> row, members;
    pointsNear(nearest, ns, row, members);
    nearest.clear(); // the rows hold it now (40 MB at 10M points)
    nearest.shrink_to_fit();
    // Guard by guard, in order, each query on all threads and its tests split over them: a point
    // is tested once per guard (it has one nearest sub point), so its label so far gives the
    // distance to beat, and taking the guards in order keeps ties with the lower guard, as the
    // closest-guard rule. With sub labels, the guard of the point's nearest sub point wins
    // whenever it sees the point, and is never displaced.
    DiscVisibilityQuery<D> q(*geo.disc);
    q.setThreads(threads);
    for (std::size_t g = 0; g < guards.size(); ++g) {
      q.compute(guards[g].data());
      labelSeenBy<D>(q, *geo.disc, sub, guards, g, seen_by[g], row, members, points, sub_label,
                     threads, label);
      if (progress)
        progress(g + 1, guards.size());
    }
    if (added)
      addGuardsForUnseen<D>(*geo.disc, q, guards, row, members, points, label, *added, max_added);
  }
  return label;
}

#define PCL_ASTAR_INSTANTIATE_HERE(D) \
  template std::vector<std::int32_t> assignThroughSubsample<D>(const PointData<D>&, const DecompositionOptions&, const std::vector<std::array<double, D>>&, const std::vector<std::vector<std::uint32_t>>&, const StridedPoints&, std::vector<std::uint32_t>, const std::function<void(std::size_t, std::size_t)>&, std::vector<std::array<double, D>>*, std::size_t, const std::vector<std::int32_t>*); \
  template std::vector<std::int32_t> assignToGuards<D>(const PointData<D>&, const DecompositionOptions&, const std::vector<std::array<double, D>>&, const std::function<void(std::size_t, std::size_t)>&); \
  template std::vector<std::int32_t> assignToGuards<D>(const PointData<D>&, double, const std::vector<std::array<double, D>>&, int, const std::function<void(std::size_t, std::size_t)>&);
PCL_ASTAR_FOR_EACH_DIMENSION(PCL_ASTAR_INSTANTIATE_HERE)
#undef PCL_ASTAR_INSTANTIATE_HERE

} // namespace core
} // namespace pcl_astar
