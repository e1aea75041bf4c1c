/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Meshes as oriented point sets: the vertices, each with the area-weighted sum of its faces'
 * normals (outward by the winding, counter-clockwise seen from outside).
 */
#pragma once

#include "tool_common.h"

#include <pcl/PolygonMesh.h>
#include <pcl/conversions.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace pcl_astar {
namespace tools {

struct MeshReport {
  std::size_t vertices = 0, faces = 0;
  std::size_t degenerate_faces = 0; ///< zero area or repeated vertex: contribute nothing
  std::size_t isolated_vertices = 0; ///< in no face: get a zero normal (invalid points)
};

/** Area-weighted vertex normals of a triangle/polygon mesh (polygons are fanned). */
inline bool
meshToPointNormals(const std::vector<std::array<double, 3>>& v,
                   const std::vector<std::vector<long>>& faces,
                   pcl::PointCloud<pcl::PointNormal>& out,
                   MeshReport& report,
                   std::string& error)
{
  std::vector<std::array<double, 3>> acc(v.size(), {0.0, 0.0, 0.0});
  std::vector<unsigned char> used(v.size(), 0);
  report.vertices = v.size();
  report.faces = faces.size();
  for (const auto& f : faces) {
    if (f.size() < 3) {
      ++report.degenerate_faces;
      continue;
    }
    for (long idx : f)
      if (idx < 0 || static_cast<std::size_t>(idx) >= v.size()) {
        error = "a face refers to vertex " + std::to_string(idx) + " but the mesh has " +
                std::to_string(v.size()) + " vertices";
        return false;
      }
    double nsum[3] = {0, 0, 0};
    const auto& a = v[static_cast<std::size_t>(f[0])];
    for (std::size_t k = 1; k + 1 < f.size(); ++k) {
      const auto& b = v[static_cast<std::size_t>(f[k])];
      const auto& c = v[static_cast<std::size_t>(f[k + 1])];
      const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
      const double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
      nsum[0] += u[1] * w[2] - u[2] * w[1];
      nsum[1] += u[2] * w[0] - u[0] * w[2];
      nsum[2] += u[0] * w[1] - u[1] * w[0];
    }
    const double len = std::sqrt(nsum[0] * nsum[0] + nsum[1] * nsum[1] + nsum[2] * nsum[2]);
    if (!(len > 0.0) || !std::isfinite(len)) {
      ++report.degenerate_faces;
      continue;
    }
    for (long idx : f) {
      auto& t = acc[static_cast<std::size_t>(idx)];
      for (int j = 0; j < 3; ++j)
        t[j] += nsum[j]; // |cross| = twice the area: area-weighted
      used[static_cast<std::size_t>(idx)] = 1;
    }
  }
  out.clear();
  out.reserve(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    pcl::PointNormal p;
    p.x = static_cast<float>(v[i][0]);
    p.y = static_cast<float>(v[i][1]);
    p.z = static_cast<float>(v[i][2]);
    const double len = std::sqrt(acc[i][0] * acc[i][0] + acc[i][1] * acc[i][1] + acc[i][2] * acc[i][2]);
    if (len > 0.0) {
      p.normal_x = static_cast<float>(acc[i][0] / len);
      p.normal_y = static_cast<float>(acc[i][1] / len);
      p.normal_z = static_cast<float>(acc[i][2] / len);
    }
    else {
      p.normal_x = p.normal_y = p.normal_z = 0.f;
      report.isolated_vertices += !used[i];
    }
    p.curvature = 0.f;
    out.push_back(p);
  }
  out.width = static_cast<std::uint32_t>(out.size());
  out.height = 1;
  out.is_dense = false;
  return true;
}

/** Read an OBJ file: 'v x y z' and 'f a b c ...' lines (1-based, negative = relative, a/b/c
 * forms take the first number); everything else is ignored. */
inline bool
readObj(const std::string& path,
        std::vector<std::array<double, 3>>& v,
        std::vector<std::vector<long>>& faces,
        std::string& error)
{
  std::ifstream in(path);
  if (!in) {
    error = "cannot open " + path;
    return false;
  }
  std::string line;
  std::size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.size() < 2)
      continue;
    if (line[0] == 'v' && (line[1] == ' ' || line[1] == '\t')) {
      std::istringstream ss(line.substr(2));
      std::array<double, 3> p;
      if (!(ss >> p[0] >> p[1] >> p[2])) {
        error = path + ":" + std::to_string(lineno) + ": malformed vertex line";
        return false;
      }
      v.push_back(p);
    }
    else if (line[0] == 'f' && (line[1] == ' ' || line[1] == '\t')) {
      std::istringstream ss(line.substr(2));
      std::string tok;
      std::vector<long> f;
      while (ss >> tok) {
        const auto slash = tok.find('/');
        long idx = 0;
        try {
          idx = std::stol(tok.substr(0, slash));
        }
        catch (...) {
          error = path + ":" + std::to_string(lineno) + ": malformed face index '" + tok + "'";
          return false;
        }
        f.push_back(idx > 0 ? idx - 1 : static_cast<long>(v.size()) + idx);
      }
      faces.push_back(f);
    }
  }
  return true;
}

/** Read a mesh (.obj, or .ply with faces): its vertices and faces (0-based indices). */
inline bool
readMesh(const std::string& path,
         const std::string& ext,
         std::vector<std::array<double, 3>>& v,
         std::vector<std::vector<long>>& faces,
         std::string& error)
{
  if (ext == "obj") {
    if (!readObj(path, v, faces, error))
      return false;
  }
  else {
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
    // The vertex records must be whole and hold float x, y, z (a malformed header can make
    // PCL's reader return success with less; found by fuzz/fuzz_load_decompose).
    const auto& c = mesh.cloud;
    if (static_cast<std::size_t>(c.width) * c.height * c.point_step > c.data.size()) {
      error = path + " declares more vertices than it holds";
      return false;
    }
    for (const char* name : {"x", "y", "z"}) {
      bool ok = false;
      for (const auto& f : c.fields)
        ok = ok || (f.name == name && f.datatype == pcl::PCLPointField::FLOAT32 && f.count == 1 &&
                    f.offset + 4 <= c.point_step);
      if (!ok && c.width * c.height > 0) {
        error = path + " has no float vertex field '" + name + "'";
        return false;
      }
    }
    pcl::PointCloud<pcl::PointXYZ> xyz;
    fromBlob(mesh.cloud, xyz);
    for (const auto& p : xyz)
      v.push_back({p.x, p.y, p.z});
    for (const auto& poly : mesh.polygons) {
      std::vector<long> f(poly.vertices.begin(), poly.vertices.end());
      faces.push_back(f);
    }
  }
  return true;
}

/** Load a mesh (.obj, or .ply with faces) as points with area-weighted outward normals.
 * Returns false with a message when the file is not a usable mesh. */
inline bool
loadMeshAsPoints(const std::string& path,
                 const std::string& ext,
                 pcl::PointCloud<pcl::PointNormal>& out,
                 MeshReport& report,
                 std::string& error)
{
  std::vector<std::array<double, 3>> v;
  std::vector<std::vector<long>> faces;
  if (!readMesh(path, ext, v, faces, error))
    return false;
  if (v.empty()) {
    error = path + " has faces but no vertices";
    if (faces.empty())
      error = path + " has no vertices";
    return false;
  }
  if (faces.empty()) {
    error = path + " has no faces: a mesh is needed to compute normals";
    return false;
  }
  return meshToPointNormals(v, faces, out, report, error);
}

} // namespace tools
} // namespace pcl_astar
