/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * pcl_astar_io on its own: the validated loaders and the field merge of the labelled output.
 */
#include <pcl_astar/io/cloud_io.h>
#include <pcl_astar/io/mesh_io.h>

#include <pcl/io/pcd_io.h>

#include <gtest/gtest.h>

#include <array>
#include <stdexcept>
#include <limits>
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

namespace {

std::string
writeFile(const std::string& name, const std::string& text)
{
  const std::string path = testing::TempDir() + "pcl_astar_test_io_" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

const char* kPcdHeader = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                         "COUNT 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 1 2 3 1 0 0 0\nPOINTS 3\n";

} // namespace

TEST(CloudIo, LoadsAPcdWithItsViewpoint)
{
  const auto path = writeFile("ok.pcd", std::string(kPcdHeader) + "DATA ascii\n0 0 0\n1 0 0\n0 1 0\n");
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  ASSERT_TRUE(pcl_astar::io::loadCloud(path, blob, &origin, &orientation));
  EXPECT_EQ(blob.width * blob.height, 3u);
  EXPECT_EQ(origin.head<3>(), Eigen::Vector3f(1, 2, 3));
  EXPECT_TRUE(pcl_astar::io::checkFields(blob, path, false));
  EXPECT_FALSE(pcl_astar::io::checkFields(blob, path, true)); // no normals
  EXPECT_EQ(pcl_astar::io::normalFieldCount(blob), 0);
  pcl::PointCloud<pcl::PointNormal> cloud;
  pcl_astar::io::fromBlobPositionsOnly(blob, cloud);
  ASSERT_EQ(cloud.size(), 3u);
  EXPECT_EQ(cloud[1].x, 1.f);
  EXPECT_EQ(cloud[1].normal_x, 0.f);
}

TEST(CloudIo, RefusesWhatWouldCrashPclsReaders)
{
  std::string why;
  // A keyword line after DATA (PCL 1.13 would take it as a header line and crash).
  const auto after_data = writeFile("after.pcd", std::string(kPcdHeader) + "DATA ascii\nCOLUMNS.9\n");
  EXPECT_FALSE(pcl_astar::io::validatePcdHeader(after_data, why));
  EXPECT_FALSE(why.empty());
  pcl::PCLPointCloud2 blob;
  EXPECT_FALSE(pcl_astar::io::loadCloud(after_data, blob));
  // A PLY claiming far more vertices than the file holds.
  const auto huge = writeFile("huge.ply", "ply\nformat binary_little_endian 1.0\nelement vertex "
                                          "4000000000\nproperty float x\nproperty float y\n"
                                          "property float z\nend_header\n");
  EXPECT_FALSE(pcl_astar::io::validatePlyHeader(huge, why));
  EXPECT_FALSE(pcl_astar::io::loadCloud(writeFile("empty.pcd", ""), blob));
  EXPECT_FALSE(pcl_astar::io::loadCloud(testing::TempDir(), blob)); // a directory
  EXPECT_FALSE(pcl_astar::io::loadCloud(writeFile("x.xyz", "0 0 0\n"), blob));
}

TEST(CloudIo, MergeFieldsKeepsLayoutAndReplacesInPlace)
{
  pcl::PointCloud<pcl::PointXYZRGB> base(2, 2); // organized 2 x 2
  for (std::size_t i = 0; i < 4; ++i) {
    base[i].x = static_cast<float>(i);
    base[i].r = static_cast<std::uint8_t>(10 * i);
  }
  pcl::PointCloud<pcl::PointXYZL> extra(2, 2);
  for (std::size_t i = 0; i < 4; ++i) {
    extra[i].x = 100.f + static_cast<float>(i); // replaces base's x, in its place
    extra[i].label = static_cast<std::uint32_t>(i + 1);
  }
  pcl::PCLPointCloud2 b, e, out;
  pcl::toPCLPointCloud2(base, b);
  pcl::toPCLPointCloud2(extra, e);
  pcl_astar::io::mergeFields(b, e, out);
  EXPECT_EQ(out.width, 2u);
  EXPECT_EQ(out.height, 2u);
  ASSERT_GE(out.fields.size(), 5u);
  EXPECT_EQ(out.fields[0].name, "x");
  EXPECT_TRUE(pcl_astar::io::hasField(out, "rgb"));
  EXPECT_EQ(out.fields.back().name, "label");
  pcl::PointCloud<pcl::PointXYZRGBL> merged;
  pcl::fromPCLPointCloud2(out, merged);
  EXPECT_EQ(merged[3].x, 103.f);
  EXPECT_EQ(merged[3].r, 30);
  EXPECT_EQ(merged[3].label, 4u);
}

TEST(CloudIo, PositionsOnlyAreReadStraightFromTheRecords)
{
  // x y z among other fields, in another order, of an organized cloud: the same positions as
  // PCL's own conversion, zero normals, the layout kept.
  pcl::PointCloud<pcl::PointXYZRGBL> in(4, 3);
  for (std::size_t i = 0; i < in.size(); ++i) {
    in[i].x = static_cast<float>(i) + 0.25f;
    in[i].y = -static_cast<float>(i);
    in[i].z = 2.f * static_cast<float>(i);
    in[i].label = 7u;
  }
  in[5].x = std::numeric_limits<float>::quiet_NaN();
  in.is_dense = false;
  pcl::PCLPointCloud2 blob;
  pcl::toPCLPointCloud2(in, blob);
  std::reverse(blob.fields.begin(), blob.fields.end()); // the order of the fields does not matter
  pcl::PointCloud<pcl::PointNormal> out;
  pcl_astar::io::fromBlobPositionsOnly(blob, out);
  ASSERT_EQ(out.size(), in.size());
  EXPECT_EQ(out.width, 4u);
  EXPECT_EQ(out.height, 3u);
  EXPECT_FALSE(out.is_dense);
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (i != 5)
      EXPECT_EQ(out[i].x, in[i].x);
    EXPECT_EQ(out[i].y, in[i].y);
    EXPECT_EQ(out[i].z, in[i].z);
    EXPECT_EQ(out[i].normal_x, 0.f);
    EXPECT_EQ(out[i].curvature, 0.f);
  }
  EXPECT_TRUE(std::isnan(out[5].x));
  for (auto& f : blob.fields)
    if (f.name == "y")
      f.datatype = pcl::PCLPointField::FLOAT64;
  EXPECT_THROW(pcl_astar::io::fromBlobPositionsOnly(blob, out), std::invalid_argument);
  pcl::PCLPointCloud2 empty;
  pcl_astar::io::fromBlobPositionsOnly(empty, out);
  EXPECT_TRUE(out.empty());
}

namespace {

/** An organized XYZRGB base of more points than one written block (65,536) and an XYZL cloud
 * of the same layout whose x y z replace base's, in their place, as blobs, and their merge. */
struct MergeInputs {
  static constexpr std::uint32_t width = 300, height = 250;
  pcl::PCLPointCloud2 b, e, merged;
  MergeInputs()
  {
    pcl::PointCloud<pcl::PointXYZRGB> base(width, height);
    for (std::size_t i = 0; i < base.size(); ++i) {
      base[i].x = static_cast<float>(i);
      base[i].y = 2.f;
      base[i].z = 1.f;
      base[i].r = static_cast<std::uint8_t>(i % 251);
    }
    pcl::PointCloud<pcl::PointXYZL> extra(width, height);
    for (std::size_t i = 0; i < extra.size(); ++i) {
      extra[i].x = 7.f + static_cast<float>(i);
      extra[i].y = -static_cast<float>(i) * 0.5f;
      extra[i].z = 0.f;
      extra[i].label = static_cast<std::uint32_t>(i * 3 + 1);
    }
    pcl::toPCLPointCloud2(base, b);
    pcl::toPCLPointCloud2(extra, e);
    pcl_astar::io::mergeFields(b, e, merged);
  }
};

std::string
fileBytes(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

} // namespace

TEST(CloudIo, WriteMergedBinaryWritesWhatPclWritesForTheMergedCloud)
{
  // The file reads back as the merged cloud, with its sensor pose, and its bytes are those of
  // pcl::PCDWriter::writeBinary.
  MergeInputs in;
  const std::uint32_t width = MergeInputs::width, height = MergeInputs::height;
  const std::size_t points = std::size_t(width) * height;
  auto& b = in.b;
  const auto& e = in.e;
  const Eigen::Vector4f origin(1.f, 2.f, 3.f, 0.f);
  const Eigen::Quaternionf orientation(0.f, 1.f, 0.f, 0.f);
  const std::string ours = testing::TempDir() + "/pcl_astar_merged_stream.pcd";
  const std::string pcls = testing::TempDir() + "/pcl_astar_merged_pcl.pcd";
  std::size_t filled = 0;
  auto fill = [&](std::size_t begin, std::size_t end, std::uint8_t* out) {
    std::memcpy(out, e.data.data() + begin * e.point_step, (end - begin) * e.point_step);
    filled += end - begin;
  };
  ASSERT_TRUE(pcl_astar::io::writeMergedBinary(ours, b, e.fields, e.point_step, fill, origin,
                                               orientation));
  EXPECT_EQ(filled, points);
  ASSERT_GE(pcl::PCDWriter().writeBinary(pcls, in.merged, origin, orientation), 0);
  const std::string a = fileBytes(ours), z = fileBytes(pcls);
  ASSERT_LE(a.size(), z.size());
  EXPECT_EQ(a, z.substr(0, a.size())); // PCL pads its file to a whole page with zeros
  EXPECT_EQ(z.find_first_not_of('\0', a.size()), std::string::npos);
  pcl::PointCloud<pcl::PointXYZRGBL> back;
  Eigen::Vector4f o;
  Eigen::Quaternionf q;
  pcl::PCLPointCloud2 blob;
  int version = 0;
  ASSERT_EQ(pcl::PCDReader().read(ours, blob, o, q, version), 0);
  pcl::fromPCLPointCloud2(blob, back);
  ASSERT_EQ(back.width, width);
  ASSERT_EQ(back.height, height);
  EXPECT_EQ(back[70000].x, 70007.f);
  EXPECT_EQ(back[70000].y, -35000.f);
  EXPECT_EQ(back[70000].z, 0.f);
  EXPECT_EQ(back[70000].r, 70000 % 251);
  EXPECT_EQ(back[70000].label, 210001u);
  EXPECT_EQ(o, origin);
  // A file that cannot be opened, or a base that holds fewer bytes than its points need.
  EXPECT_FALSE(pcl_astar::io::writeMergedBinary(testing::TempDir() + "/no/such/dir/x.pcd", b,
                                                e.fields, e.point_step, fill, origin, orientation));
  b.data.resize(b.data.size() / 2);
  EXPECT_FALSE(pcl_astar::io::writeMergedBinary(ours, b, e.fields, e.point_step, fill, origin,
                                                orientation));
  std::remove(ours.c_str());
  std::remove(pcls.c_str());
}

TEST(MeshIo, ObjWithFacesBecomesOutwardPoints)
{
  // A tetrahedron wound counter-clockwise from outside.
  const auto path = writeFile("tetra.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                                           "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  pcl::PointCloud<pcl::PointNormal> out;
  pcl_astar::MeshReport report;
  std::string error;
  ASSERT_TRUE(pcl_astar::io::loadMeshAsPoints(path, "obj", out, report, error)) << error;
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(report.normals, pcl_astar::MeshReport::Normals::Faces);
  const Eigen::Vector3f centre(0.25f, 0.25f, 0.25f);
  for (const auto& p : out)
    EXPECT_GT(p.getNormalVector3fMap().dot(p.getVector3fMap() - centre), 0.f);
  const auto bad = writeFile("bad.obj", "v 0 0 0\nf 1 2 3\n");
  EXPECT_FALSE(pcl_astar::io::loadMeshAsPoints(bad, "obj", out, report, error));
  EXPECT_NE(error.find("vertex"), std::string::npos) << error;
}

TEST(MeshIo, PlyHeadersAreCheckedLineByLineWithTheFaultNamed)
{
  const std::string ok = "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 3\n"
                         "property float x\nproperty float y\nproperty float z\nelement face 1\n"
                         "property list uchar int vertex_indices\nend_header\n"
                         "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  std::string why;
  long long faces = -1;
  EXPECT_TRUE(pcl_astar::io::validatePlyHeader(writeFile("ok.ply", ok), why, &faces)) << why;
  EXPECT_EQ(faces, 1);
  const std::pair<std::string, std::string> bad[] = {
      {"plx\nformat ascii 1.0\nend_header\n", "it does not start with 'ply'"},
      {"ply\nformat utf8 1.0\nend_header\n", "unknown format 'utf8'"},
      {"ply\nformat ascii 1.0\nproperty float x\nend_header\n", "a property comes before any element"},
      {"ply\nformat ascii 1.0\nelement vertex many\nend_header\n", "element 'vertex' has no valid count"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty half x\nend_header\n0\n",
       "unknown property type 'half'"},
      {"ply\nformat ascii 1.0\nelement face 1\nproperty list uchar text v\nend_header\n3 0 1 2\n",
       "unknown list property types"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nvertices 3\nend_header\n",
       "unknown header line 'vertices'"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", "no end_header"},
      {"ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\n"
       "property float y\nproperty float z\nend_header\n0123456789",
       "the header declares more data than the file holds"},
  };
  for (const auto& [text, message] : bad) {
    why.clear();
    EXPECT_FALSE(pcl_astar::io::validatePlyHeader(writeFile("bad.ply", text), why)) << text;
    EXPECT_NE(why.find(message), std::string::npos) << "got '" << why << "' for\n" << text;
  }
}

namespace {

/** What readObj reads from one file. */
struct Obj {
  std::vector<std::array<double, 3>> v, vn;
  std::vector<std::vector<long>> f;
  std::string why;
  bool
  read(const std::string& path)
  {
    return pcl_astar::io::readObj(path, v, f, vn, why);
  }
};

/** readObj refuses an OBJ file of \a text, with \a message in its error. */
void
expectBadObj(const std::string& text, const std::string& message)
{
  Obj obj;
  EXPECT_FALSE(obj.read(writeFile("bad.obj", text))) << text;
  EXPECT_NE(obj.why.find(message), std::string::npos) << "got '" << obj.why << "' for\n" << text;
}

} // namespace

TEST(MeshIo, ObjRecordsAreReadWithTheirLineInEveryError)
{
  // Relative indices, v//n references summed per vertex.
  Obj obj;
  ASSERT_TRUE(obj.read(writeFile("ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 2\n"
                                           "f 1//1 2//2 -1//-1\nf -3/7/2 2 3\n")))
      << obj.why;
  EXPECT_EQ(obj.f, (std::vector<std::vector<long>>{{0, 1, 2}, {0, 1, 2}}));
  // Vertex 1's normal is the sum of 1//1 and -3/7/2's.
  EXPECT_EQ(obj.vn, (std::vector<std::array<double, 3>>{{0.0, 0.0, 3.0}, {0.0, 0.0, 2.0}, {0.0, 0.0, 2.0}}));
  const std::pair<std::string, std::string> bad[] = {
      {"v 0 0 0\nv 1 x 0\n", ":2: malformed vertex line"},
      {"v 0 0 0\n\nvn 0 0\n", ":3: malformed normal line"},
      {"v 0 0 0\nf 1 a 1\n", ":2: malformed face index 'a'"},
      {"v 0 0 0\nvn 0 0 1\nf 1//x 1 1\n", ":3: malformed normal index '1//x'"},
      {"v 0 0 0\nvn 0 0 1\nf 1//4 1 1\n", "a face names normal 4 but the file has 1"},
  };
  for (const auto& [text, message] : bad)
    expectBadObj(text, message);
  EXPECT_FALSE(obj.read(testing::TempDir() + "no_such_file.obj"));
  EXPECT_NE(obj.why.find("cannot open"), std::string::npos);
}

TEST(MeshIo, ObjNumbersAreReadInAnyOfTheirWrittenForms)
{
  // Signs, exponents, tabs, Windows line ends and trailing fields (a w, vertex colours) as the
  // streams read them; what is not a finite number is a malformed line, as it was.
  Obj obj;
  ASSERT_TRUE(obj.read(writeFile("forms.obj", "v +1.5 -2e-1 3E2\r\nv\t0\t\t1  0 0.5 0.5 0.5\r\n"
                                              "v .25 -0 1e+1 1.0\nvn 0 0 +1\r\nf +1//1\t2//1 -1//1\r\n")))
      << obj.why;
  EXPECT_EQ(obj.v, (std::vector<std::array<double, 3>>{{1.5, -0.2, 300.0}, {0.0, 1.0, 0.0}, {0.25, -0.0, 10.0}}));
  EXPECT_EQ(obj.f, (std::vector<std::vector<long>>{{0, 1, 2}}));
  EXPECT_EQ(obj.vn, (std::vector<std::array<double, 3>>{{0.0, 0.0, 1.0}, {0.0, 0.0, 1.0}, {0.0, 0.0, 1.0}}));
  for (const char* text : {"v 0 0 inf\n", "v nan 0 0\n", "v 1e999 0 0\n", "v 0 +-1 0\n", "v 0 0\n", "v 1,2,3\n"})
    expectBadObj(text, ":1: malformed vertex line");
  for (const char* text : {"v 0 0 0\nf 1 2 99999999999999999999\n", "v 0 0 0\nf /1 1 1\n"})
    expectBadObj(text, ":2: malformed face index");
}
