/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * libFuzzer target: arbitrary bytes through pcl_astar_decomp's loading and decomposition path.
 * The first byte picks the format (PCD, PLY or OBJ); the rest is the file. A loaded cloud of at
 * most 4000 points is then decomposed (fixed epsilon, small lower-bound sample, one thread) and
 * its outputs checked for consistency. The points and normals go through the tool's input
 * policy first (pcl_astar::prepareInput): a cloud without normal fields gets them estimated
 * and oriented; a cloud with normals has them re-oriented on every other input (-normals
 * orient), else the automatic rule decides. An input the policy refuses (InputError) is a clean
 * refusal; any crash, sanitizer report or failed check is a finding.
 */
#include <pcl_astar/io/input.h>

#include <pcl_astar/prepare_input.h>
#include <pcl_astar/star_decomposition.h>

#include <pcl/console/print.h>
#include <pcl/conversions.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>
#include <unistd.h>

namespace {

void
check(bool ok, const char* what)
{
  if (!ok) {
    std::fprintf(stderr, "fuzz check failed: %s\n", what);
    std::abort();
  }
}

/** The bytes after the first written to a file of the format the first picks (PCD, PLY or
 * OBJ) and read by the tool's own loading path (pcl_astar_io's loadInput: a .ply is a mesh
 * when it has faces); false when it does not load. */
bool
loadBytes(const std::uint8_t* data, std::size_t size, pcl_astar::io::LoadedInput& input)
{
  static const char* exts[] = {"pcd", "ply", "obj"};
  const std::string ext = exts[data[0] % 3];
  const std::string path = "/tmp/pcl_astar_fuzz_" + std::to_string(::getpid()) + "." + ext;
  {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  const bool loaded = pcl_astar::io::loadInput(path, input);
  std::remove(path.c_str());
  return loaded;
}

/** What the tool's input policy must give for a cloud of \a points: a rule in effect, every
 * point kept, no subsample, and an orientation report that adds up. */
void
checkPrepared(const pcl_astar::PreparedInput& prepared, std::size_t points)
{
  check(prepared.normals != pcl_astar::NormalRule::Auto, "a rule in effect");
  check(prepared.cloud && prepared.cloud->size() == points, "every point kept");
  check(!prepared.subsampled(), "no subsample below max_points");
  if (prepared.mst_ran && prepared.dim == 3) {
    const auto& r = prepared.orientation;
    check(r.points + r.skipped + r.duplicates == points,
          "every point oriented, skipped or a duplicate of one");
    check(r.flipped <= r.points && r.disagreeing_edges <= r.edges, "report counts");
    check(r.confidence() >= 0.0 && r.confidence() <= 1.0, "confidence in [0, 1]");
  }
}

/** The decomposition of \a cloud in dimension \a dim (fixed epsilon, small lower-bound sample,
 * one thread), its outputs checked for consistency. */
void
decomposeAndCheck(const pcl::PointCloud<pcl::PointNormal>::Ptr& cloud, int dim)
{
  pcl::StarDecomposition<pcl::PointNormal> astar;
  astar.setInputCloud(cloud);
  astar.setDimension(dim);
  astar.setEpsilon(5.0 * M_PI / 180.0);
  astar.setNumberOfThreads(1);
  auto options = astar.getOptions();
  options.lower_bound_samples = 20;
  astar.setOptions(options);
  std::vector<pcl::PointIndices> comps;
  astar.extract(comps);
  if (comps.empty())
    return;
  const auto& labels = astar.getLabels();
  check(labels.size() == cloud->size(), "one label per point");
  std::size_t labelled = 0;
  for (const auto l : labels) {
    check(l <= comps.size(), "label in range");
    labelled += l > 0;
  }
  std::size_t members = 0;
  for (const auto& c : comps)
    members += c.indices.size();
  check(members == labelled, "components and labels agree");
  check(astar.getGuards()->size() == comps.size(), "one guard per component");
  check(astar.getCoverageReached() >= 0.0 && astar.getCoverageReached() <= 1.0, "coverage");
}

} // namespace

extern "C" int
LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  static bool quiet = [] {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    return true;
  }();
  (void)quiet;
  if (size < 1)
    return 0;
  pcl_astar::io::LoadedInput input;
  const bool loaded = loadBytes(data, size, input);
  const pcl::PointCloud<pcl::PointNormal>::Ptr cloud = input.points;
  if (!loaded || cloud->empty() || cloud->size() > 4000)
    return 0;
  pcl_astar::InputCloud in;
  in.points = cloud;
  in.has_normals = input.has_normals;
  in.organized = input.organized;
  in.origin = input.origin;
  in.orientation = input.orientation;
  pcl_astar::InputOptions policy;
  const bool orient = input.has_normals && !input.is_mesh && (data[0] / 3) % 2 == 1;
  policy.normals = !input.has_normals ? pcl_astar::NormalRule::Estimate
                   : orient           ? pcl_astar::NormalRule::Orient
                                      : pcl_astar::NormalRule::Auto;
  policy.threads = 1;
  pcl_astar::PreparedInput prepared;
  try {
    prepared = pcl_astar::prepareInput(in, policy);
  }
  catch (const pcl_astar::InputError&) {
    return 0; // refused with a message: not a finding
  }
  checkPrepared(prepared, cloud->size());
  decomposeAndCheck(prepared.cloud, prepared.dim);
  return 0;
}
