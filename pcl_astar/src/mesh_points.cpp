/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_astar/mesh_points.h>

#include <pcl/console/print.h>
#include <pcl/conversions.h>

#include <cmath>

namespace pcl_astar {

namespace {

/** Twice the area times the unit normal of a polygon, fanned from its first vertex (the sum of
 * its triangles' cross products; outward for a counter-clockwise winding). */
std::array<double, 3>
fanNormal(const std::vector<std::array<double, 3>>& v, const std::vector<long>& f)
{
  std::array<double, 3> nsum{0.0, 0.0, 0.0};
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
  return nsum;
}

} // namespace

bool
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
    const std::array<double, 3> nsum = fanNormal(v, f);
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

bool
meshToPointNormals(const pcl::PolygonMesh& mesh,
                   pcl::PointCloud<pcl::PointNormal>& out,
                   MeshReport* report)
{
  out.clear();
  int xyz = 0;
  for (const auto& f : mesh.cloud.fields)
    xyz += (f.name == "x" || f.name == "y" || f.name == "z") &&
           f.datatype == pcl::PCLPointField::FLOAT32 && f.count == 1;
  const std::size_t n = static_cast<std::size_t>(mesh.cloud.width) * mesh.cloud.height;
  if (xyz != 3 || n * mesh.cloud.point_step > mesh.cloud.data.size()) {
    PCL_ERROR("[pcl_astar::meshToPointNormals] the mesh's cloud needs float fields x, y, z for "
              "all of its %zu vertices.\n", n);
    return false;
  }
  pcl::PointCloud<pcl::PointXYZ> points;
  if (n > 0) {
    const auto level = pcl::console::getVerbosityLevel(); // its other fields are no concern
    pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
    pcl::fromPCLPointCloud2(mesh.cloud, points);
    pcl::console::setVerbosityLevel(level);
  }
  std::vector<std::array<double, 3>> v(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    v[i] = {points[i].x, points[i].y, points[i].z};
  std::vector<std::vector<long>> faces(mesh.polygons.size());
  for (std::size_t i = 0; i < mesh.polygons.size(); ++i)
    faces[i].assign(mesh.polygons[i].vertices.begin(), mesh.polygons[i].vertices.end());
  MeshReport local;
  std::string error;
  if (!meshToPointNormals(v, faces, out, report ? *report : local, error)) {
    PCL_ERROR("[pcl_astar::meshToPointNormals] %s.\n", error.c_str());
    out.clear();
    return false;
  }
  return true;
}

} // namespace pcl_astar
