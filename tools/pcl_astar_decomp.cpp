/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * pcl_astar_decomp: approximate star-shaped decomposition of a cloud (or mesh) with outward
 * normals (Lien 2007). Writes the cloud labelled by component, the guards, a JSON summary.
 *
 * A thin front end over the libraries, in the steps of main: parseOptions, prepareOutputs,
 * loadInput (pcl_astar_io), prepareNormals, decompose, labelAll, writeOutputs.
 */
#include "render.h"
#include "passive_openmp.h"
#include "safe_output.h"
#include "tool_common.h"

#include <pcl_astar/pcl_adaptor.h>
#include <pcl_astar/core/bucket_grid.h>
#include <pcl_astar/core/threads.h>
#include <pcl_astar/io/input.h>
#include <pcl_astar/label_colours.h>
#include <pcl_astar/prepare_input.h>
#include <pcl_astar/star_decomposition.h>
#include <pcl_astar/subsample.h>

#include <pcl/common/io.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/console/time.h>
#include <pcl/io/pcd_io.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <limits>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <functional>
#include <iomanip>
#include <sstream>
#include <string>
#include <type_traits>
#include <unistd.h>
#include <vector>

using namespace pcl::console;

namespace {

/** Whether stderr is a terminal: progress is then redrawn on one line with '\r'. */
bool kProgressToTerminal = false;

/** The visibility model and the components' shape. */
void
printVisibilityOptions()
{
  print_info("    -epsilon deg       bucket size in degrees, (0, 90], of -visibility epsilon\n"
             "                       (disc visibility uses none)         (default: estimated)\n");
  print_info("    -epsilon-rule r    robust | paper, when estimated        (default: robust)\n");
  print_info("    -visibility m      disc | epsilon: disc (splat) visibility, each point an\n"
             "                       oriented disc sized from its neighbours, measured closer\n"
             "                       to exact visibility; epsilon: the paper's    (default: disc)\n");
  print_info("    -coherence n       components grown from their guards through the points\n"
             "                       they see, unreached pockets bridged, then n sweeps moving\n"
             "                       stray pieces to a neighbouring component whose guard sees\n"
             "                       them; 0 = the paper's closest guard that sees each point\n"
             "                                                             (default: 8)\n");
  print_info("    -piece-guards f    with -coherence above 0: a stray piece of at least this\n"
             "                       fraction of the points that no neighbouring component's\n"
             "                       guard sees gets a guard of its own, decidedly inside, when\n"
             "                       one sees all of it; [0, 1], 0 = none  (default: 0.01)\n");
  print_info("    -inside on|off     refuse guards the winding number puts outside a closed\n"
             "                       surface                                (default: on)\n");
  print_info("    -undecided m       drop | keep a guard too near the surface for the inside\n"
             "                       test to tell that cannot be moved deeper, when it sees\n"
             "                       only samples whose normals point against most of their\n"
             "                       neighbours' (it is then outside the surface around them);\n"
             "                       drop leaves those points uncovered (label 0) (default: drop)\n");
}

/** Where guards start and how they are scored. */
void
printGuardOptions()
{
  print_info("    -coarse on|off     score expansion candidates on coarse discs (every 4th\n"
             "                       point, from 8192 points on), query the best on all\n"
             "                                                             (default: on)\n");
  print_info("    -start s           surface | deep | medial: where a new guard starts below\n"
             "                       its seed: just inside, two neighbour distances inside, or\n"
             "                       at the inner medial point (inward shrinking ball); deep\n"
             "                       and medial on closed surfaces only   (default: medial)\n");
}

/** What happens to the guards after the loop. */
void
printRefinementOptions()
{
  print_info("    -refine r          none | prune | cover | exact: after the loop keep all\n"
             "                       guards, drop the redundant ones, pool them with -pool\n"
             "                       medial candidates, cover greedily and prune, or solve that\n"
             "                       cover as an integer program (COIN-OR CBC)  (default: %s)\n",
             pcl_astar::core::toString(pcl_astar::core::defaultRefinement()));
  print_info("    -exact-nodes n     exact: branch-and-bound nodes at most, [1, 1e9]\n"
             "                                                               (default: 2000)\n");
  print_info("    -pool n            cover, exact: medial candidates of n sample points, [0, 1e6];\n"
             "                       0 = 512 up to 50k points, fewer above (default: 0)\n");
  print_info("    -refine-seconds s  cover, exact: stop after s seconds; 0 = no limit (a hit\n"
             "                       limit makes the result depend on the machine) (default: 0)\n");
}

/** The paper's loop: expansion, coverage, seed, threads. */
void
printLoopOptions()
{
  print_info("    -expand mode       none | limited | full                 (default: limited)\n");
  print_info("    -c value           limited expansion stops below |P|/c   (default: 1000)\n");
  print_info("    -coverage f        fraction of points to cover, (0, 1]  (default: 1)\n");
  print_info("    -seed n            seed of the random choices: seeds and candidates with\n"
             "                       -seed-order random, the subsample with -subsample random,\n"
             "                       the lower bound's witnesses             (default: 1)\n");
  print_info("    -seed-order o      farthest | random: each guard's seed is the point not yet\n"
             "                       seen farthest from the guards so far, and the expansion's\n"
             "                       kernel vertices farthest apart (the same guards for every\n"
             "                       -seed); random: the paper's        (default: farthest)\n");
  print_info("    -threads n         0 = all cores; same result for any n  (default: 0)\n");
}

/** Where the normals come from. */
void
printNormalOptions()
{
  print_info("    -normals m         keep | flip | orient | estimate | viewpoint\n"
             "                       keep: as given (refused when they look inward); flip: all\n"
             "                       reversed; orient: the given normals' signs made consistent\n"
             "                       and outward; estimate: new normals (PCA over -normal-k\n"
             "                       neighbours) oriented outward; viewpoint: normals (given, or\n"
             "                       estimated) turned toward the sensor, for single-view scans.\n"
             "                       Default: keep when the input has normals (flipped, with a\n"
             "                       note, when they clearly look inward); without normals,\n"
             "                       viewpoint for organized clouds and clouds with a VIEWPOINT,\n"
             "                       else estimate (then viewpoint when the cloud turns out to be\n"
             "                       one view from the origin). The rule used is printed.\n");
  print_info("    -viewpoint x,y,z   the sensor position for -normals viewpoint (default: the\n"
             "                       PCD VIEWPOINT origin, else 0,0,0)\n");
  print_info("    -normal-k n        neighbours of the normal estimate, [3, 1000] (default: 16)\n");
}

/** Subsampling large clouds, and the dimension. */
void
printLargeCloudOptions()
{
  print_info("    -voxel size        decompose one point per voxel of this size, then label\n"
             "                       every input point: the closest guard that sees it, else\n"
             "                       (-coverage 1) a guard added just below it, else the\n"
             "                       nearest labelled point                 (default: off)\n");
  print_info("    -max-points n      as -voxel, with a subset of n points, when the cloud has\n"
             "                       more finite points; 0 = every point  (default: %zu)\n",
             pcl_astar::InputOptions::kDefaultMaxPoints);
  print_info("    -subsample r       spread | random: the -max-points subset evenly spaced\n"
             "                       along a Morton curve (the same for every -seed), or\n"
             "                       uniform random from -seed           (default: spread)\n");
  print_info("    -dim d             2 | 3 | auto: 2D when all points share one z and the normals\n"
             "                       have normal_z = 0; the guards are written in that plane\n"
             "                                                             (default: auto)\n");
}

/** The box tree, kernel pull and lower bound. */
void
printTuningOptions()
{
  print_info("    -tree              box-tree queries (same result as the default flat scan)\n");
  print_info("    -leaf n            box-tree leaf size, with -tree       (default: 16)\n");
  print_info("    -pull f            candidates this far from a kernel vertex toward its\n"
             "                       interior point, [0, 1)                (default: 0.2)\n");
  print_info("    -lb-samples n      candidate witnesses of the lower bound, least seen\n"
             "                       first; 0 = skip                        (default: 64)\n");
}

/** The extra outputs. */
void
printOutputOptions()
{
  print_info("    -guards file.pcd   also write the guards (x y z label)\n");
  print_info("    -json file.json    also write a summary\n");
  print_info("    -png file.png      also write a picture: components in colours, guards as\n"
             "                       ringed markers, four views (software rendering, no display;\n"
             "                       of a cloud above 2M points, every k-th point is drawn)\n");
  print_info("    -quiet             no progress on stderr\n");
}

void
printHelp(const char* prog)
{
  print_error("Syntax is: %s input.{pcd,ply,obj} [output.pcd] <options>\n", prog);
  print_info(
      "  Splits the points into approximately star-shaped components, each seen by one guard\n"
      "  (Lien, Approximate Star-Shaped Decomposition of Point Set Data, PBG 2007).\n"
      "  Input: a PCD/PLY cloud, with outward normals (normal_x normal_y normal_z) or without\n"
      "  (then they are estimated and oriented outward), or a PLY/OBJ mesh whose vertices\n"
      "  become the points, with area-weighted face normals (outward by the counter-clockwise\n"
      "  winding).\n"
      "  Output (default <input stem>_astar.pcd next to the input): binary PCD with label\n"
      "  (1..K, 0 = not covered) and the normals used: a cloud keeps its layout, VIEWPOINT and\n"
      "  other fields; a mesh's points are pcl::PointXYZLNormal. View it with pcl_viewer.\n");
  print_info("  options:\n");
  printVisibilityOptions();
  printGuardOptions();
  printRefinementOptions();
  printLoopOptions();
  printNormalOptions();
  printLargeCloudOptions();
  printTuningOptions();
  printOutputOptions();
}

std::string
pointText(const Eigen::Vector3f& v)
{
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%g, %g, %g)", v[0], v[1], v[2]);
  return buf;
}

std::string
jsonEscape(const std::string& s)
{
  std::string o;
  for (const char c : s) {
    switch (c) {
    case '"': o += "\\\""; break;
    case '\\': o += "\\\\"; break;
    case '\n': o += "\\n"; break;
    case '\t': o += "\\t"; break;
    default:
      if (static_cast<unsigned char>(c) < 0x20) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\u%04x", c);
        o += buf;
      }
      else
        o += c;
    }
  }
  return o;
}

bool
parseDouble(int argc, char** argv, const char* flag, double& value)
{
  if (find_argument(argc, argv, flag) < 0)
    return true;
  const int i = find_argument(argc, argv, flag);
  if (i + 1 >= argc)
    return false;
  char* end = nullptr;
  value = std::strtod(argv[i + 1], &end);
  return end && *end == '\0' && end != argv[i + 1];
}

bool
parseInteger(int argc, char** argv, const char* flag, long long& value)
{
  const int i = find_argument(argc, argv, flag);
  if (i < 0)
    return true;
  if (i + 1 >= argc)
    return false;
  char* end = nullptr;
  errno = 0;
  value = std::strtoll(argv[i + 1], &end, 10);
  return errno == 0 && end && *end == '\0' && end != argv[i + 1];
}

std::string
stringArg(int argc, char** argv, const char* flag, const std::string& def)
{
  const int i = find_argument(argc, argv, flag);
  return i >= 0 && i + 1 < argc ? std::string(argv[i + 1]) : def;
}


/** Everything the command line says, checked. */
struct Options {
  std::string input, output, guards, json, png;
  /** The decomposition's options, parsed straight from their flags and checked by the library
   * (DecompositionOptions::validate()). */
  pcl_astar::core::DecompositionOptions dec;
  double eps_deg = NAN; ///< -epsilon as given, in degrees (dec.epsilon holds it in radians)
  /** The input policy's options (normals, dimension, subsample), for pcl_astar::prepareInput. */
  pcl_astar::InputOptions prep;
  bool quiet = false;
};

/** The input and output files; the output defaults to <input stem>_astar.pcd. */
bool
parseFiles(int argc, char** argv, Options& o)
{
  std::vector<std::string> files;
  if (!pcl_astar::tools::splitArguments(
          argc, argv,
          {"-epsilon", "-epsilon-rule", "-expand", "-c", "-coverage", "-seed", "-threads", "-dim",
           "-lb-samples", "-guards", "-json", "-leaf", "-pull", "-png", "-normals", "-normal-k",
           "-voxel", "-max-points", "-viewpoint", "-visibility", "-coherence", "-inside", "-coarse",
           "-undecided", "-start", "-refine", "-pool", "-refine-seconds", "-exact-nodes",
           "-piece-guards", "-seed-order", "-subsample"},
          {"-tree", "-quiet"}, files))
    return false;
  if (files.empty() || files.size() > 2) {
    print_error("Need one input file and at most one output file, got %zu file arguments.\n",
                files.size());
    return false;
  }
  o.input = files[0];
  o.output = files.size() > 1 ? files[1] : "";
  if (o.output.empty()) {
    const auto dot = o.input.find_last_of('.');
    const auto slash = o.input.find_last_of('/');
    o.output = (dot != std::string::npos && (slash == std::string::npos || dot > slash)
                    ? o.input.substr(0, dot)
                    : o.input) +
               "_astar.pcd";
  }
  if (pcl_astar::io::lowerExtension(o.output) != "pcd") {
    print_error("The output %s must be a .pcd file.\n", o.output.c_str());
    return false;
  }
  o.quiet = find_switch(argc, argv, "-quiet");
  return true;
}

/** Flag \a flag's value, when given, read as a number into \a value (a whole one for an integer
 * T, not negative for an unsigned one); false, with a message, when it is not such a number. Its
 * range is the library's to check. */
template <typename T>
bool
numberArg(int argc, char** argv, const char* flag, T& value)
{
  const int i = find_argument(argc, argv, flag);
  if (i < 0)
    return true;
  const char* text = i + 1 < argc ? argv[i + 1] : "";
  char* end = nullptr;
  bool ok = false;
  errno = 0;
  if constexpr (std::is_floating_point_v<T>) {
    const double v = std::strtod(text, &end);
    ok = end != text && *end == '\0';
    if (ok)
      value = static_cast<T>(v);
  }
  else {
    const long long v = std::strtoll(text, &end, 10);
    ok = errno == 0 && end != text && *end == '\0' && (std::is_signed_v<T> || v >= 0) &&
         v >= static_cast<long long>(std::numeric_limits<T>::min()) &&
         static_cast<unsigned long long>(v) <= static_cast<unsigned long long>(std::numeric_limits<T>::max());
    if (ok)
      value = static_cast<T>(v);
  }
  if (!ok)
    print_error("%s must be %s, got '%s'.\n", flag,
                std::is_floating_point_v<T> ? "a number"
                : std::is_signed_v<T>       ? "a whole number"
                                            : "a whole number >= 0",
                text);
  return ok;
}

/** Flag \a flag's value, when given, as one of enum E's names into \a value; false, with a
 * message listing them, otherwise. */
template <typename E>
bool
choiceArg(int argc, char** argv, const char* flag, E& value)
{
  const int i = find_argument(argc, argv, flag);
  if (i < 0)
    return true;
  const std::string text = i + 1 < argc ? argv[i + 1] : "";
  if (pcl_astar::core::fromString(text, value))
    return true;
  print_error("%s must be %s, got '%s'.\n", flag, pcl_astar::core::choices<E>().c_str(), text.c_str());
  return false;
}

/** Flag \a flag's value, when given, as one of two words (\a yes sets \a value, \a no clears
 * it); false, with a message, otherwise. */
bool
switchArg(int argc, char** argv, const char* flag, const char* yes, const char* no, bool& value)
{
  const std::string text = stringArg(argc, argv, flag, value ? yes : no);
  if (text != yes && text != no) {
    print_error("%s must be %s or %s, got '%s'.\n", flag, yes, no, text.c_str());
    return false;
  }
  value = text == yes;
  return true;
}

/** -epsilon (degrees, or auto) and -epsilon-rule. */
bool
parseEpsilon(int argc, char** argv, Options& o)
{
  const std::string eps_s = stringArg(argc, argv, "-epsilon", "auto");
  o.dec.auto_epsilon = eps_s == "auto";
  if (o.dec.auto_epsilon)
    return choiceArg(argc, argv, "-epsilon-rule", o.dec.epsilon_rule);
  if (!numberArg(argc, argv, "-epsilon", o.eps_deg))
    return false;
  if (!std::isfinite(o.eps_deg) || !(o.eps_deg > 0.0) || !(o.eps_deg <= 90.0)) {
    print_error("-epsilon %g is outside (0, 90] degrees.\n", o.eps_deg);
    return false;
  }
  o.dec.epsilon = o.eps_deg * M_PI / 180.0;
  if (o.dec.epsilon < pcl_astar::core::BucketGrid<2>::minimumEpsilon()) {
    print_error("-epsilon %g degrees is too small: its bucket grid would not fit in memory "
                "(at least %g degrees in 2D, %g in 3D).\n",
                o.eps_deg, pcl_astar::core::BucketGrid<2>::minimumEpsilon() * 180.0 / M_PI,
                pcl_astar::core::BucketGrid<3>::minimumEpsilon() * 180.0 / M_PI);
    return false;
  }
  if (find_argument(argc, argv, "-epsilon-rule") >= 0) {
    print_error("-epsilon-rule chooses how epsilon is estimated; with a fixed -epsilon %s it "
                "would be ignored: give one of them.\n",
                eps_s.c_str());
    return false;
  }
  return true;
}

/** -start, -refine, -pool, -refine-seconds, -exact-nodes, and the flags that belong to one
 * refinement given with another. */
bool
parseRefinement(int argc, char** argv, Options& o)
{
  auto& d = o.dec;
  if (!choiceArg(argc, argv, "-start", d.start) || !choiceArg(argc, argv, "-refine", d.refinement) ||
      !numberArg(argc, argv, "-exact-nodes", d.exact_nodes) ||
      !numberArg(argc, argv, "-pool", d.pool_size) ||
      !numberArg(argc, argv, "-refine-seconds", d.refine_seconds))
    return false;
  using pcl_astar::core::Refinement;
  const char* refine = pcl_astar::core::toString(d.refinement);
  if (d.refinement != Refinement::Exact && find_argument(argc, argv, "-exact-nodes") >= 0) {
    print_error("-exact-nodes belongs to -refine exact; with -refine %s it would be ignored.\n",
                refine);
    return false;
  }
  if (d.refinement != Refinement::Cover && d.refinement != Refinement::Exact &&
      (find_argument(argc, argv, "-pool") >= 0 || find_argument(argc, argv, "-refine-seconds") >= 0)) {
    print_error("-pool and -refine-seconds belong to -refine cover and exact; with -refine %s "
                "they would be ignored.\n",
                refine);
    return false;
  }
  return true;
}

/** -visibility, -inside, -undecided, -coarse, -coherence, -piece-guards, -seed-order, -expand,
 * -c, -coverage, -seed, -threads, -lb-samples, -leaf, -pull, -tree. */
bool
parseDecomposition(int argc, char** argv, Options& o)
{
  auto& d = o.dec;
  if (find_switch(argc, argv, "-tree"))
    d.method = pcl_astar::core::QueryMethod::BoxTree;
  return choiceArg(argc, argv, "-visibility", d.visibility) &&
         switchArg(argc, argv, "-inside", "on", "off", d.inside_test) &&
         switchArg(argc, argv, "-undecided", "keep", "drop", d.keep_undecided_guards) &&
         switchArg(argc, argv, "-coarse", "on", "off", d.coarse_candidates) &&
         numberArg(argc, argv, "-coherence", d.coherence_sweeps) &&
         numberArg(argc, argv, "-piece-guards", d.piece_guards) &&
         choiceArg(argc, argv, "-seed-order", d.seed_order) &&
         choiceArg(argc, argv, "-expand", d.expansion) && numberArg(argc, argv, "-c", d.c) &&
         numberArg(argc, argv, "-coverage", d.coverage) && numberArg(argc, argv, "-seed", d.seed) &&
         numberArg(argc, argv, "-threads", d.threads) &&
         numberArg(argc, argv, "-lb-samples", d.lower_bound_samples) &&
         numberArg(argc, argv, "-leaf", d.leaf_size) &&
         numberArg(argc, argv, "-pull", d.candidate_pull);
}

/** The library's check of the decomposition's options, its message naming the flag. */
bool
checkDecomposition(const Options& o)
{
  static const std::pair<const char*, const char*> kFlags[] = {
      {"candidate_pull", "-pull"},   {"piece_guards", "-piece-guards"},
      {"coherence_sweeps", "-coherence"}, {"refine_seconds", "-refine-seconds"},
      {"exact_nodes", "-exact-nodes"},    {"refinement", "-refine"},
      {"pool_size", "-pool"},             {"leaf_size", "-leaf"},
      {"lower_bound_samples", "-lb-samples"}};
  try {
    o.dec.validate();
    return true;
  }
  catch (const pcl_astar::core::OptionError& e) {
    std::string flag = "-" + e.option;
    for (const auto& [field, name] : kFlags)
      if (e.option == field)
        flag = name;
    print_error("%s%s.\n", flag.c_str(), e.what() + e.option.size());
    return false;
  }
}

/** -normals, -viewpoint, -normal-k. */
bool
parseNormals(int argc, char** argv, Options& o)
{
  auto& in = o.prep;
  const std::string normals = stringArg(argc, argv, "-normals", "auto");
  if (!pcl_astar::fromString(normals, in.normals)) {
    print_error("-normals must be keep, flip, orient, estimate or viewpoint, got '%s'.\n",
                normals.c_str());
    return false;
  }
  in.given_viewpoint = find_argument(argc, argv, "-viewpoint") >= 0;
  if (in.given_viewpoint) {
    double vx = NAN, vy = NAN, vz = NAN;
    using pcl_astar::tools::finiteAsFloat;
    if (parse_3x_arguments(argc, argv, "-viewpoint", vx, vy, vz) < 0 || !finiteAsFloat(vx) ||
        !finiteAsFloat(vy) || !finiteAsFloat(vz)) {
      print_error("-viewpoint needs three finite numbers (floats: within 3.4e38) separated by "
                  "commas (x,y,z).\n");
      return false;
    }
    in.viewpoint = Eigen::Vector3f(static_cast<float>(vx), static_cast<float>(vy),
                                   static_cast<float>(vz));
    if (in.normals != pcl_astar::NormalRule::Viewpoint && in.normals != pcl_astar::NormalRule::Auto) {
      print_error("-viewpoint applies to -normals viewpoint only, not to -normals %s.\n",
                  normals.c_str());
      return false;
    }
  }
  if (!numberArg(argc, argv, "-normal-k", in.normal_k))
    return false;
  if (in.normal_k < 3 || in.normal_k > 1000) {
    print_error("-normal-k must be a whole number in [3, 1000].\n");
    return false;
  }
  return true;
}

/** -voxel, -max-points, -subsample, -dim, -guards, -json, -png. */
bool
parseSubsampleAndOutputs(int argc, char** argv, Options& o)
{
  auto& in = o.prep;
  if (!numberArg(argc, argv, "-voxel", in.voxel) || !numberArg(argc, argv, "-max-points", in.max_points))
    return false;
  const char* problem = nullptr;
  if (!std::isfinite(in.voxel) || !(in.voxel >= 0.0))
    problem = "-voxel must be a finite size >= 0 (0 = off).";
  else if (in.max_points > 0 && in.max_points < 100)
    problem = "-max-points must be 0 (off) or a whole number of at least 100.";
  else if (in.voxel > 0.0 && in.max_points > 0 && find_argument(argc, argv, "-max-points") >= 0)
    problem = "-voxel and -max-points both choose the subsample: give one of them.";
  if (in.voxel > 0.0)
    in.max_points = 0; // the voxels choose
  if (problem) {
    print_error("%s\n", problem);
    return false;
  }
  in.seed = o.dec.seed;
  in.threads = o.dec.threads;
  const std::string subsample = stringArg(argc, argv, "-subsample", "spread");
  if (subsample != "spread" && subsample != "random") {
    print_error("-subsample must be spread or random, got '%s'.\n", subsample.c_str());
    return false;
  }
  in.subsample = subsample == "random" ? pcl::StarSubsampleRule::Random : pcl::StarSubsampleRule::Spread;
  const std::string dim = stringArg(argc, argv, "-dim", "auto");
  if (dim != "auto" && dim != "2" && dim != "3") {
    print_error("-dim must be 2, 3 or auto, got '%s'.\n", dim.c_str());
    return false;
  }
  in.dim = dim == "auto" ? 0 : std::stoi(dim);
  o.guards = stringArg(argc, argv, "-guards", "");
  o.json = stringArg(argc, argv, "-json", "");
  o.png = stringArg(argc, argv, "-png", "");
  if (!o.png.empty() && pcl_astar::io::lowerExtension(o.png) != "png") {
    print_error("-png %s must be a .png file.\n", o.png.c_str());
    return false;
  }
  if (!o.guards.empty() && pcl_astar::io::lowerExtension(o.guards) != "pcd") {
    print_error("-guards %s must be a .pcd file.\n", o.guards.c_str());
    return false;
  }
  return true;
}

/** Every option, each checked with a message naming it, before any file is opened. */
bool
parseOptions(int argc, char** argv, Options& o)
{
  if (!(parseFiles(argc, argv, o) && parseEpsilon(argc, argv, o) &&
        parseDecomposition(argc, argv, o) && parseRefinement(argc, argv, o) &&
        checkDecomposition(o) && parseNormals(argc, argv, o) &&
        parseSubsampleAndOutputs(argc, argv, o)))
    return false;
  if (o.dec.visibility == pcl_astar::core::VisibilityModel::Disc &&
      (find_argument(argc, argv, "-epsilon") >= 0 || find_argument(argc, argv, "-epsilon-rule") >= 0))
    print_warn("-epsilon and -epsilon-rule set the bucket size of epsilon-visibility; disc "
               "visibility (the default) uses no epsilon: add -visibility epsilon to use it.\n");
  return true;
}

/** The output files, checked against the input and each other before any work. */
struct Outputs {
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  pcl_astar::tools::OutputSet set;
  std::size_t cloud = kNone, guards = kNone, json = kNone, png = kNone;
};

bool
prepareOutputs(const Options& o, Outputs& out)
{
  out.cloud = out.set.add("the output", o.output);
  if (!o.guards.empty())
    out.guards = out.set.add("-guards", o.guards);
  if (!o.json.empty())
    out.json = out.set.add("-json", o.json);
  if (!o.png.empty())
    out.png = out.set.add("-png", o.png);
  return out.set.prepare({o.input});
}

/** The input as loaded, and how long it took. */
struct Input {
  pcl_astar::io::LoadedInput file;
  double seconds = 0.0;
};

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

/** The points and normals as they go into the decomposition, and how they came to be. */
using Prepared = pcl_astar::PreparedInput;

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

/** The decomposition and what it gave. */
struct Result {
  pcl::StarDecomposition<pcl::PointNormal> astar;
  std::vector<pcl::PointIndices> components;
  std::vector<std::uint32_t> labels; ///< one per input point
  pcl::StarDecomposition<pcl::PointNormal>::LabelReport label_report;
  double seconds = 0.0;
  bool eps_fallback = false; ///< too few points to estimate epsilon: the library's 2 degrees
};

void
configure(const Options& o, const Prepared& p, pcl::StarDecomposition<pcl::PointNormal>& astar)
{
  astar.setInputCloud(p.work);
  pcl_astar::core::DecompositionOptions dec = o.dec;
  dec.dim = p.dim;
  astar.setOptions(dec);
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
        line.print(cov >= 1.0, "guards %zu, coverage %.2f%%", guards, 100.0 * cov);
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
  if (o.dec.visibility == pcl_astar::core::VisibilityModel::Disc)
    print_info("disc visibility (%zu guard%s outside the shape%s, coherence %.3f, %zu labels "
               "changed by %zu sweeps%s); ",
               st.guards_outside, st.guards_outside == 1 ? "" : "s",
               undecidedNote(st).c_str(), st.coherence, st.relabelled, o.dec.coherence_sweeps,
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
  print_info("%zu guard%s, lower bound %zu%s, coverage %.2f%% of %zu valid point%s, %.3f s\n",
             r.components.size(), r.components.size() == 1 ? "" : "s", astar.getLowerBound(),
             o.dec.coverage < 1.0 ? " (for full coverage)" : "",
             // Floored, so that a few points left uncovered never read as 100.00%.
             std::floor(1e4 * astar.getCoverageReached()) / 100.0,
             astar.getNumValidPoints(), astar.getNumValidPoints() == 1 ? "" : "s", r.seconds);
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
 * guard that sees the point, else its nearest labelled neighbour. */
bool
labelAll(const Options& o, const Prepared& p, Result& r)
{
  if (!p.subsampled()) {
    r.labels = r.astar.getLabels();
    return true;
  }
  ProgressLine line(o.quiet);
  const bool ok = r.astar.labelCloud(
      p.cloud, nullptr, r.labels, &r.label_report, [&](std::size_t done, std::size_t all) {
        line.print(done == all, "labelling all points: guard %zu of %zu", done, all);
        if (done == all && kProgressToTerminal && !o.quiet)
          std::fprintf(stderr, "\n");
      },
      p.nearest_work.empty() ? nullptr : &p.nearest_work);
  if (!ok)
    return false;
  const auto& rep = r.label_report;
  print_info("Labelled all %zu points in %.3f s: %zu by a guard that sees them (their subsample "
             "point's where it does, else the closest), %zu "
             "by %zu guards added for the points no guard saw, %zu by their nearest labelled "
             "neighbour, %zu invalid (label 0).\n",
             p.cloud->size(), rep.seconds, rep.by_guard, rep.by_added_guard,
             rep.added_guards.size(), rep.fallback, rep.invalid);
  if (!rep.added_guards.empty())
    print_info("%zu guards in all.\n", r.components.size() + rep.added_guards.size());
  return true;
}

/** The labelled cloud. A cloud input keeps its layout, sensor pose and fields, with the
 * normals used and the label replacing or following them; a mesh's points are written as
 * pcl::PointXYZLNormal. */
bool
writeCloud(const Input& in, const Prepared& p, const Result& r, const std::string& path)
{
  pcl::PCDWriter writer;
  if (in.file.is_mesh) {
    pcl::PointCloud<pcl::PointXYZLNormal> labelled;
    pcl::copyPointCloud(*p.cloud, labelled);
    for (std::size_t i = 0; i < labelled.size(); ++i)
      labelled[i].label = r.labels[i];
    labelled.is_dense = false;
    return writer.writeBinary(path, labelled) >= 0;
  }
  // The merged cloud is written a block at a time: at 10M points it would otherwise be held
  // whole twice (the normals and labels, then the merged records).
  std::vector<pcl::PCLPointField> extra;
  const char* names[] = {"normal_x", "normal_y", "normal_z", "label"};
  for (std::uint32_t k = 0; k < 4; ++k) {
    pcl::PCLPointField f;
    f.name = names[k];
    f.offset = 4 * k;
    f.datatype = k < 3 ? pcl::PCLPointField::FLOAT32 : pcl::PCLPointField::UINT32;
    f.count = 1;
    extra.push_back(f);
  }
  auto fill = [&](std::size_t begin, std::size_t end, std::uint8_t* out) {
    for (std::size_t i = begin; i < end; ++i, out += 16) {
      const auto& q = (*p.cloud)[i];
      const float n[3] = {q.normal_x, q.normal_y, q.normal_z};
      std::memcpy(out, n, 12);
      std::memcpy(out + 12, &r.labels[i], 4);
    }
  };
  return pcl_astar::io::writeMergedBinary(path, in.file.blob, extra, 16, fill, in.file.origin,
                                          in.file.orientation);
}

/** Every guard, guard i of label i + 1: the decomposition's, then those the labelling of a
 * subsampled cloud added. */
std::vector<Eigen::Vector3f>
allGuards(const Result& r)
{
  std::vector<Eigen::Vector3f> out;
  const auto guards = r.astar.getGuards(); // (held: a range over *getGuards() would dangle)
  for (const auto& g : *guards)
    out.push_back(g.getVector3fMap());
  for (const auto& g : r.label_report.added_guards)
    out.push_back(g.cast<float>());
  return out;
}

/** The guards, x y z label (label = component). */
bool
writeGuards(const Result& r, const std::string& path)
{
  pcl::PointCloud<pcl::PointXYZL> guards;
  const std::vector<Eigen::Vector3f> g = allGuards(r);
  for (std::size_t i = 0; i < g.size(); ++i) {
    pcl::PointXYZL q;
    q.getVector3fMap() = g[i];
    q.label = static_cast<std::uint32_t>(i + 1);
    guards.push_back(q);
  }
  return pcl::PCDWriter().writeBinary(path, guards) >= 0;
}

std::string
jsonNormalRecords(const Prepared& p)
{
  const auto& v = p.view;
  const auto& n = p.orientation;
  std::ostringstream js;
  js << "  \"viewpoint\": "
     << (p.normals == pcl_astar::NormalRule::Viewpoint || p.view_checked
             ? "[" + std::to_string(p.viewpoint[0]) + ", " + std::to_string(p.viewpoint[1]) +
                   ", " + std::to_string(p.viewpoint[2]) + "]"
             : std::string("null"))
     << ",\n"
     << "  \"single_view_check\": "
     << (p.view_checked ? "{\"facing\": " + std::to_string(v.facing) +
                              ", \"behind\": " + std::to_string(v.behind) +
                              ", \"concentration\": " + std::to_string(v.concentration) +
                              ", \"single_view\": " + (v.singleView() ? "true" : "false") + "}"
                        : std::string("null"))
     << ",\n"
     << "  \"normal_orientation\": "
     << (p.mst_ran ? "{\"points\": " + std::to_string(n.points) +
                         ", \"parts\": " + std::to_string(n.components) +
                         ", \"flipped\": " + std::to_string(n.flipped) +
                         ", \"disagreement\": " + std::to_string(n.disagreement()) +
                         ", \"weakest_sign_vote\": " + std::to_string(n.weakest_sign_vote) +
                         ", \"confidence\": " + std::to_string(n.confidence()) +
                         ", \"trustworthy\": " + (n.trustworthy() ? "true" : "false") + "}"
                   : std::string("null"))
     << ",\n";
  return js.str();
}

/** The summary: inputs, the normal rule and its evidence, epsilon, guards, bound, timings. */
/** The JSON's guard count, both lower bounds and what each bounds, and the refinement's counts. */
std::string
jsonGuardsAndBounds(const Result& r)
{
  const auto& stats = r.astar.getStatistics();
  std::ostringstream js;
  js << "  \"lower_bound_is_for\": \"full coverage\",\n"
     << "  \"lower_bound_kind\": \"witnesses with disjoint visible sets under the visibility "
        "model (Lien 2007, Section 7): an estimate, not a proof, and never an optimum\",\n"
     << "  \"guards_placed\": " << stats.guards_placed << ",\n"
     << "  \"pool_candidates\": " << stats.pool << ",\n"
     << "  \"pool_candidates_scored\": " << stats.pool_scored << ",\n"
     << "  \"pool_bound\": " << stats.pool_bound << ",\n"
     << "  \"pool_bound_kind\": \"no cover drawn from the refinement's candidates (the loop's "
        "guards and the pool) has fewer guards, under the visibility model; not a bound over "
        "every location in the shape\",\n"
     << "  \"cover_bound\": " << stats.cover_bound << ",\n"
     << "  \"cover_bound_kind\": \"-refine exact only (0 otherwise): the integer program's bound "
        "(linear relaxation and branching) on any cover drawn from the same pool, at least "
        "pool_bound; relative to the pool like it, not to every location in the shape\",\n"
     << "  \"cover_optimal\": " << (stats.cover_optimal ? "true" : "false") << ",\n"
     << "  \"guards\": " << r.components.size() + r.label_report.added_guards.size() << ",\n"
     << "  \"lower_bound\": " << r.astar.getLowerBound() << ",\n";
  return js.str();
}

/** The JSON's "subsample" record: how the subsample was chosen and how each point was
 * labelled (null when every point was decomposed). */
std::string
jsonSubsample(const Options& o, const Prepared& p, const Result& r)
{
  if (!p.subsampled())
    return "null";
  const auto& rep = r.label_report;
  std::ostringstream js;
  const auto& in = o.prep;
  js << "{\"voxel\": " << pcl_astar::tools::exactNumber(in.voxel) << ", \"max_points\": " << in.max_points
     << ", \"rule\": \""
     << (in.voxel > 0.0 ? "voxel" : in.subsample == pcl::StarSubsampleRule::Random ? "random" : "spread") << "\""
     << ", \"labelled_by_guard\": " << rep.by_guard << ", \"guards_added\": "
     << rep.added_guards.size() << ", \"labelled_by_added_guard\": " << rep.by_added_guard
     << ", \"labelled_by_neighbour\": " << rep.fallback << "}";
  return js.str();
}

/** The JSON's "parameters" object: the decomposition's options as given. */
std::string
jsonParameters(const Options& o)
{
  using pcl_astar::core::toString;
  const auto& d = o.dec;
  const auto yes = [](bool b) { return b ? "true" : "false"; };
  std::ostringstream js;
  js << std::setprecision(10);
  js << "  \"parameters\": {\"visibility\": \"" << toString(d.visibility)
     << "\", \"coherence_sweeps\": " << d.coherence_sweeps << ", \"piece_guards\": " << d.piece_guards
     << ", \"seed_order\": \"" << toString(d.seed_order) << "\", \"inside_test\": " << yes(d.inside_test)
     << ", \"undecided\": \"" << (d.keep_undecided_guards ? "keep" : "drop") << "\""
     << ", \"coarse_candidates\": " << yes(d.coarse_candidates) << ", \"start\": \""
     << toString(d.start) << "\", \"refine\": \"" << toString(d.refinement)
     << "\", \"pool\": " << d.pool_size << ", \"refine_seconds\": " << d.refine_seconds
     << ", \"exact_nodes\": " << d.exact_nodes << ", \"expand\": \"" << toString(d.expansion)
     << "\", \"c\": " << d.c << ", \"coverage\": " << d.coverage << ", \"seed\": " << d.seed
     << ", \"threads\": " << d.threads << ", \"box_tree\": "
     << yes(d.method == pcl_astar::core::QueryMethod::BoxTree) << ", \"leaf\": " << d.leaf_size
     << ", \"pull\": " << d.candidate_pull << ", \"lower_bound_samples\": " << d.lower_bound_samples
     << "},\n";
  return js.str();
}

bool
writeJson(const Options& o, const Input& in, const Prepared& p, const Result& r,
          const std::string& path)
{
  const auto& astar = r.astar;
  const auto& stats = astar.getStatistics();
  // Disc visibility uses no epsilon: it is neither estimated nor reported.
  const bool eps_used = astar.usesEpsilon();
  const double eps = astar.getEpsilon();
  const auto eps_field = [eps_used](double v) {
    std::ostringstream f;
    f << std::setprecision(10) << v;
    return eps_used ? f.str() : std::string("null");
  };
  std::ofstream js(path);
  js << std::setprecision(10);
  js << "{\n"
     << "  \"input\": \"" << jsonEscape(o.input) << "\",\n"
     << "  \"input_kind\": \"" << (in.file.is_mesh ? "mesh" : "cloud") << "\",\n"
     << "  \"output\": \"" << jsonEscape(o.output) << "\",\n"
     << "  \"points\": " << p.cloud->size() << ",\n"
     << "  \"valid_points\": " << astar.getNumValidPoints() << ",\n"
     << "  \"invalid_points\": " << astar.getNumInvalidPoints() << ",\n"
     << "  \"dimension\": " << p.dim << ",\n"
     << "  \"normals\": \"" << pcl_astar::toString(p.normals) << "\",\n"
     << "  \"normal_rule_reason\": \"" << jsonEscape(p.reason_text) << "\",\n"
     << "  \"normal_source\": \"" << jsonEscape(p.estimating ? "estimated" : in.file.normal_source)
     << "\",\n"
     << jsonNormalRecords(p)
     << "  \"decomposed_points\": " << p.work->size() << ",\n"
     << "  \"subsample\": " << jsonSubsample(o, p, r) << ",\n"
     << "  \"orientation_score\": " << astar.getOrientationScore() << ",\n"
     << "  \"epsilon_used\": " << (eps_used ? "true" : "false") << ",\n"
     << "  \"epsilon_radians\": " << eps_field(eps) << ",\n"
     << "  \"epsilon_degrees\": " << eps_field(eps * 180.0 / M_PI) << ",\n"
     << "  \"epsilon_estimated\": " << (eps_used && o.dec.auto_epsilon ? "true" : "false") << ",\n"
     << "  \"epsilon_rule\": "
     << (eps_used ? "\"" + (o.dec.auto_epsilon ? std::string(pcl_astar::core::toString(o.dec.epsilon_rule)) : std::string("fixed")) + "\"" : std::string("null"))
     << ",\n"
     << "  \"epsilon_paper_literal_degrees\": "
     << (eps_used && o.dec.auto_epsilon && o.dec.epsilon_rule == pcl_astar::EpsilonRule::Paper && !r.eps_fallback
             ? std::to_string(astar.getEpsilonEstimate().literal_max * 180.0 / M_PI)
             : std::string("null"))
     << ",\n"
     << jsonGuardsAndBounds(r)
     << "  \"coverage\": " << astar.getCoverageReached() << ",\n"
     << "  \"covered_points\": " << stats.covered << ",\n"
     << "  \"unguardable_seeds\": " << stats.unguardable << ",\n"
     << "  \"visibility\": \"" << pcl_astar::core::toString(o.dec.visibility) << "\",\n"
     << "  \"guards_outside\": " << stats.guards_outside << ",\n"
     << "  \"guards_undecided\": " << stats.guards_undecided << ",\n"
     << "  \"guards_relocated_inside\": " << stats.relocated << ",\n"
     << "  \"guards_for_pieces\": " << stats.piece_guards << ",\n"
     << "  \"uncovered_undecided\": " << stats.uncovered_undecided << ",\n"
     << "  \"moves_refused_outside\": " << stats.refused_outside << ",\n"
     << "  \"relabelled\": " << stats.relabelled << ",\n"
     << "  \"coherence\": " << (stats.coherence >= 0.0 ? std::to_string(stats.coherence) : std::string("null")) << ",\n"
     << jsonParameters(o)
     << "  \"seed\": " << o.dec.seed << ",\n"
     << "  \"queries\": " << stats.queries << ",\n"
     << "  \"coarse_queries\": " << stats.coarse_queries << ",\n"
     << "  \"kernels\": " << stats.kernels << ",\n"
     << "  \"kernel_failures\": " << stats.kernel_failures << ",\n"
     << "  \"seconds\": {\"load\": " << in.seconds << ", \"epsilon\": "
     << astar.getEpsilonSeconds() << ", \"guards\": " << stats.seconds_guards
     << ", \"refine\": " << stats.seconds_refine << ", \"coherence\": " << stats.seconds_assign
     << ", \"lower_bound\": " << stats.seconds_lower_bound << ", \"total\": " << r.seconds
     << "}\n"
     << "}\n";
  js.close();
  return static_cast<bool>(js);
}

/** Components in colours, guards as ringed markers, four views. */
bool
writePng(const Prepared& p, const Result& r, const std::string& path, std::string& error)
{
  std::vector<pcl_astar::tools::RenderPoint> pts;
  const std::size_t step = pcl_astar::tools::drawStep(p.cloud->size());
  pts.reserve(p.cloud->size() / step + 1);
  for (std::size_t i = 0; i < p.cloud->size(); i += step) {
    const auto& q = (*p.cloud)[i];
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
      continue;
    const auto c = pcl_astar::labelColour(r.labels[i]);
    pts.push_back({q.x, q.y, q.z, q.normal_x, q.normal_y, q.normal_z, c[0], c[1], c[2]});
  }
  std::vector<pcl_astar::tools::RenderGuard> gs;
  const std::vector<Eigen::Vector3f> g = allGuards(r);
  for (std::size_t i = 0; i < g.size(); ++i) {
    const auto c = pcl_astar::labelColour(static_cast<std::uint32_t>(i + 1));
    gs.push_back({g[i].x(), g[i].y(), g[i].z(), c[0], c[1], c[2]});
  }
  return pcl_astar::tools::renderDecomposition(pts, gs).writePng(path, error);
}

/** Every output into its temporary file, then all renamed into place at once. */
bool
writeOutputs(const Options& o, const Input& in, const Prepared& p, const Result& r, Outputs& out)
{
  try {
    if (!writeCloud(in, p, r, out.set.tempPath(out.cloud))) {
      print_error("Failed to write %s.\n", o.output.c_str());
      return false;
    }
    if (out.guards != Outputs::kNone && !writeGuards(r, out.set.tempPath(out.guards))) {
      print_error("Failed to write %s.\n", o.guards.c_str());
      return false;
    }
    if (out.json != Outputs::kNone && !writeJson(o, in, p, r, out.set.tempPath(out.json))) {
      print_error("Failed to write %s.\n", o.json.c_str());
      return false;
    }
  }
  catch (const std::exception& e) {
    print_error("Failed to write the outputs: %s\n", e.what());
    return false;
  }
  std::string error;
  if (out.png != Outputs::kNone && !writePng(p, r, out.set.tempPath(out.png), error)) {
    print_error("Failed to write %s: %s\n", o.png.c_str(), error.c_str());
    return false;
  }
  if (!out.set.commitAll())
    return false;
  print_info("Wrote %s%s%s%s\n", o.output.c_str(), o.guards.empty() ? "" : (", " + o.guards).c_str(),
             o.json.empty() ? "" : (", " + o.json).c_str(),
             o.png.empty() ? "" : (", " + o.png).c_str());
  return true;
}

} // namespace

int
main(int argc, char** argv)
{
  // Messages in the order they happen, also when stdout is a file or a pipe.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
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
