/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * pcl_astar_decomp: approximate star-shaped decomposition of a cloud (or mesh) with outward
 * normals (Lien 2007). Writes the cloud labelled by component, the guards, a JSON summary.
 *
 * A thin front end over the libraries, in the steps of main: parseOptions, prepareOutputs,
 * loadInput (pcl_astar_io), prepareNormals, decompose, labelAll, writeOutputs.
 */
#include "decomp.h"
#include "passive_openmp.h"

using namespace pcl::console;
using namespace pcl_astar_decomp;

namespace {

/** Whether stderr is a terminal: progress is then redrawn on one line with '\r'. */
bool kProgressToTerminal = false;

bool
loadInput(const Options& o, Input& in)
{
  TicToc tt;
  tt.tic();
  if (!pcl_astar::io::loadInput(o.input, in.file))
    return false;
  in.seconds = tt.toc() / 1000.0;
  print_info("Loaded %s (%s): %zu points in %.3f s\n", o.input.c_str(),
             in.file.is_mesh ? "mesh" : "cloud", in.file.points->size(), in.seconds);
  if (in.file.points->empty()) {
    print_error("The input %s has no points.\n", o.input.c_str());
    return false;
  }
  return true;
}

/** From the loaded points to the points and normals the decomposition takes: the library's
 * input policy (pcl_astar::prepareInput), then the epsilon check that needs the dimension. */
bool
prepareNormals(const Options& o, const Input& in, Prepared& p)
{
  pcl_astar::InputCloud cloud;
  cloud.points = in.file.points;
  cloud.has_normals = in.file.has_normals;
  cloud.organized = in.file.organized;
  cloud.origin = in.file.origin;
  cloud.orientation = in.file.orientation;
  cloud.name = o.input;
  pcl_astar::InputOptions options = o.prep;
  const auto start = std::chrono::steady_clock::now();
  options.progress = [quiet = o.quiet, start](const char* name) {
    if (!quiet)
      std::fprintf(stderr, "[pcl_astar_decomp] normals: %s (at %.1f s)\n", name,
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  };
  try {
    p = pcl_astar::prepareInput(cloud, options);
  }
  catch (const std::exception& e) {
    print_error("%s\n", e.what());
    return false;
  }
  if (!o.dec.auto_epsilon && p.dim == 3 &&
      o.dec.epsilon < pcl_astar::core::BucketGrid<3>::minimumEpsilon()) {
    const pcl_astar::core::BucketGrid<2> probe(o.dec.epsilon);
    print_error("-epsilon %g degrees is too small for a 3D cloud: %.0f MiB of bucket minima per "
                "query, more than the limit of 256 MiB; use at least %g degrees.\n",
                o.eps_deg,
                std::pow(static_cast<double>(probe.cellsPerAxis()), 2) * 6 * 8 / 1048576.0,
                pcl_astar::core::BucketGrid<3>::minimumEpsilon() * 180.0 / M_PI);
    return false;
  }
  return true;
}

/** A progress line: on a terminal one line redrawn 4 times a second, in a file a line every
 * 2 s (and always the last one). */
class ProgressLine {
public:
  explicit ProgressLine(bool quiet) : quiet_(quiet) {}
  template <typename... Args>
  void
  print(bool last, const char* format, Args... args)
  {
    const auto now = std::chrono::steady_clock::now();
    if (quiet_ || (now - last_ < std::chrono::milliseconds(kProgressToTerminal ? 250 : 2000) && !last))
      return;
    last_ = now;
    std::fprintf(stderr, "%s[pcl_astar_decomp] ", kProgressToTerminal ? "\r" : "");
    std::fprintf(stderr, format, args...);
    std::fprintf(stderr, "%s", kProgressToTerminal ? "   " : "\n");
    std::fflush(stderr);
  }

private:
  bool quiet_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

/** The summary's words on guards the inside test could not place (empty when there are none). */
std::string
undecidedNote(const pcl_astar::StarDecompositionStatistics& st)
{
  std::string note;
  if (st.guards_undecided > 0)
    note += ", " + std::to_string(st.guards_undecided) +
            " too near the surface to tell, labelling only points no other guard sees";
  if (st.uncovered_undecided > 0)
    note += ", " + std::to_string(st.uncovered_undecided) +
            " point(s) with a normal against its neighbours' left uncovered";
  return note;
}

/** Where the inside test put the guards; nothing is said to be inside that it did not place
 * there. */
std::string
insideNote(const pcl_astar::StarDecompositionStatistics& st, std::size_t guards)
{
  if (!st.inside_test_ran)
    return "no inside test: the surface is not closed, so no guard is known to be inside";
  return std::to_string(st.guards_inside) + " of " + std::to_string(guards) +
         " guards inside by the winding number, " + std::to_string(st.guards_outside) +
         " outside";
}

void
configure(const Options& o, const Prepared& p, pcl::StarDecomposition<pcl::PointNormal>& astar)
{
  astar.setInputCloud(p.work);
  pcl_astar::core::DecompositionOptions dec = o.dec;
  dec.dim = p.dim;
  astar.setOptions(dec);
}

/** The summary's first part: what the visibility model, the refinement and epsilon did. */
void
printModelSummary(const Options& o, const Result& r)
{
  const auto& astar = r.astar;
  const auto& st = astar.getStatistics();
  if (o.dec.visibility == pcl_astar::core::VisibilityModel::Disc)
    print_info("disc visibility (%s%s, %s, %zu labels changed by %zu sweeps%s); ",
               insideNote(st, astar.getGuards()->size()).c_str(), undecidedNote(st).c_str(),
               st.coherence >= 0.0 ? ("coherence " + std::to_string(st.coherence).substr(0, 5)).c_str()
                                   : "no coherence (too few points)",
               st.relabelled, o.dec.coherence_sweeps,
               st.piece_guards == 0 ? ""
               : st.piece_guards == 1 ? ", 1 guard added for a stray piece"
                                      : (", " + std::to_string(st.piece_guards) + " guards added for stray pieces").c_str());
  if (o.dec.refinement != pcl_astar::core::Refinement::None)
    print_info("%s refinement (%zu guards placed, %zu pool candidates%s, no cover from them "
               "below %zu, %.3f s); ",
               pcl_astar::core::toString(o.dec.refinement), st.guards_placed, st.pool,
               st.pool_scored == st.pool
                   ? ""
                   : (" picked from " + std::to_string(st.pool_scored) + " scored on coarse discs").c_str(),
               std::max(st.pool_bound, st.cover_bound), st.seconds_refine);
  if (o.dec.refinement == pcl_astar::core::Refinement::Exact)
    print_info("the cover %s; ", st.cover_optimal      ? "proven the smallest of the pool"
                                 : st.cover_bound == 0 ? "solved over the candidates decidedly inside "
                                                         "(the others set aside: no bound from it)"
                                                       : "not proven the smallest of the pool (node "
                                                         "or time limit)");
  if (astar.usesEpsilon())
    print_info("epsilon %.4f deg%s, ", astar.getEpsilon() * 180.0 / M_PI,
               r.eps_fallback ? " (fallback: too few points to estimate it)"
               : o.dec.auto_epsilon ? " (estimated)"
                              : "");
}

bool
decompose(const Options& o, const Prepared& p, Result& r)
{
  auto& astar = r.astar;
  TicToc tt;
  try {
    configure(o, p, astar);
    ProgressLine line(o.quiet);
    if (!o.quiet)
      astar.setProgressCallback([&line](std::size_t guards, double cov) {
        line.print(cov >= 1.0, "placing guards: %zu placed, coverage %.2f%% (before the refinement)",
                   guards, 100.0 * cov);
      });
    tt.tic();
    astar.extract(r.components);
    if (!o.quiet && kProgressToTerminal)
      std::fprintf(stderr, "\n");
  }
  catch (const std::exception& e) {
    print_error("%s\n", e.what());
    return false;
  }
  r.seconds = tt.toc() / 1000.0;
  if (r.components.empty()) {
    print_error("The decomposition produced no component (see the messages above).%s\n",
                astar.getNumValidPoints() == 0 && p.has_normals && !p.estimating
                    ? " Every given normal is zero or not finite: -normals estimate computes "
                      "new ones from the positions."
                    : "");
    return false;
  }
  r.eps_fallback = o.dec.auto_epsilon && astar.usesEpsilon() && astar.getNumValidPoints() < 5;
  const auto& st = astar.getStatistics();
  printModelSummary(o, r);
  print_info("%zu guard%s, lower bound %zu%s, coverage %.2f%% of %zu valid point%s%s, %.3f s\n",
             r.components.size(), r.components.size() == 1 ? "" : "s", astar.getLowerBound(),
             o.dec.coverage < 1.0 ? " (for full coverage)" : "",
             // Floored, so that a few points left uncovered never read as 100.00%.
             std::floor(1e4 * astar.getCoverageReached()) / 100.0,
             astar.getNumValidPoints(), astar.getNumValidPoints() == 1 ? "" : "s",
             p.subsampled() ? " of the subsample" : "", r.seconds);
  if (astar.getNumInvalidPoints() > 0)
    print_warn("%zu points had a non-finite position or a zero normal: label 0.\n",
               astar.getNumInvalidPoints());
  if (st.uncovered_undecided > 0)
    print_warn("%zu point%s with a normal against its neighbours', seen only from a guard too "
               "near the surface to tell inside from outside, which was dropped: label 0 "
               "(-undecided keep keeps such guards).\n",
               st.uncovered_undecided, st.uncovered_undecided == 1 ? "" : "s");
  return true;
}

/** A label for every input point: the decomposition's own, or (subsample mode) the closest
 * guard that sees the point, else its nearest labelled neighbour; 0 for the outliers
 * (pcl_astar::labelInput). */
bool
labelAll(const Options& o, const Prepared& p, Result& r)
{
  ProgressLine line(o.quiet);
  const bool ok = pcl_astar::labelInput(
      p, r.astar, r.labels, &r.label_report, [&](std::size_t done, std::size_t all) {
        line.print(done == all, "labelling all points: guard %zu of %zu", done, all);
        if (done == all && kProgressToTerminal && !o.quiet)
          std::fprintf(stderr, "\n");
      });
  if (!ok || !p.subsampled())
    return ok;
  const auto& rep = r.label_report;
  print_info("Labelled all %zu points in %.3f s: %zu by a guard that sees them (their subsample "
             "point's where it does, else the closest), %zu "
             "by %zu guards added for the points no guard saw, %zu by their nearest labelled "
             "neighbour, %zu invalid (label 0)%s.\n",
             p.cloud->size(), rep.seconds, rep.by_guard, rep.by_added_guard,
             rep.added_guards.size(), rep.fallback, rep.invalid,
             p.outliers.empty() ? ""
                                : (", " + std::to_string(p.outliers.size()) + " outliers (label 0)").c_str());
  if (!rep.added_guards.empty())
    print_info("%zu guards in all.\n", r.components.size() + rep.added_guards.size());
  return true;
}

/** The labelled cloud. A cloud input keeps its layout, sensor pose and fields, with the
 * normals used and the label replacing or following them; a mesh's points are written as
 * pcl::PointXYZLNormal. */
} // namespace

int
main(int argc, char** argv)
{
  pcl_astar::tools::startTool();
  kProgressToTerminal = ::isatty(2) == 1;
  if (const int code = pcl_astar::tools::helpExitCode(argc, argv, printHelp); code >= 0)
    return code;
  Options options;
  Outputs outputs;
  Input input;
  Prepared prepared;
  Result result;
  const bool ok = parseOptions(argc, argv, options) && prepareOutputs(options, outputs) &&
                  loadInput(options, input) && prepareNormals(options, input, prepared) &&
                  decompose(options, prepared, result) && labelAll(options, prepared, result) &&
                  writeOutputs(options, input, prepared, result, outputs);
  return ok ? 0 : 1;
}
