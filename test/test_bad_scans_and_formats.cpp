/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The rows of docs/bad_inputs.md about real scans (PCL's own, skipped when the shared scans
 * are absent), organized clouds, planar clouds, files from other tools (Open3D's doubles,
 * meshes with normals), duplicates, small slips, pcl_astar_visible and the output's fields.
 */
#include "bad_input.h"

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
  expectSays(r, {"a single view from (0, 0, 0)", "A single view is an open surface"});
  EXPECT_GE(guardsIn(r.output), 1) << r.output;
  EXPECT_LE(guardsIn(r.output), 3) << r.output;
  // The rule can be overridden: the spanning-tree orientation alone leaves a few normals
  // pointing away from the sensor, and they cost guards.
  const auto mst = decomp(kScans + "milk.pcd", "-normals estimate");
  ASSERT_EQ(mst.code, 0) << mst.output;
  expectNotSaid(mst, "single view");
}

TEST_F(BadInput, InwardBunnyScanIsOriented)
{
  // Its normals point mostly inward, but their signs also disagree with each other (6.7% of
  // neighbour pairs, 0.2% once oriented): oriented, not all flipped.
  REQUIRE_SCAN("bun0.pcd");
  const auto r = decomp(kScans + "bun0.pcd");
  ASSERT_EQ(r.code, 0) << r.output;
  expectSays(r, "signs of the given normals disagree");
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
  expectSays(r, {"an organized cloud: one view from its sensor", "A single view is an open surface"});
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
  save("org.pcd", c);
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
  expectSays(r, "decomposing in 2D");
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
  expectSays(r, "stores coordinates or normals as doubles: converted to float");
  expectSays(r, "were rounded"); // the 1e-9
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
  expectSays(r, "Using the vertex normals stored in");
  expectNotSaid(r, "look inward");
  EXPECT_NE(slurpFile(path("t.json")).find("\"normal_source\": \"the file's vertex normals\""),
            std::string::npos);
  // OBJ: normals named by the faces (v//n), and an OBJ of v and vn lines only (a cloud).
  r = decompText("t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                          "vn -1 -1 -1\nvn 1 -0.3 -0.3\nvn -0.3 1 -0.3\nvn -0.3 -0.3 1\n"
                          "f 1//1 2//2 3//3\nf 1//1 4//4 2//2\nf 1//1 3//3 4//4\n"
                          "f 2//2 4//4 3//3\n");
  ASSERT_EQ(r.code, 0) << r.output;
  expectSays(r, "Using the vertex normals stored in");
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
  expectSays(r, {"has no faces and no normals", "estimating them"});
}

TEST_F(BadInput, DuplicatedPointsDoNotSpoilTheNormals)
{
  pcl::PointCloud<pcl::PointXYZ> once, thrice;
  for (const auto& p : comb()) {
    once.push_back(pcl::PointXYZ(p.x, p.y, p.z));
    for (int k = 0; k < 3; ++k)
      thrice.push_back(pcl::PointXYZ(p.x, p.y, p.z));
  }
  save("once.pcd", once);
  save("thrice.pcd", thrice);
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
  save("far.pcd", far);
  const auto f = decomp(path("far.pcd"));
  expectSays(f, "distinct positions among 8000 points");
}

TEST_F(BadInput, SmallThingsACarefulUserTripsOn)
{
  // -h lists every option the tool takes.
  auto r = runTool(kDecomp, "-h");
  expectSays(r, {"-leaf n", "-viewpoint x,y,z"});
  // A fixed epsilon with disc visibility (the default): accepted with a warning that no query
  // uses it; the JSON says so.
  r = decomp(kComb, "-epsilon 3 -json '" + path("e.json") + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  expectSays(r, "disc visibility (the default) uses no epsilon");
  EXPECT_NE(slurpFile(path("e.json")).find("\"epsilon_used\": false"), std::string::npos);
  EXPECT_NE(slurpFile(path("e.json")).find("\"epsilon_degrees\": null"), std::string::npos);
  // A fixed epsilon with an estimation rule: refused, not silently ignored.
  r = decomp(kComb, "-epsilon 3 -epsilon-rule paper");
  expectError(r, "would be ignored");
  // The paper's literal epsilon is null unless the paper rule ran; the bound is labelled.
  r = decomp(kComb, "-coverage 0.9 -json '" + path("s.json") + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  expectSays(r, "(for full coverage)");
  const std::string js = slurpFile(path("s.json"));
  EXPECT_NE(js.find("\"epsilon_paper_literal_degrees\": null"), std::string::npos) << js;
  EXPECT_NE(js.find("\"lower_bound_is_for\": \"full coverage\""), std::string::npos) << js;
  r = decomp(kComb, "-visibility epsilon -epsilon-rule paper -json '" + path("p.json") + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(slurpFile(path("p.json")).find("\"epsilon_paper_literal_degrees\": null"),
            std::string::npos);
}

TEST_F(BadInput, MessagesComeInOrderAndWithoutPclNoise)
{
  // Messages in order when stdout and stderr go to one file, and no '\r' progress there.
  auto r = runTool(kDecomp, "'" + kComb + "' '" + path("out.pcd") + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  expectNotSaid(r, "\r");
  expectSays(r, "[pcl_astar_decomp] placing guards");
  auto c = comb();
  flipNormals(c);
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
  expectNotSaid(r, "Failed to find match");
  // A point-cloud PLY with an empty face element (as some writers emit): no PCL notes about it.
  r = decompText("faces0.ply",
                 "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                 "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
                 "element face 0\nproperty list uchar int vertex_indices\nend_header\n"
                 "0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n1 1 0 0 0 1\n");
  EXPECT_EQ(r.code, 0) << r.output;
  expectNotSaid(r, "is not handled");
  expectNotSaid(r, "no fitting callbacks");
}

TEST_F(BadInput, TinyCloudsDirectoriesAndNaNNormalsSaySo)
{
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
  auto r = decomp(path("three.pcd"), "-dim 3 -visibility epsilon");
  ASSERT_EQ(r.code, 0) << r.output;
  expectSays(r, {", 1 guard, ", "(fallback: too few points to estimate it)"});
  // A directory as input; all-NaN normals point to -normals estimate.
  fs::create_directories(path("indir.pcd"));
  r = decomp(path("indir.pcd"));
  expectError(r, "is a directory");
  auto nan_normals = comb();
  for (auto& p : nan_normals)
    p.normal_x = p.normal_y = p.normal_z = std::numeric_limits<float>::quiet_NaN();
  save("nan_normals.pcd", nan_normals);
  r = decomp(path("nan_normals.pcd"));
  expectError(r, "-normals estimate computes new ones");
}

TEST_F(BadInput, VisibleToolSaysWhenNothingIsVisible)
{
  // From far outside the comb, every point facing the viewpoint is a back point.
  auto c = comb();
  c[0].x = std::numeric_limits<float>::quiet_NaN();
  save("c.pcd", c);
  auto r = runTool(PCL_ASTAR_VISIBLE_TOOL, "'" + path("c.pcd") + "' '" + path("v.pcd") +
                                                "' -vp 1000,1000,1000");
  EXPECT_EQ(r.code, 1) << r.output; // no point kept: nothing written (no empty PCD Open3D reads)
  expectSays(r, {"No point is visible", "0 of 7999 valid points visible, 7999 hidden"});
  expectOnlyFiles({"c.pcd"});
  // The library stays silent about the NaN point (PCL's filters do), the tool counts it.
  expectNotSaid(r, "[pcl::VisibilityFilter");
  expectSays(r, "1 point had a non-finite position");
  r = runTool(PCL_ASTAR_VISIBLE_TOOL, "'" + path("c.pcd") + "' '" + path("v.pcd") +
                                           "' -vp 1000,1000,1000 -negative");
  EXPECT_EQ(r.code, 0) << r.output;
  expectSays(r, "0 of 7999 valid points visible, 7999 hidden");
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
