/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * One test per row of docs/bad_inputs.md: what pcl_astar_decomp does with each bad input
 * (clouds, files, options, outputs; the scans and other formats are in
 * test_bad_scans_and_formats.cpp). Every case checks the exit code, the message or the
 * documented result, and that no partial or temporary output file is left behind.
 */
#include "bad_input.h"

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
  expectSays(r, "1600 points had a non-finite position or a zero normal");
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
  flipNormals(c);
  save("inward.pcd", c);
  // By default they are flipped, said so, and the comb gets its 3 guards.
  const auto r = decomp(path("inward.pcd"));
  ASSERT_EQ(r.code, 0) << r.output;
  expectSays(r, {"The given normals look inward (orientation score", "all flipped"});
  EXPECT_EQ(guardsIn(r.output), 3) << r.output;
  // Asked to keep them, the tool stops rather than decompose with inward normals.
  const auto kept = decomp(path("inward.pcd"), "-normals keep");
  expectError(kept, "look inward");
  expectNotSaid(kept, "guards");
  const auto flipped = decomp(path("inward.pcd"), "-normals flip");
  ASSERT_EQ(flipped.code, 0) << flipped.output;
  expectNotSaid(flipped, "look inward");
  EXPECT_EQ(guardsIn(flipped.output), 3) << flipped.output;
  const auto bad = decomp(path("inward.pcd"), "-normals sideways");
  expectFailed(bad, "-normals must be keep, flip, orient, estimate or viewpoint");
  // orient detects that every normal points inward and flips them all.
  const auto oriented = decomp(path("inward.pcd"), "-normals orient");
  ASSERT_EQ(oriented.code, 0) << oriented.output;
  expectSays(oriented, std::to_string(c.size()) + " flipped");
  expectNotSaid(oriented, "look inward");
  EXPECT_EQ(guardsIn(oriented.output), 3) << oriented.output;
}

TEST_F(BadInput, MixedNormalsAreOriented)
{
  auto c = comb();
  flipNormals(c, 3);
  save("mixed.pcd", c);
  const auto r = decomp(path("mixed.pcd"), "-normals orient");
  ASSERT_EQ(r.code, 0) << r.output;
  expectSays(r, std::to_string((c.size() + 2) / 3) + " flipped");
  EXPECT_EQ(guardsIn(r.output), 3) << r.output;
}

TEST_F(BadInput, MissingOrPartialNormals)
{
  save("xyz.pcd", positionsOf(comb()));
  // Without normals they are estimated (the default) ...
  const auto est = decomp(path("xyz.pcd"));
  ASSERT_EQ(est.code, 0) << est.output;
  expectSays(est, "has no normals: estimating them");
  EXPECT_GE(guardsIn(est.output), 3) << est.output;
  EXPECT_LE(guardsIn(est.output), 8) << est.output;
  // ... unless the user asked to keep or flip normals that are not there.
  for (const char* m : {"keep", "flip", "orient"}) {
    const auto r = decomp(path("xyz.pcd"), std::string("-normals ") + m);
    EXPECT_NE(r.code, 0) << m;
    expectSays(r, "has no normals");
  }
  // Two of the three normal fields.
  const std::string head =
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z normal_x normal_y\nSIZE 4 4 4 4 4\nTYPE F F F F F\n"
      "COUNT 1 1 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n"
      "0 0 0 1 0\n1 0 0 1 0\n";
  const auto r = decompText("partial.pcd", head);
  expectFailed(r, "has only 2 of the fields normal_x normal_y normal_z");
  // A planar cloud without normals cannot be estimated in 2D.
  pcl::PointCloud<pcl::PointXYZ> flat;
  for (int i = 0; i < 200; ++i)
    flat.push_back(pcl::PointXYZ(std::cos(i * 0.0314f), std::sin(i * 0.0314f), 0.f));
  save("flat.pcd", flat);
  const auto f = decomp(path("flat.pcd"));
  expectFailed(f, "cannot be estimated for a 2D");
  // Points with no neighbourhood to estimate from: duplicates of one point, in 3D.
  pcl::PointCloud<pcl::PointXYZ> dup;
  for (int i = 0; i < 50; ++i)
    dup.push_back(pcl::PointXYZ(1.f, 2.f, 3.f));
  save("dup.pcd", dup);
  auto d = decomp(path("dup.pcd"), "-dim 3");
  expectFailed(d, "All 50 finite points");
  // The same without -dim: said the same way, not "decomposing in 2D" first (and one point).
  d = decomp(path("dup.pcd"));
  expectError(d, "are at one position: no normal can be estimated");
  expectNotSaid(d, "2D");
  pcl::PointCloud<pcl::PointXYZ> one;
  one.push_back(pcl::PointXYZ(1.f, 2.f, 3.f));
  save("one.pcd", one);
  d = decomp(path("one.pcd"));
  expectError(d, "All 1 finite points");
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
  expectSays(r, "coverage 100.00%");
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
  expectSays(r, "coverage 100.00%");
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
  expectSays(b, "coverage 100.00%");
}

namespace {

/** The comb with its positions scaled by \a s. */
pcl::PointCloud<pcl::PointNormal>
scaledComb(float s)
{
  pcl::PointCloud<pcl::PointNormal> out = comb();
  for (auto& p : out) {
    p.x *= s;
    p.y *= s;
    p.z *= s;
  }
  return out;
}

} // namespace

TEST_F(BadInput, CloudsBeyondTheScalesOfFloatsAreRefusedWithTheReason)
{
  // Squared distances are single precision: the comb scaled by 1e-25 (spacing about 1e-27,
  // squared 1e-54) and by 1e20 (squares past 3.4e38) cannot be decomposed, and each says why
  // and what to do; with and without normals (the estimate refuses them too). Scaled by 1e-9
  // and 1e15, both within the range, it decomposes with the guards of the comb itself.
  expectCloudRefused("tiny.pcd", scaledComb(1e-25f), "scale the points up");
  std::remove(path("tiny.pcd").c_str());
  expectCloudRefused("huge.pcd", scaledComb(1e20f), "scale the points down");
  std::remove(path("huge.pcd").c_str());
  save("tiny_xyz.pcd", positionsOf(scaledComb(1e-25f)));
  expectFailed(decomp(path("tiny_xyz.pcd")), "the points span only");
  expectOnlyFiles({"tiny_xyz.pcd"});
  const auto base = decomp(kComb);
  ASSERT_EQ(base.code, 0) << base.output;
  for (const float s : {1e-9f, 1e15f}) {
    save("in_range.pcd", scaledComb(s));
    const auto r = decomp(path("in_range.pcd"));
    ASSERT_EQ(r.code, 0) << s << "\n" << r.output;
    EXPECT_EQ(guardsIn(r.output), guardsIn(base.output)) << s << "\n" << r.output;
  }
}

TEST_F(BadInput, VisibilityToolAndFilterRefuseCloudsBeyondTheScalesOfFloats)
{
  // The comb scaled by 1e20, as above: an error, not "nothing is visible" and an empty file.
  save("huge_v.pcd", scaledComb(1e20f));
  const auto v = runTool(PCL_ASTAR_VISIBLE_TOOL, "'" + path("huge_v.pcd") + "' '" + path("v.pcd") + "' -vp 0,0,0");
  expectFailed(v, "scale the points down");
  expectNotSaid(v, "No point is visible");
  expectOnlyFiles({"huge_v.pcd"});
  for (const auto model : {pcl_astar::core::VisibilityModel::Disc, pcl_astar::core::VisibilityModel::Epsilon}) {
    pcl::VisibilityFilter<pcl::PointNormal> filter;
    filter.setVisibilityModel(model);
    pcl::Indices kept;
    filter.setInputCloud(scaledComb(1e20f).makeShared());
    filter.filter(kept);
    EXPECT_TRUE(kept.empty());
    EXPECT_NE(filter.getLastError().find("scale the points down"), std::string::npos) << filter.getLastError();
    filter.setInputCloud(scaledComb(1.f).makeShared());
    filter.filter(kept);
    EXPECT_FALSE(kept.empty());
    EXPECT_EQ(filter.getLastError(), "");
  }
}

TEST_F(BadInput, TruncatedPcd)
{
  std::ifstream src(kComb, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(src)), std::istreambuf_iterator<char>());
  std::ofstream(path("cut.pcd"), std::ios::binary) << bytes.substr(0, bytes.size() / 3);
  const auto r = decomp(path("cut.pcd"));
  expectFailed(r, "Cannot parse");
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
  expectFailed(r, "Cannot parse");
  r = decomp(path("three.pcd"));
  expectFailed(r, "SIZE of field 'normal_z' must be 1, 2, 4 or 8");
  // Doubles (as Open3D writes them) are converted to float; these values are exact floats.
  r = decomp(path("double.pcd"));
  EXPECT_EQ(r.code, 0) << r.output;
  expectSays(r, "converted to float without loss");
  // A coordinate that is neither float nor double is still refused.
  std::ofstream(path("int16.pcd")) << head << "SIZE 2 4 4 4 4 4\nTYPE I F F F F F\n" << tail;
  r = decomp(path("int16.pcd"));
  expectError(r, "field 'x' is not one 4-byte float");
  expectOnlyFiles({"short.pcd", "three.pcd", "double.pcd", "int16.pcd", "out.pcd"});
}

TEST_F(BadInput, PlyWithFacesButNoVertices)
{
  const auto r = decompText("novert.ply",
                            "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                            "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                            "end_header\n3 0 1 2\n");
  EXPECT_NE(r.code, 0);
  EXPECT_TRUE(r.output.find("faces but no vertices") != std::string::npos ||
              r.output.find("Cannot use") != std::string::npos)
      << r.output;
  expectOnlyFiles({"novert.ply"});
}

TEST_F(BadInput, FileProblems)
{
  auto r = decomp(path("missing.pcd"));
  expectFailed(r, "Cannot open");
  r = decompText("cloud.xyz", "0 0 0\n");
  expectFailed(r, "Unknown input extension");
  r = runTool(kDecomp, "'" + kComb + "' '" + path("no/such/dir/out.pcd") + "' -quiet");
  expectFailed(r, "Cannot write output");
  // An output folder without write permission (root ignores permissions: then skipped).
  fs::create_directories(path("ro"));
  fs::permissions(path("ro"), fs::perms::owner_read | fs::perms::owner_exec);
  if (std::ofstream(path("ro/probe")).good()) {
    fs::remove(path("ro/probe"));
  }
  else {
    r = runTool(kDecomp, "'" + kComb + "' '" + path("ro/out.pcd") + "' -quiet");
    expectFailed(r, "Cannot write output");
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
  expectError(r, "Refusing to write");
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
  expectError(r, "is a directory");
  expectNotSaid(r, "Loaded");
  r = runTool(kDecomp, "'" + kComb + "' '" + path("o.pcd") + "' -guards '" + path("g.pcd") +
                           "' -json '" + path("s.json") + "' -png '" + path("dir.png") +
                           "' -quiet");
  expectError(r, "is a directory");
  // Nothing of the other outputs may have been written.
  expectOnlyFiles({"adir.pcd", "dir.png"});
  EXPECT_TRUE(fs::is_empty(path("adir.pcd")));
  EXPECT_TRUE(fs::is_empty(path("dir.png")));
}

TEST_F(BadInput, ASignalLeavesNoTemporaryFile)
{
  // A cloud without normals, large enough that estimating them takes a while; the outputs'
  // temporary files exist from the start of the run, so the signal is sent once one is seen.
  save("big.pcd", *pcl_astar::test::positionsCloud(pcl_astar::test::sampleSphere(3, 400000, 1.0, 7)));
  // Any signal that ends the process and can be caught, not only the terminal's.
  for (const int sig : {SIGINT, SIGTERM, SIGUSR1, SIGALRM}) {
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
  expectError(r, "-epsilon 1e-300 degrees is too small");
  // 0.02 degrees in 3D would need 0.97 GB of bucket minima per query: refused with the figure.
  r = decomp(kComb, "-epsilon 0.02");
  expectError(r, "927 MiB");
  expectSays(r, "use at least 0.038");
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
  expectError(r, "a header line 'COLUMNS.975' follows the DATA line");
  expectOnlyFiles({"cols.pcd"});
}

TEST_F(BadInput, PcdFoundByFuzzingIsRefused)
{
  // The fuzzer's own file, where the shared data holds it.
  const std::string shared = std::string(PCL_ASTAR_SHARED_DATA_DIR) + "/../bad/columns_line_segfault.pcd";
  if (!fs::exists(shared))
    GTEST_SKIP() << shared << " absent";
  const auto r = decomp(shared);
  expectError(r, "follows the DATA line");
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
  expectSays(r, "toward the sensor at (0, 0, 5)");
  r = decomp(path("v.pcd"), "-viewpoint 1e39,0,0");
  expectError(r, "-viewpoint needs three finite numbers");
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
  EXPECT_TRUE(extracted(astar).empty());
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
    const auto components = extracted(astar);
    ASSERT_FALSE(components.empty());
    EXPECT_LE(astar.getLowerBound(), components.size()) << "seed " << seed;
  }
}

// ---- Real scans: PCL's own test clouds with default options ----

