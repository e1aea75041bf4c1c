/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The guard cover as a 0-1 integer program, solved by COIN-OR CBC (EPL-2.0, linked
 * dynamically; Debian coinor-libcbc-dev) when the build has it.
 */
#include <pcl_astar/core/exact_cover.h>

#include "cover_sets.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#ifdef PCL_ASTAR_HAVE_CBC
#include <coin/Cbc_C_Interface.h>
#endif

namespace pcl_astar {
namespace core {
namespace {

/** The covering constraints: per minimal seer list of a needed point, its candidates. */
struct CoverRows {
  std::vector<std::size_t> start{0};
  std::vector<std::uint32_t> seer;

  CoverRows(const detail::Seers& all,
            std::size_t candidates,
            std::size_t points,
            const std::vector<std::uint8_t>& need)
  {
    std::vector<std::uint32_t> order;
    for (std::uint32_t i = 0; i < points; ++i)
      if ((need.empty() || need[i]) && all.count(i) > 0)
        order.push_back(i);
    auto less = [&](std::uint32_t a, std::uint32_t b) {
      if (all.count(a) != all.count(b))
        return all.count(a) < all.count(b);
      return std::lexicographical_compare(all.first(a), all.last(a), all.first(b), all.last(b));
    };
    auto same = [&](std::uint32_t a, std::uint32_t b) {
      return all.count(a) == all.count(b) && std::equal(all.first(a), all.last(a), all.first(b));
    };
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
      return less(a, b) || (!less(b, a) && a < b);
    });
    order.erase(std::unique(order.begin(), order.end(), same), order.end());
    // A point whose candidates include all of another's is covered whenever that one is: only
    // the minimal lists stay. Shortest first, so every list that could lie inside the current
    // one is already kept. A kept list inside the current one has its smallest candidate in
    // it: the kept lists are indexed by their smallest candidate, and tested against the
    // current list's candidates marked in \a in_row.
    std::vector<std::vector<std::uint32_t>> by_first(candidates); // kept rows by smallest candidate
    std::vector<std::uint8_t> in_row(candidates, 0);
    for (const std::uint32_t i : order) {
      for (auto c = all.first(i); c != all.last(i); ++c)
        in_row[*c] = 1;
      bool dominated = false;
      for (auto c = all.first(i); c != all.last(i) && !dominated; ++c)
        for (const std::uint32_t r : by_first[*c]) {
          const auto b = seer.begin() + static_cast<std::ptrdiff_t>(start[r]);
          const auto e = seer.begin() + static_cast<std::ptrdiff_t>(start[r + 1]);
          if (std::all_of(b, e, [&](std::uint32_t k) { return in_row[k] != 0; })) {
            dominated = true;
            break;
          }
        }
      for (auto c = all.first(i); c != all.last(i); ++c)
        in_row[*c] = 0;
      if (dominated)
        continue;
      by_first[*all.first(i)].push_back(static_cast<std::uint32_t>(size()));
      seer.insert(seer.end(), all.first(i), all.last(i));
      start.push_back(seer.size());
    }
  }
  std::size_t
  size() const
  {
    return start.size() - 1;
  }
};

void
checkStart(const std::vector<std::vector<std::uint32_t>>& sets,
           const CoverRows& rows,
           const std::vector<std::size_t>& start)
{
  std::vector<std::uint8_t> chosen(sets.size(), 0);
  for (const std::size_t c : start) {
    if (c >= sets.size())
      throw std::invalid_argument("exactCover: the start has no candidate " + std::to_string(c));
    chosen[c] = 1;
  }
  for (std::size_t r = 0; r < rows.size(); ++r)
    if (std::none_of(rows.seer.begin() + static_cast<std::ptrdiff_t>(rows.start[r]),
                     rows.seer.begin() + static_cast<std::ptrdiff_t>(rows.start[r + 1]),
                     [&](std::uint32_t c) { return chosen[c] != 0; }))
      throw std::invalid_argument("exactCover: the start does not cover a needed point that " +
                                  std::to_string(rows.start[r + 1] - rows.start[r]) +
                                  " candidates see");
}

/** exactCover's limits, checked (std::invalid_argument), for \a candidates candidates. */
void
checkLimits(std::size_t candidates, const ExactCoverLimits& limits)
{
  if (limits.nodes == 0 || limits.nodes > std::size_t(1) << 30)
    throw std::invalid_argument("exactCover: nodes must be in [1, 2^30], got " + std::to_string(limits.nodes));
  if (!std::isfinite(limits.seconds) || limits.seconds < 0.0)
    throw std::invalid_argument("exactCover: seconds must be finite and >= 0, got " +
                                std::to_string(limits.seconds));
  if (candidates > std::size_t(1) << 30)
    throw std::invalid_argument("exactCover: more than 2^30 candidates");
}

#ifdef PCL_ASTAR_HAVE_CBC
/** Owns one CBC model. */
struct CbcModel {
  Cbc_Model* m = Cbc_newModel();
  CbcModel() = default;
  CbcModel(const CbcModel&) = delete;
  CbcModel&
  operator=(const CbcModel&) = delete;
  ~CbcModel() { Cbc_deleteModel(m); }
};

/** Loads min sum x subject to one >= 1 row per constraint, x binary. */
void
load(CbcModel& model, std::size_t candidates, const CoverRows& rows)
{
  // Column-major copy of the rows.
  std::vector<CoinBigIndex> col_start(candidates + 1, 0);
  for (const std::uint32_t c : rows.seer)
    ++col_start[c + 1];
  for (std::size_t c = 0; c < candidates; ++c)
    col_start[c + 1] += col_start[c];
  std::vector<int> index(rows.seer.size());
  std::vector<CoinBigIndex> fill(col_start.begin(), col_start.end() - 1);
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (std::size_t k = rows.start[r]; k < rows.start[r + 1]; ++k)
      index[static_cast<std::size_t>(fill[rows.seer[k]]++)] = static_cast<int>(r);
  const std::vector<double> value(index.size(), 1.0), lo(candidates, 0.0), hi(candidates, 1.0),
    cost(candidates, 1.0), row_lo(rows.size(), 1.0), row_hi(rows.size(), std::numeric_limits<double>::infinity());
  Cbc_loadProblem(model.m, static_cast<int>(candidates), static_cast<int>(rows.size()), col_start.data(),
                  index.data(), value.data(), lo.data(), hi.data(), cost.data(), row_lo.data(),
                  row_hi.data());
  for (std::size_t c = 0; c < candidates; ++c)
    Cbc_setInteger(model.m, static_cast<int>(c));
}

/** Solves the loaded \a model within \a limits, silently, from the cover \a chosen (the start). */
void
solveFrom(CbcModel& model, const ExactCoverLimits& limits, const std::vector<std::size_t>& chosen)
{
  Cbc_setLogLevel(model.m, 0);
  Cbc_setMaximumNodes(model.m, static_cast<int>(limits.nodes));
  if (limits.seconds > 0.0)
    Cbc_setMaximumSeconds(model.m, limits.seconds);
  // (ones made before on: the other order draws a false -Wfree-nonheap-object from GCC 12.)
  const std::vector<double> ones(chosen.size(), 1.0);
  std::vector<int> on(chosen.begin(), chosen.end());
  Cbc_setMIPStartI(model.m, static_cast<int>(on.size()), on.data(), ones.data());
  // No cut generation: on the shared models' covers (up to 600 constraints and 150 candidates
  // after the merging) the root's cuts took 0.7 s where branching alone proved the optimum in
  // 0.06 to 0.3 s.
  Cbc_setParameter(model.m, "cuts", "off");
  Cbc_solve(model.m);
}

/** After solveFrom(): the solver's best solution replaces out.chosen (the start) when it covers
 * every row with fewer candidates; then out.optimal and out.lower_bound. */
void
takeSolution(CbcModel& model,
             const std::vector<std::vector<std::uint32_t>>& sets,
             const CoverRows& rows,
             ExactCoverResult& out)
{
  const double* x = Cbc_bestSolution(model.m);
  if (x) {
    std::vector<std::size_t> found;
    for (std::size_t c = 0; c < sets.size(); ++c)
      if (x[c] > 0.5)
        found.push_back(c);
    bool covers = true;
    try {
      checkStart(sets, rows, found);
    }
    catch (const std::invalid_argument&) {
      covers = false; // never expected; the start stands
    }
    if (covers && found.size() < out.chosen.size())
      out.chosen = std::move(found);
  }
  out.optimal = Cbc_isProvenOptimal(model.m) != 0;
  const double bound = Cbc_getBestPossibleObjValue(model.m);
  out.lower_bound = out.optimal ? out.chosen.size()
                                : static_cast<std::size_t>(std::max(0.0, std::ceil(bound - 1e-6)));
  out.lower_bound = std::min(out.lower_bound, out.chosen.size());
}
#endif

} // namespace

bool
exactCoverAvailable()
{
#ifdef PCL_ASTAR_HAVE_CBC
  return true;
#else
  return false;
#endif
}

ExactCoverResult
exactCover(const std::vector<std::vector<std::uint32_t>>& sets,
           std::size_t points,
           const std::vector<std::uint8_t>& need,
           const std::vector<std::size_t>& start,
           const ExactCoverLimits& limits)
{
  detail::checkSets(sets, points, need);
  checkLimits(sets.size(), limits);
  const detail::Seers all(sets, points);
  const CoverRows rows(all, sets.size(), points, need);
  checkStart(sets, rows, start);
  ExactCoverResult out;
  out.rows = rows.size();
  out.chosen = start;
  std::sort(out.chosen.begin(), out.chosen.end());
  out.chosen.erase(std::unique(out.chosen.begin(), out.chosen.end()), out.chosen.end());
  if (rows.size() == 0) {
    out.chosen.clear();
    out.optimal = true;
    return out;
  }
#ifdef PCL_ASTAR_HAVE_CBC
  CbcModel model;
  load(model, sets.size(), rows);
  solveFrom(model, limits, out.chosen);
  takeSolution(model, sets, rows, out);
  return out;
#else
  throw std::runtime_error("exactCover: this build of pcl_astar has no COIN-OR CBC (configure with "
                           "coinor-libcbc-dev installed)");
#endif
}

} // namespace core
} // namespace pcl_astar
