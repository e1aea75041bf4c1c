/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The command-line tools end to end: exit codes, messages, outputs written whole or not at all.
 */
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

struct RunResult {
  int code;
  std::string output; // stdout and stderr
};

RunResult
runTool(const std::string& tool, const std::string& args)
{
  const fs::path log = fs::temp_directory_path() / ("pcl_astar_tool_" + std::to_string(::rand()) + ".log");
  const std::string cmd = "'" + tool + "' " + args + " > '" + log.string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  fs::remove(log);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

class ToolTest : public ::testing::Test {
protected:
  void
  SetUp() override
  {
    dir_ = fs::temp_directory_path() /
           ("pcl_astar_test_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void
  TearDown() override
  {
    fs::remove_all(dir_);
  }
  std::string
  path(const std::string& name) const
  {
    return (dir_ / name).string();
  }
  /** No file other than the inputs may be left in the folder (no partial or temporary output). */
  void
  expectOnlyFiles(std::initializer_list<std::string> names) const
  {
    std::size_t count = 0;
    for (const auto& e : fs::directory_iterator(dir_)) {
      ++count;
      bool expected = false;
      for (const auto& n : names)
        expected = expected || e.path().filename() == n;
      EXPECT_TRUE(expected) << "unexpected file left behind: " << e.path();
    }
    EXPECT_EQ(count, names.size());
  }
  fs::path dir_;
};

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
  // From the centre of the central cube (whose arms are all seen from it) every point is kept.
  const auto all = runTool(kVisible, "'" + kSample + "' '" + path("all.pcd") + "' -vp 2,2,2");
  ASSERT_EQ(all.code, 0) << all.output;
  pcl::PointCloud<pcl::PointNormal> everything;
  ASSERT_EQ(pcl::io::loadPCDFile(path("all.pcd"), everything), 0);
  EXPECT_EQ(everything.size(), in.size());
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
  const auto r = runTool(kVisible, "'" + path("bad.PCD") + "' '" + path("out.pcd") + "' -vp 2,2,2");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("2 points had a non-finite position"), std::string::npos) << r.output;
  pcl::PointCloud<pcl::PointNormal> out;
  ASSERT_EQ(pcl::io::loadPCDFile(path("out.pcd"), out), 0);
  EXPECT_EQ(out.size(), cloud.size() - 2);
}
