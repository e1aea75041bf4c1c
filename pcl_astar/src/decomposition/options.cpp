/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * DecompositionOptions: the valid range of every option (validate()) and the enums' names.
 */
#include "internal.h"

#include <cstdio>

namespace pcl_astar {
namespace core {

namespace {
/** A number as a message shows it: %g, so that 1e-7 is not 0.000000. */
std::string
shown(double x)
{
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}
} // namespace

Refinement
defaultRefinement()
{
  return exactCoverAvailable() ? Refinement::Exact : Refinement::Cover;
}

void
DecompositionOptions::validate() const
{
  const auto check = [](bool ok, const char* field, const std::string& rule) {
    if (!ok)
      throw OptionError(field, "must be " + rule);
  };
  const auto real = [](double x) { return std::isfinite(x); };
  check(real(epsilon) && epsilon > 0.0 && epsilon <= M_PI / 2.0 + 1e-12, "epsilon",
        "in (0, pi/2] radians, got " + shown(epsilon));
  check(real(c) && c > 0.0, "c", "a positive number, got " + shown(c));
  check(real(coverage) && coverage > 0.0 && coverage <= 1.0, "coverage",
        "in (0, 1], got " + shown(coverage));
  check(threads >= 0 && threads <= kMaxThreads, "threads",
        "in [0, " + std::to_string(kMaxThreads) + "] (0: all cores), got " + std::to_string(threads));
  check(real(candidate_pull) && candidate_pull >= 0.0 && candidate_pull < 1.0, "candidate_pull",
        "in [0, 1), got " + shown(candidate_pull));
  check(real(guard_offset) && guard_offset >= 0.0 && guard_offset <= 0.1, "guard_offset",
        "in [0, 0.1], got " + shown(guard_offset));
  check(max_rounds >= 1, "max_rounds", "at least 1");
  check(real(disc_scale) && disc_scale >= 0.0, "disc_scale",
        "finite and >= 0 (0: from the sampling), got " + shown(disc_scale));
  check(real(disc_touch) && disc_touch >= 0.0, "disc_touch",
        "finite and >= 0, got " + shown(disc_touch));
  check(piece_guards >= 0.0 && piece_guards <= 1.0, "piece_guards",
        "a fraction in [0, 1], got " + shown(piece_guards));
  check(real(disc_near_front) && disc_near_front >= 0.0, "disc_near_front",
        "finite and >= 0, got " + shown(disc_near_front));
  check(coherence_sweeps <= kMaxSweeps, "coherence_sweeps",
        "in [0, " + std::to_string(kMaxSweeps) + "], got " + std::to_string(coherence_sweeps));
  check(real(refine_seconds) && refine_seconds >= 0.0, "refine_seconds",
        "finite and >= 0 (0: no limit), got " + shown(refine_seconds));
  check(exact_nodes >= 1 && exact_nodes <= kMaxExactNodes, "exact_nodes",
        "in [1, " + std::to_string(kMaxExactNodes) + "], got " + std::to_string(exact_nodes));
  check(refinement != Refinement::Exact || exactCoverAvailable(), "refinement",
        "none, prune or cover in this build: exact needs COIN-OR CBC, and this build of pcl_astar "
        "has none (configure with coinor-libcbc-dev installed)");
  check(pool_size <= kMaxPool, "pool_size",
        "in [0, " + std::to_string(kMaxPool) + "] (0: automatic), got " + std::to_string(pool_size));
  check(real(epsilon_quantile) && epsilon_quantile > 0.0 && epsilon_quantile <= 1.0,
        "epsilon_quantile", "in (0, 1], got " + shown(epsilon_quantile));
  check(leaf_size >= 1, "leaf_size", "at least 1");
  check(dim == 2 || dim == 3, "dim", "2 or 3, got " + std::to_string(dim));
}

} // namespace core
} // namespace pcl_astar
