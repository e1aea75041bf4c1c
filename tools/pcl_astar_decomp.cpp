/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * pcl_astar_decomp: approximate star-shaped decomposition of a cloud (or mesh) with outward
 * normals (Lien 2007). Writes the cloud labelled by component, the guards, a JSON summary.
 */
#include <pcl_astar/normal_transfer.h>
#include <pcl_astar/subsample.h>
#include <pcl_astar/io/mesh_io.h>
#include "render.h"
#include "safe_output.h"
#include "tool_common.h"

#include <pcl_astar/core/bucket_grid.h>
#include <pcl_astar/label_colours.h>
#include <pcl_astar/cloud_arrays.h>
#include <pcl_astar/outward_normal_estimation.h>
#include <pcl_astar/single_view.h>
#include <pcl_astar/star_decomposition.h>

#define PCL_NO_PRECOMPILE
#include <pcl/point_types.h>
#include <pcl/register_point_struct.h>
#undef PCL_NO_PRECOMPILE

#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/console/time.h>
#include <pcl/conversions.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/kdtree/kdtree_flann.h>

#include <cerrno>
#include <unistd.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

namespace pcl_astar_tool {
/** The output point: what pcl_viewer colours by label, with the normals kept. */
struct EIGEN_ALIGN16 PointNormalLabel {
  PCL_ADD_POINT4D;
  PCL_ADD_NORMAL4D;
  std::uint32_t label;
  PCL_MAKE_ALIGNED_OPERATOR_NEW
};
} // namespace pcl_astar_tool

POINT_CLOUD_REGISTER_POINT_STRUCT(pcl_astar_tool::PointNormalLabel,
                                  (float, x, x)(float, y, y)(float, z, z)(float, normal_x, normal_x)(
                                      float, normal_y, normal_y)(float, normal_z, normal_z)(
                                      std::uint32_t, label, label))

using namespace pcl::console;

namespace {

/** Whether stderr is a terminal: progress is then redrawn on one line with '\r'. */
bool kProgressToTerminal = false;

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
      "  Output (default <input stem>_astar.pcd next to the input): binary PCD with x y z\n"
      "  normal_x normal_y normal_z label (1..K, 0 = not covered); view it with pcl_viewer.\n");
  print_info("  options:\n");
  print_info("    -epsilon deg       bucket size in degrees, (0, 90]      (default: estimated)\n");
  print_info("    -epsilon-rule r    robust | paper, when estimated        (default: robust)\n");
  print_info("    -expand mode       none | limited | full                 (default: limited)\n");
  print_info("    -c value           limited expansion stops below |P|/c   (default: 1000)\n");
  print_info("    -coverage f        fraction of points to cover, (0, 1]  (default: 1)\n");
  print_info("    -seed n            random seed                           (default: 1)\n");
  print_info("    -threads n         0 = all cores; same result for any n  (default: 0)\n");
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
  print_info("    -voxel size        decompose one point per voxel of this size, then label\n"
             "                       every input point (closest guard that sees it, else the\n"
             "                       nearest labelled point)                (default: off)\n");
  print_info("    -max-points n      as -voxel, with a seeded random subset of n points\n");
  print_info("    -dim d             2 | 3 | auto: 2D when all points share one z and the normals\n"
             "                       have normal_z = 0; the guards are written in that plane\n"
             "                                                             (default: auto)\n");
  print_info("    -tree              box-tree queries (same result as the default flat scan)\n");
  print_info("    -leaf n            box-tree leaf size, with -tree       (default: 16)\n");
  print_info("    -pull f            candidates this far from a kernel vertex toward its\n"
             "                       interior point, [0, 1)                (default: 0.2)\n");
  print_info("    -lb-samples n      random samples for the lower bound, 0 = skip (default: 200)\n");
  print_info("    -guards file.pcd   also write the guards (x y z label)\n");
  print_info("    -json file.json    also write a summary\n");
  print_info("    -png file.png      also write a picture: components in colours, guards as\n"
             "                       ringed markers, four views (software rendering, no display)\n");
  print_info("    -quiet             no progress on stderr\n");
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

} // namespace

int
main(int argc, char** argv)
{
  // Messages in the order they happen, also when stdout is a file or a pipe.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  kProgressToTerminal = ::isatty(2) == 1;
  if (argc < 2 || find_switch(argc, argv, "-h") || find_switch(argc, argv, "--help")) {
    printHelp(argv[0]);
    return argc < 2 ? 1 : 0;
  }
  std::vector<std::string> files;
  if (!pcl_astar::tools::splitArguments(
          argc, argv,
          {"-epsilon", "-epsilon-rule", "-expand", "-c", "-coverage", "-seed", "-threads", "-dim",
           "-lb-samples", "-guards", "-json", "-leaf", "-pull", "-png", "-normals", "-normal-k",
           "-voxel", "-max-points", "-viewpoint"},
          {"-tree", "-quiet"}, files))
    return 1;
  if (files.empty() || files.size() > 2) {
    print_error("Need one input file and at most one output file, got %zu file arguments.\n",
                files.size());
    return 1;
  }
  const std::string input = files[0];
  std::string output = files.size() > 1 ? files[1] : "";
  if (output.empty()) {
    const auto dot = input.find_last_of('.');
    const auto slash = input.find_last_of('/');
    output = (dot != std::string::npos && (slash == std::string::npos || dot > slash)
                  ? input.substr(0, dot)
                  : input) +
             "_astar.pcd";
  }
  if (pcl_astar::io::lowerExtension(output) != "pcd") {
    print_error("The output %s must be a .pcd file.\n", output.c_str());
    return 1;
  }
  const bool quiet = find_switch(argc, argv, "-quiet");

  // ---- options, each checked with a message naming it ----
  double eps_deg = NAN, c = 1000.0, coverage = 1.0;
  long long seed = 1, threads = 0, lb = 200, leaf = 16;
  const std::string eps_s = stringArg(argc, argv, "-epsilon", "auto");
  const bool auto_eps = eps_s == "auto";
  if (!auto_eps && !parseDouble(argc, argv, "-epsilon", eps_deg)) {
    print_error("-epsilon needs a number of degrees (or 'auto').\n");
    return 1;
  }
  if (!auto_eps && (!std::isfinite(eps_deg) || !(eps_deg > 0.0) || !(eps_deg <= 90.0))) {
    print_error("-epsilon %g is outside (0, 90] degrees.\n", eps_deg);
    return 1;
  }
  if (!auto_eps && eps_deg * M_PI / 180.0 < pcl_astar::core::BucketGrid<2>::minimumEpsilon()) {
    print_error("-epsilon %g degrees is too small: its bucket grid would not fit in memory "
                "(at least %g degrees in 2D, %g in 3D).\n",
                eps_deg, pcl_astar::core::BucketGrid<2>::minimumEpsilon() * 180.0 / M_PI,
                pcl_astar::core::BucketGrid<3>::minimumEpsilon() * 180.0 / M_PI);
    return 1;
  }
  const std::string rule_s = stringArg(argc, argv, "-epsilon-rule", "robust");
  if (rule_s != "robust" && rule_s != "paper") {
    print_error("-epsilon-rule must be robust or paper, got '%s'.\n", rule_s.c_str());
    return 1;
  }
  if (!auto_eps && find_argument(argc, argv, "-epsilon-rule") >= 0) {
    print_error("-epsilon-rule chooses how epsilon is estimated; with a fixed -epsilon %s it "
                "would be ignored: give one of them.\n",
                eps_s.c_str());
    return 1;
  }
  const std::string expand_s = stringArg(argc, argv, "-expand", "limited");
  pcl_astar::core::Expansion expansion;
  if (expand_s == "none")
    expansion = pcl_astar::core::Expansion::None;
  else if (expand_s == "limited")
    expansion = pcl_astar::core::Expansion::Limited;
  else if (expand_s == "full")
    expansion = pcl_astar::core::Expansion::Full;
  else {
    print_error("-expand must be none, limited or full, got '%s'.\n", expand_s.c_str());
    return 1;
  }
  if (!parseDouble(argc, argv, "-c", c) || !std::isfinite(c) || !(c > 0.0)) {
    print_error("-c must be a positive number.\n");
    return 1;
  }
  if (!parseDouble(argc, argv, "-coverage", coverage) || !std::isfinite(coverage) ||
      !(coverage > 0.0) || !(coverage <= 1.0)) {
    print_error("-coverage must be in (0, 1].\n");
    return 1;
  }
  if (!parseInteger(argc, argv, "-seed", seed) || seed < 0) {
    print_error("-seed must be a non-negative whole number.\n");
    return 1;
  }
  if (!parseInteger(argc, argv, "-threads", threads) || threads < 0 || threads > 256) {
    print_error("-threads must be a whole number in [0, 256] (0 = all cores).\n");
    return 1;
  }
  if (!parseInteger(argc, argv, "-lb-samples", lb) || lb < 0) {
    print_error("-lb-samples must be a non-negative whole number.\n");
    return 1;
  }
  if (!parseInteger(argc, argv, "-leaf", leaf) || leaf < 1) {
    print_error("-leaf must be a whole number of at least 1.\n");
    return 1;
  }
  double pull = 0.2;
  if (!parseDouble(argc, argv, "-pull", pull) || !std::isfinite(pull) || pull < 0.0 || pull >= 1.0) {
    print_error("-pull must be in [0, 1).\n");
    return 1;
  }
  std::string normals_s = stringArg(argc, argv, "-normals", "auto");
  if (normals_s != "auto" && normals_s != "keep" && normals_s != "flip" &&
      normals_s != "orient" && normals_s != "estimate" && normals_s != "viewpoint") {
    print_error("-normals must be keep, flip, orient, estimate or viewpoint, got '%s'.\n",
                normals_s.c_str());
    return 1;
  }
  const bool given_viewpoint = find_argument(argc, argv, "-viewpoint") >= 0;
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();
  if (given_viewpoint) {
    double vx = NAN, vy = NAN, vz = NAN;
    if (parse_3x_arguments(argc, argv, "-viewpoint", vx, vy, vz) < 0 || !std::isfinite(vx) ||
        !std::isfinite(vy) || !std::isfinite(vz)) {
      print_error("-viewpoint needs three finite numbers separated by commas (x,y,z).\n");
      return 1;
    }
    viewpoint = Eigen::Vector3f(static_cast<float>(vx), static_cast<float>(vy),
                                static_cast<float>(vz));
    if (normals_s != "viewpoint" && normals_s != "auto") {
      print_error("-viewpoint applies to -normals viewpoint only, not to -normals %s.\n",
                  normals_s.c_str());
      return 1;
    }
  }
  long long normal_k = 16;
  if (!parseInteger(argc, argv, "-normal-k", normal_k) || normal_k < 3 || normal_k > 1000) {
    print_error("-normal-k must be a whole number in [3, 1000].\n");
    return 1;
  }
  double voxel = 0.0;
  if (!parseDouble(argc, argv, "-voxel", voxel) || !std::isfinite(voxel) || !(voxel >= 0.0)) {
    print_error("-voxel must be a finite size >= 0 (0 = off).\n");
    return 1;
  }
  long long max_points = 0;
  if (!parseInteger(argc, argv, "-max-points", max_points) || max_points < 0 ||
      (max_points > 0 && max_points < 100)) {
    print_error("-max-points must be 0 (off) or a whole number of at least 100.\n");
    return 1;
  }
  if (voxel > 0.0 && max_points > 0) {
    print_error("-voxel and -max-points both choose the subsample: give one of them.\n");
    return 1;
  }
  const std::string dim_s = stringArg(argc, argv, "-dim", "auto");
  if (dim_s != "auto" && dim_s != "2" && dim_s != "3") {
    print_error("-dim must be 2, 3 or auto, got '%s'.\n", dim_s.c_str());
    return 1;
  }
  const std::string guards_path = stringArg(argc, argv, "-guards", "");
  const std::string json_path = stringArg(argc, argv, "-json", "");
  const std::string png_path = stringArg(argc, argv, "-png", "");
  if (!png_path.empty() && pcl_astar::io::lowerExtension(png_path) != "png") {
    print_error("-png %s must be a .png file.\n", png_path.c_str());
    return 1;
  }
  if (!guards_path.empty() && pcl_astar::io::lowerExtension(guards_path) != "pcd") {
    print_error("-guards %s must be a .pcd file.\n", guards_path.c_str());
    return 1;
  }

  // ---- outputs: checked before any work, written whole or not at all ----
  pcl_astar::tools::OutputSet outputs;
  const std::size_t out_cloud = outputs.add("the output", output);
  constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  const std::size_t out_guards = guards_path.empty() ? kNone : outputs.add("-guards", guards_path);
  const std::size_t out_json = json_path.empty() ? kNone : outputs.add("-json", json_path);
  const std::size_t out_png = png_path.empty() ? kNone : outputs.add("-png", png_path);
  if (!outputs.prepare({input}))
    return 1;

  // ---- load ----
  TicToc tt;
  tt.tic();
  const std::string ext = pcl_astar::io::lowerExtension(input);
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
  std::string source_kind = "cloud";
  std::string normal_source; // where the normals of the input came from
  bool has_normals = true;
  bool organized = false;
  pcl::PCLPointCloud2 blob; // a cloud input as read: its layout and fields go to the output
  Eigen::Vector4f sensor_origin = Eigen::Vector4f::Zero();
  Eigen::Quaternionf sensor_orientation = Eigen::Quaternionf::Identity();
  try {
    if (ext != "pcd" && ext != "ply" && ext != "obj") {
      print_error("Unknown input extension '%s' of %s: expected .pcd, .ply or .obj.\n", ext.c_str(),
                  input.c_str());
      return 1;
    }
    if (!pcl_astar::io::checkInputFile(input))
      return 1;
    bool is_mesh = ext == "obj";
    if (ext == "ply") {
      // A PLY with faces is a mesh; without, a cloud that must carry normals.
      long long faces = 0;
      std::string why;
      if (!pcl_astar::io::validatePlyHeader(input, why, &faces)) {
        print_error("Cannot parse %s as a PLY file (truncated or malformed): %s.\n",
                    input.c_str(), why.c_str());
        return 1;
      }
      is_mesh = faces > 0;
    }
    if (is_mesh) {
      pcl_astar::MeshReport report;
      std::string error;
      if (!pcl_astar::io::loadMeshAsPoints(input, ext, *cloud, report, error)) {
        print_error("Cannot use %s as a mesh: %s.\n", input.c_str(), error.c_str());
        return 1;
      }
      source_kind = "mesh";
      has_normals = report.normals != pcl_astar::MeshReport::Normals::None;
      normal_source = report.normals == pcl_astar::MeshReport::Normals::Faces
                          ? "faces (area-weighted, by the winding)"
                          : has_normals ? "the file's vertex normals" : "none";
      if (report.normals == pcl_astar::MeshReport::Normals::File)
        print_info("Using the vertex normals stored in %s (not normals from the faces).\n",
                   input.c_str());
      else if (!has_normals)
        print_info("%s has no faces and no normals: its vertices are taken as a cloud.\n",
                   input.c_str());
      if (report.degenerate_faces > 0)
        print_warn("%zu degenerate faces (zero area or fewer than 3 vertices) ignored.\n",
                   report.degenerate_faces);
      if (report.isolated_vertices > 0)
        print_warn("%zu vertices are in no face and have no normal; they are left out.\n",
                   report.isolated_vertices);
    }
    else {
      if (!pcl_astar::io::loadCloud(input, blob, &sensor_origin, &sensor_orientation))
        return 1;
      organized = blob.height > 1;
      const int normal_fields = pcl_astar::io::normalFieldCount(blob);
      if (normal_fields != 0 && normal_fields != 3) {
        print_error("Input %s has only %d of the fields normal_x normal_y normal_z: give all "
                    "three, or none to have them estimated.\n",
                    input.c_str(), normal_fields);
        return 1;
      }
      has_normals = normal_fields == 3;
      normal_source = has_normals ? "the file's normal fields" : "none";
      if (!pcl_astar::io::checkFields(blob, input, has_normals))
        return 1;
      if (has_normals)
        pcl_astar::io::fromBlob(blob, *cloud);
      else
        pcl_astar::io::fromBlobPositionsOnly(blob, *cloud);
    }
  }
  catch (const std::exception& e) {
    print_error("Cannot read %s: %s\n", input.c_str(), e.what());
    return 1;
  }
  const double seconds_load = tt.toc() / 1000.0;
  print_info("Loaded %s (%s): %zu points in %.3f s\n", input.c_str(), source_kind.c_str(),
             cloud->size(), seconds_load);
  if (cloud->empty()) {
    print_error("The input %s has no points.\n", input.c_str());
    return 1;
  }

  if (!has_normals && normals_s != "auto" && normals_s != "estimate" && normals_s != "viewpoint") {
    print_error("Input %s has no normals (normal_x normal_y normal_z), so -normals %s cannot "
                "apply: use -normals estimate (the default without normals) or viewpoint.\n",
                input.c_str(), normals_s.c_str());
    return 1;
  }
  const bool auto_normals = normals_s == "auto";
  const bool pose_given = !pcl_astar::isDefaultSensorPose(sensor_origin, sensor_orientation);
  if (!given_viewpoint)
    viewpoint = sensor_origin.head<3>();
  std::string normal_reason = auto_normals ? "default" : "-normals " + normals_s;
  if (auto_normals) {
    if (given_viewpoint) {
      normals_s = "viewpoint";
      normal_reason = "-viewpoint given";
    }
    else if (has_normals)
      normals_s = "keep";
    else if (organized || pose_given) {
      normals_s = "viewpoint";
      normal_reason = organized ? "an organized cloud: one view from its sensor"
                                : "the cloud's VIEWPOINT is set: one view from there";
    }
    else
      normals_s = "estimate";
    if (!has_normals)
      print_info("%s has no normals: estimating them (PCA over %lld neighbours) and %s.\n",
                 input.c_str(), normal_k,
                 normals_s == "viewpoint"
                     ? ("turning them toward the sensor at " + pointText(viewpoint) + " (" +
                        normal_reason + ")")
                           .c_str()
                     : "orienting them outward");
  }
  if (normals_s == "flip") {
    for (auto& p : *cloud) {
      p.normal_x = -p.normal_x;
      p.normal_y = -p.normal_y;
      p.normal_z = -p.normal_z;
    }
    print_info("Normals flipped (-normals flip).\n");
  }
  const bool estimating = normals_s == "estimate" || (normals_s == "viewpoint" && !has_normals);

  // ---- estimation needs distinct points ----
  if (estimating) {
    const pcl::PointNormal* first = nullptr;
    bool distinct = false;
    std::size_t finite = 0;
    for (const auto& p : *cloud) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        continue;
      ++finite;
      if (!first)
        first = &p;
      else if (p.x != first->x || p.y != first->y || p.z != first->z)
        distinct = true;
    }
    if (!distinct && finite > 0) {
      print_error("All %zu finite points of %s are at one position: no normal can be estimated "
                  "(a normal needs at least 3 distinct, non-collinear neighbours).\n",
                  finite, input.c_str());
      return 1;
    }
  }

  // ---- dimension ----
  int dim = dim_s == "2" ? 2 : 3;
  if (dim_s == "auto") {
    bool planar = true;
    float z0 = 0.f;
    for (const auto& p : *cloud)
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
        z0 = p.z;
        break;
      }
    for (const auto& p : *cloud)
      if (std::isfinite(p.z) && (p.z != z0 || (!estimating && std::abs(p.normal_z) > 1e-6f))) {
        planar = false;
        break;
      }
    if (planar) {
      dim = 2;
      print_info("All points have z = %g%s: decomposing in 2D (-dim 3 to override).\n", z0,
                 estimating ? "" : " and normals in the xy plane");
    }
  }
  if (!auto_eps && dim == 3 &&
      eps_deg * M_PI / 180.0 < pcl_astar::core::BucketGrid<3>::minimumEpsilon()) {
    const pcl_astar::core::BucketGrid<2> probe(eps_deg * M_PI / 180.0);
    print_error("-epsilon %g degrees is too small for a 3D cloud: %.0f MiB of bucket minima per "
                "query, more than the limit of 256 MiB; use at least %g degrees.\n",
                eps_deg,
                std::pow(static_cast<double>(probe.cellsPerAxis()), 2) * 6 * 8 / 1048576.0,
                pcl_astar::core::BucketGrid<3>::minimumEpsilon() * 180.0 / M_PI);
    return 1;
  }
  if (estimating && dim == 2) {
    print_error("Normals cannot be estimated for a 2D (planar) cloud: give 2D outward normals "
                "(normal_x normal_y), or use -dim 3 for a curved 3D surface.\n");
    return 1;
  }

  // ---- given normals that look inward: never decomposed as they are ----
  if (normals_s == "keep") {
    const pcl_astar::CloudArrays arrays = pcl_astar::toCloudArrays(*cloud, *cloud, nullptr, dim);
    const double score = pcl_astar::orientationScore(arrays);
    if (score < pcl_astar::kInwardScore) {
      if (!auto_normals) {
        print_error("The normals of %s look inward (orientation score %.2f; outward normals of "
                    "closed shapes score +0.3 to +0.85): the method needs outward normals. Use "
                    "-normals flip (all reversed), orient (made consistent and outward) or "
                    "viewpoint (toward the sensor, for a single view).\n",
                    input.c_str(), score);
        return 1;
      }
      for (auto& p : *cloud) {
        p.normal_x = -p.normal_x;
        p.normal_y = -p.normal_y;
        p.normal_z = -p.normal_z;
      }
      normals_s = "flip";
      normal_reason = "the given normals looked inward (orientation score " +
                      std::to_string(score).substr(0, 5) + ")";
      print_info("The given normals look inward (orientation score %.2f): all flipped. Give "
                 "-normals keep to refuse such normals, or -normals orient to have their signs "
                 "recomputed.\n",
                 score);
    }
  }

  // ---- subsample (-voxel / -max-points) ----
  pcl::PointCloud<pcl::PointNormal>::Ptr work = cloud;
  if (voxel > 0.0 || (max_points > 0 && cloud->size() > static_cast<std::size_t>(max_points))) {
    tt.tic();
    pcl::StarSubsample<pcl::PointNormal> sub;
    sub.setInputCloud(cloud);
    sub.setVoxelSize(voxel);
    sub.setMaxPoints(static_cast<std::size_t>(max_points));
    sub.setSeed(static_cast<std::uint64_t>(seed));
    pcl::Indices keep;
    sub.filter(keep);
    if (!sub.getError().empty()) {
      print_error("-%s\n", sub.getError().c_str());
      return 1;
    }
    work.reset(new pcl::PointCloud<pcl::PointNormal>);
    work->reserve(keep.size());
    for (const auto i : keep)
      work->push_back((*cloud)[static_cast<std::size_t>(i)]);
    print_info("Decomposing a subsample of %zu of the %zu points (%s), in %.3f s; every "
               "point is labelled afterwards.\n",
               work->size(), cloud->size(),
               voxel > 0.0 ? ("one per voxel of " + std::to_string(voxel)).c_str()
                           : "-max-points",
               tt.toc() / 1000.0);
    if (work->size() < 10) {
      print_error("The subsample has only %zu points: use a smaller -voxel or a larger "
                  "-max-points.\n",
                  work->size());
      return 1;
    }
  }
  const bool subsampled = work != cloud;

  // ---- normals: estimate or orient ----
  pcl_astar::OrientationReport orientation;
  const bool orienting = estimating || normals_s == "orient";
  bool mst_ran = false; // the spanning-tree orientation ran (its report goes to the JSON)
  if (orienting) {
    tt.tic();
    const auto normals_start = std::chrono::steady_clock::now();
    auto phase = [quiet, normals_start](const char* name) {
      if (!quiet)
        std::fprintf(stderr, "[pcl_astar_decomp] normals: %s (at %.1f s)\n", name,
                     std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                                   normals_start)
                         .count());
    };
    mst_ran = !(dim == 3 && normals_s == "viewpoint");
    if (!mst_ran) {
      // PCL's own rule: PCA normals turned toward the sensor (no spanning-tree orientation).
      phase("estimating (PCA, toward the sensor)");
      pcl::NormalEstimationOMP<pcl::PointNormal, pcl::Normal> ne;
      ne.setInputCloud(work);
      ne.setKSearch(static_cast<int>(normal_k));
      ne.setNumberOfThreads(static_cast<unsigned>(threads));
      ne.setViewPoint(viewpoint[0], viewpoint[1], viewpoint[2]);
      pcl::PointCloud<pcl::Normal> normals;
      ne.compute(normals);
      orientation = pcl_astar::OrientationReport{};
      for (std::size_t i = 0; i < work->size(); ++i) {
        auto& p = (*work)[i];
        p.normal_x = normals[i].normal_x;
        p.normal_y = normals[i].normal_y;
        p.normal_z = normals[i].normal_z;
        if (std::isfinite(p.normal_x) && std::isfinite(p.normal_y) && std::isfinite(p.normal_z))
          ++orientation.points;
        else
          ++orientation.skipped;
      }
    }
    else if (dim == 3) {
      pcl::OutwardNormalEstimation<pcl::PointNormal, pcl::PointNormal> ne;
      ne.setInputCloud(work);
      ne.setKSearch(static_cast<int>(normal_k));
      ne.setNumberOfThreads(static_cast<int>(threads));
      ne.setProgressCallback(phase);
      if (!estimating) {
        pcl::PointCloud<pcl::Normal>::Ptr given(new pcl::PointCloud<pcl::Normal>);
        given->resize(work->size());
        for (std::size_t i = 0; i < work->size(); ++i)
          (*given)[i] = pcl::Normal((*work)[i].normal_x, (*work)[i].normal_y, (*work)[i].normal_z);
        ne.setInputNormals(given);
      }
      pcl::PointCloud<pcl::PointNormal> oriented;
      if (!ne.compute(oriented))
        return 1;
      if (!subsampled) {
        work.reset(new pcl::PointCloud<pcl::PointNormal>(oriented));
        cloud = work;
      }
      else
        work.reset(new pcl::PointCloud<pcl::PointNormal>(oriented));
      orientation = ne.getReport();
    }
    else {
      std::vector<float> pos(2 * work->size()), nrm(2 * work->size());
      for (std::size_t i = 0; i < work->size(); ++i) {
        pos[2 * i] = (*work)[i].x;
        pos[2 * i + 1] = (*work)[i].y;
        nrm[2 * i] = (*work)[i].normal_x;
        nrm[2 * i + 1] = (*work)[i].normal_y;
      }
      orientation = pcl_astar::orientNormals(pos, nrm, 2, {}, phase);
      for (std::size_t i = 0; i < work->size(); ++i) {
        (*work)[i].normal_x = nrm[2 * i];
        (*work)[i].normal_y = nrm[2 * i + 1];
      }
    }
    if (orientation.points == 0) {
      print_error("No normal could be %s for the %zu points of %s: a normal needs finite "
                  "points with at least 3 distinct, non-collinear neighbours (a single point, "
                  "duplicates of one point or points on a line have none).\n",
                  estimating ? "estimated" : "oriented", work->size(), input.c_str());
      return 1;
    }
    if (normals_s == "viewpoint")
      print_info("Normals estimated in %.3f s (PCA over %lld neighbours) for %zu points.\n",
                 tt.toc() / 1000.0, normal_k, orientation.points);
    else
      print_info("Normals %s in %.3f s: %s\n", estimating ? "estimated and oriented" : "oriented",
                 tt.toc() / 1000.0, orientation.summary().c_str());
    std::size_t non_finite = 0;
    for (const auto& p : *work)
      non_finite += !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z);
    if (orientation.skipped > non_finite) // non-finite points are reported by the decomposition
      print_warn("%zu points got no normal (too few distinct neighbours): they get label 0.\n",
                 orientation.skipped - non_finite);
    // (With the default rule on a 3D cloud, the warning waits for the single-view check below.)
    const bool view_check_follows = auto_normals && normals_s == "estimate" && dim == 3;
    if (!orientation.trustworthy() && normals_s != "viewpoint" && !view_check_follows)
      print_warn("The normal orientation is doubtful (see docs/normals.md: thin parts and "
                 "sparse sampling); check the result, or try a larger -normal-k.\n");
    if (subsampled) {
      tt.tic();
      pcl_astar::transferNormals(*work, *cloud,
                                 estimating ? pcl_astar::NormalTransfer::Copy
                                            : pcl_astar::NormalTransfer::SignOnly,
                                 static_cast<int>(threads));
      print_info("Normals carried to all %zu points from their nearest subsample point in "
                 "%.3f s.\n",
                 cloud->size(), tt.toc() / 1000.0);
    }
  }

  // ---- single views: normals toward the sensor ----
  pcl_astar::SingleViewEvidence view_evidence;
  bool view_checked = false;
  if (auto_normals && normals_s == "estimate" && dim == 3) {
    // Consistent normals that nearly all face the origin, one surface per direction: a single
    // view from there (PCL's scans without a VIEWPOINT). Its outward side faces the sensor, and
    // the few normals the orientation got wrong (noise, edges) would occlude the rest.
    view_evidence = pcl_astar::singleViewEvidence(*cloud, viewpoint);
    view_checked = true;
    if (view_evidence.singleView()) {
      normals_s = "viewpoint";
      normal_reason = "a single view from " + pointText(viewpoint) + ": " +
                      view_evidence.summary();
    }
    else if (!orientation.trustworthy())
      print_warn("The normal orientation is doubtful (see docs/normals.md: thin parts and "
                 "sparse sampling); check the result, or try a larger -normal-k.\n");
  }
  if (normals_s == "viewpoint") {
    const std::size_t flipped = pcl_astar::orientTowardViewpoint(*cloud, viewpoint);
    if (work != cloud)
      pcl_astar::orientTowardViewpoint(*work, viewpoint);
    print_info("Normals turned toward the sensor at (%g, %g, %g), %zu flipped (%s).\n",
               viewpoint[0], viewpoint[1], viewpoint[2], flipped, normal_reason.c_str());
    print_info("A single view is an open surface seen from one place: its components are the "
               "parts that one guard on the sensor's side sees whole, not parts of a closed "
               "shape. For a shape, register views from all sides first; for a large scene, "
               "-voxel makes it faster.\n");
  }

  // ---- decompose ----
  pcl::StarDecomposition<pcl::PointNormal> astar;
  std::vector<pcl::PointIndices> components;
  auto last = std::chrono::steady_clock::now();
  try {
    astar.setInputCloud(work);
    astar.setDimension(dim);
    if (auto_eps)
      astar.setAutomaticEpsilon(rule_s == "paper" ? pcl_astar::EpsilonRule::Paper
                                                  : pcl_astar::EpsilonRule::Robust);
    else
      astar.setEpsilon(eps_deg * M_PI / 180.0);
    astar.setExpansion(expansion);
    astar.setExpansionConstant(c);
    astar.setCoverage(coverage);
    astar.setSeed(static_cast<std::uint64_t>(seed));
    astar.setNumberOfThreads(static_cast<int>(threads));
    astar.setUseBoxTree(find_switch(argc, argv, "-tree"));
    astar.setLeafSize(static_cast<std::size_t>(leaf));
    astar.setLowerBoundSamples(static_cast<std::size_t>(lb));
    astar.setCandidatePull(pull);
    if (!quiet)
      astar.setProgressCallback([&last](std::size_t guards, double cov) {
        const auto now = std::chrono::steady_clock::now();
        // On a terminal one line redrawn 4 times a second; in a file a line every 2 s.
        if (now - last < std::chrono::milliseconds(kProgressToTerminal ? 250 : 2000) &&
            cov < 1.0)
          return;
        last = now;
        std::fprintf(stderr, "%s[pcl_astar_decomp] guards %zu, coverage %.2f%%%s",
                     kProgressToTerminal ? "\r" : "", guards, 100.0 * cov,
                     kProgressToTerminal ? "   " : "\n");
        std::fflush(stderr);
      });
    tt.tic();
    astar.extract(components);
    if (!quiet && kProgressToTerminal)
      std::fprintf(stderr, "\n");
  }
  catch (const std::exception& e) {
    print_error("%s\n", e.what());
    return 1;
  }
  const double seconds_total = tt.toc() / 1000.0;
  if (components.empty()) {
    print_error("The decomposition produced no component (see the messages above).%s\n",
                astar.getNumValidPoints() == 0 && has_normals && !estimating
                    ? " Every given normal is zero or not finite: -normals estimate computes "
                      "new ones from the positions."
                    : "");
    return 1;
  }
  const auto& stats = astar.getStatistics();
  const double eps = astar.getEpsilon();
  // (The library falls back to 2 degrees when there are too few points to estimate from.)
  const bool eps_fallback = auto_eps && astar.getNumValidPoints() < 5;
  print_info("epsilon %.4f deg%s, %zu guard%s, lower bound %zu%s, coverage %.2f%% of %zu valid "
             "point%s, %.3f s\n",
             eps * 180.0 / M_PI,
             eps_fallback ? " (fallback: too few points to estimate it)"
             : auto_eps   ? " (estimated)"
                          : "",
             components.size(), components.size() == 1 ? "" : "s", astar.getLowerBound(),
             coverage < 1.0 ? " (for full coverage)" : "", 100.0 * astar.getCoverageReached(),
             astar.getNumValidPoints(), astar.getNumValidPoints() == 1 ? "" : "s",
             seconds_total);
  if (astar.getNumInvalidPoints() > 0)
    print_warn("%zu points had a non-finite position or a zero normal: label 0.\n",
               astar.getNumInvalidPoints());

  // ---- label every input point (subsample mode) ----
  std::vector<std::uint32_t> labels;
  pcl::StarDecomposition<pcl::PointNormal>::LabelReport label_report;
  if (subsampled) {
    auto last_label = std::chrono::steady_clock::now();
    const bool ok = astar.labelCloud(
        cloud, nullptr, labels, &label_report, [&](std::size_t done, std::size_t all) {
          const auto now = std::chrono::steady_clock::now();
          if (quiet || (now - last_label < std::chrono::milliseconds(
                                               kProgressToTerminal ? 250 : 2000) &&
                        done < all))
            return;
          last_label = now;
          std::fprintf(stderr, "%s[pcl_astar_decomp] labelling all points: guard %zu of %zu%s",
                       kProgressToTerminal ? "\r" : "", done, all,
                       kProgressToTerminal ? "   " : "\n");
          if (done == all && kProgressToTerminal)
            std::fprintf(stderr, "\n");
          std::fflush(stderr);
        });
    if (!ok)
      return 1;
    print_info("Labelled all %zu points in %.3f s: %zu by the closest guard that sees them, %zu "
               "by their nearest labelled neighbour, %zu invalid (label 0).\n",
               cloud->size(), label_report.seconds, label_report.by_guard,
               label_report.fallback, label_report.invalid);
  }
  else
    labels = astar.getLabels();

  // ---- write ----
  try {
    pcl::PCDWriter writer;
    int written = -1;
    if (source_kind == "cloud") {
      // The input's layout, sensor pose and fields, with the normals used and the label.
      pcl::PCLPointCloud2 extra, merged;
      extra.width = blob.width;
      extra.height = blob.height;
      extra.is_dense = false;
      const char* names[] = {"normal_x", "normal_y", "normal_z", "label"};
      for (std::uint32_t k = 0; k < 4; ++k) {
        pcl::PCLPointField f;
        f.name = names[k];
        f.offset = 4 * k;
        f.datatype = k < 3 ? pcl::PCLPointField::FLOAT32 : pcl::PCLPointField::UINT32;
        f.count = 1;
        extra.fields.push_back(f);
      }
      extra.point_step = 16;
      extra.row_step = 16 * extra.width;
      extra.data.resize(16 * cloud->size());
      for (std::size_t i = 0; i < cloud->size(); ++i) {
        const auto& p = (*cloud)[i];
        const float n[3] = {p.normal_x, p.normal_y, p.normal_z};
        std::memcpy(&extra.data[16 * i], n, 12);
        std::memcpy(&extra.data[16 * i + 12], &labels[i], 4);
      }
      pcl_astar::io::mergeFields(blob, extra, merged);
      merged.is_dense = false;
      written = writer.writeBinary(outputs.tempPath(out_cloud), merged, sensor_origin,
                                   sensor_orientation);
    }
    else {
      pcl::PointCloud<pcl_astar_tool::PointNormalLabel> labelled;
      labelled.resize(cloud->size());
      for (std::size_t i = 0; i < cloud->size(); ++i) {
        auto& o = labelled[i];
        const auto& p = (*cloud)[i];
        o.x = p.x;
        o.y = p.y;
        o.z = p.z;
        o.normal_x = p.normal_x;
        o.normal_y = p.normal_y;
        o.normal_z = p.normal_z;
        o.label = labels[i];
      }
      labelled.width = static_cast<std::uint32_t>(labelled.size());
      labelled.height = 1;
      labelled.is_dense = false;
      written = writer.writeBinary(outputs.tempPath(out_cloud), labelled);
    }
    if (written < 0) {
      print_error("Failed to write %s.\n", output.c_str());
      return 1;
    }
    if (out_guards != kNone) {
      pcl::PointCloud<pcl::PointXYZL> guards;
      const auto g = astar.getGuards();
      for (std::size_t i = 0; i < g->size(); ++i) {
        pcl::PointXYZL q;
        q.x = (*g)[i].x;
        q.y = (*g)[i].y;
        q.z = (*g)[i].z;
        q.label = static_cast<std::uint32_t>(i + 1);
        guards.push_back(q);
      }
      if (writer.writeBinary(outputs.tempPath(out_guards), guards) < 0) {
        print_error("Failed to write %s.\n", guards_path.c_str());
        return 1;
      }
    }
    if (out_json != kNone) {
      std::ofstream js(outputs.tempPath(out_json));
      js << std::setprecision(10);
      const auto& est = astar.getEpsilonEstimate();
      js << "{\n"
         << "  \"input\": \"" << jsonEscape(input) << "\",\n"
         << "  \"input_kind\": \"" << source_kind << "\",\n"
         << "  \"output\": \"" << jsonEscape(output) << "\",\n"
         << "  \"points\": " << cloud->size() << ",\n"
         << "  \"valid_points\": " << astar.getNumValidPoints() << ",\n"
         << "  \"invalid_points\": " << astar.getNumInvalidPoints() << ",\n"
         << "  \"dimension\": " << dim << ",\n"
         << "  \"normals\": \"" << normals_s << "\",\n"
         << "  \"normal_rule_reason\": \"" << jsonEscape(normal_reason) << "\",\n"
         << "  \"normal_source\": \"" << jsonEscape(estimating ? "estimated" : normal_source)
         << "\",\n"
         << "  \"viewpoint\": "
         << (normals_s == "viewpoint" || view_checked
                 ? "[" + std::to_string(viewpoint[0]) + ", " + std::to_string(viewpoint[1]) +
                       ", " + std::to_string(viewpoint[2]) + "]"
                 : std::string("null"))
         << ",\n"
         << "  \"single_view_check\": "
         << (view_checked ? "{\"facing\": " + std::to_string(view_evidence.facing) +
                                ", \"behind\": " + std::to_string(view_evidence.behind) +
                                ", \"concentration\": " +
                                std::to_string(view_evidence.concentration) +
                                ", \"single_view\": " +
                                (view_evidence.singleView() ? "true" : "false") + "}"
                          : std::string("null"))
         << ",\n"
         << "  \"normal_orientation\": "
         << (mst_ran ? "{\"points\": " + std::to_string(orientation.points) +
                             ", \"parts\": " + std::to_string(orientation.components) +
                             ", \"flipped\": " + std::to_string(orientation.flipped) +
                             ", \"disagreement\": " + std::to_string(orientation.disagreement()) +
                             ", \"weakest_sign_vote\": " +
                             std::to_string(orientation.weakest_sign_vote) +
                             ", \"confidence\": " + std::to_string(orientation.confidence()) +
                             ", \"trustworthy\": " +
                             (orientation.trustworthy() ? "true" : "false") + "}"
                       : std::string("null"))
         << ",\n"
         << "  \"decomposed_points\": " << work->size() << ",\n"
         << "  \"subsample\": "
         << (subsampled ? "{\"voxel\": " + std::to_string(voxel) + ", \"max_points\": " +
                              std::to_string(max_points) + ", \"labelled_by_guard\": " +
                              std::to_string(label_report.by_guard) +
                              ", \"labelled_by_neighbour\": " +
                              std::to_string(label_report.fallback) + "}"
                        : std::string("null"))
         << ",\n"
         << "  \"orientation_score\": " << astar.getOrientationScore() << ",\n"
         << "  \"epsilon_radians\": " << eps << ",\n"
         << "  \"epsilon_degrees\": " << eps * 180.0 / M_PI << ",\n"
         << "  \"epsilon_estimated\": " << (auto_eps ? "true" : "false") << ",\n"
         << "  \"epsilon_rule\": \"" << (auto_eps ? rule_s : "fixed") << "\",\n"
         << "  \"epsilon_paper_literal_degrees\": "
         << (auto_eps && rule_s == "paper" && !eps_fallback
                 ? std::to_string(est.literal_max * 180.0 / M_PI)
                 : std::string("null"))
         << ",\n"
         << "  \"lower_bound_is_for\": \"full coverage\",\n"
         << "  \"guards\": " << components.size() << ",\n"
         << "  \"lower_bound\": " << astar.getLowerBound() << ",\n"
         << "  \"coverage\": " << astar.getCoverageReached() << ",\n"
         << "  \"covered_points\": " << stats.covered << ",\n"
         << "  \"unguardable_seeds\": " << stats.unguardable << ",\n"
         << "  \"parameters\": {\"expand\": \"" << expand_s << "\", \"c\": " << c
         << ", \"coverage\": " << coverage << ", \"seed\": " << seed << ", \"threads\": "
         << threads << ", \"box_tree\": " << (find_switch(argc, argv, "-tree") ? "true" : "false")
         << ", \"leaf\": " << leaf << ", \"pull\": " << pull << ", \"lower_bound_samples\": " << lb << "},\n"
         << "  \"seed\": " << seed << ",\n"
         << "  \"queries\": " << stats.queries << ",\n"
         << "  \"kernels\": " << stats.kernels << ",\n"
         << "  \"kernel_failures\": " << stats.kernel_failures << ",\n"
         << "  \"seconds\": {\"load\": " << seconds_load << ", \"epsilon\": "
         << astar.getEpsilonSeconds() << ", \"guards\": " << stats.seconds_guards
         << ", \"lower_bound\": " << stats.seconds_lower_bound << ", \"total\": "
         << seconds_total << "}\n"
         << "}\n";
      js.close();
      if (!js) {
        print_error("Failed to write %s.\n", json_path.c_str());
        return 1;
      }
    }
  }
  catch (const std::exception& e) {
    print_error("Failed to write the outputs: %s\n", e.what());
    return 1;
  }
  if (out_png != kNone) {
    std::vector<pcl_astar::tools::RenderPoint> pts;
    pts.reserve(cloud->size());
    for (std::size_t i = 0; i < cloud->size(); ++i) {
      const auto& p = (*cloud)[i];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        continue;
      const auto c = pcl_astar::labelColour(labels[i]);
      pts.push_back({p.x, p.y, p.z, p.normal_x, p.normal_y, p.normal_z, c[0], c[1], c[2]});
    }
    std::vector<pcl_astar::tools::RenderGuard> gs;
    const auto g = astar.getGuards();
    for (std::size_t i = 0; i < g->size(); ++i) {
      const auto c = pcl_astar::labelColour(static_cast<std::uint32_t>(i + 1));
      gs.push_back({(*g)[i].x, (*g)[i].y, (*g)[i].z, c[0], c[1], c[2]});
    }
    std::string error;
    if (!pcl_astar::tools::renderDecomposition(pts, gs).writePng(outputs.tempPath(out_png), error)) {
      print_error("Failed to write %s: %s\n", png_path.c_str(), error.c_str());
      return 1;
    }
  }
  if (!outputs.commitAll())
    return 1;
  print_info("Wrote %s%s%s%s\n", output.c_str(), out_guards != kNone ? (", " + guards_path).c_str() : "",
             out_json != kNone ? (", " + json_path).c_str() : "",
             out_png != kNone ? (", " + png_path).c_str() : "");
  return 0;
}
