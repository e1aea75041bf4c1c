/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

/** \file
 * \brief Reading meshes (OBJ; PLY with faces) as oriented point sets (component pcl_astar_io):
 * the vertices become the points, with the file's own vertex normals when it has them, else
 * the area-weighted normals of the faces (pcl_astar::meshToPointNormals). */

#include <pcl_astar/mesh_points.h>
#include <pcl_astar/pcl_astar_io_export.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <array>
#include <string>
#include <vector>

namespace pcl_astar {
namespace io {

/** Read an OBJ file: 'v x y z' and 'f a b c ...' lines (1-based, negative = relative, a/b/c
 * forms take the first number); everything else is ignored. */
PCL_ASTAR_IO_EXPORTS bool
readObj(const std::string& path,
        std::vector<std::array<double, 3>>& v,
        std::vector<std::vector<long>>& faces,
        std::vector<std::array<double, 3>>& vertex_normals,
        std::string& error);

/** Read a mesh (.obj, or .ply with faces): its vertices and faces (0-based indices), and when
 * \a vertex_normals is given the file's own vertex normals (empty when it has none). */
PCL_ASTAR_IO_EXPORTS bool
readMesh(const std::string& path,
         const std::string& ext,
         std::vector<std::array<double, 3>>& v,
         std::vector<std::vector<long>>& faces,
         std::string& error,
         std::vector<std::array<double, 3>>* vertex_normals = nullptr);

/** Load a mesh (.obj, or .ply with faces) as points with area-weighted outward normals.
 * Returns false with a message when the file is not a usable mesh. */
PCL_ASTAR_IO_EXPORTS bool
loadMeshAsPoints(const std::string& path,
                 const std::string& ext,
                 pcl::PointCloud<pcl::PointNormal>& out,
                 MeshReport& report,
                 std::string& error);

} // namespace io
} // namespace pcl_astar
