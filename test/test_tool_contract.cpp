/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The tools do what they say and what was asked: a closed stdout (`| head`) costs no output
 * and leaves no temporary file, options that cannot apply are refused instead of quietly
 * doing something else, and the dimension is decided with a tolerance relative to the
 * cloud's extent.
 */
#include "bad_input.h"

#include <pcl_astar/label_colours.h>

#include <sys/types.h>

namespace {

/** Runs \a tool with \a args, its stdout a pipe whose reading end is already closed (as after
 * `| head -1`: every write to stdout fails), stderr to /dev/null; returns the wait status. */
int
runWithClosedStdout(const std::string& tool, const std::vector<std::string>& args)
{
  int fds[2];
  if (::pipe(fds) != 0)
    return -1;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    ::dup2(fds[1], 1);
    const int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, 2);
    std::vector<char*> argv{const_cast<char*>(tool.c_str())};
    for (const auto& a : args)
      argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(tool.c_str(), argv.data());
    ::_exit(127);
  }
  ::close(fds[0]);
  ::close(fds[1]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

std::string
describe(int status)
{
  if (WIFSIGNALED(status))
    return "killed by signal " + std::to_string(WTERMSIG(status));
  return "exit " + std::to_string(WEXITSTATUS(status));
}

} // namespace

TEST_F(BadInput, AClosedStdoutCostsNoOutput)
{
  const std::string out = path("out.pcd"), guards = path("g.pcd"), json = path("s.json");
  const int status = runWithClosedStdout(kDecomp, {kComb, out, "-guards", guards, "-json", json});
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << describe(status);
  pcl::PointCloud<pcl::PointXYZLNormal> labelled;
  ASSERT_EQ(pcl::io::loadPCDFile(out, labelled), 0);
  EXPECT_EQ(labelled.size(), 8000u);
  EXPECT_NE(slurpFile(json).find("\"guards\""), std::string::npos);
  const std::string visible = path("v.pcd");
  const int v = runWithClosedStdout(PCL_ASTAR_VISIBLE_TOOL, {kComb, visible, "-vp", "0,0,0"});
  ASSERT_TRUE(WIFEXITED(v) && WEXITSTATUS(v) == 0) << describe(v);
  expectOnlyFiles({"out.pcd", "g.pcd", "s.json", "v.pcd"});
}

TEST_F(BadInput, MalformedViewpointsAreRefused)
{
  // PCL's parse_3x_arguments reads "a" as 0 and "1x" as 1: both ran, from the wrong place.
  for (const char* vp : {"a,b,c", "1x,2,3", "1,2", "1,2,3,4", "1,,3", "1,2,3,", " 1,2,3"}) {
    const auto v = runTool(PCL_ASTAR_VISIBLE_TOOL,
                           "'" + kComb + "' '" + path("v.pcd") + "' -vp '" + vp + "'");
    EXPECT_EQ(v.code, 1) << vp << "\n" << v.output;
    EXPECT_NE(v.output.find("malformed -vp"), std::string::npos) << v.output;
    const auto d = decomp(kComb, std::string("-normals viewpoint -viewpoint '") + vp + "'");
    EXPECT_EQ(d.code, 1) << vp << "\n" << d.output;
    EXPECT_NE(d.output.find("-viewpoint needs three finite numbers"), std::string::npos)
        << d.output;
  }
  const auto ok = runTool(PCL_ASTAR_VISIBLE_TOOL,
                          "'" + kComb + "' '" + path("v.pcd") + "' -vp +1e-3,-2,3.5");
  EXPECT_EQ(ok.code, 0) << ok.output;
  expectOnlyFiles({"v.pcd"});
}

TEST_F(BadInput, DimTwoOnASolidIsRefused)
{
  // Its projection was decomposed without a word; 3845 of 8000 points got label 0.
  const auto r = decomp(kComb, "-dim 2");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("-dim 2 decomposes a planar outline"), std::string::npos) << r.output;
  expectOnlyFiles({});
}

TEST_F(BadInput, AnOutlineOffItsPlaneByRoundingIsTwoDimensional)
{
  // A square outline at z = 0 with outward normals, one point at z = 1e-6: 2D, one guard, in
  // the plane.
  pcl::PointCloud<pcl::PointNormal> square;
  for (int side = 0; side < 4; ++side)
    for (int i = 0; i < 100; ++i) {
      const float t = -1.f + 2.f * (static_cast<float>(i) + 0.5f) / 100.f;
      pcl::PointNormal p;
      const float pos[4][2] = {{t, -1.f}, {1.f, t}, {-t, 1.f}, {-1.f, -t}};
      const float nrm[4][2] = {{0.f, -1.f}, {1.f, 0.f}, {0.f, 1.f}, {-1.f, 0.f}};
      p.x = pos[side][0];
      p.y = pos[side][1];
      p.z = 0.f;
      p.normal_x = nrm[side][0];
      p.normal_y = nrm[side][1];
      p.normal_z = 0.f;
      square.push_back(p);
    }
  square[17].z = 1e-6f;
  save("square.pcd", square);
  const auto r = runTool(kDecomp, "'" + path("square.pcd") + "' '" + path("out.pcd") +
                                      "' -guards '" + path("g.pcd") + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("decomposing in 2D"), std::string::npos) << r.output;
  EXPECT_EQ(guardsIn(r.output), 1) << r.output;
  pcl::PointCloud<pcl::PointXYZ> g;
  ASSERT_EQ(pcl::io::loadPCDFile(path("g.pcd"), g), 0);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_LT(std::abs(g[0].z), 1e-6f);
}

TEST_F(BadInput, StdoutIsNoOutputFile)
{
  // "-json -" created a file named "-" (-guards and -png want their extensions).
  const auto r = decomp(kComb, "-json -");
  EXPECT_EQ(r.code, 1) << r.output;
  expectSays(r, "-json cannot be '-'");
  for (const char* flag : {"-guards -", "-png -"})
    EXPECT_EQ(decomp(kComb, flag).code, 1) << flag;
  expectOnlyFiles({});
}

TEST_F(BadInput, RemediesNameTheFlagsThatApply)
{
  // A voxel too large: the advice is a smaller voxel (-max-points does not combine with it).
  const auto voxel = decomp(kComb, "-voxel 1e6");
  EXPECT_EQ(voxel.code, 1) << voxel.output;
  expectSays(voxel, "use a smaller -voxel");
  EXPECT_EQ(voxel.output.find("-max-points"), std::string::npos) << voxel.output;
  // -normals flip on outward normals: refused, naming the flags (it offered C++ calls).
  const auto flip = decomp(kComb, "-normals flip");
  EXPECT_EQ(flip.code, 1) << flip.output;
  expectSays(flip, {"look inward once flipped", "-normals orient"});
  EXPECT_EQ(flip.output.find("pcl::"), std::string::npos) << flip.output;
  expectOnlyFiles({});
}

TEST_F(BadInput, RepeatedPositionsAreSaidAlsoWithGivenNormals)
{
  pcl::PointCloud<pcl::PointNormal> twice = comb();
  twice += comb();
  save("twice.pcd", twice);
  const auto r = decomp(path("twice.pcd"));
  ASSERT_EQ(r.code, 0) << r.output;
  expectSays(r, "Only 8000 distinct positions among 16000 points");
}

TEST_F(BadInput, ReplacedFieldsAreSaid)
{
  // An input label field is replaced, an input rgb is kept unless -colour label.
  pcl::PointCloud<pcl::PointXYZRGBNormal> coloured;
  pcl::copyPointCloud(comb(), coloured);
  for (auto& p : coloured)
    p.r = p.g = p.b = 200;
  pcl::io::savePCDFileBinary(path("rgb.pcd"), coloured);
  const auto kept = runTool(kDecomp, "'" + path("rgb.pcd") + "' '" + path("out.pcd") + "' -quiet");
  ASSERT_EQ(kept.code, 0) << kept.output;
  expectSays(kept, "-colour label writes the components' colours into rgb");
  const auto label = runTool(kDecomp, "'" + path("rgb.pcd") + "' '" + path("out.pcd") +
                                          "' -quiet -colour label");
  ASSERT_EQ(label.code, 0) << label.output;
  pcl::PointCloud<pcl::PointXYZRGBL> out;
  ASSERT_EQ(pcl::io::loadPCDFile(path("out.pcd"), out), 0);
  for (const auto& p : out) {
    const auto c = pcl_astar::labelColour(p.label);
    ASSERT_EQ(p.r, c[0]);
    ASSERT_EQ(p.g, c[1]);
    ASSERT_EQ(p.b, c[2]);
  }
  pcl::PointCloud<pcl::PointXYZLNormal> labelled;
  pcl::copyPointCloud(comb(), labelled);
  pcl::io::savePCDFileBinary(path("labelled.pcd"), labelled);
  const auto l = runTool(kDecomp, "'" + path("labelled.pcd") + "' '" + path("out.pcd") + "' -quiet");
  ASSERT_EQ(l.code, 0) << l.output;
  expectSays(l, "The input's own label field is replaced by the component labels");
}

TEST_F(BadInput, MeshVertexColoursAreSaidToBeDropped)
{
  // A tetrahedron with coloured vertices (outward winding).
  std::ofstream(path("tet.ply")) << "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n"
                                    "property float y\nproperty float z\nproperty uchar red\n"
                                    "property uchar green\nproperty uchar blue\nelement face 4\n"
                                    "property list uchar int vertex_indices\nend_header\n"
                                    "0 0 0 255 0 0\n1 0 0 0 255 0\n0 1 0 0 0 255\n0 0 1 9 9 9\n"
                                    "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  const auto r = runTool(kDecomp, "'" + path("tet.ply") + "' '" + path("out.pcd") + "' -quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  expectSays(r, "The mesh's vertex colours are not carried");
}

TEST_F(BadInput, TheJsonCountsTheWholeInputAndTheSubsampleApart)
{
  // valid_points and covered_points said 250000 of a 280000-point cloud that was all labelled.
  const auto r = decomp(kComb, "-max-points 1000 -json '" + path("s.json") + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string js = slurpFile(path("s.json"));
  for (const char* field : {"\"points\": 8000,", "\"valid_points\": 8000,",
                            "\"labelled_points\": 8000,", "\"decomposed_points\": 1000,",
                            "\"decomposed_valid_points\": 1000,"})
    EXPECT_NE(js.find(field), std::string::npos) << field << "\n" << js;
  pcl::PointCloud<pcl::PointNormal> one;
  one.push_back(comb()[0]);
  save("one.pcd", one);
  const auto single = runTool(kDecomp, "'" + path("one.pcd") + "' '" + path("out.pcd") + "'");
  ASSERT_EQ(single.code, 0) << single.output;
  EXPECT_EQ(single.output.find("coherence -1"), std::string::npos) << single.output;
}
