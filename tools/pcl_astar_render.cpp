/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * pcl_astar_render: a PNG picture of a labelled cloud (pcl_astar_decomp's output) with its
 * guards as markers. Software rendering: no display, GPU or VTK window needed.
 */
#include "render.h"
#include "passive_openmp.h"
#include "safe_output.h"
#include "tool_common.h"

#include <pcl_astar/label_colours.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/point_types.h>

#include <cmath>
#include <exception>
#include <string>
#include <vector>

using namespace pcl::console;

namespace {

void
printHelp(const char* prog)
{
  print_error("Syntax is: %s labelled.pcd [guards.pcd] out.png [-size n]\n", prog);
  print_info("  Draws the points coloured by their 'label' field (0 = grey), shaded by their\n"
             "  normals when present, and the guards (x y z [label]) as ringed markers, in four\n"
             "  views: iso, front (along +y), side (along -x), top (along -z).\n"
             "    -size n   pixels per view, 64..4096 (default: 480)\n");
}

/** The command line, checked. */
struct Options {
  std::string cloud, guards, output;
  int size = 480;
};

bool
parseOptions(int argc, char** argv, Options& o)
{
  std::vector<std::string> files;
  if (!pcl_astar::tools::splitArguments(argc, argv, {"-size"}, {}, files))
    return false;
  if (files.size() < 2 || files.size() > 3) {
    print_error("Need a labelled cloud, optionally the guards, and the output .png.\n");
    return false;
  }
  o.cloud = files[0];
  o.output = files.back();
  o.guards = files.size() == 3 ? files[1] : "";
  if (pcl_astar::io::lowerExtension(o.output) != "png") {
    print_error("The output %s must be a .png file.\n", o.output.c_str());
    return false;
  }
  if (find_argument(argc, argv, "-size") >= 0 &&
      (parse_argument(argc, argv, "-size", o.size) < 0 || o.size < 64 || o.size > 4096)) {
    print_error("-size must be a whole number in [64, 4096].\n");
    return false;
  }
  return true;
}

/** A cloud to draw: as read, and its points with their labels (0 when it has none). */
struct LabelledCloud {
  pcl::PCLPointCloud2 blob;
  pcl::PointCloud<pcl::PointXYZL> xyzl;
  bool labelled = false; ///< whether it has a 'label' field
  bool empty = false;    ///< it has no points (nothing else is read)
};

/** The cloud at \a path into \a c; false, with a message, when it cannot be read or has no x y z
 * (a cloud of no points is read, and marked empty). \a unlabelled_warning: printed (with the
 * path) when it has no labels, before its points are converted. */
bool
loadLabelled(const std::string& path, LabelledCloud& c, const char* unlabelled_warning)
{
  if (!pcl_astar::io::loadCloud(path, c.blob))
    return false;
  c.empty = c.blob.width * c.blob.height == 0;
  if (c.empty)
    return true;
  if (!pcl_astar::io::checkFields(c.blob, path, false))
    return false;
  c.labelled = pcl_astar::io::hasField(c.blob, "label");
  if (!c.labelled && unlabelled_warning)
    print_warn(unlabelled_warning, path.c_str());
  pcl_astar::io::fromBlob(c.blob, c.xyzl);
  return true;
}

/** The finite points of the labelled cloud, coloured by label and shaded by normal. */
bool
loadPoints(const std::string& path, std::vector<pcl_astar::tools::RenderPoint>& pts)
{
  LabelledCloud cloud;
  if (!loadLabelled(path, cloud, "%s has no 'label' field: all points drawn grey.\n"))
    return false;
  if (cloud.empty) {
    print_error("%s has no points: nothing to draw.\n", path.c_str());
    return false;
  }
  const bool labelled = cloud.labelled;
  const auto& xyzl = cloud.xyzl;
  pcl::PointCloud<pcl::Normal> nrm;
  const bool normals = pcl_astar::io::hasField(cloud.blob, "normal_x");
  if (normals)
    pcl_astar::io::fromBlob(cloud.blob, nrm); // (its missing curvature field is not reported)
  const std::size_t step = pcl_astar::tools::drawStep(xyzl.size());
  for (std::size_t i = 0; i < xyzl.size(); i += step) {
    const auto& p = xyzl[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      continue;
    const auto c = pcl_astar::labelColour(labelled ? p.label : 0);
    const float nx = normals ? nrm[i].normal_x : 0.f, ny = normals ? nrm[i].normal_y : 0.f,
                nz = normals ? nrm[i].normal_z : 0.f;
    pts.push_back({p.x, p.y, p.z, std::isfinite(nx) ? nx : 0.f, std::isfinite(ny) ? ny : 0.f,
                   std::isfinite(nz) ? nz : 0.f, c[0], c[1], c[2]});
  }
  if (pts.empty()) {
    print_error("%s has no finite point to draw.\n", path.c_str());
    return false;
  }
  return true;
}

/** The guards (x y z [label]) as markers in their component's colour. A guards file with no
 * points draws no marker (a warning, not an error: the cloud is still worth a picture). */
bool
loadGuards(const std::string& path, std::vector<pcl_astar::tools::RenderGuard>& guards)
{
  LabelledCloud cloud;
  if (!loadLabelled(path, cloud, nullptr))
    return false;
  if (cloud.empty) {
    print_warn("%s has no points: no guards drawn.\n", path.c_str());
    return true;
  }
  const auto& g = cloud.xyzl;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const auto c =
        pcl_astar::labelColour(cloud.labelled ? g[i].label : static_cast<std::uint32_t>(i + 1));
    guards.push_back({g[i].x, g[i].y, g[i].z, c[0], c[1], c[2]});
  }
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
  if (!outputs.prepare(o.guards.empty() ? std::vector<std::string>{o.cloud}
                                        : std::vector<std::string>{o.cloud, o.guards}))
    return 1;
  try {
    std::vector<pcl_astar::tools::RenderPoint> pts;
    std::vector<pcl_astar::tools::RenderGuard> guards;
    if (!loadPoints(o.cloud, pts) || (!o.guards.empty() && !loadGuards(o.guards, guards)))
      return 1;
    const auto img = pcl_astar::tools::renderDecomposition(pts, guards, o.size);
    std::string error;
    if (!img.writePng(outputs.tempPath(out), error)) {
      print_error("%s\n", error.c_str());
      return 1;
    }
    if (!outputs.commitAll())
      return 1;
    print_info("Wrote %s (%dx%d, %zu points, %zu guards)\n", o.output.c_str(), img.width(),
               img.height(), pts.size(), guards.size());
  }
  catch (const std::exception& e) {
    print_error("%s\n", e.what());
    return 1;
  }
  return 0;
}
