/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The rows of docs/bad_inputs.md about pcl_astar_render and pcl_astar_visible: guards beyond
 * the points stay in the picture, clouds and guard files of no points, and no output when
 * nothing is kept.
 */
#include "bad_input.h"

#include "../tools/render.h"

#include <pcl_astar/io/cloud_io.h>
#include <pcl_astar/label_colours.h>

#include <png.h>

#include <array>
#include <cstdint>
#include <tuple>
#include <vector>

namespace {

const std::string kRender = PCL_ASTAR_RENDER_TOOL;
const std::string kVisible = PCL_ASTAR_VISIBLE_TOOL;

/** A PNG as 8-bit RGB; empty when it cannot be read. */
std::vector<unsigned char>
readPng(const std::string& path, int& w, int& h)
{
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str()))
    return {};
  img.format = PNG_FORMAT_RGB;
  std::vector<unsigned char> buf(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, buf.data(), 0, nullptr))
    return {};
  w = static_cast<int>(img.width);
  h = static_cast<int>(img.height);
  return buf;
}

/** Pixels of colour \a c in the tile [ox, ox + tile) x [oy, oy + tile) of an RGB image \a w wide. */
std::size_t
pixelsOf(const std::vector<unsigned char>& rgb, int w, int ox, int oy, int tile,
         const std::array<std::uint8_t, 3>& c)
{
  std::size_t n = 0;
  for (int y = oy; y < oy + tile; ++y)
    for (int x = ox; x < ox + tile; ++x) {
      const unsigned char* p = &rgb[(static_cast<std::size_t>(y) * w + x) * 3];
      n += p[0] == c[0] && p[1] == c[1] && p[2] == c[2];
    }
  return n;
}

/** The pixels of a marker's inside (its component's colour, within the white ring) in a tile
 * \a tile pixels wide. */
std::size_t
markerInside(int tile)
{
  const double r = pcl_astar::tools::markerRadius(tile) - 2.5;
  const int ri = static_cast<int>(std::ceil(r));
  std::size_t n = 0;
  for (int dy = -ri; dy <= ri; ++dy)
    for (int dx = -ri; dx <= ri; ++dx)
      n += std::sqrt(static_cast<double>(dx * dx + dy * dy)) <= r;
  return n;
}

/** The faces of the unit cube sampled on a grid, every point labelled 1. */
pcl::PointCloud<pcl::PointXYZL>
labelledCube()
{
  pcl::PointCloud<pcl::PointXYZL> c;
  const int n = 12;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      for (int f = 0; f < 6; ++f) {
        const float a = static_cast<float>(i) / n, b = static_cast<float>(j) / n;
        const float side = static_cast<float>(f % 2);
        pcl::PointXYZL p;
        p.x = f / 2 == 0 ? side : a;
        p.y = f / 2 == 1 ? side : (f / 2 == 0 ? a : b);
        p.z = f / 2 == 2 ? side : b;
        p.label = 1;
        c.push_back(p);
      }
  return c;
}

const char* const kNoPointsXyzl = "# .PCD v0.7 - Point Cloud Data file format\n"
                                  "VERSION 0.7\nFIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\n"
                                  "COUNT 1 1 1 1\nWIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
                                  "POINTS 0\nDATA ascii\n";

} // namespace

TEST_F(BadInput, RenderKeepsGuardsBeyondThePointsInEveryView)
{
  // Guards need not lie within the points' box, and one at its edge needs room for its
  // marker: the frame of every view holds the guards' whole markers too. Fitted to the points
  // only, each view left this guard outside its tile.
  save("cube.pcd", labelledCube());
  pcl::PointCloud<pcl::PointXYZL> guards;
  pcl::PointXYZL inside, outside;
  inside.x = inside.y = inside.z = 0.5f;
  inside.label = 3;
  outside.x = outside.y = outside.z = 4.0f;
  outside.label = 2;
  guards.push_back(inside);
  guards.push_back(outside);
  save("guards.pcd", guards);
  const int tile = 240;
  const auto r = runTool(kRender, "'" + path("cube.pcd") + "' '" + path("guards.pcd") + "' '" +
                                      path("c.png") + "' -size " + std::to_string(tile));
  ASSERT_EQ(r.code, 0) << r.output;
  expectSays(r, "2 guards");
  int w = 0, h = 0;
  const auto rgb = readPng(path("c.png"), w, h);
  ASSERT_EQ(w, 2 * tile);
  ASSERT_EQ(h, 2 * tile);
  const std::size_t whole = markerInside(tile);
  const auto grey_cube = pcl_astar::labelColour(1);
  for (const auto& [ox, oy, view] : {std::tuple{0, 0, "iso"}, std::tuple{tile, 0, "front"},
                                     std::tuple{0, tile, "side"}, std::tuple{tile, tile, "top"}}) {
    EXPECT_EQ(pixelsOf(rgb, w, ox, oy, tile, pcl_astar::labelColour(2)), whole)
        << view << ": the outside guard's marker is cut off or missing";
    // The inside guard is drawn whole as well, over the cube's points.
    EXPECT_EQ(pixelsOf(rgb, w, ox, oy, tile, pcl_astar::labelColour(3)), whole) << view;
    // The points are still drawn (shaded: not their colour's exact value).
    std::size_t drawn = 0;
    for (int y = oy; y < oy + tile; ++y)
      for (int x = ox; x < ox + tile; ++x) {
        const unsigned char* p = &rgb[(static_cast<std::size_t>(y) * w + x) * 3];
        drawn += p[0] == static_cast<unsigned char>(grey_cube[0] * 0.85) &&
                 p[1] == static_cast<unsigned char>(grey_cube[1] * 0.85) &&
                 p[2] == static_cast<unsigned char>(grey_cube[2] * 0.85);
      }
    EXPECT_GT(drawn, 100u) << view << ": the cube is not drawn";
  }
  expectOnlyFiles({"cube.pcd", "guards.pcd", "c.png"});
}

TEST_F(BadInput, RenderRefusesACloudOfNoPoints)
{
  // A header of no points, by hand and as PCL's binary writer pads it (4096 bytes), also
  // with guards: exit 1, the file named, no picture.
  std::ofstream(path("empty.pcd"), std::ios::binary) << kNoPointsXyzl;
  pcl::io::savePCDFileBinary(path("empty_binary.pcd"), pcl::PointCloud<pcl::PointXYZL>());
  save("guards.pcd", labelledCube());
  for (const std::string name : {"empty.pcd", "empty_binary.pcd"}) {
    auto r = runTool(kRender, "'" + path(name) + "' '" + path("out.png") + "'");
    expectError(r, path(name) + " has no points: nothing to draw");
    expectNotSaid(r, "no 'label' field");
    r = runTool(kRender, "'" + path(name) + "' '" + path("guards.pcd") + "' '" +
                             path("out.png") + "'");
    expectError(r, path(name) + " has no points: nothing to draw");
  }
  expectOnlyFiles({"empty.pcd", "empty_binary.pcd", "guards.pcd"});
}

TEST_F(BadInput, RenderDrawsACloudWithAGuardsFileOfNoPoints)
{
  // No guards is still a picture of the cloud: a warning, exit 0.
  save("cube.pcd", labelledCube());
  std::ofstream(path("guards.pcd"), std::ios::binary) << kNoPointsXyzl;
  const auto r = runTool(kRender, "'" + path("cube.pcd") + "' '" + path("guards.pcd") + "' '" +
                                      path("c.png") + "' -size 100");
  ASSERT_EQ(r.code, 0) << r.output;
  expectSays(r, {path("guards.pcd") + " has no points: no guards drawn", "0 guards"});
  int w = 0, h = 0;
  EXPECT_FALSE(readPng(path("c.png"), w, h).empty());
  EXPECT_EQ(w, 200);
  expectOnlyFiles({"cube.pcd", "guards.pcd", "c.png"});
}

TEST_F(BadInput, VisibleWritesNothingWhenNoPointIsKept)
{
  // From far outside the comb nothing is visible. PCL would write a header padded to 4096
  // bytes, and Open3D refuses every PCD of no points: exit 1, the hint, no file.
  auto r = runTool(kVisible, "'" + kComb + "' '" + path("v.pcd") + "' -vp 1000,1000,1000");
  expectError(r, "No point kept: " + path("v.pcd") + " not written");
  expectSays(r, {"0 of 8000 valid points visible, 8000 hidden", "No point is visible from",
                 "Visibility looks from inside a shape"});
  // Under disc visibility (the default) the hint does not name epsilon-visibility, and no
  // banner opens the output.
  expectNotSaid(r, "psilon-visibility");
  expectNotSaid(r, "For more information");
  EXPECT_EQ(r.output.rfind("> Loading", 0), 0u) << r.output;
  expectOnlyFiles({});
  // A cloud of no points has nothing to filter.
  std::ofstream(path("empty.pcd"), std::ios::binary)
      << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z normal_x normal_y normal_z\n"
         "SIZE 4 4 4 4 4 4\nTYPE F F F F F F\nCOUNT 1 1 1 1 1 1\nWIDTH 0\nHEIGHT 1\n"
         "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA ascii\n";
  r = runTool(kVisible, "'" + path("empty.pcd") + "' '" + path("v.pcd") + "' -vp 0,0,0");
  expectError(r, "The input " + path("empty.pcd") + " has no points: nothing to filter");
  expectOnlyFiles({"empty.pcd"});
  // From inside, the kept points are written as before.
  r = runTool(kVisible, "'" + kComb + "' '" + path("v.pcd") + "' -vp 0,0,0");
  ASSERT_EQ(r.code, 0) << r.output;
  pcl::PCLPointCloud2 out;
  ASSERT_EQ(pcl::io::loadPCDFile(path("v.pcd"), out), 0);
  EXPECT_GT(out.width * out.height, 0u);
  EXPECT_TRUE(pcl_astar::io::hasField(out, "normal_x"));
}
