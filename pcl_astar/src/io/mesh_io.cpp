/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_astar/io/cloud_io.h>
#include <pcl_astar/io/mesh_io.h>

#include <pcl/PolygonMesh.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <string_view>
#include <type_traits>

namespace pcl_astar {
namespace io {

namespace {

/** Blanks as the classic locale has them. */
bool
blank(char c)
{
  return c == ' ' || c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r';
}

/** The number at p (after blanks and an optional sign), as operator>> / std::stol read one: the
 * longest number there, p moved past it. False when there is none, when it is out of range, and
 * for a double that is not finite (operator>> takes no inf or nan either). std::from_chars,
 * where a std::istringstream per line made the reading of a mesh cost as much as a tenth of
 * its decomposition. */
template <typename T>
bool
readNumber(const char*& p, const char* end, T& out)
{
  while (p < end && blank(*p))
    ++p;
  if (p < end && *p == '+') {
    ++p;
    if (p < end && *p == '-')
      return false;
  }
  const auto [q, ec] = std::from_chars(p, end, out);
  if (ec != std::errc())
    return false;
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(out))
      return false;
  }
  p = q;
  return true;
}

/** The three numbers of a v or vn record, after its first \a skip characters. */
bool
readTriple(const std::string& line, std::size_t skip, std::array<double, 3>& out)
{
  const char* p = line.data() + std::min(skip, line.size());
  const char* end = line.data() + line.size();
  return readNumber(p, end, out[0]) && readNumber(p, end, out[1]) && readNumber(p, end, out[2]);
}

/** An f record: its vertex indices, 0-based (relative ones counted back from the \a vertices
 * and \a normals read so far), into \a f; the (vertex, normal) pairs of its v/t/n and v//n
 * tokens appended to \a refs. Returns what is malformed, or an empty string. */
std::string
readFace(const std::string& line,
         std::size_t vertices,
         std::size_t normals,
         std::vector<long>& f,
         std::vector<std::pair<long, long>>& refs)
{
  const char* p = line.data() + std::min<std::size_t>(2, line.size());
  const char* const end = line.data() + line.size();
  for (;;) {
    while (p < end && blank(*p))
      ++p;
    if (p == end)
      break;
    const char* const tok = p;
    while (p < end && !blank(*p))
      ++p;
    const std::string_view token(tok, static_cast<std::size_t>(p - tok));
    const auto slash = token.find('/');
    const char* at = tok;
    long idx = 0;
    if (!readNumber(at, tok + std::min(slash, token.size()), idx))
      return "malformed face index '" + std::string(token) + "'";
    f.push_back(idx > 0 ? idx - 1 : static_cast<long>(vertices) + idx);
    const auto second = slash == std::string_view::npos ? slash : token.find('/', slash + 1);
    if (second != std::string_view::npos && second + 1 < token.size()) {
      const char* n_at = tok + second + 1;
      long ni = 0;
      if (!readNumber(n_at, p, ni))
        return "malformed normal index '" + std::string(token) + "'";
      refs.push_back({f.back(), ni > 0 ? ni - 1 : static_cast<long>(normals) + ni});
    }
  }
  return {};
}

/** Per-vertex normals from the file: the normals the faces name for each vertex (summed), or,
 * without such references, vn i for v i when there are as many of both (a point-cloud OBJ). */
bool
fileVertexNormals(const std::string& path,
                  std::size_t vertices,
                  const std::vector<std::array<double, 3>>& vn,
                  const std::vector<std::pair<long, long>>& refs,
                  std::vector<std::array<double, 3>>& vertex_normals,
                  std::string& error)
{
  vertex_normals.clear();
  if (refs.empty()) {
    if (!vn.empty() && vn.size() == vertices)
      vertex_normals = vn;
    return true;
  }
  vertex_normals.assign(vertices, {0.0, 0.0, 0.0});
  for (const auto& [vi, ni] : refs) {
    if (vi < 0 || static_cast<std::size_t>(vi) >= vertices || ni < 0 ||
        static_cast<std::size_t>(ni) >= vn.size()) {
      error = path + ": a face names normal " + std::to_string(ni + 1) + " but the file has " +
              std::to_string(vn.size());
      return false;
    }
    for (int j = 0; j < 3; ++j)
      vertex_normals[static_cast<std::size_t>(vi)][j] += vn[static_cast<std::size_t>(ni)][j];
  }
  return true;
}

} // namespace

bool
readObj(const std::string& path,
        std::vector<std::array<double, 3>>& v,
        std::vector<std::vector<long>>& faces,
        std::vector<std::array<double, 3>>& vertex_normals,
        std::string& error)
{
  // Line by line (v, vn, f records; every error names its line): relative (negative) indices
  // count back from the records read so far. Then the per-vertex normals the faces name.
  std::vector<std::array<double, 3>> vn;
  std::vector<std::pair<long, long>> refs; // (vertex, normal) pairs that faces name (v//n)
  std::ifstream in(path);
  if (!in) {
    error = "cannot open " + path;
    return false;
  }
  std::string line;
  std::size_t lineno = 0;
  auto fail = [&](const std::string& what) {
    error = path + ":" + std::to_string(lineno) + ": " + what;
    return false;
  };
  while (std::getline(in, line)) {
    ++lineno;
    if (line.size() < 2)
      continue;
    const bool blank1 = line[1] == ' ' || line[1] == '\t';
    if (line[0] == 'v' && blank1) {
      std::array<double, 3> p;
      if (!readTriple(line, 2, p))
        return fail("malformed vertex line");
      v.push_back(p);
    }
    else if (line.size() > 2 && line[0] == 'v' && line[1] == 'n' &&
             (line[2] == ' ' || line[2] == '\t')) {
      std::array<double, 3> n;
      if (!readTriple(line, 3, n))
        return fail("malformed normal line");
      vn.push_back(n);
    }
    else if (line[0] == 'f' && blank1) {
      std::vector<long> f;
      if (const std::string bad = readFace(line, v.size(), vn.size(), f, refs); !bad.empty())
        return fail(bad);
      faces.push_back(f);
    }
  }
  return fileVertexNormals(path, v.size(), vn, refs, vertex_normals, error);
}

namespace {

/** readPly: the vertex records of \a c must be whole and hold float x, y, z (a malformed header
 * can make PCL's reader return success with less; found by fuzz/fuzz_load_decompose); double
 * fields are converted to float first. False, with \a error naming \a path, when they do not. */
bool
checkVertexRecords(pcl::PCLPointCloud2& c, const std::string& path, std::string& error)
{
  if (static_cast<std::size_t>(c.width) * c.height * c.point_step > c.data.size()) {
    error = path + " declares more vertices than it holds";
    return false;
  }
  convertDoubleFields(c, path);
  for (const char* name : {"x", "y", "z"}) {
    bool ok = false;
    for (const auto& f : c.fields)
      ok = ok || (f.name == name && f.datatype == pcl::PCLPointField::FLOAT32 && f.count == 1 &&
                  f.offset + 4 <= c.point_step);
    if (!ok && c.width * c.height > 0) {
      error = path + " has no vertex field '" + name + "' stored as one float or double";
      return false;
    }
  }
  return true;
}

/** readMesh's PLY: PCL's reader after validatePlyHeader, then the vertex records checked
 * (checkVertexRecords) before they are trusted; the vertex normals when the file has them. */
bool
readPly(const std::string& path,
        std::vector<std::array<double, 3>>& v,
        std::vector<std::vector<long>>& faces,
        std::vector<std::array<double, 3>>& vertex_normals,
        std::string& error)
{
  std::string why;
  if (!validatePlyHeader(path, why)) {
    error = "cannot parse " + path + " as a PLY mesh: " + why;
    return false;
  }
  pcl::PolygonMesh mesh;
  pcl::PLYReader reader;
  if (reader.read(path, mesh) < 0) {
    error = "cannot parse " + path + " as a PLY mesh";
    return false;
  }
  if (!checkVertexRecords(mesh.cloud, path, error))
    return false;
  pcl::PointCloud<pcl::PointXYZ> xyz;
  fromBlob(mesh.cloud, xyz);
  for (const auto& p : xyz)
    v.push_back({p.x, p.y, p.z});
  // PCL's PLY reader names nx ny nz normal_x normal_y normal_z.
  if (normalFieldCount(mesh.cloud) == 3 && checkFields(mesh.cloud, path, true)) {
    pcl::PointCloud<pcl::PointNormal> pn;
    fromBlob(mesh.cloud, pn);
    for (const auto& p : pn)
      vertex_normals.push_back({p.normal_x, p.normal_y, p.normal_z});
  }
  for (const auto& poly : mesh.polygons) {
    std::vector<long> f(poly.vertices.begin(), poly.vertices.end());
    faces.push_back(f);
  }
  return true;
}

} // namespace

bool
readMesh(const std::string& path,
         const std::string& ext,
         std::vector<std::array<double, 3>>& v,
         std::vector<std::vector<long>>& faces,
         std::string& error,
         std::vector<std::array<double, 3>>* file_normals)
{
  // OBJ through readObj, PLY through readPly: each check names the file.
  std::vector<std::array<double, 3>> ignored;
  std::vector<std::array<double, 3>>& vertex_normals = file_normals ? *file_normals : ignored;
  vertex_normals.clear();
  if (ext == "obj")
    return readObj(path, v, faces, vertex_normals, error);
  return readPly(path, v, faces, vertex_normals, error);
}

bool
loadMeshAsPoints(const std::string& path,
                 const std::string& ext,
                 pcl::PointCloud<pcl::PointNormal>& out,
                 MeshReport& report,
                 std::string& error)
{
  std::vector<std::array<double, 3>> v, vertex_normals;
  std::vector<std::vector<long>> faces;
  if (!readMesh(path, ext, v, faces, error, &vertex_normals))
    return false;
  if (v.empty()) {
    error = path + " has faces but no vertices";
    if (faces.empty())
      error = path + " has no vertices";
    return false;
  }
  report.normals = MeshReport::Normals::Faces;
  if (!faces.empty() && !meshToPointNormals(v, faces, out, report, error))
    return false;
  if (faces.empty()) { // a cloud stored as a mesh file: its points, normals as below
    out.clear();
    for (const auto& q : v) {
      pcl::PointNormal p;
      p.x = static_cast<float>(q[0]);
      p.y = static_cast<float>(q[1]);
      p.z = static_cast<float>(q[2]);
      p.normal_x = p.normal_y = p.normal_z = p.curvature = 0.f;
      out.push_back(p);
    }
    report.vertices = v.size();
    report.normals = MeshReport::Normals::None;
  }
  if (vertex_normals.size() == v.size()) { // the file's own normals win over face normals
    for (std::size_t i = 0; i < v.size(); ++i) {
      const auto& n = vertex_normals[i];
      const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      out[i].normal_x = len > 0.0 ? static_cast<float>(n[0] / len) : 0.f;
      out[i].normal_y = len > 0.0 ? static_cast<float>(n[1] / len) : 0.f;
      out[i].normal_z = len > 0.0 ? static_cast<float>(n[2] / len) : 0.f;
    }
    report.normals = MeshReport::Normals::File;
    report.isolated_vertices = 0;
  }
  return true;
}

} // namespace io
} // namespace pcl_astar
