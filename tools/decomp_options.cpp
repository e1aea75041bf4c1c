/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * pcl_astar_decomp's flags: -h, and the parsing of every flag into Options (the
 * decomposition's straight into core::DecompositionOptions, checked by the library).
 */
#include "decomp.h"

using namespace pcl::console;

namespace pcl_astar_decomp {

namespace {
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
  print_info("    -exact-nodes n     exact: branch-and-bound nodes at most, [1, 2^30]\n"
             "                                                               (default: 2000)\n");
  print_info("    -pool n            cover, exact: medial candidates of n sample points, [0, 2^24];\n"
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
  print_info("    -outliers on|off   find isolated points (far from the surface their neighbours\n"
             "                       sample) before the normals, leave them out of the\n"
             "                       decomposition and write them with label 0  (default: on)\n");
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
  print_info("    -colour m          keep (default: an input's rgb stays, and pcl_viewer shows\n"
             "                       it) | label (rgb from the components' colours, as in -png)\n");
  print_info("    -quiet             no progress on stderr\n");
}

} // namespace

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

namespace {

std::string
stringArg(int argc, char** argv, const char* flag, const std::string& def)
{
  const int i = find_argument(argc, argv, flag);
  return i >= 0 && i + 1 < argc ? std::string(argv[i + 1]) : def;
}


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
           "-piece-guards", "-seed-order", "-subsample", "-colour", "-outliers"},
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

/** Whether flag \a flag is given, and then its value's text into \a text ("" when the flag is the
 * last argument). */
bool
givenText(int argc, char** argv, const char* flag, std::string& text)
{
  const int i = find_argument(argc, argv, flag);
  if (i < 0)
    return false;
  text = i + 1 < argc ? argv[i + 1] : "";
  return true;
}

/** Flag \a flag's value, when given, read as a number into \a value (a whole one for an integer
 * T, not negative for an unsigned one); false, with a message, when it is not such a number. Its
 * range is the library's to check. */
template <typename T>
bool
numberArg(int argc, char** argv, const char* flag, T& value)
{
  std::string given;
  if (!givenText(argc, argv, flag, given))
    return true;
  const char* text = given.c_str();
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
  std::string text;
  if (!givenText(argc, argv, flag, text) || pcl_astar::core::fromString(text, value))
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

/** The library's check of \a options (DecompositionOptions or InputOptions), its message
 * under the flag's name: the field's name with a dash, or the flag this table gives it. */
template <typename Checked>
bool
checkWithLibrary(const Checked& options)
{
  static const std::pair<const char*, const char*> kFlags[] = {
      {"candidate_pull", "-pull"},   {"piece_guards", "-piece-guards"},
      {"coherence_sweeps", "-coherence"}, {"refine_seconds", "-refine-seconds"},
      {"exact_nodes", "-exact-nodes"},    {"refinement", "-refine"},
      {"pool_size", "-pool"},             {"leaf_size", "-leaf"},
      {"lower_bound_samples", "-lb-samples"}, {"normal_k", "-normal-k"},
      {"max_points", "-max-points"}};
  try {
    options.validate();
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
    if (!pcl_astar::tools::parseTriple(argc, argv, "-viewpoint", vx, vy, vz) || !finiteAsFloat(vx) ||
        !finiteAsFloat(vy) || !finiteAsFloat(vz)) {
      const int at = find_argument(argc, argv, "-viewpoint");
      print_error("-viewpoint needs three finite numbers (floats: within 3.4e38) separated by "
                  "commas (x,y,z)%s.\n",
                  at + 1 < argc ? (std::string(", got '") + argv[at + 1] + "'").c_str() : "");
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
  return numberArg(argc, argv, "-normal-k", in.normal_k) &&
         switchArg(argc, argv, "-outliers", "on", "off", in.outliers);
}

/** -voxel, -max-points, -subsample, -dim, -guards, -json, -png. */
bool
parseSubsampleAndOutputs(int argc, char** argv, Options& o)
{
  auto& in = o.prep;
  if (!numberArg(argc, argv, "-voxel", in.voxel) || !numberArg(argc, argv, "-max-points", in.max_points))
    return false;
  in.threads = o.dec.threads;
  if (!checkWithLibrary(in)) // -normal-k, -voxel, -max-points
    return false;
  if (in.voxel > 0.0 && in.max_points > 0 && find_argument(argc, argv, "-max-points") >= 0) {
    print_error("-voxel and -max-points both choose the subsample: give one of them.\n");
    return false;
  }
  if (in.voxel > 0.0)
    in.max_points = 0; // the voxels choose
  in.seed = o.dec.seed;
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
  const std::string colour = stringArg(argc, argv, "-colour", "keep");
  if (colour != "keep" && colour != "label") {
    print_error("-colour must be keep or label, got '%s'.\n", colour.c_str());
    return false;
  }
  o.colour_labels = colour == "label";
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

} // namespace

bool
parseOptions(int argc, char** argv, Options& o)
{
  if (!(parseFiles(argc, argv, o) && parseEpsilon(argc, argv, o) &&
        parseDecomposition(argc, argv, o) && parseRefinement(argc, argv, o) &&
        checkWithLibrary(o.dec) && parseNormals(argc, argv, o) &&
        parseSubsampleAndOutputs(argc, argv, o)))
    return false;
  if (o.dec.visibility == pcl_astar::core::VisibilityModel::Disc &&
      (find_argument(argc, argv, "-epsilon") >= 0 || find_argument(argc, argv, "-epsilon-rule") >= 0))
    print_warn("-epsilon and -epsilon-rule set the bucket size of epsilon-visibility; disc "
               "visibility (the default) uses no epsilon: add -visibility epsilon to use it.\n");
  return true;
}

} // namespace pcl_astar_decomp
