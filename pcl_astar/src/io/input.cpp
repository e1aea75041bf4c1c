/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_astar/io/cloud_io.h>
#include <pcl_astar/io/input.h>
#include <pcl_astar/io/mesh_io.h>

#include <pcl/console/print.h>

#include <exception>

namespace pcl_astar {
namespace io {

namespace {

using pcl::console::print_error;
using pcl::console::print_info;
using pcl::console::print_warn;

bool
loadMesh(const std::string& path, const std::string& ext, LoadedInput& in)
{
  std::string error;
  if (!loadMeshAsPoints(path, ext, *in.points, in.mesh, error)) {
    print_error("Cannot use %s as a mesh: %s.\n", path.c_str(), error.c_str());
    return false;
  }
  in.is_mesh = true;
  in.has_normals = in.mesh.normals != MeshReport::Normals::None;
  in.normal_source = in.mesh.normals == MeshReport::Normals::Faces
                         ? "faces (area-weighted, by the winding)"
                         : in.has_normals ? "the file's vertex normals" : "none";
  if (in.mesh.normals == MeshReport::Normals::File)
    print_info("Using the vertex normals stored in %s (not normals from the faces).\n",
               path.c_str());
  else if (!in.has_normals)
    print_info("%s has no faces and no normals: its vertices are taken as a cloud.\n",
               path.c_str());
  if (in.mesh.degenerate_faces > 0)
    print_warn("%zu degenerate faces (zero area or fewer than 3 vertices) ignored.\n",
               in.mesh.degenerate_faces);
  if (in.mesh.isolated_vertices > 0)
    print_warn("%zu vertices are in no face and have no normal; they are left out.\n",
               in.mesh.isolated_vertices);
  return true;
}

bool
loadPointCloud(const std::string& path, LoadedInput& in)
{
  if (!loadCloud(path, in.blob, &in.origin, &in.orientation))
    return false;
  in.organized = in.blob.height > 1;
  const int normal_fields = normalFieldCount(in.blob);
  if (normal_fields != 0 && normal_fields != 3) {
    print_error("Input %s has only %d of the fields normal_x normal_y normal_z: give all "
                "three, or none to have them estimated.\n",
                path.c_str(), normal_fields);
    return false;
  }
  in.has_normals = normal_fields == 3;
  in.normal_source = in.has_normals ? "the file's normal fields" : "none";
  if (!checkFields(in.blob, path, in.has_normals))
    return false;
  if (in.has_normals)
    fromBlob(in.blob, *in.points);
  else
    fromBlobPositionsOnly(in.blob, *in.points);
  return true;
}

} // namespace

bool
loadInput(const std::string& path, LoadedInput& in)
{
  try {
    const std::string ext = lowerExtension(path);
    if (ext != "pcd" && ext != "ply" && ext != "obj") {
      print_error("Unknown input extension '%s' of %s: expected .pcd, .ply or .obj.\n",
                  ext.c_str(), path.c_str());
      return false;
    }
    if (!checkInputFile(path))
      return false;
    bool is_mesh = ext == "obj";
    if (ext == "ply") {
      // A PLY with faces is a mesh; without, a cloud.
      long long faces = 0;
      std::string why;
      if (!validatePlyHeader(path, why, &faces)) {
        print_error("Cannot parse %s as a PLY file (truncated or malformed): %s.\n", path.c_str(),
                    why.c_str());
        return false;
      }
      is_mesh = faces > 0;
    }
    return is_mesh ? loadMesh(path, ext, in) : loadPointCloud(path, in);
  }
  catch (const std::exception& e) {
    print_error("Cannot read %s: %s\n", path.c_str(), e.what());
    return false;
  }
}

} // namespace io
} // namespace pcl_astar
