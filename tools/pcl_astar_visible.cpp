/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * pcl_astar_visible: keep the points of a cloud that are visible from a viewpoint, under disc
 * visibility (the default) or the paper's epsilon-visibility (Lien 2007, Section 3 and
 * Algorithm 5.1, with the box tree of Section 5.2): pcl::VisibilityFilter.
 */
#include "passive_openmp.h"
#include "safe_output.h"
#include "tool_common.h"

#include <pcl_astar/core/bucket_grid.h>
#include <pcl_astar/epsilon_estimation.h>
#include <pcl_astar/pcl_adaptor.h>
#include <pcl_astar/visibility_filter.h>

#include <pcl/console/time.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/point_types.h>

#include <cmath>
#include <limits>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

using namespace pcl::console;

namespace {


void
printHelp(const char* prog)
{
  print_error("Syntax is: %s input.{pcd,ply} output.pcd -vp x,y,z <options>\n", prog);
  print_info("  Keeps the points visible from the viewpoint (which should be inside the shape).\n"
             "  The input needs outward normals (normal_x normal_y normal_z).\n");
  print_info("  where options are:\n");
  print_info("                     -vp x,y,z   = the viewpoint (required)\n");
  print_info("                     -model m    = disc | epsilon (default: disc): disc visibility,\n"
             "                                   each point an oriented disc sized from its\n"
             "                                   neighbours (measured closer to exact\n"
             "                                   visibility), or the paper's epsilon-visibility\n");
  print_info("                     -disc-scale s = disc radius over the 6th-neighbour distance,\n"
             "                                   > 0 (default: from the sampling, 0.75 to 1)\n");
  print_info("                     -near-front k = front discs within k median radii of the\n"
             "                                   viewpoint hide too, >= 0 (default: 60; 0: back\n"
             "                                   discs only)\n");
  print_info("                     -subpixel s = on | off: the depth test at the four pixel\n"
             "                                   centres around a point, weighted, or at its\n"
             "                                   own pixel's centre (default: on)\n");
  print_info("                     -epsilon d  = bucket size in degrees, in (0, 90], with -model\n"
             "                                   epsilon, which it implies (default: estimated from\n"
             "                                   the sampling density, as pcl_astar_decomp does)\n");
  print_info("                     -negative   = keep the points that are NOT visible instead\n");
  print_info("                     -tree       = use the box tree (paper Section 5.2) instead of "
             "the flat scan\n");
  print_info("                     -flat       = use the flat scan (default; same result, measured "
             "faster)\n");
  print_info("                     -leaf n     = box-tree leaf size (default: ");
  print_value("16");
  print_info(")\n");
  print_info("  The output is a binary PCD with all the input's fields, written whole or not at "
             "all.\n"
             "  When no point is kept, nothing is written and the exit status is 1: a PCD of no\n"
             "  points is not read by every reader (Open3D refuses one).\n");
}

/** The command line, checked. */
struct Options {
  std::string input, output;
  double vx = NAN, vy = NAN, vz = NAN;
  double eps_deg = NAN; ///< NAN: estimated from the data
  std::string model = "disc";
  double disc_scale = 0.0; ///< 0: from the sampling
  double near_front = pcl_astar::core::DiscModel<3>::kDefaultNearFront;
  std::string subpixel = "on";
  int leaf = 16;
  bool negative = false, flat = true;
};

bool
parseSearch(int argc, char** argv, Options& o);

/** -model and the disc model's -disc-scale, -near-front, -subpixel. */
bool
parseModel(int argc, char** argv, Options& o)
{
  // -epsilon alone chooses the epsilon model (it means nothing to discs).
  const bool given_model = find_argument(argc, argv, "-model") >= 0;
  if (given_model)
    parse_argument(argc, argv, "-model", o.model);
  else if (find_argument(argc, argv, "-epsilon") >= 0)
    o.model = "epsilon";
  if (o.model != "disc" && o.model != "epsilon") {
    print_error("-model must be disc or epsilon, got '%s'.\n", o.model.c_str());
    return false;
  }
  if (find_argument(argc, argv, "-disc-scale") >= 0 &&
      (parse_argument(argc, argv, "-disc-scale", o.disc_scale) < 0 ||
       !std::isfinite(o.disc_scale) || !(o.disc_scale > 0.0))) {
    print_error("-disc-scale needs a positive number.\n");
    return false;
  }
  if (find_argument(argc, argv, "-near-front") >= 0 &&
      (parse_argument(argc, argv, "-near-front", o.near_front) < 0 ||
       !std::isfinite(o.near_front) || !(o.near_front >= 0.0))) {
    print_error("-near-front needs a number >= 0 (median radii).\n");
    return false;
  }
  if (o.model == "epsilon" && find_argument(argc, argv, "-near-front") >= 0) {
    print_error("-near-front applies to -model disc only.\n");
    return false;
  }
  if (find_argument(argc, argv, "-subpixel") >= 0) {
    parse_argument(argc, argv, "-subpixel", o.subpixel);
    if (o.subpixel != "on" && o.subpixel != "off") {
      print_error("-subpixel must be on or off, got '%s'.\n", o.subpixel.c_str());
      return false;
    }
    if (o.model == "epsilon") {
      print_error("-subpixel applies to -model disc only.\n");
      return false;
    }
  }
  return true;
}

/** The visibility model's numbers: its own flags (parseModel), -epsilon, then the search's. */
bool
parseNumbers(int argc, char** argv, Options& o)
{
  if (!parseModel(argc, argv, o))
    return false;
  if (o.model == "disc" && find_argument(argc, argv, "-epsilon") >= 0) {
    print_error("-epsilon is the bucket size of -model epsilon; with -model disc it would be "
                "ignored: give one of them.\n");
    return false;
  }
  if (o.model == "epsilon" && find_argument(argc, argv, "-disc-scale") >= 0) {
    print_error("-disc-scale applies to -model disc only.\n");
    return false;
  }
  if (find_argument(argc, argv, "-epsilon") >= 0 &&
      parse_argument(argc, argv, "-epsilon", o.eps_deg) < 0) {
    print_error("-epsilon needs a number of degrees.\n");
    return false;
  }
  if (find_argument(argc, argv, "-epsilon") < 0)
    return parseSearch(argc, argv, o);
  if (!std::isfinite(o.eps_deg) || !(o.eps_deg > 0.0) || !(o.eps_deg <= 90.0)) {
    print_error("-epsilon %g is outside (0, 90] degrees.\n", o.eps_deg);
    return false;
  }
  if (o.eps_deg * M_PI / 180.0 < pcl_astar::core::BucketGrid<3>::minimumEpsilon()) {
    print_error("-epsilon %g degrees is too small: its bucket grid would not fit in memory "
                "(256 MiB of bucket minima at most); use at least %g degrees.\n",
                o.eps_deg, pcl_astar::core::BucketGrid<3>::minimumEpsilon() * 180.0 / M_PI);
    return false;
  }
  return parseSearch(argc, argv, o);
}

/** -leaf, -negative, -flat / -tree. */
bool
parseSearch(int argc, char** argv, Options& o)
{
  if (find_argument(argc, argv, "-leaf") >= 0 && parse_argument(argc, argv, "-leaf", o.leaf) < 0) {
    print_error("-leaf needs a whole number.\n");
    return false;
  }
  if (o.leaf < 1) {
    print_error("-leaf %d must be at least 1.\n", o.leaf);
    return false;
  }
  o.negative = find_switch(argc, argv, "-negative");
  if (find_switch(argc, argv, "-flat") && find_switch(argc, argv, "-tree")) {
    print_error("Choose one of -flat and -tree.\n");
    return false;
  }
  o.flat = !find_switch(argc, argv, "-tree");
  return true;
}

bool
parseOptions(int argc, char** argv, Options& o)
{
  std::vector<std::string> files;
  if (!pcl_astar::tools::splitArguments(argc, argv, {"-vp", "-epsilon", "-leaf", "-model", "-disc-scale", "-near-front", "-subpixel"},
                                        {"-negative", "-flat", "-tree"}, files))
    return false;
  if (files.size() != 2) {
    print_error("Need exactly one input and one output file, got %zu file arguments.\n",
                files.size());
    printHelp(argv[0]);
    return false;
  }
  o.input = files[0];
  o.output = files[1];
  if (pcl_astar::io::lowerExtension(o.output) != "pcd") {
    print_error("The output %s must be a .pcd file.\n", o.output.c_str());
    return false;
  }
  if (!pcl_astar::tools::parseTriple(argc, argv, "-vp", o.vx, o.vy, o.vz)) {
    const int at = find_argument(argc, argv, "-vp");
    print_error("Missing or malformed -vp x,y,z (three numbers separated by commas)%s.\n",
                at >= 0 && at + 1 < argc ? (std::string(", got '") + argv[at + 1] + "'").c_str()
                                         : "");
    return false;
  }
  using pcl_astar::tools::finiteAsFloat;
  if (!finiteAsFloat(o.vx) || !finiteAsFloat(o.vy) || !finiteAsFloat(o.vz)) {
    print_error("The viewpoint -vp %g,%g,%g is not finite (as floats: within 3.4e38).\n", o.vx, o.vy, o.vz);
    return false;
  }
  return parseNumbers(argc, argv, o);
}

/** Invalid points, the visible count, and a hint when nothing is visible. */
void
reportVisibility(const Options& o, const pcl::VisibilityFilter<pcl::PointNormal>& vis,
                 std::size_t points, std::size_t kept)
{
  const std::size_t invalid = vis.getNumInvalidPoints();
  if (invalid > 0)
    print_warn("%zu point%s had a non-finite position or a zero or non-finite normal: neither "
               "visible nor hidden, never kept.\n",
               invalid, invalid == 1 ? "" : "s");
  const std::size_t valid = points - invalid;
  const std::size_t visible = o.negative ? valid - kept : kept;
  print_info("%zu of %zu valid points visible, %zu hidden.\n", visible, valid, valid - visible);
  if (valid > 0 && visible == 0)
    print_warn("No point is visible from (%g, %g, %g). Visibility looks from inside a shape "
               "with outward normals: from outside, every point facing the viewpoint is a "
               "back point. Is the viewpoint outside the shape, or are the normals inward?\n",
               o.vx, o.vy, o.vz);
  if (vis.getNumRenormalised() > 0)
    print_info("%zu normals were not of unit length and were normalised.\n",
               vis.getNumRenormalised());
}

/** The input cloud (with all its fields, for the output) and its points with normals. */
/** The end of a "Loading" or "Saving" line, as PCL's tools print it. */
void
printDone(double ms, std::size_t points)
{
  print_info("[done, ");
  print_value("%g", ms);
  print_info(" ms : ");
  print_value("%zu", points);
  print_info(" points]\n");
}

bool
loadInput(const Options& o, pcl::PCLPointCloud2& blob, pcl::PointCloud<pcl::PointNormal>& cloud)
{
  TicToc tt;
  tt.tic();
  print_highlight("Loading ");
  print_value("%s ", o.input.c_str());
  try {
    if (!pcl_astar::io::loadCloud(o.input, blob))
      return false;
  }
  catch (const std::exception& e) {
    print_error("\nCannot read %s: %s\n", o.input.c_str(), e.what());
    return false;
  }
  printDone(tt.toc(), blob.width * blob.height);
  if (!pcl_astar::io::checkFields(blob, o.input, true))
    return false;
  pcl_astar::io::fromBlob(blob, cloud);
  if (cloud.empty()) {
    print_error("The input %s has no points: nothing to filter, nothing written.\n",
                o.input.c_str());
    return false;
  }
  return true;
}

/** Epsilon from the sampling density (the decomposition's robust rule); 2 degrees when there
 * are too few valid points to estimate it. */
double
estimatedEpsilonDegrees(const pcl::PointCloud<pcl::PointNormal>& cloud)
{
  const pcl_astar::CloudArrays arrays =
      pcl_astar::uniquePositions(pcl_astar::toCloudArrays(cloud, cloud, nullptr, 3));
  if (arrays.size() < 5)
    return 2.0;
  return pcl_astar::estimateEpsilon(arrays, pcl_astar::EpsilonRule::Robust).epsilon * 180.0 / M_PI;
}

/** The kept indices: the visible points (or, with -negative, the others). */
bool
filterVisible(const Options& o, const pcl::PointCloud<pcl::PointNormal>::Ptr& cloud,
              pcl::Indices& kept)
{
  pcl::VisibilityFilter<pcl::PointNormal> vis;
  TicToc tt;
  try {
    vis.setInputCloud(cloud);
    vis.setViewPoint(static_cast<float>(o.vx), static_cast<float>(o.vy), static_cast<float>(o.vz));
    vis.setNegative(o.negative);
    vis.setLeafSize(static_cast<std::size_t>(o.leaf));
    tt.tic();
    if (o.model == "disc") {
      vis.setVisibilityModel(pcl_astar::core::VisibilityModel::Disc);
      vis.setDiscScale(o.disc_scale);
      vis.setDiscNearFront(o.near_front);
      vis.setDiscSubpixel(o.subpixel == "on");
      print_highlight("Computing disc visibility from (%g, %g, %g), disc radius %s ", o.vx, o.vy,
                      o.vz, o.disc_scale > 0.0 ? (pcl_astar::tools::shortNumber(o.disc_scale) + " x d6").c_str()
                                               : "from the sampling");
    }
    else {
      const double eps_deg = std::isnan(o.eps_deg) ? estimatedEpsilonDegrees(*cloud) : o.eps_deg;
      vis.setVisibilityModel(pcl_astar::core::VisibilityModel::Epsilon);
      vis.setEpsilon(eps_deg * M_PI / 180.0);
      vis.setUseBoxTree(!o.flat);
      print_highlight("Computing epsilon-visibility from (%g, %g, %g), epsilon %g deg%s, %s ",
                      o.vx, o.vy, o.vz, eps_deg, std::isnan(o.eps_deg) ? " (estimated)" : "",
                      o.flat ? "flat scan" : "box tree");
    }
    std::fflush(stdout); // (the line above before any message of the filter's)
    vis.filter(kept);
  }
  catch (const std::exception& e) {
    print_error("\n%s\n", e.what());
    return false;
  }
  if (!vis.getLastError().empty()) { // (its message is printed above)
    print_error("\nNo visibility computed: nothing written.\n");
    return false;
  }
  print_info("[done, ");
  print_value("%g", tt.toc());
  print_info(" ms : ");
  print_value("%zu", kept.size());
  print_info(" %s point%s]\n", o.negative ? "hidden" : "visible", kept.size() == 1 ? "" : "s");
  reportVisibility(o, vis, cloud->size(), kept.size());
  return true;
}

/** The kept points with every field of the input, written whole or not at all; nothing when no
 * point is kept: PCL writes a PCD of no points (binary: its header padded with zeros to 4096
 * bytes), but Open3D refuses any PCD whose POINTS is 0 ("PCD has no data"). */
bool
writeOutput(const Options& o, const pcl::PCLPointCloud2& blob, const pcl::Indices& kept,
            pcl_astar::tools::OutputSet& outputs, std::size_t out)
{
  if (kept.empty()) {
    print_error("No point kept: %s not written, since a PCD of no points is not read by every "
                "reader (Open3D refuses one).\n",
                o.output.c_str());
    return false;
  }
  pcl::PCLPointCloud2 result;
  pcl::copyPointCloud(blob, kept, result);
  result.is_dense = false;
  TicToc tt;
  tt.tic();
  print_highlight("Saving ");
  print_value("%s ", o.output.c_str());
  try {
    pcl::PCDWriter writer;
    if (writer.writeBinary(outputs.tempPath(out), result) < 0 || !outputs.commitAll()) {
      print_error("\nFailed to write %s.\n", o.output.c_str());
      return false;
    }
  }
  catch (const std::exception& e) {
    print_error("\nFailed to write %s: %s\n", o.output.c_str(), e.what());
    return false;
  }
  printDone(tt.toc(), kept.size());
  return true;
}

} // namespace

int
main(int argc, char** argv)
{
  Options o;
  if (const int code = pcl_astar::tools::startAndParse(argc, argv, printHelp, parseOptions, o);
      code >= 0)
    return code;
  pcl_astar::tools::OutputSet outputs;
  const std::size_t out = outputs.add("the output", o.output);
  if (!outputs.prepare({o.input}))
    return 1;
  pcl::PCLPointCloud2 blob;
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
  pcl::Indices kept;
  if (!loadInput(o, blob, *cloud) || !filterVisible(o, cloud, kept) ||
      !writeOutput(o, blob, kept, outputs, out))
    return 1;
  print_info("kept %zu of %zu points (%s)\n", kept.size(), cloud->size(),
             o.negative ? "not visible" : "visible");
  return 0;
}
