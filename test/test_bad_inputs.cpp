/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * One test per row of docs/bad_inputs.md: what pcl_astar_decomp does with each bad input.
 * Every case checks the exit code, the message or the documented result, and that no partial
 * or temporary output file is left behind.
 */
#include "shapes.h"
#include "tool_runner.h"

#include <pcl_astar/core/bucket_grid.h>
#include <pcl_astar/visibility_filter.h>
#include <pcl_astar/star_decomposition.h>

#include <pcl/common/io.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <iterator>
#include <vector>
#include <csignal>
#include <fcntl.h>
#include <fstream>
#include <iostream>
#include <sys/wait.h>
#include <limits>
#include <string>

using namespace pcl_astar_test;

namespace {

const std::string kDecomp = PCL_ASTAR_DECOMP_TOOL;
const std::string kComb = std::string(PCL_ASTAR_SOURCE_DIR) + "/data/comb.pcd";

pcl::PointCloud<pcl::PointNormal>
comb()
{
  pcl::PointCloud<pcl::PointNormal> c;
  pcl::io::loadPCDFile(kComb, c);
  return c;
}

/** Guards reported in the tool's output line "..., N guards, ...", or -1. */
int
guardsIn(const std::string& out)
{
  auto at = out.find(" guards, lower bound");
  if (at == std::string::npos)
    at = out.find(" guard, lower bound");
  if (at == std::string::npos)
    return -1;
  auto start = out.rfind(' ', at - 1);
  return std::stoi(out.substr(start + 1, at - start - 1));
}

class BadInput : public ToolTest {
protected:
  RunResult
  decomp(const std::string& input, const std::string& extra = "")
  {
    return runTool(kDecomp, "'" + input + "' '" + path("out.pcd") + "' -quiet " + extra);
  }
  void
  save(const std::string& name, const pcl::PointCloud<pcl::PointNormal>& c)
  {
    pcl::io::savePCDFileBinary(path(name), c);
  }
  /** \a cloud saved as \a name makes the tool fail with \a message, leaving no other file. */
  void
  expectCloudRefused(const std::string& name,
                     const pcl::PointCloud<pcl::PointNormal>& cloud,
                     const std::string& message)
  {
    save(name, cloud);
    const auto r = decomp(path(name));
    EXPECT_NE(r.code, 0);
    EXPECT_NE(r.output.find(message), std::string::npos) << r.output;
    expectOnlyFiles({name});
  }
  /** Each (options, message) pair makes the tool fail on \a input with that message, and no
   * file is left behind. */
  template <std::size_t N>
  void
  expectRefused(const std::string& input, const std::pair<const char*, const char*> (&bad)[N])
  {
    for (const auto& [o, msg] : bad) {
      const auto r = decomp(input, o);
      EXPECT_NE(r.code, 0) << o;
      EXPECT_NE(r.output.find(msg), std::string::npos) << o << "\n" << r.output;
    }
    expectOnlyFiles({});
  }
};

} // namespace

TEST_F(BadInput, EmptyCloud)
{
  pcl::PointCloud<pcl::PointNormal> empty;
  expectCloudRefused("empty.pcd", empty, "has no points");
}

TEST_F(BadInput, SinglePointIsOneComponent)
{
  pcl::PointCloud<pcl::PointNormal> one;
  pcl::PointNormal p;
  p.x = 1;
  p.y = 2;
  p.z = 3;
  p.normal_x = 0;
  p.normal_y = 0;
  p.normal_z = 1;
  one.push_back(p);
  save("one.pcd", one);
  const auto r = decomp(path("one.pcd"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(guardsIn(r.output), 1) << r.output;
  pcl::PointCloud<pcl::PointXYZL> out;
  ASSERT_EQ(pcl::io::loadPCDFile(path("out.pcd"), out), 0);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].label, 1u);
}

TEST_F(BadInput, AllNaN)
{
  auto c = comb();
  c.resize(50);
  for (auto& p : c)
    p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
  c.is_dense = false;
  expectCloudRefused("nan.pcd", c, "No valid point");
}

TEST_F(BadInput, SomeNaNAndZeroNormalsGetLabelZero)
{
  auto c = comb();
  for (std::size_t i = 0; i < c.size(); i += 10)
    c[i].y = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 5; i < c.size(); i += 10)
    c[i].normal_x = c[i].normal_y = c[i].normal_z = 0.f;
  c.is_dense = false;
  save("some.pcd", c);
  const auto r = decomp(path("some.pcd"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("1600 points had a non-finite position or a zero normal"),
            std::string::npos)
      << r.output;
  pcl::PointCloud<pcl::PointXYZL> out;
  ASSERT_EQ(pcl::io::loadPCDFile(path("out.pcd"), out), 0);
  ASSERT_EQ(out.size(), c.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (i % 10 == 0 || i % 10 == 5)
      EXPECT_EQ(out[i].label, 0u) << i;
    else
      EXPECT_GE(out[i].label, 1u) << i;
  }
}

TEST_F(BadInput, InwardNormalsAreReportedAndCanBeFlipped)
{
  auto c = comb();
  for (auto& p : c) {
    p.normal_x = -p.normal_x;
    p.normal_y = -p.normal_y;
    p.normal_z = -p.normal_z;
  }
  save("inward.pcd", c);
  // By default they are flipped, said so, and the comb gets its 3 guards.
  const auto r = decomp(path("inward.pcd"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("The given normals look inward (orientation score"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("all flipped"), std::string::npos) << r.output;
  EXPECT_EQ(guardsIn(r.output), 3) << r.output;
  // Asked to keep them, the tool stops rather than decompose with inward normals.
  const auto kept = decomp(path("inward.pcd"), "-normals keep");
  EXPECT_EQ(kept.code, 1) << kept.output;
  EXPECT_NE(kept.output.find("look inward"), std::string::npos) << kept.output;
  EXPECT_EQ(kept.output.find("guards"), std::string::npos) << kept.output;
  const auto flipped = decomp(path("inward.pcd"), "-normals flip");
  ASSERT_EQ(flipped.code, 0) << flipped.output;
  EXPECT_EQ(flipped.output.find("look inward"), std::string::npos) << flipped.output;
  EXPECT_EQ(guardsIn(flipped.output), 3) << flipped.output;
  const auto bad = decomp(path("inward.pcd"), "-normals sideways");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.output.find("-normals must be keep, flip, orient, estimate or viewpoint"),
            std::string::npos);
  // orient detects that every normal points inward and flips them all.
  const auto oriented = decomp(path("inward.pcd"), "-normals orient");
  ASSERT_EQ(oriented.code, 0) << oriented.output;
  EXPECT_NE(oriented.output.find(std::to_string(c.size()) + " flipped"), std::string::npos)
      << oriented.output;
  EXPECT_EQ(oriented.output.find("look inward"), std::string::npos) << oriented.output;
  EXPECT_EQ(guardsIn(oriented.output), 3) << oriented.output;
}

TEST_F(BadInput, MixedNormalsAreOriented)
{
  auto c = comb();
  for (std::size_t i = 0; i < c.size(); i += 3) {
    c[i].normal_x = -c[i].normal_x;
    c[i].normal_y = -c[i].normal_y;
    c[i].normal_z = -c[i].normal_z;
  }
  save("mixed.pcd", c);
  const auto r = decomp(path("mixed.pcd"), "-normals orient");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find(std::to_string((c.size() + 2) / 3) + " flipped"), std::string::npos)
      << r.output;
  EXPECT_EQ(guardsIn(r.output), 3) << r.output;
}

TEST_F(BadInput, MissingOrPartialNormals)
{
  const auto full = comb();
  pcl::PointCloud<pcl::PointXYZ> xyz;
  for (const auto& p : full)
    xyz.push_back(pcl::PointXYZ(p.x, p.y, p.z));
  pcl::io::savePCDFileBinary(path("xyz.pcd"), xyz);
  // Without normals they are estimated (the default) ...
  const auto est = decomp(path("xyz.pcd"));
  ASSERT_EQ(est.code, 0) << est.output;
  EXPECT_NE(est.output.find("has no normals: estimating them"), std::string::npos) << est.output;
  EXPECT_GE(guardsIn(est.output), 3) << est.output;
  EXPECT_LE(guardsIn(est.output), 8) << est.output;
  // ... unless the user asked to keep or flip normals that are not there.
  for (const char* m : {"keep", "flip", "orient"}) {
    const auto r = decomp(path("xyz.pcd"), std::string("-normals ") + m);
    EXPECT_NE(r.code, 0) << m;
    EXPECT_NE(r.output.find("has no normals"), std::string::npos) << r.output;
  }
  // Two of the three normal fields.
  const std::string head =
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z normal_x normal_y\nSIZE 4 4 4 4 4\nTYPE F F F F F\n"
      "COUNT 1 1 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n"
      "0 0 0 1 0\n1 0 0 1 0\n";
  std::ofstream(path("partial.pcd")) << head;
  const auto r = decomp(path("partial.pcd"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("has only 2 of the fields normal_x normal_y normal_z"), std::string::npos)
      << r.output;
  // A planar cloud without normals cannot be estimated in 2D.
  pcl::PointCloud<pcl::PointXYZ> flat;
  for (int i = 0; i < 200; ++i)
    flat.push_back(pcl::PointXYZ(std::cos(i * 0.0314f), std::sin(i * 0.0314f), 0.f));
  pcl::io::savePCDFileBinary(path("flat.pcd"), flat);
  const auto f = decomp(path("flat.pcd"));
  EXPECT_NE(f.code, 0);
  EXPECT_NE(f.output.find("cannot be estimated for a 2D"), std::string::npos) << f.output;
  // Points with no neighbourhood to estimate from: duplicates of one point, in 3D.
  pcl::PointCloud<pcl::PointXYZ> dup;
  for (int i = 0; i < 50; ++i)
    dup.push_back(pcl::PointXYZ(1.f, 2.f, 3.f));
  pcl::io::savePCDFileBinary(path("dup.pcd"), dup);
  auto d = decomp(path("dup.pcd"), "-dim 3");
  EXPECT_NE(d.code, 0);
  EXPECT_NE(d.output.find("All 50 finite points"), std::string::npos) << d.output;
  // The same without -dim: said the same way, not "decomposing in 2D" first (and one point).
  d = decomp(path("dup.pcd"));
  EXPECT_EQ(d.code, 1);
  EXPECT_NE(d.output.find("are at one position: no normal can be estimated"), std::string::npos)
      << d.output;
  EXPECT_EQ(d.output.find("2D"), std::string::npos) << d.output;
  pcl::PointCloud<pcl::PointXYZ> one;
  one.push_back(pcl::PointXYZ(1.f, 2.f, 3.f));
  pcl::io::savePCDFileBinary(path("one.pcd"), one);
  d = decomp(path("one.pcd"));
  EXPECT_EQ(d.code, 1);
  EXPECT_NE(d.output.find("All 1 finite points"), std::string::npos) << d.output;
  fs::remove(path("one.pcd"));
  expectOnlyFiles({"xyz.pcd", "partial.pcd", "flat.pcd", "out.pcd", "dup.pcd"});
}

TEST_F(BadInput, SubsampleOptionsAreChecked)
{
  const std::pair<const char*, const char*> bad[] = {
      {"-voxel -1", "-voxel must be a finite size"},
      {"-voxel nan", "-voxel must be a finite size"},
      {"-voxel 1e-12", "-voxel 1e-12 is too small"},
      {"-max-points 50", "-max-points must be 0 (off) or a whole number of at least 100"},
      {"-max-points -1", "-max-points must"},
      {"-voxel 0.1 -max-points 1000", "give one of them"},
      {"-voxel 100", "The subsample has only"},
      {"-normal-k 2", "-normal-k must be"},
  };
  expectRefused(kComb, bad);
}

TEST_F(BadInput, DuplicatePointsAreCovered)
{
  auto c = comb();
  const auto n = c.size();
  for (std::size_t i = 0; i < n; ++i)
    c.push_back(c[i]);
  save("dup.pcd", c);
  const auto r = decomp(path("dup.pcd"), "-json '" + path("s.json") + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("coverage 100.00%"), std::string::npos) << r.output;
  EXPECT_EQ(guardsIn(r.output), 3) << r.output;
}

TEST_F(BadInput, CoplanarPointsIn3D)
{
  pcl::PointCloud<pcl::PointNormal> plane;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) {
      pcl::PointNormal p;
      p.x = static_cast<float>(i);
      p.y = static_cast<float>(j);
      p.z = 5.f;
      p.normal_x = p.normal_y = 0.f;
      p.normal_z = 1.f;
      plane.push_back(p);
    }
  save("plane.pcd", plane);
  const auto r = decomp(path("plane.pcd"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("coverage 100.00%"), std::string::npos) << r.output;
  EXPECT_EQ(guardsIn(r.output), 1) << "a plane seen from its inner side\n" << r.output;
}

TEST_F(BadInput, LargeCoordinateOffsetGivesTheSameDecomposition)
{
  // The comb scaled to kilometres and moved by 1e7: floats there are 1 unit apart, far below
  // the sample spacing, so the decomposition must not change.
  auto c = comb();
  for (auto& p : c) {
    p.x *= 1000.f;
    p.y *= 1000.f;
    p.z *= 1000.f;
  }
  save("scaled.pcd", c);
  for (auto& p : c) {
    p.x += 1e7f;
    p.y += 1e7f;
    p.z -= 1e7f;
  }
  save("offset.pcd", c);
  const auto a = decomp(path("scaled.pcd"), "-seed 2");
  const auto b = decomp(path("offset.pcd"), "-seed 2");
  ASSERT_EQ(a.code, 0) << a.output;
  ASSERT_EQ(b.code, 0) << b.output;
  EXPECT_EQ(guardsIn(a.output), guardsIn(b.output)) << a.output << "\n" << b.output;
  EXPECT_NE(b.output.find("coverage 100.00%"), std::string::npos) << b.output;
}

TEST_F(BadInput, CloudsBeyondTheScalesOfFloatsAreRefusedWithTheReason)
{
  // Squared distances are single precision: the comb scaled by 1e-25 (spacing about 1e-27,
  // squared 1e-54) and by 1e20 (squares past 3.4e38) cannot be decomposed, and each says why
  // and what to do; with and without normals (the estimate refuses them too). Scaled by 1e-9
  // and 1e15, both within the range, it decomposes with the guards of the comb itself.
  const auto c = comb();
  auto scaled = [&](float s, bool normals) {
    pcl::PointCloud<pcl::PointNormal> out = c;
    for (auto& p : out) {
      p.x *= s;
      p.y *= s;
      p.z *= s;
      if (!normals)
        p.normal_x = p.normal_y = p.normal_z = std::numeric_limits<float>::quiet_NaN();
    }
    return out;
  };
  expectCloudRefused("tiny.pcd", scaled(1e-25f, true), "scale the points up");
  std::remove(path("tiny.pcd").c_str());
  expectCloudRefused("huge.pcd", scaled(1e20f, true), "scale the points down");
  std::remove(path("huge.pcd").c_str());
  {
    pcl::PointCloud<pcl::PointXYZ> xyz;
    pcl::copyPointCloud(scaled(1e-25f, true), xyz);
    pcl::io::savePCDFileBinary(path("tiny_xyz.pcd"), xyz);
    const auto r = decomp(path("tiny_xyz.pcd"));
    EXPECT_NE(r.code, 0);
    EXPECT_NE(r.output.find("the points span only"), std::string::npos) << r.output;
    expectOnlyFiles({"tiny_xyz.pcd"});
  }
  // The visibility tool and filter likewise: an error, not "nothing is visible" and an empty
  // file.
  save("huge_v.pcd", scaled(1e20f, true));
  const auto v = runTool(PCL_ASTAR_VISIBLE_TOOL, "'" + path("huge_v.pcd") + "' '" + path("v.pcd") + "' -vp 0,0,0");
  EXPECT_NE(v.code, 0) << v.output;
  EXPECT_NE(v.output.find("scale the points down"), std::string::npos) << v.output;
  EXPECT_EQ(v.output.find("No point is visible"), std::string::npos) << v.output;
  expectOnlyFiles({"tiny_xyz.pcd", "huge_v.pcd"});
  for (const auto model : {pcl_astar::core::VisibilityModel::Disc, pcl_astar::core::VisibilityModel::Epsilon}) {
    pcl::VisibilityFilter<pcl::PointNormal> filter;
    filter.setVisibilityModel(model);
    pcl::Indices kept;
    filter.setInputCloud(scaled(1e20f, true).makeShared());
    filter.filter(kept);
    EXPECT_TRUE(kept.empty());
    EXPECT_NE(filter.getLastError().find("scale the points down"), std::string::npos) << filter.getLastError();
    filter.setInputCloud(scaled(1.f, true).makeShared());
    filter.filter(kept);
    EXPECT_FALSE(kept.empty());
    EXPECT_EQ(filter.getLastError(), "");
  }
  const auto base = decomp(kComb);
  ASSERT_EQ(base.code, 0) << base.output;
  for (const float s : {1e-9f, 1e15f}) {
    save("in_range.pcd", scaled(s, true));
    const auto r = decomp(path("in_range.pcd"));
    ASSERT_EQ(r.code, 0) << s << "\n" << r.output;
    EXPECT_EQ(guardsIn(r.output), guardsIn(base.output)) << s << "\n" << r.output;
  }
}

TEST_F(BadInput, TruncatedPcd)
{
  std::ifstream src(kComb, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(src)), std::istreambuf_iterator<char>());
  std::ofstream(path("cut.pcd"), std::ios::binary) << bytes.substr(0, bytes.size() / 3);
  const auto r = decomp(path("cut.pcd"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("Cannot parse"), std::string::npos) << r.output;
  expectOnlyFiles({"cut.pcd"});
}

TEST_F(BadInput, PcdWithWrongFieldSizes)
{
  const std::string head = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z normal_x normal_y normal_z\n";
  const std::string tail = "COUNT 1 1 1 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
                           "POINTS 2\nDATA ascii\n0 0 0 0 0 1\n1 0 0 0 0 1\n";
  std::ofstream(path("short.pcd")) << head << "SIZE 4 4 4 4 4\nTYPE F F F F F F\n" << tail;
  std::ofstream(path("three.pcd")) << head << "SIZE 4 4 4 4 4 3\nTYPE F F F F F F\n" << tail;
  std::ofstream(path("double.pcd")) << head << "SIZE 8 8 8 8 8 8\nTYPE F F F F F F\n" << tail;
  auto r = decomp(path("short.pcd"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("Cannot parse"), std::string::npos) << r.output;
  r = decomp(path("three.pcd"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("SIZE of field 'normal_z' must be 1, 2, 4 or 8"), std::string::npos)
      << r.output;
  // Doubles (as Open3D writes them) are converted to float; these values are exact floats.
  r = decomp(path("double.pcd"));
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("converted to float without loss"), std::string::npos) << r.output;
  // A coordinate that is neither float nor double is still refused.
  std::ofstream(path("int16.pcd")) << head << "SIZE 2 4 4 4 4 4\nTYPE I F F F F F\n" << tail;
  r = decomp(path("int16.pcd"));
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("field 'x' is not one 4-byte float"), std::string::npos) << r.output;
  expectOnlyFiles({"short.pcd", "three.pcd", "double.pcd", "int16.pcd", "out.pcd"});
}

TEST_F(BadInput, PlyWithFacesButNoVertices)
{
  std::ofstream(path("novert.ply"))
      << "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
         "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
         "3 0 1 2\n";
  const auto r = decomp(path("novert.ply"));
  EXPECT_NE(r.code, 0);
  EXPECT_TRUE(r.output.find("faces but no vertices") != std::string::npos ||
              r.output.find("Cannot use") != std::string::npos)
      << r.output;
  expectOnlyFiles({"novert.ply"});
}

TEST_F(BadInput, FileProblems)
{
  auto r = decomp(path("missing.pcd"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("Cannot open"), std::string::npos) << r.output;
  std::ofstream(path("cloud.xyz")) << "0 0 0\n";
  r = decomp(path("cloud.xyz"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("Unknown input extension"), std::string::npos) << r.output;
  r = runTool(kDecomp, "'" + kComb + "' '" + path("no/such/dir/out.pcd") + "' -quiet");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("Cannot write output"), std::string::npos) << r.output;
  // An output folder without write permission (root ignores permissions: then skipped).
  fs::create_directories(path("ro"));
  fs::permissions(path("ro"), fs::perms::owner_read | fs::perms::owner_exec);
  if (std::ofstream(path("ro/probe")).good()) {
    fs::remove(path("ro/probe"));
  }
  else {
    r = runTool(kDecomp, "'" + kComb + "' '" + path("ro/out.pcd") + "' -quiet");
    EXPECT_NE(r.code, 0);
    EXPECT_NE(r.output.find("Cannot write output"), std::string::npos) << r.output;
  }
  fs::permissions(path("ro"), fs::perms::owner_all);
  fs::remove_all(path("ro"));
  expectOnlyFiles({"cloud.xyz"});
}

TEST_F(BadInput, NumericOptionsAtTheirLimitsAreAccepted)
{
  const char* ok[] = {"-epsilon 90",  "-epsilon 0.5", "-coverage 1",   "-coverage 0.01",
                      "-c 1e-9",      "-c 1e9",       "-threads 1",    "-threads 256",
                      "-seed 0",      "-seed 9223372036854775807",     "-leaf 1",
                      "-lb-samples 0", "-pull 0",     "-pull 0.999",   "-expand full",
                      "-expand none", "-dim 3",       "-epsilon-rule paper",
                      "-pool 0",      "-pool 1000000", "-refine-seconds 0", "-refine none",
                      "-refine prune", "-refine cover", "-start surface", "-start deep", "-coarse off",
                      "-undecided keep", "-undecided drop"};
  std::vector<const char*> all(std::begin(ok), std::end(ok));
  if (pcl_astar::core::exactCoverAvailable()) // (the exact cover needs a build with CBC)
    all.insert(all.end(), {"-refine exact -exact-nodes 1", "-refine exact -exact-nodes 1000000000"});
  for (const char* o : all) {
    const auto r = decomp(kComb, o);
    EXPECT_EQ(r.code, 0) << o << "\n" << r.output;
    EXPECT_NE(r.output.find("coverage"), std::string::npos) << o;
  }
}

TEST_F(BadInput, NumericOptionsBeyondTheirLimitsAreRefused)
{
  const std::pair<const char*, const char*> bad[] = {
      {"-epsilon 90.001", "outside (0, 90]"},   {"-epsilon 0", "outside (0, 90]"},
      {"-epsilon -1", "outside (0, 90]"},       {"-epsilon nan", "outside (0, 90]"},
      {"-epsilon inf", "outside (0, 90]"},      {"-coverage 0", "-coverage must be in (0, 1]"},
      {"-coverage 1.0001", "-coverage must"},   {"-coverage nan", "-coverage must"},
      {"-c 0", "-c must be a positive number"}, {"-c -1", "-c must"},
      {"-c inf", "-c must"},                    {"-threads -1", "-threads must"},
      {"-threads 1025", "-threads must"},        {"-threads 2.5", "-threads must"},
      {"-seed -1", "-seed must"},               {"-seed 99999999999999999999", "-seed must"},
      {"-leaf 0", "-leaf must"},                {"-lb-samples -3", "-lb-samples must"},
      {"-pull 1", "-pull must be in [0, 1)"},   {"-pull -0.1", "-pull must"},
      {"-epsilon", "needs a value"},
      {"-pool -1", "-pool must"},               {"-pool 16777217", "-pool must"},
      {"-refine-seconds -1", "-refine-seconds must"}, {"-refine-seconds nan", "-refine-seconds must"},
      {"-refine all", "-refine must be none, prune, cover or exact"}, {"-start middle", "-start must"},
      {"-refine none -pool 8", "belong to -refine cover and exact"},
      {"-exact-nodes 0", "-exact-nodes must"}, {"-exact-nodes 1e12", "-exact-nodes must"},
      {"-refine cover -exact-nodes 9", "-exact-nodes belongs to -refine exact"},
      {"-coarse yes", "-coarse must be on or off"},
      {"-undecided maybe", "-undecided must be keep or drop"}, {"-undecided", "needs a value"},
      {"-piece-guards -1", "-piece-guards must be a fraction in [0, 1]"},
      {"-piece-guards nan", "-piece-guards must"}, {"-piece-guards 1.5", "-piece-guards must"},
      {"-seed-order sorted", "-seed-order must be farthest or random"},
      {"-subsample even", "-subsample must be spread or random, got 'even'"},
  };
  expectRefused(kComb, bad);
}

TEST_F(BadInput, FuzzFindingsAreCleanErrors)
{
  // Inputs that crashed the loading path inside PCL's readers (fuzz/corpus/regression_*): the
  // first byte picks the format as in the fuzz target, the rest is the file. Each must end in a
  // clean exit (0, or 1 with a message), never a signal.
  const char* exts[] = {"pcd", "ply", "obj"};
  int seen = 0;
  for (const auto& e : fs::directory_iterator(std::string(PCL_ASTAR_SOURCE_DIR) + "/fuzz/corpus")) {
    std::ifstream in(e.path(), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (bytes.empty())
      continue;
    const std::string name = e.path().filename().string() + "." +
                             exts[static_cast<unsigned char>(bytes[0]) % 3];
    std::ofstream(path(name), std::ios::binary) << bytes.substr(1);
    const auto r = decomp(path(name));
    EXPECT_TRUE(r.code == 0 || r.code == 1) << name << " exit " << r.code << "\n" << r.output;
    if (r.code == 1)
      EXPECT_TRUE(r.output.find("Cannot") != std::string::npos ||
                  r.output.find("has no points") != std::string::npos)
          << name << "\n" << r.output;
    fs::remove(path(name));
    fs::remove(path("out.pcd"));
    ++seen;
  }
  EXPECT_GE(seen, 4);
}

// ---- Never harm the input (issue: "Never harm the input, and take real PCL scans") ----

namespace {

std::string
slurpFile(const std::string& p)
{
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

} // namespace

TEST_F(BadInput, OutputEqualToAnInputIsRefusedBeforeAnyWork)
{
  save("c.pcd", comb());
  const std::string before = slurpFile(path("c.pcd"));
  fs::create_symlink(path("c.pcd"), path("link.pcd"));
  fs::create_hard_link(path("c.pcd"), path("hard.pcd"));
  fs::create_symlink(path("c.pcd"), path("link.png"));
  const std::string c = "'" + path("c.pcd") + "' ";
  const std::string dot = "'" + (dir_ / "." / "c.pcd").string() + "'";
  const std::string cases[] = {
      c + c,                                  // the output is the input
      c + dot,                                // the same through "./"
      c + "'" + path("link.pcd") + "'",       // through a symlink
      c + "'" + path("hard.pcd") + "'",       // a hard link to the input
      c + "'" + path("o.pcd") + "' -guards " + c,
      c + "'" + path("o.pcd") + "' -json " + c,
      c + "'" + path("o.pcd") + "' -png " + "'" + path("link.png") + "'",
  };
  for (const auto& args : cases) {
    const auto r = runTool(kDecomp, args + " -quiet");
    EXPECT_EQ(r.code, 1) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("Refusing to write"), std::string::npos) << args << "\n" << r.output;
    EXPECT_EQ(r.output.find("Loaded"), std::string::npos) << "work was done: " << args;
    EXPECT_EQ(slurpFile(path("c.pcd")), before) << "the input changed: " << args;
  }
  // pcl_astar_visible and pcl_astar_render follow the same rule.
  auto r = runTool(PCL_ASTAR_VISIBLE_TOOL, c + c + " -vp 0,0,0");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("Refusing to write"), std::string::npos) << r.output;
  EXPECT_EQ(slurpFile(path("c.pcd")), before);
  expectOnlyFiles({"c.pcd", "link.pcd", "hard.pcd", "link.png"});
}

TEST_F(BadInput, TwoOutputsWithOnePathAreRefused)
{
  const std::string c = "'" + kComb + "' ";
  const std::string cases[] = {
      c + "'" + path("o.pcd") + "' -guards '" + path("o.pcd") + "'",
      c + "'" + path("o.pcd") + "' -json '" + path("x.png") + "' -png '" + path("x.png") + "'",
      c + "'" + path("o.pcd") + "' -guards '" + (dir_ / "." / "o.pcd").string() + "'",
  };
  for (const auto& args : cases) {
    const auto r = runTool(kDecomp, args + " -quiet");
    EXPECT_EQ(r.code, 1) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("both name"), std::string::npos) << args << "\n" << r.output;
    EXPECT_EQ(r.output.find("Loaded"), std::string::npos) << args;
  }
  expectOnlyFiles({});
}

TEST_F(BadInput, OutputThatIsADirectoryIsCaughtUpFrontAndNothingIsWritten)
{
  fs::create_directories(path("adir.pcd"));
  fs::create_directories(path("dir.png"));
  auto r = runTool(kDecomp, "'" + kComb + "' '" + path("adir.pcd") + "' -quiet");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("is a directory"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("Loaded"), std::string::npos) << r.output;
  r = runTool(kDecomp, "'" + kComb + "' '" + path("o.pcd") + "' -guards '" + path("g.pcd") +
                           "' -json '" + path("s.json") + "' -png '" + path("dir.png") +
                           "' -quiet");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("is a directory"), std::string::npos) << r.output;
  // Nothing of the other outputs may have been written.
  expectOnlyFiles({"adir.pcd", "dir.png"});
  EXPECT_TRUE(fs::is_empty(path("adir.pcd")));
  EXPECT_TRUE(fs::is_empty(path("dir.png")));
}

TEST_F(BadInput, ASignalLeavesNoTemporaryFile)
{
  // A cloud without normals, large enough that estimating them takes a while; the outputs'
  // temporary files exist from the start of the run, so the signal is sent once one is seen.
  pcl::PointCloud<pcl::PointXYZ> big;
  const auto s = pcl_astar::test::sampleSphere(3, 400000, 1.0, 7);
  for (std::size_t i = 0; i < s.size(); ++i)
    big.push_back(pcl::PointXYZ(s.pos[3 * i], s.pos[3 * i + 1], s.pos[3 * i + 2]));
  pcl::io::savePCDFileBinary(path("big.pcd"), big);
  for (const int sig : {SIGINT, SIGTERM}) {
    const std::string out = path("out.pcd"), guards = path("g.pcd");
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const int devnull = ::open("/dev/null", O_WRONLY);
      ::dup2(devnull, 1);
      ::dup2(devnull, 2);
      ::execl(kDecomp.c_str(), kDecomp.c_str(), path("big.pcd").c_str(), out.c_str(), "-guards",
              guards.c_str(), "-threads", "1", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    auto temps = [&] {
      int count = 0;
      for (const auto& e : fs::directory_iterator(dir_))
        count += e.path().filename().string().find(".tmp") != std::string::npos;
      return count;
    };
    bool seen = false;
    for (int i = 0; i < 120000 && !seen; ++i) { // up to a minute on a loaded machine
      seen = temps() == 2;
      if (!seen)
        ::usleep(500);
    }
    ASSERT_TRUE(seen) << "the run never created its temporary outputs";
    ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before the signal (exit "
                                     << WEXITSTATUS(status) << "): make the cloud larger";
    EXPECT_EQ(WTERMSIG(status), sig);
    EXPECT_EQ(temps(), 0) << "a temporary file was left behind after signal " << sig;
  }
  expectOnlyFiles({"big.pcd"});
}

TEST_F(BadInput, TinyEpsilonIsRefusedWhileParsing)
{
  // Before the input is even opened (it does not exist here): the option alone is wrong.
  auto r = decomp(path("missing.pcd"), "-epsilon 1e-300");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("-epsilon 1e-300 degrees is too small"), std::string::npos) << r.output;
  // 0.02 degrees in 3D would need 0.97 GB of bucket minima per query: refused with the figure.
  r = decomp(kComb, "-epsilon 0.02");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("927 MiB"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("use at least 0.038"), std::string::npos) << r.output;
  // The smallest accepted epsilon runs (fewer concurrent queries when threads x grid would
  // exceed the budget; the result is the same as with one thread).
  r = decomp(kComb, "-epsilon 0.04 -threads 8");
  EXPECT_EQ(r.code, 0) << r.output;
  const int g8 = guardsIn(r.output);
  r = decomp(kComb, "-epsilon 0.04 -threads 1");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(guardsIn(r.output), g8);
  EXPECT_THROW(pcl_astar::core::BucketGrid<3>(0.9 * pcl_astar::core::BucketGrid<3>::minimumEpsilon()),
               std::invalid_argument);
  EXPECT_NO_THROW(pcl_astar::core::BucketGrid<3>(pcl_astar::core::BucketGrid<3>::minimumEpsilon()));
  EXPECT_NO_THROW(pcl_astar::core::BucketGrid<2>(pcl_astar::core::BucketGrid<2>::minimumEpsilon()));
}

TEST_F(BadInput, PcdWithAHeaderLineAfterDataIsRefused)
{
  // What PCL 1.13's reader does with it: it goes on reading header lines after DATA, and
  // "COLUMNS.9" (a prefix match for COLUMNS) empties the field list; its ASCII reader then
  // crashed (found by fuzzing: shared/data/bad/columns_line_segfault.pcd).
  std::ofstream(path("cols.pcd")) << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                                     "COUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n"
                                     "COLUMNS.975\n0 0 0\n1 1 1\n";
  auto r = decomp(path("cols.pcd"));
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("a header line 'COLUMNS.975' follows the DATA line"), std::string::npos)
      << r.output;
  expectOnlyFiles({"cols.pcd"});
}

TEST_F(BadInput, PcdFoundByFuzzingIsRefused)
{
  // The fuzzer's own file, where the shared data holds it.
  const std::string shared = std::string(PCL_ASTAR_SHARED_DATA_DIR) + "/../bad/columns_line_segfault.pcd";
  if (!fs::exists(shared))
    GTEST_SKIP() << shared << " absent";
  const auto r = decomp(shared);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("follows the DATA line"), std::string::npos) << r.output;
  expectOnlyFiles({});
}

TEST_F(BadInput, AViewpointThatIsNotSevenFiniteNumbersIsRefused)
{
  // PCL reads VIEWPOINT with a stream: "nan" or 1e39 stopped it and left the sensor at
  // whatever was in memory ((0, 8.4e-45, 0) here), toward which the normals were then turned.
  // Such a header is refused, and so is a -viewpoint that is not finite as a float; "+1" and
  // exponents are numbers as PCL reads them.
  auto pcd = [&](const std::string& name, const std::string& viewpoint) {
    std::ofstream out(path(name));
    out << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 400\n"
           "HEIGHT 1\nVIEWPOINT "
        << viewpoint << "\nPOINTS 400\nDATA ascii\n";
    for (int i = 0; i < 20; ++i)
      for (int j = 0; j < 20; ++j) // a bumpy sheet seen from above
        out << i * 0.05 << ' ' << j * 0.05 << ' ' << 0.01 * ((i * 7 + j * 3) % 5) << '\n';
  };
  for (const std::string bad : {"nan 0 0 1 0 0 0", "1e39 0 0 1 0 0 0", "0 0 0 1 0 0", "0 0 0 1 0 0 0 0", "0 0 x 1 0 0 0"}) {
    pcd("v.pcd", bad);
    const auto r = decomp(path("v.pcd"));
    EXPECT_EQ(r.code, 1) << bad << "\n" << r.output;
    EXPECT_NE(r.output.find("VIEWPOINT must be 7 finite numbers"), std::string::npos) << bad << "\n" << r.output;
  }
  pcd("v.pcd", "+0 0 5e+0 1 0 0 0");
  auto r = decomp(path("v.pcd"));
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("toward the sensor at (0, 0, 5)"), std::string::npos) << r.output;
  r = decomp(path("v.pcd"), "-viewpoint 1e39,0,0");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("-viewpoint needs three finite numbers"), std::string::npos) << r.output;
  expectOnlyFiles({"v.pcd", "out.pcd"});
}

TEST(BadLibraryInput, IndicesOutsideTheCloudAreRefused)
{
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>(comb()));
  ASSERT_GT(cloud->size(), 100u);
  pcl::IndicesPtr bad(new pcl::Indices{0, 1, 2, 99999});
  pcl::StarDecomposition<pcl::PointNormal> astar;
  astar.setInputCloud(cloud);
  astar.setIndices(bad);
  std::vector<pcl::PointIndices> components;
  astar.extract(components);
  EXPECT_TRUE(components.empty());
  pcl::VisibilityFilter<pcl::PointNormal> vis;
  vis.setInputCloud(cloud);
  vis.setIndices(bad);
  vis.setViewPoint(0.f, 0.f, 0.f);
  pcl::Indices kept;
  vis.filter(kept);
  EXPECT_TRUE(kept.empty());
  pcl::IndicesPtr negative(new pcl::Indices{0, -1});
  vis.setIndices(negative);
  vis.filter(kept);
  EXPECT_TRUE(kept.empty());
}

TEST(BadLibraryInput, LowerBoundNeverExceedsTheGuards)
{
  // Points on a line whose normals turn around it: every point's own visible set is tiny and
  // they are pairwise disjoint, yet one guard sees many points. The bound once came out at 8
  // or 9 against 7 guards.
  pcl::PointCloud<pcl::PointNormal>::Ptr line(new pcl::PointCloud<pcl::PointNormal>);
  for (int i = 0; i < 50; ++i) {
    pcl::PointNormal p;
    p.x = 0.1f * i;
    p.y = p.z = 0.f;
    p.normal_x = 0.f;
    p.normal_y = std::cos(0.7f * i);
    p.normal_z = std::sin(0.7f * i);
    line->push_back(p);
  }
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    pcl::StarDecomposition<pcl::PointNormal> astar;
    astar.setInputCloud(line);
    astar.setSeed(seed);
    std::vector<pcl::PointIndices> components;
    astar.extract(components);
    ASSERT_FALSE(components.empty());
    EXPECT_LE(astar.getLowerBound(), components.size()) << "seed " << seed;
  }
}

// ---- Real scans: PCL's own test clouds with default options ----

namespace {
const std::string kScans = std::string(PCL_ASTAR_SHARED_DATA_DIR) + "/../scans/";

} // namespace

/** Skips the test (GoogleTest counts it as skipped, not passed) when shared scan \a name is
 * absent. */
#define REQUIRE_SCAN(name)                                                                     \
  if (!fs::exists(kScans + (name)))                                                            \
  GTEST_SKIP() << kScans + (name) << " absent (the shared scans)"

TEST_F(BadInput, MilkCartonScanIsOneViewAndNeedsFewGuards)
{
  REQUIRE_SCAN("milk.pcd");
  const auto r = decomp(kScans + "milk.pcd");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("a single view from (0, 0, 0)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("A single view is an open surface"), std::string::npos) << r.output;
  EXPECT_GE(guardsIn(r.output), 1) << r.output;
  EXPECT_LE(guardsIn(r.output), 3) << r.output;
  // The rule can be overridden: the spanning-tree orientation alone leaves a few normals
  // pointing away from the sensor, and they cost guards.
  const auto mst = decomp(kScans + "milk.pcd", "-normals estimate");
  ASSERT_EQ(mst.code, 0) << mst.output;
  EXPECT_EQ(mst.output.find("single view"), std::string::npos) << mst.output;
}

TEST_F(BadInput, InwardBunnyScanIsFlipped)
{
  REQUIRE_SCAN("bun0.pcd");
  const auto r = decomp(kScans + "bun0.pcd");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("look inward"), std::string::npos) << r.output;
  EXPECT_GE(guardsIn(r.output), 1) << r.output;
  // One sparse view (397 points): 1 to 2 guards under epsilon-visibility, 3 under the default
  // disc visibility, whose discs at this sparsity hide a little more.
  EXPECT_LE(guardsIn(r.output), 3) << r.output;
  const auto eps = decomp(kScans + "bun0.pcd", "-visibility epsilon");
  EXPECT_LE(guardsIn(eps.output), 2) << eps.output;
  const auto keep = decomp(kScans + "bun0.pcd", "-normals keep");
  EXPECT_EQ(keep.code, 1) << keep.output;
}

TEST_F(BadInput, OrganizedTableSceneSaysWhatItIsAndKeepsItsLayout)
{
  REQUIRE_SCAN("table_scene_mug_stereo_textured.pcd");
  const auto r = decomp(kScans + "table_scene_mug_stereo_textured.pcd");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("an organized cloud: one view from its sensor"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("A single view is an open surface"), std::string::npos) << r.output;
  pcl::PCLPointCloud2 out;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  ASSERT_EQ(pcl::io::loadPCDFile(path("out.pcd"), out, origin, orientation), 0);
  EXPECT_EQ(out.width, 640u);
  EXPECT_EQ(out.height, 480u);
  // The sensor pose of the input (VIEWPOINT 0 0 0 0 1 0 0) and its colour field are kept.
  EXPECT_FLOAT_EQ(orientation.x(), 1.f);
  EXPECT_FLOAT_EQ(orientation.w(), 0.f);
  std::set<std::string> names;
  for (const auto& f : out.fields)
    names.insert(f.name);
  for (const char* f : {"x", "y", "z", "rgba", "normal_x", "normal_y", "normal_z", "label"})
    EXPECT_TRUE(names.count(f)) << "missing field " << f;
  expectOnlyFiles({"out.pcd"});
}

TEST_F(BadInput, OrganizedCloudsKeepLayoutPoseAndFields)
{
  // A small organized cloud with colour and a sensor pose, holes as NaN (self-made).
  pcl::PointCloud<pcl::PointXYZRGBNormal> c;
  c.width = 40;
  c.height = 30;
  c.resize(40 * 30);
  c.sensor_origin_ = Eigen::Vector4f(0.f, 0.f, 0.f, 0.f);
  c.sensor_orientation_ = Eigen::Quaternionf(0.f, 1.f, 0.f, 0.f);
  for (int v = 0; v < 30; ++v)
    for (int u = 0; u < 40; ++u) {
      auto& p = c.at(u, v);
      p.x = 0.01f * (u - 20);
      p.y = 0.01f * (v - 15);
      p.z = 1.f + 0.2f * std::abs(p.x); // a shallow V seen from the origin
      p.normal_x = p.x > 0 ? 0.196f : -0.196f;
      p.normal_y = 0.f;
      p.normal_z = -0.98f;
      p.r = static_cast<std::uint8_t>(u);
      p.g = static_cast<std::uint8_t>(v);
      p.b = 7;
      if (u == 3 && v == 4)
        p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
    }
  pcl::io::savePCDFileBinary(path("org.pcd"), c);
  const auto r = decomp(path("org.pcd"));
  ASSERT_EQ(r.code, 0) << r.output;
  pcl::PointCloud<pcl::PointXYZRGBL> out;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  pcl::PCLPointCloud2 blob;
  ASSERT_EQ(pcl::io::loadPCDFile(path("out.pcd"), blob, origin, orientation), 0);
  pcl::fromPCLPointCloud2(blob, out);
  EXPECT_EQ(out.width, 40u);
  EXPECT_EQ(out.height, 30u);
  EXPECT_FLOAT_EQ(orientation.x(), 1.f);
  EXPECT_EQ(out.at(5, 6).r, 5);
  EXPECT_EQ(out.at(5, 6).g, 6);
  EXPECT_EQ(out.at(5, 6).b, 7);
  EXPECT_FALSE(std::isfinite(out.at(3, 4).x));
  EXPECT_EQ(out.at(3, 4).label, 0u);
  EXPECT_GE(out.at(10, 10).label, 1u);
  // The library keeps the layout too.
  pcl::PointCloud<pcl::PointXYZRGBNormal>::Ptr in(new pcl::PointCloud<pcl::PointXYZRGBNormal>(c));
  pcl::StarDecomposition<pcl::PointXYZRGBNormal> astar;
  astar.setInputCloud(in);
  std::vector<pcl::PointIndices> comps;
  astar.extract(comps);
  ASSERT_FALSE(comps.empty());
  const auto coloured = astar.getColoredCloud();
  ASSERT_TRUE(coloured);
  EXPECT_EQ(coloured->width, 40u);
  EXPECT_EQ(coloured->height, 30u);
}

TEST_F(BadInput, PlanarCloudOffTheOriginKeepsItsGuardsInItsPlane)
{
  // The comb's outline in the plane z = 5 with in-plane normals: a 2D decomposition.
  pcl::PointCloud<pcl::PointNormal> c;
  for (int i = 0; i < 400; ++i) {
    const float a = 2.f * static_cast<float>(M_PI) * i / 400.f;
    pcl::PointNormal p;
    p.x = std::cos(a);
    p.y = std::sin(a);
    p.z = 5.f;
    p.normal_x = std::cos(a);
    p.normal_y = std::sin(a);
    p.normal_z = 0.f;
    c.push_back(p);
  }
  save("disc.pcd", c);
  const auto r = decomp(path("disc.pcd"), "-guards '" + path("g.pcd") + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("decomposing in 2D"), std::string::npos) << r.output;
  pcl::PointCloud<pcl::PointXYZL> guards;
  ASSERT_EQ(pcl::io::loadPCDFile(path("g.pcd"), guards), 0);
  ASSERT_EQ(guards.size(), 1u); // a circle is convex
  EXPECT_FLOAT_EQ(guards[0].z, 5.f);
}

// ---- Files as other programs write them ----

namespace {
/** The comb as a binary little-endian PLY with double x y z (and nx ny nz), as Open3D's
 * write_point_cloud writes it; \a offset moves it so that doubles carry more than floats. */
void
writeDoublePly(const std::string& file, const pcl::PointCloud<pcl::PointNormal>& c, double offset,
               bool normals)
{
  std::ofstream out(file, std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\ncomment Created by Open3D\nelement vertex "
      << c.size() << "\nproperty double x\nproperty double y\nproperty double z\n";
  if (normals)
    out << "property double nx\nproperty double ny\nproperty double nz\n";
  out << "end_header\n";
  for (const auto& p : c) {
    const double v[6] = {p.x + offset + 1e-9, p.y + 0.0, p.z + 0.0, p.normal_x, p.normal_y,
                         p.normal_z};
    out.write(reinterpret_cast<const char*>(v), (normals ? 6 : 3) * sizeof(double));
  }
}
} // namespace

TEST_F(BadInput, Open3DDoublePrecisionFilesAreConverted)
{
  const auto c = comb();
  writeDoublePly(path("o3d.ply"), c, 0.0, true);
  auto r = decomp(path("o3d.ply"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("stores coordinates or normals as doubles: converted to float"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("were rounded"), std::string::npos) << r.output; // the 1e-9
  EXPECT_EQ(guardsIn(r.output), 3) << r.output;
  // A mesh whose vertices are doubles (PCL's reader once made this "no float vertex field").
  std::ofstream mesh(path("tetra.ply"), std::ios::binary);
  mesh << "ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\nproperty double y\n"
          "property double z\nelement face 4\nproperty list uchar int vertex_indices\n"
          "end_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  mesh.close();
  r = decomp(path("tetra.ply"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(guardsIn(r.output), 1) << r.output;
}

TEST_F(BadInput, NormalsStoredInMeshFilesAreUsed)
{
  // A tetrahedron wound clockwise (inward face normals) but with outward normals in the file:
  // the file's normals are used, and said so.
  const std::string verts = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
  std::ofstream(path("t.ply"))
      << "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
         "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
         "element face 4\nproperty list uchar int vertex_indices\nend_header\n"
         "0 0 0 -1 -1 -1\n1 0 0 1 -0.3 -0.3\n0 1 0 -0.3 1 -0.3\n0 0 1 -0.3 -0.3 1\n"
         "3 0 1 2\n3 0 3 1\n3 0 2 3\n3 1 3 2\n";
  auto r = decomp(path("t.ply"), "-json '" + path("t.json") + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("Using the vertex normals stored in"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("look inward"), std::string::npos) << r.output;
  EXPECT_NE(slurpFile(path("t.json")).find("\"normal_source\": \"the file's vertex normals\""),
            std::string::npos);
  // OBJ: normals named by the faces (v//n), and an OBJ of v and vn lines only (a cloud).
  std::ofstream(path("t.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                                  "vn -1 -1 -1\nvn 1 -0.3 -0.3\nvn -0.3 1 -0.3\nvn -0.3 -0.3 1\n"
                                  "f 1//1 2//2 3//3\nf 1//1 4//4 2//2\nf 1//1 3//3 4//4\n"
                                  "f 2//2 4//4 3//3\n";
  r = decomp(path("t.obj"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("Using the vertex normals stored in"), std::string::npos) << r.output;
  EXPECT_EQ(guardsIn(r.output), 1) << r.output;
  std::ofstream cloud_obj(path("cloud.obj"));
  for (const auto& p : comb())
    cloud_obj << "v " << p.x << " " << p.y << " " << p.z << "\nvn " << p.normal_x << " "
              << p.normal_y << " " << p.normal_z << "\n";
  cloud_obj.close();
  r = decomp(path("cloud.obj"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(guardsIn(r.output), 3) << r.output;
  // Without faces and without normals: a cloud whose normals are estimated.
  std::ofstream bare(path("bare.obj"));
  for (const auto& p : comb())
    bare << "v " << p.x << " " << p.y << " " << p.z << "\n";
  bare.close();
  r = decomp(path("bare.obj"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("has no faces and no normals"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("estimating them"), std::string::npos) << r.output;
}

TEST_F(BadInput, DuplicatedPointsDoNotSpoilTheNormals)
{
  pcl::PointCloud<pcl::PointXYZ> once, thrice;
  for (const auto& p : comb()) {
    once.push_back(pcl::PointXYZ(p.x, p.y, p.z));
    for (int k = 0; k < 3; ++k)
      thrice.push_back(pcl::PointXYZ(p.x, p.y, p.z));
  }
  pcl::io::savePCDFileBinary(path("once.pcd"), once);
  pcl::io::savePCDFileBinary(path("thrice.pcd"), thrice);
  const auto a = decomp(path("once.pcd"), "-visibility epsilon -json '" + path("a.json") + "'");
  const auto b = decomp(path("thrice.pcd"), "-visibility epsilon -json '" + path("b.json") + "'");
  ASSERT_EQ(a.code, 0) << a.output;
  ASSERT_EQ(b.code, 0) << b.output;
  // The same orientation (confidence and parts) and the same guards as the cloud given once.
  auto field = [](const std::string& json, const std::string& key) {
    const auto at = json.find("\"" + key + "\": ");
    return at == std::string::npos ? std::string() : json.substr(at, json.find_first_of(",}", at) - at);
  };
  const std::string ja = slurpFile(path("a.json")), jb = slurpFile(path("b.json"));
  EXPECT_EQ(field(ja, "confidence"), field(jb, "confidence")) << jb;
  EXPECT_EQ(field(ja, "parts"), field(jb, "parts")) << jb;
  // Epsilon sees each position once; the guards differ only by the random seeds drawn from
  // three times as many points.
  EXPECT_EQ(field(ja, "epsilon_degrees"), field(jb, "epsilon_degrees")) << jb;
  EXPECT_NEAR(guardsIn(a.output), guardsIn(b.output), 2) << b.output;
  // Far from the origin float32 merges most points: said plainly.
  pcl::PointCloud<pcl::PointXYZ> far;
  for (const auto& p : once)
    far.push_back(pcl::PointXYZ(p.x + 4e6f, p.y + 4e6f, p.z));
  pcl::io::savePCDFileBinary(path("far.pcd"), far);
  const auto f = decomp(path("far.pcd"));
  EXPECT_NE(f.output.find("distinct positions among 8000 points"), std::string::npos) << f.output;
}

TEST_F(BadInput, SmallThingsACarefulUserTripsOn)
{
  // -h lists every option the tool takes.
  auto r = runTool(kDecomp, "-h");
  EXPECT_NE(r.output.find("-leaf n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("-viewpoint x,y,z"), std::string::npos) << r.output;
  // A fixed epsilon with disc visibility (the default): accepted with a warning that no query
  // uses it; the JSON says so.
  r = decomp(kComb, "-epsilon 3 -json '" + path("e.json") + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("disc visibility (the default) uses no epsilon"), std::string::npos)
      << r.output;
  EXPECT_NE(slurpFile(path("e.json")).find("\"epsilon_used\": false"), std::string::npos);
  EXPECT_NE(slurpFile(path("e.json")).find("\"epsilon_degrees\": null"), std::string::npos);
  // A fixed epsilon with an estimation rule: refused, not silently ignored.
  r = decomp(kComb, "-epsilon 3 -epsilon-rule paper");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("would be ignored"), std::string::npos) << r.output;
  // The paper's literal epsilon is null unless the paper rule ran; the bound is labelled.
  r = decomp(kComb, "-coverage 0.9 -json '" + path("s.json") + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("(for full coverage)"), std::string::npos) << r.output;
  const std::string js = slurpFile(path("s.json"));
  EXPECT_NE(js.find("\"epsilon_paper_literal_degrees\": null"), std::string::npos) << js;
  EXPECT_NE(js.find("\"lower_bound_is_for\": \"full coverage\""), std::string::npos) << js;
  r = decomp(kComb, "-visibility epsilon -epsilon-rule paper -json '" + path("p.json") + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(slurpFile(path("p.json")).find("\"epsilon_paper_literal_degrees\": null"),
            std::string::npos);
  // Messages in order when stdout and stderr go to one file, and no '\r' progress there.
  r = runTool(kDecomp, "'" + kComb + "' '" + path("out.pcd") + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find('\r'), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("[pcl_astar_decomp] guards"), std::string::npos) << r.output;
  auto c = comb();
  for (auto& p : c) {
    p.normal_x = -p.normal_x;
    p.normal_y = -p.normal_y;
    p.normal_z = -p.normal_z;
  }
  save("inward.pcd", c);
  r = decomp(path("inward.pcd"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_LT(r.output.find("Loaded"), r.output.find("look inward")) << r.output;
  // No PCL noise about fields the tool does not use: a cloud with normals but no curvature.
  pcl::PointCloud<pcl::PointXYZ> xyz;
  pcl::PointCloud<pcl::Normal> nrm;
  for (const auto& p : comb()) {
    xyz.push_back(pcl::PointXYZ(p.x, p.y, p.z));
    nrm.push_back(pcl::Normal(p.normal_x, p.normal_y, p.normal_z));
  }
  pcl::PCLPointCloud2 a, b, ab;
  pcl::toPCLPointCloud2(xyz, a);
  pcl::toPCLPointCloud2(nrm, b);
  b.fields.pop_back(); // drop curvature: x y z normal_x normal_y normal_z only
  pcl::concatenateFields(a, b, ab);
  pcl::io::savePCDFile(path("nocurv.pcd"), ab, Eigen::Vector4f::Zero(),
                       Eigen::Quaternionf::Identity(), true);
  r = decomp(path("nocurv.pcd"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("Failed to find match"), std::string::npos) << r.output;
  // A point-cloud PLY with an empty face element (as some writers emit): no PCL notes about it.
  std::ofstream(path("faces0.ply"))
      << "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
         "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
         "element face 0\nproperty list uchar int vertex_indices\nend_header\n"
         "0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n1 1 0 0 0 1\n";
  r = decomp(path("faces0.ply"));
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("is not handled"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("no fitting callbacks"), std::string::npos) << r.output;
  // One guard is "1 guard"; too few points for an estimate say so.
  pcl::PointCloud<pcl::PointNormal> three;
  for (int i = 0; i < 3; ++i) {
    pcl::PointNormal p;
    p.x = static_cast<float>(i);
    p.y = static_cast<float>(i * i);
    p.z = 1.f;
    p.normal_x = p.normal_y = 0.f;
    p.normal_z = 1.f;
    three.push_back(p);
  }
  save("three.pcd", three);
  r = decomp(path("three.pcd"), "-dim 3 -visibility epsilon");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find(", 1 guard, "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("(fallback: too few points to estimate it)"), std::string::npos)
      << r.output;
  // A directory as input; all-NaN normals point to -normals estimate.
  fs::create_directories(path("indir.pcd"));
  r = decomp(path("indir.pcd"));
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("is a directory"), std::string::npos) << r.output;
  auto nan_normals = comb();
  for (auto& p : nan_normals)
    p.normal_x = p.normal_y = p.normal_z = std::numeric_limits<float>::quiet_NaN();
  save("nan_normals.pcd", nan_normals);
  r = decomp(path("nan_normals.pcd"));
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("-normals estimate computes new ones"), std::string::npos) << r.output;
}

TEST_F(BadInput, VisibleToolSaysWhenNothingIsVisible)
{
  // From far outside the comb, every point facing the viewpoint is a back point.
  auto c = comb();
  c[0].x = std::numeric_limits<float>::quiet_NaN();
  save("c.pcd", c);
  auto r = runTool(PCL_ASTAR_VISIBLE_TOOL, "'" + path("c.pcd") + "' '" + path("v.pcd") +
                                                "' -vp 1000,1000,1000");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("No point is visible"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0 of 7999 valid points visible, 7999 hidden"), std::string::npos)
      << r.output;
  // The library stays silent about the NaN point (PCL's filters do), the tool counts it.
  EXPECT_EQ(r.output.find("[pcl::VisibilityFilter"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1 point had a non-finite position"), std::string::npos) << r.output;
  r = runTool(PCL_ASTAR_VISIBLE_TOOL, "'" + path("c.pcd") + "' '" + path("v.pcd") +
                                           "' -vp 1000,1000,1000 -negative");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("0 of 7999 valid points visible, 7999 hidden"), std::string::npos)
      << r.output;
}

TEST_F(BadInput, OutputFieldsKeepTheirPlaceAndARerunReplacesTheLabel)
{
  // The comb's fields in its order, with label appended; normals replaced where they were.
  auto r = decomp(kComb);
  ASSERT_EQ(r.code, 0) << r.output;
  auto names = [](const std::string& file) {
    pcl::PCLPointCloud2 blob;
    pcl::io::loadPCDFile(file, blob);
    std::string all;
    for (const auto& f : blob.fields)
      all += (all.empty() ? "" : " ") + f.name;
    return all;
  };
  EXPECT_EQ(names(path("out.pcd")), "x y z normal_x normal_y normal_z curvature label");
  // Decomposing the labelled output again: one label field, replaced.
  fs::rename(path("out.pcd"), path("first.pcd"));
  r = decomp(path("first.pcd"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(names(path("out.pcd")), "x y z normal_x normal_y normal_z curvature label");
  EXPECT_EQ(guardsIn(r.output), 3) << r.output;
}
