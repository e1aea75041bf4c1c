/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

/** \file
 * \brief Validated loading of PCD and PLY clouds (component pcl_astar_io): every malformed
 * file ends in a message naming the problem, never in a crash inside PCL's readers (several
 * found by fuzz/fuzz_load_decompose are guarded here), and the checks of the fields the
 * decomposition reads. Messages go through pcl::console::print_error. */

#include <pcl_astar/pcl_astar_io_export.h>

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace pcl_astar {
namespace io {

/** \brief The extension of \a path after its last dot, in lower case ("" when none). */
PCL_ASTAR_IO_EXPORTS std::string
lowerExtension(const std::string& path);

/** The input must be a readable file: says which of missing, a directory or unreadable it is. */
PCL_ASTAR_IO_EXPORTS bool
checkInputFile(const std::string& path);

/** Check a PCD header before PCL reads the file: PCL 1.13's reader dereferences a null pointer
 * on some malformed headers (found by fuzz/fuzz_load_decompose), so the header is validated
 * here first. Returns false with the reason. */
PCL_ASTAR_IO_EXPORTS bool
validatePcdHeader(const std::string& path, std::string& error);

/** Check a PLY header before PCL reads the file: PCL 1.13 allocates what the header declares,
 * so a header claiming billions of vertices exhausts memory (found by fuzzing). Each element's
 * count times its smallest possible record (binary: the property sizes; ASCII: two characters
 * per property) must fit in the rest of the file. \a faces, when given, receives the count of
 * the 'face' element (0 without one). */
PCL_ASTAR_IO_EXPORTS bool
validatePlyHeader(const std::string& path, std::string& error, long long* faces = nullptr);

/** Coordinates and normals stored as doubles (Open3D writes x y z as double in PLY and PCD)
 * become floats, PCL's point types' precision: the fields are rewritten in place, with a
 * warning when some value is not exactly a float (and an info line when none lost anything).
 * Other fields are untouched. Returns the number of fields converted. */
PCL_ASTAR_IO_EXPORTS int
convertDoubleFields(pcl::PCLPointCloud2& cloud, const std::string& path);

/** Load a .pcd or .ply (extension matched case-insensitively) into a PCLPointCloud2.
 * Prints an error naming the problem and returns false on failure. */
PCL_ASTAR_IO_EXPORTS bool
loadCloud(const std::string& path,
          pcl::PCLPointCloud2& cloud,
          Eigen::Vector4f* origin = nullptr,
          Eigen::Quaternionf* orientation = nullptr);

/** \brief Whether \a cloud has a field called \a name. */
PCL_ASTAR_IO_EXPORTS bool
hasField(const pcl::PCLPointCloud2& cloud, const std::string& name);

/** A field used as a coordinate must be one 4-byte float ("SIZE 4 TYPE F COUNT 1"), which is
 * what PCL's point types hold; anything else would be converted wrongly without a word. */
PCL_ASTAR_IO_EXPORTS bool
checkFloatField(const pcl::PCLPointCloud2& cloud, const std::string& path, const std::string& name);

/** Check that the fields x y z and (when needed) normal_x normal_y normal_z are there, as
 * 4-byte floats. */
PCL_ASTAR_IO_EXPORTS bool
checkFields(const pcl::PCLPointCloud2& cloud, const std::string& path, bool need_normals);

/** pcl::fromPCLPointCloud2, except for a cloud without points: PCL 1.13's conversion then
 * takes a reference to element 0 of an empty vector (undefined behaviour, found by fuzzing). */
template <typename PointT>
void
fromBlob(const pcl::PCLPointCloud2& blob, pcl::PointCloud<PointT>& cloud)
{
  if (static_cast<std::size_t>(blob.width) * blob.height == 0 || blob.data.empty()) {
    cloud.clear();
    return;
  }
  // The fields this project needs are checked before; PCL's notes about the point type's other
  // fields ("Failed to find match for field 'curvature'") are noise on ordinary files.
  const auto level = pcl::console::getVerbosityLevel();
  if (level < pcl::console::L_DEBUG)
    pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  pcl::fromPCLPointCloud2(blob, cloud);
  pcl::console::setVerbosityLevel(level);
}

/** How many of normal_x, normal_y, normal_z the cloud has (0 to 3). */
PCL_ASTAR_IO_EXPORTS int
normalFieldCount(const pcl::PCLPointCloud2& cloud);

/** \brief The x y z of a cloud without normal fields, as PointNormal with zero normals (to be
 * estimated), read straight from the records (PCL's conversion to PointNormal would warn about
 * every missing normal field, and one through PointXYZ costs a copy).
 * \throws std::invalid_argument when x y z are not 4-byte floats within the records (what
 * checkFields ensures) */
PCL_ASTAR_IO_EXPORTS void
fromBlobPositionsOnly(const pcl::PCLPointCloud2& blob, pcl::PointCloud<pcl::PointNormal>& cloud);

/** \a base with the fields of \a extra added, or replacing base's fields of the same name in
 * place;
 * the layout (width, height), density flag and every other field of \a base are kept, so an
 * organized scan stays organized and keeps its colours. Both must hold the same number of
 * points. */
PCL_ASTAR_IO_EXPORTS void
mergeFields(const pcl::PCLPointCloud2& base, const pcl::PCLPointCloud2& extra,
            pcl::PCLPointCloud2& out);

/** \brief Writes, as a binary PCD file at \a path, what mergeFields would make of \a base and a
 * cloud with \a extra_fields (records of \a extra_step bytes), without holding either the extra
 * or the merged cloud whole: \a fill(begin, end, out) writes the extra records of points [begin,
 * end) to \a out, a block of points at a time, and each block is merged and written. The bytes
 * are those pcl::PCDWriter::writeBinary writes for the merged cloud (without the zeros it pads
 * the file with to a whole page).
 * \return false, with the reason printed, when the file cannot be written (the caller removes
 * it) */
PCL_ASTAR_IO_EXPORTS bool
writeMergedBinary(const std::string& path,
                  const pcl::PCLPointCloud2& base,
                  const std::vector<pcl::PCLPointField>& extra_fields,
                  std::uint32_t extra_step,
                  const std::function<void(std::size_t, std::size_t, std::uint8_t*)>& fill,
                  const Eigen::Vector4f& origin,
                  const Eigen::Quaternionf& orientation);

} // namespace io
} // namespace pcl_astar
