/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

/** \file
 * \brief One loading path for every front end (pcl_astar_decomp, the fuzz target): a cloud
 * (.pcd, .ply without faces) or a mesh (.obj, .ply with faces) as points with normals. */

#include <pcl_astar/mesh_points.h>
#include <pcl_astar/pcl_astar_io_export.h>

#include <pcl/PCLPointCloud2.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>

namespace pcl_astar {
namespace io {

/** \brief What loadInput read. */
struct LoadedInput {
  /// The points; their normals are the file's (or the faces'), zero when has_normals is false.
  pcl::PointCloud<pcl::PointNormal>::Ptr points{new pcl::PointCloud<pcl::PointNormal>};
  /// A cloud input as read, with all of its fields and its layout (empty for a mesh): what a
  /// labelled output built with mergeFields keeps.
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();                 ///< PCD VIEWPOINT position
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();  ///< PCD VIEWPOINT rotation
  bool is_mesh = false;     ///< an .obj, or a .ply with faces
  bool has_normals = false; ///< normals came with the input (fields, vertex normals, faces)
  bool organized = false;   ///< a cloud with height > 1
  MeshReport mesh;          ///< for a mesh: what it gave
  std::string normal_source = "none"; ///< where the normals came from, for logs and summaries
};

/** \brief Load \a path (extension .pcd, .ply or .obj, any case) as points with normals.
 *
 * A .ply is a mesh when it has faces, else a cloud. A cloud must hold float (or double) x y z,
 * and all three or none of normal_x normal_y normal_z. A mesh's vertices become the points,
 * with the file's vertex normals when it has them, else area-weighted face normals. Every
 * problem is printed (pcl::console::print_error) naming the file and what is wrong; notes
 * about a mesh (its normals' source, degenerate faces, isolated vertices) are printed too.
 * \return false on any problem; \a input is then unspecified */
PCL_ASTAR_IO_EXPORTS bool
loadInput(const std::string& path, LoadedInput& input);

} // namespace io
} // namespace pcl_astar
