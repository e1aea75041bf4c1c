/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_astar/pcl_astar_export.h>

#include <pcl/PolygonMesh.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <array>
#include <string>
#include <vector>

namespace pcl_astar {

/** \brief What a mesh gave when it was turned into points. */
struct MeshReport {
  std::size_t vertices = 0;          ///< vertices of the mesh (= points of the output)
  std::size_t faces = 0;             ///< faces of the mesh
  std::size_t degenerate_faces = 0;  ///< zero area or fewer than 3 vertices: contribute nothing
  std::size_t isolated_vertices = 0; ///< in no face: get a zero normal (invalid points)
  /// Where the normals come from: the faces (area-weighted, by the winding), the file's own
  /// vertex normals (PLY nx ny nz, OBJ vn), or nowhere (a file without faces or normals).
  enum class Normals { Faces, File, None };
  Normals normals = Normals::Faces; ///< where the normals come from
};

/** \brief The vertices of a polygon mesh as points with outward unit normals: each vertex
 * gets the area-weighted sum of the normals of its faces, outward by the winding
 * (counter-clockwise seen from outside); polygons are fanned from their first vertex.
 *
 * Computed in double precision. A vertex in no face (or only in degenerate ones) gets a zero
 * normal, which pcl::StarDecomposition leaves out as invalid; both are counted in \a report.
 *
 * Why not PCL's pcl::features::computeApproximateNormals: it turns every face normal and
 * every vertex normal toward the origin (flipNormalTowardsViewpoint with viewpoint 0,0,0),
 * which makes the normals on the far side of the origin point inward, whatever the winding
 * says, and this method needs outward normals; it also weighs a polygon by its first triangle
 * only, works in float, and indexes the cloud without checking the faces.
 * \return false, with \a error, when a face refers to a vertex that does not exist */
PCL_ASTAR_EXPORTS bool
meshToPointNormals(const std::vector<std::array<double, 3>>& v,
                   const std::vector<std::vector<long>>& faces,
                   pcl::PointCloud<pcl::PointNormal>& out,
                   MeshReport& report,
                   std::string& error);

/** \brief meshToPointNormals for a pcl::PolygonMesh (its cloud needs float x, y, z): the
 * mesh's vertices with area-weighted outward normals. On failure (no x y z fields, a face
 * naming a vertex that does not exist) it logs PCL_ERROR with the reason and leaves \a out
 * empty. */
PCL_ASTAR_EXPORTS bool
meshToPointNormals(const pcl::PolygonMesh& mesh,
                   pcl::PointCloud<pcl::PointNormal>& out,
                   MeshReport* report = nullptr);

} // namespace pcl_astar
