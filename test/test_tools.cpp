/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The command-line tools end to end: exit codes, messages, outputs written whole or not at all.
 */
#include "shapes.h"
#include "tool_runner.h"

#include <png.h>

#include <random>
#include <set>
#include <sys/stat.h>

using namespace pcl_astar_test;
namespace fs = std::filesystem;

namespace {

const std::string kVisible = PCL_ASTAR_VISIBLE_TOOL;
const std::string kSample = std::string(PCL_ASTAR_SOURCE_DIR) + "/data/box_set.pcd";

} // namespace

TEST_F(ToolTest, VisibleRunsOnTheBundledCloud)
{
  const auto r = runTool(kVisible, "'" + kSample + "' '" + path("out.pcd") + "' -vp 6,2,2 -epsilon 3");
  ASSERT_EQ(r.code, 0) << r.output;
  pcl::PointCloud<pcl::PointNormal> in, out;
  ASSERT_EQ(pcl::io::loadPCDFile(kSample, in), 0);
  ASSERT_EQ(pcl::io::loadPCDFile(path("out.pcd"), out), 0);
  EXPECT_GT(out.size(), 0u);
  EXPECT_LT(out.size(), in.size());
  // Every kept point faces the viewpoint's side (no back point is ever kept).
  for (const auto& p : out)
    EXPECT_GE(p.normal_x * (p.x - 6) + p.normal_y * (p.y - 2) + p.normal_z * (p.z - 2), 0.f);
  // Negative keeps the rest; the flat scan gives the same as the box tree.
  const auto neg = runTool(kVisible, "'" + kSample + "' '" + path("neg.pcd") + "' -vp 6,2,2 -epsilon 3 -negative");
  ASSERT_EQ(neg.code, 0) << neg.output;
  pcl::PointCloud<pcl::PointNormal> rest;
  ASSERT_EQ(pcl::io::loadPCDFile(path("neg.pcd"), rest), 0);
  EXPECT_EQ(out.size() + rest.size(), in.size());
  const auto flat = runTool(kVisible, "'" + kSample + "' '" + path("flat.pcd") + "' -vp 6,2,2 -epsilon 3 -tree");
  ASSERT_EQ(flat.code, 0) << flat.output;
  pcl::PointCloud<pcl::PointNormal> same;
  ASSERT_EQ(pcl::io::loadPCDFile(path("flat.pcd"), same), 0);
  ASSERT_EQ(same.size(), out.size());
  for (std::size_t i = 0; i < out.size(); ++i)
    EXPECT_EQ(same[i].x, out[i].x);
  // From near the centre of the central cube (whose arms are all seen from it) every point is
  // kept. (Not from the centre itself: it lies in the plane of one arm's top face, which it sees
  // edge-on, and so not at all.)
  const auto all = runTool(kVisible, "'" + kSample + "' '" + path("all.pcd") + "' -vp 2,2,1.5");
  ASSERT_EQ(all.code, 0) << all.output;
  pcl::PointCloud<pcl::PointNormal> everything;
  ASSERT_EQ(pcl::io::loadPCDFile(path("all.pcd"), everything), 0);
  EXPECT_EQ(everything.size(), in.size());
  EXPECT_NE(all.output.find("disc visibility"), std::string::npos) << all.output; // the default
  // The epsilon model with its epsilon estimated from the data sees everything there too.
  const auto eps = runTool(kVisible, "'" + kSample + "' '" + path("eps.pcd") + "' -vp 2,2,1.5 -model epsilon");
  ASSERT_EQ(eps.code, 0) << eps.output;
  EXPECT_NE(eps.output.find("(estimated)"), std::string::npos) << eps.output;
  pcl::PointCloud<pcl::PointNormal> eps_out;
  ASSERT_EQ(pcl::io::loadPCDFile(path("eps.pcd"), eps_out), 0);
  EXPECT_EQ(eps_out.size(), in.size());
}

TEST_F(ToolTest, VisibleRejectsBadArguments)
{
  struct Case {
    std::string args, message;
  };
  const std::string in = "'" + kSample + "' ";
  const std::string out = "'" + path("out.pcd") + "'";
  const Case cases[] = {
      {in + out, "-vp"},
      {in + out + " -vp 1,2", "-vp"},
      {in + out + " -vp nan,0,0", "not finite"},
      {in + out + " -vp 2,2,2 -epsilon 0", "outside (0, 90]"},
      {in + out + " -vp 2,2,2 -epsilon 91", "outside (0, 90]"},
      {in + out + " -vp 2,2,2 -epsilon -3", "outside (0, 90]"},
      {in + out + " -vp 2,2,2 -epsilon abc", "-epsilon"},
      {in + out + " -vp 2,2,2 -model foo", "-model must be disc or epsilon"},
      {in + out + " -vp 2,2,2 -model disc -epsilon 3", "give one of them"},
      {in + out + " -vp 2,2,2 -model epsilon -disc-scale 1", "-model disc only"},
      {in + out + " -vp 2,2,2 -disc-scale 0", "positive number"},
      {in + out + " -vp 2,2,2 -near-front -3", "-near-front needs a number >= 0"},
      {in + out + " -vp 2,2,2 -epsilon 2 -near-front 10", "-near-front applies to -model disc only"},
      {in + out + " -vp 2,2,2 -subpixel maybe", "-subpixel must be on or off, got 'maybe'"},
      {in + out + " -vp 2,2,2 -epsilon 2 -subpixel off", "-subpixel applies to -model disc only"},
      {in + out + " -vp 2,2,2 -epsilon 0.01", "too small"},
      {in + out + " -vp 2,2,2 -leaf 0", "at least 1"},
      {in + out + " -vp 2,2,2 -bogus", "Unknown option"},
      {in + out + " -vp 2,2,2 -flat -tree", "one of -flat and -tree"},
      {in + " -vp 2,2,2", "exactly one input and one output"},
      {in + "'" + path("out.txt") + "' -vp 2,2,2", "must be a .pcd"},
      {"'" + path("missing.pcd") + "' " + out + " -vp 0,0,0", "Cannot open"},
      {"'" + path("cloud.xyz") + "' " + out + " -vp 0,0,0", "Unknown input extension"},
      {in + "'" + path("no_such_dir/out.pcd") + "' -vp 2,2,2", "Cannot write output"},
  };
  for (const auto& c : cases) {
    const auto r = runTool(kVisible, c.args);
    EXPECT_NE(r.code, 0) << c.args;
    EXPECT_NE(r.output.find(c.message), std::string::npos)
        << "args: " << c.args << "\nexpected message containing: " << c.message
        << "\ngot: " << r.output;
  }
  expectOnlyFiles({});
}

TEST_F(ToolTest, VisibleAcceptsOptionsAtTheirLimits)
{
  for (const char* o : {"-epsilon 90", "-epsilon 0.04", "-leaf 1", "-leaf 100000", "-flat", "-tree",
                        "-negative"}) {
    const auto r = runTool(kVisible, "'" + kSample + "' '" + path("out.pcd") + "' -vp 2,2,2 " + o);
    EXPECT_EQ(r.code, 0) << o << "\n" << r.output;
    EXPECT_NE(r.output.find("kept"), std::string::npos) << o;
  }
}

TEST_F(ToolTest, VisibleRejectsBadFiles)
{
  // A cloud without normals.
  pcl::PointCloud<pcl::PointXYZ> xyz;
  xyz.push_back(pcl::PointXYZ(0, 0, 0));
  xyz.push_back(pcl::PointXYZ(1, 0, 0));
  pcl::io::savePCDFileBinary(path("xyz.pcd"), xyz);
  auto r = runTool(kVisible, "'" + path("xyz.pcd") + "' '" + path("out.pcd") + "' -vp 0,0,0");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("no 'normal_x' field"), std::string::npos) << r.output;
  // A truncated PCD.
  {
    std::ifstream src(kSample, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(src)), std::istreambuf_iterator<char>());
    std::ofstream(path("cut.pcd"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  r = runTool(kVisible, "'" + path("cut.pcd") + "' '" + path("out.pcd") + "' -vp 0,0,0");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("Cannot parse"), std::string::npos) << r.output;
  // Garbage and empty files.
  std::ofstream(path("junk.ply")) << "this is not a ply file\n";
  r = runTool(kVisible, "'" + path("junk.ply") + "' '" + path("out.pcd") + "' -vp 0,0,0");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("Cannot parse"), std::string::npos) << r.output;
  std::ofstream(path("empty.pcd")).close();
  r = runTool(kVisible, "'" + path("empty.pcd") + "' '" + path("out.pcd") + "' -vp 0,0,0");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("is empty"), std::string::npos) << r.output;
  expectOnlyFiles({"xyz.pcd", "cut.pcd", "junk.ply", "empty.pcd"});
}

TEST_F(ToolTest, VisibleCountsInvalidPointsAndAcceptsUppercaseExtensions)
{
  pcl::PointCloud<pcl::PointNormal> cloud;
  ASSERT_EQ(pcl::io::loadPCDFile(kSample, cloud), 0);
  cloud[0].x = std::numeric_limits<float>::quiet_NaN();
  cloud[1].normal_x = cloud[1].normal_y = cloud[1].normal_z = 0.f;
  cloud.is_dense = false;
  pcl::io::savePCDFileBinary(path("bad.PCD"), cloud);
  const auto r = runTool(kVisible, "'" + path("bad.PCD") + "' '" + path("out.pcd") + "' -vp 2,2,1.5");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("2 points had a non-finite position"), std::string::npos) << r.output;
  pcl::PointCloud<pcl::PointNormal> out;
  ASSERT_EQ(pcl::io::loadPCDFile(path("out.pcd"), out), 0);
  EXPECT_EQ(out.size(), cloud.size() - 2);
}

// ---------------------------------------------------------------------------------------------
// pcl_astar_decomp

namespace {

const std::string kDecomp = PCL_ASTAR_DECOMP_TOOL;

/** A minimal JSON syntax check (objects, arrays, strings, numbers, true/false/null). */
class JsonChecker {
public:
  explicit JsonChecker(const std::string& s) : s_(s) {}
  bool
  valid()
  {
    ws();
    if (!value())
      return false;
    ws();
    return i_ == s_.size();
  }

private:
  void
  ws()
  {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_])))
      ++i_;
  }
  bool
  literal(const char* w)
  {
    const std::string t(w);
    if (s_.compare(i_, t.size(), t) != 0)
      return false;
    i_ += t.size();
    return true;
  }
  bool
  string()
  {
    if (s_[i_] != '"')
      return false;
    for (++i_; i_ < s_.size(); ++i_) {
      if (s_[i_] == '\\')
        ++i_;
      else if (s_[i_] == '"') {
        ++i_;
        return true;
      }
    }
    return false;
  }
  bool
  number()
  {
    const char* start = s_.c_str() + i_;
    char* end = nullptr;
    std::strtod(start, &end);
    if (end == start)
      return false;
    i_ += static_cast<std::size_t>(end - start);
    return true;
  }
  bool
  value()
  {
    if (i_ >= s_.size())
      return false;
    const char c = s_[i_];
    if (c == '{' || c == '[') {
      const char close = c == '{' ? '}' : ']';
      ++i_;
      ws();
      if (i_ < s_.size() && s_[i_] == close) {
        ++i_;
        return true;
      }
      while (true) {
        ws();
        if (c == '{') {
          if (!string())
            return false;
          ws();
          if (i_ >= s_.size() || s_[i_++] != ':')
            return false;
          ws();
        }
        if (!value())
          return false;
        ws();
        if (i_ >= s_.size())
          return false;
        if (s_[i_] == ',') {
          ++i_;
          continue;
        }
        if (s_[i_] == close) {
          ++i_;
          return true;
        }
        return false;
      }
    }
    if (c == '"')
      return string();
    if (c == 't')
      return literal("true");
    if (c == 'f')
      return literal("false");
    if (c == 'n')
      return literal("null");
    return number();
  }
  const std::string& s_;
  std::size_t i_ = 0;
};

std::string
readAll(const std::string& path)
{
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/** A closed, outward-wound triangle mesh of the L of two boxes, as OBJ, with one extra
 * degenerate face (repeated vertex) and one zero-area face. */
void
writeLMeshObj(const std::string& path)
{
  // Unit cubes (corner c) glued into an L: cubes at (0,0,0), (1,0,0), (0,1,0); each cube
  // face not shared with another cube becomes two triangles, wound counter-clockwise seen
  // from outside.
  const int cubes[3][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  auto occupied = [&](int x, int y, int z) {
    for (const auto& c : cubes)
      if (c[0] == x && c[1] == y && c[2] == z)
        return true;
    return false;
  };
  std::ofstream out(path);
  int nv = 0;
  for (const auto& c : cubes)
    for (int axis = 0; axis < 3; ++axis)
      for (int s = 0; s < 2; ++s) {
        int nb[3] = {c[0], c[1], c[2]};
        nb[axis] += s ? 1 : -1;
        if (occupied(nb[0], nb[1], nb[2]))
          continue;
        // Face corners in the plane axis = c[axis] + s.
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        double q[4][3];
        const int order[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
        for (int k = 0; k < 4; ++k) {
          q[k][axis] = c[axis] + s;
          q[k][u] = c[u] + order[k][0];
          q[k][v] = c[v] + order[k][1];
        }
        for (const auto& p : q)
          out << "v " << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
        // (u, v, axis) is right-handed, so u-then-v is counter-clockwise seen from +axis.
        if (s)
          out << "f " << nv + 1 << ' ' << nv + 2 << ' ' << nv + 3 << "\nf " << nv + 1 << ' '
              << nv + 3 << ' ' << nv + 4 << '\n';
        else
          out << "f " << nv + 1 << ' ' << nv + 3 << ' ' << nv + 2 << "\nf " << nv + 1 << ' '
              << nv + 4 << ' ' << nv + 3 << '\n';
        nv += 4;
      }
  out << "f 1 1 2\n";       // repeated vertex
  out << "f 1 2 1\n";       // zero area
}

} // namespace

TEST_F(ToolTest, OpenMpThreadsWaitPassivelyUnlessTheUserSaysOtherwise)
{
  // Spinning idle threads made the default two threads slower than one on a machine where
  // another job held a core: the tools set OMP_WAIT_POLICY=passive before libgomp starts, and
  // keep a value the user gave. (libgomp prints its settings with OMP_DISPLAY_ENV. libgomp 12
  // shows an unset policy as PASSIVE too, so what tells them apart is the spin count: 0 only
  // when the policy was really passive, 300,000 when unset.)
  ::setenv("OMP_DISPLAY_ENV", "verbose", 1);
  ::unsetenv("OMP_WAIT_POLICY");
  ::unsetenv("GOMP_SPINCOUNT");
  auto r = runTool(kDecomp, "'" + kSample + "' '" + path("p.pcd") + "' -quiet");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("OMP_WAIT_POLICY = 'PASSIVE'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("GOMP_SPINCOUNT = '0'"), std::string::npos) << r.output;
  ::setenv("OMP_WAIT_POLICY", "active", 1);
  r = runTool(kVisible, "'" + kSample + "' '" + path("v.pcd") + "' -vp 2,2,2");
  ::unsetenv("OMP_WAIT_POLICY");
  ::unsetenv("OMP_DISPLAY_ENV");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("OMP_WAIT_POLICY = 'ACTIVE'"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("GOMP_SPINCOUNT = '0'"), std::string::npos) << r.output;
}

TEST_F(ToolTest, OutputsGetTheUsualPermissions)
{
  // Outputs are written to a private temporary file and moved into place: the result must
  // still be readable like any file the user creates (0666 less the umask), and an output that
  // replaces a file keeps that file's mode.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  const std::string out = path("perm.pcd"), json = path("perm.json");
  auto r = runTool(kDecomp, "'" + kSample + "' '" + out + "' -json '" + json + "' -quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  struct stat st;
  for (const auto& f : {out, json}) {
    ASSERT_EQ(::stat(f.c_str(), &st), 0) << f;
    EXPECT_EQ(st.st_mode & 0777, 0666 & ~mask) << f;
  }
  ASSERT_EQ(::chmod(out.c_str(), 0640), 0);
  r = runTool(kDecomp, "'" + kSample + "' '" + out + "' -quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  ASSERT_EQ(::stat(out.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
}

TEST_F(ToolTest, DecompRunsOnTheBundledCloud)
{
  const std::string out = path("out.pcd"), guards = path("guards.pcd"), json = path("s.json");
  const auto r = runTool(kDecomp, "'" + kSample + "' '" + out + "' -guards '" + guards +
                                      "' -json '" + json + "' -seed 3");
  ASSERT_EQ(r.code, 0) << r.output;
  pcl::PCLPointCloud2 blob;
  ASSERT_EQ(pcl::io::loadPCDFile(out, blob), 0);
  std::vector<std::string> names;
  for (const auto& f : blob.fields)
    names.push_back(f.name);
  for (const char* f : {"x", "y", "z", "normal_x", "normal_y", "normal_z", "label"})
    EXPECT_NE(std::find(names.begin(), names.end(), f), names.end()) << "missing field " << f;
  pcl::PointCloud<pcl::PointXYZL> labelled;
  ASSERT_EQ(pcl::io::loadPCDFile(out, labelled), 0);
  pcl::PointCloud<pcl::PointXYZL> g;
  ASSERT_EQ(pcl::io::loadPCDFile(guards, g), 0);
  ASSERT_GE(g.size(), 1u);
  for (const auto& p : labelled) {
    EXPECT_GE(p.label, 1u);
    EXPECT_LE(p.label, g.size());
  }
  for (std::size_t i = 0; i < g.size(); ++i)
    EXPECT_EQ(g[i].label, i + 1);
  const std::string js = readAll(json);
  EXPECT_TRUE(JsonChecker(js).valid()) << js;
  for (const char* key : {"\"input\"", "\"points\"", "\"epsilon_radians\"", "\"epsilon_degrees\"",
                          "\"guards\"", "\"lower_bound\"", "\"coverage\"", "\"parameters\"",
                          "\"seed\": 3", "\"seconds\""})
    EXPECT_NE(js.find(key), std::string::npos) << key;
  // Same seed, one or two threads: identical output bytes, and the same summary but for the
  // output's name, the thread count and the seconds (the counters too: queries, kernels).
  const auto r1 = runTool(kDecomp, "'" + kSample + "' '" + path("t1.pcd") + "' -seed 3 -threads 1 -quiet -json '" + path("t1.json") + "'");
  const auto r2 = runTool(kDecomp, "'" + kSample + "' '" + path("t2.pcd") + "' -seed 3 -threads 2 -quiet -json '" + path("t2.json") + "'");
  ASSERT_EQ(r1.code, 0) << r1.output;
  ASSERT_EQ(r2.code, 0) << r2.output;
  EXPECT_EQ(readAll(path("t1.pcd")), readAll(path("t2.pcd")));
  auto summary = [](const std::string& js) {
    std::istringstream in(js);
    std::string line, kept;
    while (std::getline(in, line))
      if (line.find("\"output\"") == std::string::npos && line.find("\"seconds\"") == std::string::npos &&
          line.find("\"parameters\"") == std::string::npos)
        kept += line + "\n";
    return kept;
  };
  const std::string j1 = readAll(path("t1.json")), j2 = readAll(path("t2.json"));
  EXPECT_NE(j1.find("\"queries\""), std::string::npos) << j1;
  EXPECT_EQ(summary(j1), summary(j2));
  EXPECT_NE(j2.find("\"threads\": 2"), std::string::npos) << j2;
}

TEST_F(ToolTest, DecompEstimatesNormalsAndLabelsEveryPointOfASubsample)
{
  const std::string comb = std::string(PCL_ASTAR_SOURCE_DIR) + "/data/comb.pcd";
  pcl::PointCloud<pcl::PointNormal> truth;
  ASSERT_EQ(pcl::io::loadPCDFile(comb, truth), 0);
  pcl::PointCloud<pcl::PointXYZ> xyz;
  for (const auto& p : truth)
    xyz.push_back(pcl::PointXYZ(p.x, p.y, p.z));
  pcl::io::savePCDFileBinary(path("xyz.pcd"), xyz);
  const std::string json = path("s.json");
  for (const std::string mode : {"-max-points 2000", "-voxel 0.05"}) {
    const auto r = runTool(kDecomp, "'" + path("xyz.pcd") + "' '" + path("out.pcd") + "' " +
                                        mode + " -json '" + json + "'");
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_NE(r.output.find("Decomposing a subsample of"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("labelling all points"), std::string::npos) << r.output; // progress
    pcl::PointCloud<pcl::PointNormal> out;
    pcl::PointCloud<pcl::PointXYZL> labelled;
    ASSERT_EQ(pcl::io::loadPCDFile(path("out.pcd"), out), 0);
    ASSERT_EQ(pcl::io::loadPCDFile(path("out.pcd"), labelled), 0);
    ASSERT_EQ(out.size(), truth.size());
    std::size_t outward = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
      EXPECT_EQ(out[i].x, truth[i].x); // every input point, in input order
      EXPECT_GE(labelled[i].label, 1u) << mode << ": point " << i << " unlabelled";
      outward += out[i].normal_x * truth[i].normal_x + out[i].normal_y * truth[i].normal_y +
                     out[i].normal_z * truth[i].normal_z > 0.f;
    }
    EXPECT_GE(static_cast<double>(outward) / out.size(), 0.99) << mode;
    const std::string js = readAll(json);
    EXPECT_TRUE(JsonChecker(js).valid()) << js;
    EXPECT_NE(js.find("\"labelled_by_guard\""), std::string::npos) << js;
    EXPECT_NE(js.find("\"trustworthy\": true"), std::string::npos) << js;
    if (mode == "-voxel 0.05") { // (it was printed as 0.050000)
      EXPECT_NE(js.find("\"voxel\": 0.05,"), std::string::npos) << js;
      EXPECT_NE(r.output.find("one per voxel of 0.05)"), std::string::npos) << r.output;
    }
  }
  // Same seed, one or two threads: identical bytes, with estimation and a subsample.
  const std::string base = "'" + path("xyz.pcd") + "' '";
  const auto r1 = runTool(kDecomp, base + path("t1.pcd") + "' -max-points 3000 -threads 1 -quiet");
  const auto r2 = runTool(kDecomp, base + path("t2.pcd") + "' -max-points 3000 -threads 2 -quiet");
  ASSERT_EQ(r1.code, 0) << r1.output;
  ASSERT_EQ(r2.code, 0) << r2.output;
  EXPECT_EQ(readAll(path("t1.pcd")), readAll(path("t2.pcd")));
}

TEST_F(ToolTest, DecompSubsamplesLargeCloudsByDefault)
{
  // 260,000 points on a sphere: above the default of 250,000 finite points, so a subsample is
  // decomposed and every point labelled after; with 20,000 of them not finite, the rest are
  // decomposed whole. Convex either way: one guard sees everything.
  const auto s = pcl_astar::test::sampleSphere(3, 260000, 1.0, 5);
  pcl::PointCloud<pcl::PointNormal> cloud;
  for (std::size_t i = 0; i < s.size(); ++i) {
    pcl::PointNormal q;
    q.x = s.pos[3 * i], q.y = s.pos[3 * i + 1], q.z = s.pos[3 * i + 2];
    q.normal_x = s.nrm[3 * i], q.normal_y = s.nrm[3 * i + 1], q.normal_z = s.nrm[3 * i + 2];
    cloud.push_back(q);
  }
  for (const bool holes : {false, true}) {
    if (holes)
      for (std::size_t i = 0; i < 20000; ++i)
        cloud[13 * i].x = std::numeric_limits<float>::quiet_NaN();
    pcl::io::savePCDFileBinary(path("sphere.pcd"), cloud);
    const auto r = runTool(kDecomp, "'" + path("sphere.pcd") + "' '" + path("out.pcd") +
                                        "' -json '" + path("s.json") + "'");
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_EQ(r.output.find("Decomposing a subsample of 250000 of the 260000 points (-max-points "
                            "250000 by default") != std::string::npos,
              !holes)
        << r.output;
    pcl::PointCloud<pcl::PointXYZL> labelled;
    ASSERT_EQ(pcl::io::loadPCDFile(path("out.pcd"), labelled), 0);
    ASSERT_EQ(labelled.size(), cloud.size());
    for (std::size_t i = 0; i < labelled.size(); ++i)
      ASSERT_EQ(labelled[i].label, std::isfinite(cloud[i].x) ? 1u : 0u) << "point " << i;
    const std::string js = readAll(path("s.json"));
    EXPECT_NE(js.find("\"guards\": 1,"), std::string::npos) << js;
    EXPECT_EQ(js.find("\"labelled_by_guard\": 260000") != std::string::npos, !holes) << js;
  }
}


TEST_F(ToolTest, DecompDefaultOutputNameAndMeshInput)
{
  const std::string mesh = path("l.obj");
  writeLMeshObj(mesh);
  const auto r = runTool(kDecomp, "'" + mesh + "' -json '" + path("l.json") + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("degenerate faces"), std::string::npos) << r.output;
  pcl::PointCloud<pcl::PointNormal> out;
  ASSERT_EQ(pcl::io::loadPCDFile(path("l_astar.pcd"), out), 0) << "default output name";
  // The L's vertices with area-weighted normals: every normal points out of the solid, so a
  // step along it leaves the three cubes and a step against it enters them.
  // (The mesh repeats the corners of every face, so a corner may carry one face's normal only:
  // the inward step may end on the boundary, hence closed cubes for it, open for the outward.)
  auto inside = [](double x, double y, double z, double tol) {
    auto in = [&](double cx, double cy, double cz) {
      return x > cx - tol && x < cx + 1 + tol && y > cy - tol && y < cy + 1 + tol &&
             z > cz - tol && z < cz + 1 + tol;
    };
    return in(0, 0, 0) || in(1, 0, 0) || in(0, 1, 0);
  };
  ASSERT_FALSE(out.empty());
  for (const auto& p : out) {
    EXPECT_NEAR(std::sqrt(p.normal_x * p.normal_x + p.normal_y * p.normal_y + p.normal_z * p.normal_z), 1.0, 1e-5);
    const double e = 0.01;
    EXPECT_FALSE(inside(p.x + e * p.normal_x, p.y + e * p.normal_y, p.z + e * p.normal_z, -1e-6));
    EXPECT_TRUE(inside(p.x - e * p.normal_x, p.y - e * p.normal_y, p.z - e * p.normal_z, 1e-6))
        << p.x << " " << p.y << " " << p.z;
  }
  const std::string js = readAll(path("l.json"));
  EXPECT_TRUE(JsonChecker(js).valid()) << js;
  EXPECT_NE(js.find("\"input_kind\": \"mesh\""), std::string::npos);
}

TEST_F(ToolTest, DecompRejectsBadInput)
{
  pcl::PointCloud<pcl::PointXYZ> xyz;
  for (int i = 0; i < 10; ++i)
    xyz.push_back(pcl::PointXYZ(static_cast<float>(i), 0, 0));
  pcl::io::savePCDFileBinary(path("xyz.pcd"), xyz);
  std::ofstream(path("faces_only.obj")) << "f 1 2 3\n";
  std::ofstream(path("bad_index.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n";
  std::ofstream(path("empty.pcd")).close();
  const std::string in = "'" + kSample + "' '" + path("out.pcd") + "'";
  struct Case {
    std::string args, message;
  };
  std::vector<Case> cases = {
      {"'" + path("xyz.pcd") + "' -normals keep", "has no normals"},
      {"'" + path("faces_only.obj") + "'", "faces but no vertices"},
      {"'" + path("bad_index.obj") + "'", "refers to vertex"},
      {"'" + path("empty.pcd") + "'", "is empty"},
      {"'" + path("missing.ply") + "'", "Cannot open"},
      {"'" + path("cloud.stl") + "'", "Unknown input extension"},
      {in + " -guards '" + path("g.txt") + "'", "must be a .pcd file"},
      {"'" + kSample + "' '" + path("nodir/out.pcd") + "'", "Cannot write output"},
      {in + " -json '" + path("nodir/s.json") + "'", "Cannot write output"},
  };
  // Options out of their range, on the bundled sample.
  const std::pair<const char*, const char*> options[] = {
      {"-coverage 0", "-coverage must be in (0, 1]"},
      {"-coverage 1.5", "-coverage must be in (0, 1]"},
      {"-coverage abc", "-coverage must be a number, got 'abc'"},
      {"-c 0", "-c must be a positive number"},
      {"-c -5", "-c must be a positive number"},
      {"-epsilon 0", "outside (0, 90]"},
      {"-epsilon 100", "outside (0, 90]"},
      {"-expand most", "-expand must be none, limited or full"},
      {"-epsilon-rule max", "-epsilon-rule must be robust or paper"},
      {"-threads -1", "-threads must be"},
      {"-seed 1.5", "-seed must be"},
      {"-dim 4", "-dim must be 2, 3 or auto"},
      {"-leaf 0", "-leaf must be"},
      {"-whatever", "Unknown option"},
  };
  for (const auto& [option, message] : options)
    cases.push_back({in + " " + option, message});
  for (const auto& c : cases) {
    const auto r = runTool(kDecomp, c.args + " -quiet");
    EXPECT_NE(r.code, 0) << c.args;
    EXPECT_NE(r.output.find(c.message), std::string::npos)
        << "args: " << c.args << "\nexpected: " << c.message << "\ngot: " << r.output;
  }
  expectOnlyFiles({"xyz.pcd", "faces_only.obj", "bad_index.obj", "empty.pcd"});
}

TEST_F(ToolTest, DecompDetects2DAndCoverage)
{
  // A planar cloud (z = 0, normals in the plane): decomposed in 2D, and partial coverage.
  pcl::PointCloud<pcl::PointNormal> ring;
  for (int i = 0; i < 2000; ++i) {
    const double a = 2.0 * M_PI * i / 2000.0;
    pcl::PointNormal p;
    p.x = static_cast<float>(std::cos(a));
    p.y = static_cast<float>(std::sin(a));
    p.z = 0.f;
    p.normal_x = p.x;
    p.normal_y = p.y;
    p.normal_z = 0.f;
    ring.push_back(p);
  }
  pcl::io::savePCDFileBinary(path("ring.pcd"), ring);
  const auto r = runTool(kDecomp, "'" + path("ring.pcd") + "' -json '" + path("r.json") + "' -coverage 0.9");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("decomposing in 2D"), std::string::npos) << r.output;
  const std::string js = readAll(path("r.json"));
  EXPECT_NE(js.find("\"dimension\": 2"), std::string::npos) << js;
  EXPECT_NE(js.find("\"guards\": 1,"), std::string::npos) << "a circle is convex: one guard\n" << js;
}

// ---------------------------------------------------------------------------------------------
// Pictures

namespace {

const std::string kRender = PCL_ASTAR_RENDER_TOOL;

/** Distinct colours of a PNG (0 when it cannot be read), and the fraction of pixels that are
 * not the white background. */
std::size_t
pngColours(const std::string& path, int& w, int& h, double* drawn = nullptr)
{
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str()))
    return 0;
  img.format = PNG_FORMAT_RGB;
  std::vector<unsigned char> buf(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, buf.data(), 0, nullptr))
    return 0;
  w = static_cast<int>(img.width);
  h = static_cast<int>(img.height);
  std::set<std::uint32_t> colours;
  std::size_t non_white = 0;
  for (std::size_t i = 0; i + 2 < buf.size(); i += 3) {
    const std::uint32_t c = std::uint32_t{buf[i]} << 16 | std::uint32_t{buf[i + 1]} << 8 | buf[i + 2];
    colours.insert(c);
    non_white += c != 0xffffffu;
  }
  if (drawn)
    *drawn = static_cast<double>(non_white) / static_cast<double>(buf.size() / 3);
  return colours.size();
}

} // namespace

TEST_F(ToolTest, PicturesShowTheComponents)
{
  const std::string comb = std::string(PCL_ASTAR_SOURCE_DIR) + "/data/comb.pcd";
  const auto r = runTool(kDecomp, "'" + comb + "' '" + path("c.pcd") + "' -guards '" +
                                      path("g.pcd") + "' -png '" + path("c.png") + "' -quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  int w = 0, h = 0;
  double drawn = 0.0;
  const std::size_t colours = pngColours(path("c.png"), w, h, &drawn);
  EXPECT_EQ(w, 960);
  EXPECT_EQ(h, 960);
  // Background, borders, markers, and three components in a few shades each (flat box faces).
  EXPECT_GE(colours, 12u) << "the picture has too few colours";
  EXPECT_GT(drawn, 0.05) << "the picture looks blank";
  // The render tool draws the same from the files.
  const auto rr = runTool(kRender, "'" + path("c.pcd") + "' '" + path("g.pcd") + "' '" +
                                       path("r.png") + "' -size 200");
  ASSERT_EQ(rr.code, 0) << rr.output;
  EXPECT_GE(pngColours(path("r.png"), w, h, &drawn), 12u);
  EXPECT_GT(drawn, 0.05);
  EXPECT_EQ(w, 400);
  // Bad arguments: clear errors, nothing written.
  const auto bad = runTool(kRender, "'" + path("c.pcd") + "' '" + path("x.jpg") + "'");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.output.find("must be a .png"), std::string::npos) << bad.output;
  const auto size = runTool(kRender, "'" + path("c.pcd") + "' '" + path("y.png") + "' -size 5");
  EXPECT_NE(size.code, 0);
  EXPECT_NE(size.output.find("-size must be"), std::string::npos) << size.output;
  const auto missing = runTool(kRender, "'" + path("none.pcd") + "' '" + path("z.png") + "'");
  EXPECT_NE(missing.code, 0);
  expectOnlyFiles({"c.pcd", "g.pcd", "c.png", "r.png"});
}
