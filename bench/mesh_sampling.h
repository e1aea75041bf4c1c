/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Uniform samples on a mesh's surface with the face normals (the ground truth of the scaling
 * and normal-orientation benchmarks).
 */
#pragma once

#include <pcl_astar/io/cloud_io.h>
#include <pcl_astar/io/mesh_io.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace pcl_astar {
namespace bench {

/** The triangles of a mesh's faces (fans of polygons) of non-zero area, with their unit normals
 * and the running total of their areas. */
struct Triangles {
  struct Tri {
    std::array<long, 3> i;
    std::array<double, 3> normal;
  };
  std::vector<Tri> tris;
  std::vector<double> cumulative;
  double total = 0.0;

  /** False, with \a error, when a face refers to a missing vertex or no triangle has an area. */
  bool
  build(const std::vector<std::array<double, 3>>& v, const std::vector<std::vector<long>>& faces,
        std::string& error)
  {
    for (const auto& f : faces)
      for (std::size_t k = 1; k + 1 < f.size(); ++k) {
        const long a = f[0], b = f[k], c = f[k + 1];
        if (a < 0 || b < 0 || c < 0 || a >= static_cast<long>(v.size()) ||
            b >= static_cast<long>(v.size()) || c >= static_cast<long>(v.size())) {
          error = "a face refers to a missing vertex";
          return false;
        }
        const auto &A = v[a], &B = v[b], &C = v[c];
        const double u[3] = {B[0] - A[0], B[1] - A[1], B[2] - A[2]};
        const double w[3] = {C[0] - A[0], C[1] - A[1], C[2] - A[2]};
        const double cr[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                              u[0] * w[1] - u[1] * w[0]};
        const double len = std::sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]);
        if (!(len > 0.0))
          continue;
        total += 0.5 * len;
        tris.push_back({{a, b, c}, {cr[0] / len, cr[1] / len, cr[2] / len}});
        cumulative.push_back(total);
      }
    if (tris.empty()) {
      error = "the mesh has no triangle of non-zero area";
      return false;
    }
    return true;
  }
};

/** \a n points uniform by area on the triangles of the faces (fans of polygons), each with its
 * triangle's unit normal (outward for counter-clockwise winding). Deterministic for a seed. */
inline bool
sampleMesh(const std::vector<std::array<double, 3>>& v,
           const std::vector<std::vector<long>>& faces,
           std::size_t n,
           unsigned seed,
           pcl::PointCloud<pcl::PointNormal>& out,
           std::string& error)
{
  Triangles t;
  if (!t.build(v, faces, error))
    return false;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  out.clear();
  out.reserve(n);
  for (std::size_t s = 0; s < n; ++s) {
    const double r = u01(rng) * t.total;
    const std::size_t k = std::min<std::size_t>(
        static_cast<std::size_t>(std::lower_bound(t.cumulative.begin(), t.cumulative.end(), r) -
                                 t.cumulative.begin()),
        t.tris.size() - 1);
    double a = u01(rng), b = u01(rng);
    if (a + b > 1.0) {
      a = 1.0 - a;
      b = 1.0 - b;
    }
    const auto& tri = t.tris[k];
    const auto &A = v[tri.i[0]], &B = v[tri.i[1]], &C = v[tri.i[2]];
    pcl::PointNormal p;
    p.x = static_cast<float>(A[0] + a * (B[0] - A[0]) + b * (C[0] - A[0]));
    p.y = static_cast<float>(A[1] + a * (B[1] - A[1]) + b * (C[1] - A[1]));
    p.z = static_cast<float>(A[2] + a * (B[2] - A[2]) + b * (C[2] - A[2]));
    p.normal_x = static_cast<float>(tri.normal[0]);
    p.normal_y = static_cast<float>(tri.normal[1]);
    p.normal_z = static_cast<float>(tri.normal[2]);
    p.curvature = 0.f;
    out.push_back(p);
  }
  out.width = static_cast<std::uint32_t>(out.size());
  out.height = 1;
  return true;
}

/** Read a mesh file and sample it (see sampleMesh). */
inline bool
sampleMeshFile(const std::string& path,
               std::size_t n,
               unsigned seed,
               pcl::PointCloud<pcl::PointNormal>& out,
               std::string& error)
{
  std::vector<std::array<double, 3>> v;
  std::vector<std::vector<long>> faces;
  const std::string ext = pcl_astar::io::lowerExtension(path);
  if (!pcl_astar::io::readMesh(path, ext, v, faces, error))
    return false;
  return sampleMesh(v, faces, n, seed, out, error);
}

} // namespace bench
} // namespace pcl_astar
