/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * DecompositionOptions: the checks of validate() and the enums' names.
 */
#include "internal.h"

namespace pcl_astar {
namespace core {


const char*
toString(Expansion e)
{
  switch (e) {
  case Expansion::None:
    return "none";
  case Expansion::Limited:
    return "limited";
  case Expansion::Full:
    return "full";
  }
  return "?";
}

const char*
toString(Start s)
{
  switch (s) {
  case Start::Surface:
    return "surface";
  case Start::Deep:
    return "deep";
  case Start::Medial:
    return "medial";
  }
  return "?";
}

const char*
toString(SeedOrder s)
{
  switch (s) {
  case SeedOrder::Random:
    return "random";
  case SeedOrder::Farthest:
    return "farthest";
  }
  return "?";
}

const char*
toString(Refinement r)
{
  switch (r) {
  case Refinement::None:
    return "none";
  case Refinement::Prune:
    return "prune";
  case Refinement::Cover:
    return "cover";
  case Refinement::Exact:
    return "exact";
  }
  return "?";
}

Refinement
defaultRefinement()
{
  return exactCoverAvailable() ? Refinement::Exact : Refinement::Cover;
}

const char*
toString(VisibilityModel m)
{
  return m == VisibilityModel::Disc ? "disc" : "epsilon";
}

void
DecompositionOptions::validate() const
{
  auto fail = [](const std::string& what) { throw std::invalid_argument(what); };
  if (!std::isfinite(epsilon) || !(epsilon > 0.0) || !(epsilon <= M_PI / 2.0 + 1e-12))
    fail("epsilon must be in (0, pi/2] radians, got " + std::to_string(epsilon));
  if (!std::isfinite(c) || !(c > 0.0))
    fail("c must be a positive number, got " + std::to_string(c));
  if (!std::isfinite(coverage) || !(coverage > 0.0) || !(coverage <= 1.0))
    fail("coverage must be in (0, 1], got " + std::to_string(coverage));
  if (threads < 0)
    fail("threads must be 0 (all) or positive, got " + std::to_string(threads));
  if (!std::isfinite(candidate_pull) || candidate_pull < 0.0 || candidate_pull >= 1.0)
    fail("candidate_pull must be in [0, 1), got " + std::to_string(candidate_pull));
  if (!std::isfinite(guard_offset) || guard_offset < 0.0 || guard_offset > 0.1)
    fail("guard_offset must be in [0, 0.1], got " + std::to_string(guard_offset));
  if (max_rounds == 0)
    fail("max_rounds must be at least 1");
  if (!std::isfinite(disc_scale) || !(disc_scale >= 0.0))
    fail("disc_scale must be finite and >= 0 (0: from the sampling), got " +
         std::to_string(disc_scale));
  if (!std::isfinite(disc_touch) || disc_touch < 0.0)
    fail("disc_touch must be finite and >= 0, got " + std::to_string(disc_touch));
  if (!(piece_guards >= 0.0 && piece_guards <= 1.0))
    fail("piece_guards must be in [0, 1], got " + std::to_string(piece_guards));
  if (!std::isfinite(disc_near_front) || disc_near_front < 0.0)
    fail("disc_near_front must be finite and >= 0, got " + std::to_string(disc_near_front));
  if (!std::isfinite(refine_seconds) || refine_seconds < 0.0)
    fail("refine_seconds must be finite and >= 0 (0: no limit), got " +
         std::to_string(refine_seconds));
  if (exact_nodes == 0 || exact_nodes > (std::size_t(1) << 30))
    fail("exact_nodes must be in [1, 1073741824], got " + std::to_string(exact_nodes));
  if (refinement == Refinement::Exact && !exactCoverAvailable())
    fail("refinement exact needs COIN-OR CBC, and this build of pcl_astar has none (configure "
         "with coinor-libcbc-dev installed)");
  if (pool_size > (std::size_t(1) << 24))
    fail("pool_size must be at most 16777216, got " + std::to_string(pool_size));
}

} // namespace core
} // namespace pcl_astar
