/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_astar/io/cloud_io.h>

#include <pcl_astar/core/huge_pages.h>

#include <pcl/common/io.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

namespace pcl_astar {
namespace io {

std::string
lowerExtension(const std::string& path)
{
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
    return "";
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

bool
checkInputFile(const std::string& path)
{
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) {
    pcl::console::print_error("Cannot open input file %s (missing or unreadable).\n",
                              path.c_str());
    return false;
  }
  if (S_ISDIR(st.st_mode)) {
    pcl::console::print_error("Input %s is a directory, not a point cloud or mesh file.\n",
                              path.c_str());
    return false;
  }
  if (!std::ifstream(path)) {
    pcl::console::print_error("Cannot open input file %s (missing or unreadable).\n",
                              path.c_str());
    return false;
  }
  return true;
}

namespace {

/** convertDoubleFields, first pass: which fields of \a cloud are doubles to convert (x y z and
 * the normal, one value each, inside the record) into \a convert; how many. */
int
doubleFieldsToConvert(const pcl::PCLPointCloud2& cloud, std::vector<bool>& convert)
{
  static const char* names[] = {"x", "y", "z", "normal_x", "normal_y", "normal_z"};
  convert.assign(cloud.fields.size(), false);
  int converted = 0;
  for (std::size_t k = 0; k < cloud.fields.size(); ++k)
    for (const char* n : names)
      if (cloud.fields[k].name == n && cloud.fields[k].datatype == pcl::PCLPointField::FLOAT64 &&
          cloud.fields[k].count == 1 && cloud.fields[k].offset + 8 <= cloud.point_step) {
        convert[k] = true;
        ++converted;
      }
  return converted;
}

/** convertDoubleFields, second pass: \a out's layout, the fields of \a cloud packed in order
 * with the converted ones as floats (no data yet); each field's size in \a cloud into \a bytes. */
void
floatLayout(const pcl::PCLPointCloud2& cloud,
            const std::vector<bool>& convert,
            pcl::PCLPointCloud2& out,
            std::vector<std::size_t>& bytes)
{
  out = cloud;
  out.data.clear();
  std::uint32_t offset = 0;
  bytes.resize(cloud.fields.size());
  for (std::size_t k = 0; k < cloud.fields.size(); ++k) {
    auto& f = out.fields[k];
    bytes[k] = convert[k] ? 8
                          : static_cast<std::size_t>(pcl::getFieldSize(f.datatype)) *
                                std::max<std::uint32_t>(1, f.count);
    f.offset = offset;
    if (convert[k])
      f.datatype = pcl::PCLPointField::FLOAT32;
    offset += static_cast<std::uint32_t>(convert[k] ? 4 : bytes[k]);
  }
  out.point_step = offset;
  out.row_step = out.point_step * out.width;
}

/** convertDoubleFields, third pass: the \a n records of \a cloud copied into \a out's layout,
 * the doubles as floats; how many values rounding changed into \a inexact, by up to \a worst. */
void
copyConverting(const pcl::PCLPointCloud2& cloud,
               const std::vector<bool>& convert,
               const std::vector<std::size_t>& bytes,
               std::size_t n,
               pcl::PCLPointCloud2& out,
               std::size_t& inexact,
               double& worst)
{
  out.data.resize(n * out.point_step);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < cloud.fields.size(); ++k) {
      const std::uint8_t* src = &cloud.data[i * cloud.point_step + cloud.fields[k].offset];
      std::uint8_t* dst = &out.data[i * out.point_step + out.fields[k].offset];
      if (!convert[k]) {
        std::memcpy(dst, src, bytes[k]);
        continue;
      }
      double d;
      std::memcpy(&d, src, 8);
      const float f = static_cast<float>(d);
      if (std::isfinite(d) && static_cast<double>(f) != d) {
        ++inexact;
        worst = std::max(worst, std::abs(static_cast<double>(f) - d));
      }
      std::memcpy(dst, &f, 4);
    }
}

} // namespace

int
convertDoubleFields(pcl::PCLPointCloud2& cloud, const std::string& path)
{
  // Three passes: which fields to convert, the new layout, the copy (counting what rounding
  // changed).
  std::vector<bool> convert;
  const int converted = doubleFieldsToConvert(cloud, convert);
  if (!converted)
    return 0;
  const std::size_t n = static_cast<std::size_t>(cloud.width) * cloud.height;
  if (n * cloud.point_step > cloud.data.size())
    return 0; // a short cloud: the caller's size check reports it
  pcl::PCLPointCloud2 out;
  std::vector<std::size_t> bytes;
  floatLayout(cloud, convert, out, bytes);
  std::size_t inexact = 0;
  double worst = 0.0;
  copyConverting(cloud, convert, bytes, n, out, inexact, worst);
  cloud = std::move(out);
  if (inexact > 0)
    pcl::console::print_warn("%s stores coordinates or normals as doubles: converted to float "
                             "(PCL's precision); %zu values were rounded, by up to %g.\n",
                             path.c_str(), inexact, worst);
  else
    pcl::console::print_info("%s stores coordinates or normals as doubles: converted to float "
                             "without loss.\n",
                             path.c_str());
  return converted;
}

namespace {

/** loadCloud's first checks: a known extension \a ext, then a file \a path that can be read
 * and is not empty; false, with a message, at the first that fails. */
bool
checkCloudFile(const std::string& path, const std::string& ext)
{
  if (ext != "pcd" && ext != "ply") {
    pcl::console::print_error("Unknown input extension '%s' of %s: expected .pcd or .ply.\n",
                              ext.c_str(), path.c_str());
    return false;
  }
  if (!checkInputFile(path))
    return false;
  std::ifstream probe(path, std::ios::binary);
  probe.seekg(0, std::ios::end);
  if (probe.tellg() <= 0) {
    pcl::console::print_error("Input file %s is empty.\n", path.c_str());
    return false;
  }
  return true;
}

/** loadCloud's parse of a .pcd or .ply (\a ext): the format's header check, then PCL's reader;
 * false, with a message, when either fails. */
bool
readCloudFile(const std::string& path,
              const std::string& ext,
              pcl::PCLPointCloud2& cloud,
              Eigen::Vector4f& origin,
              Eigen::Quaternionf& orientation)
{
  const bool pcd = ext == "pcd";
  const char* format = pcd ? "PCD" : "PLY";
  std::string why;
  if (!(pcd ? validatePcdHeader(path, why) : validatePlyHeader(path, why))) {
    pcl::console::print_error("Cannot parse %s as a %s file (truncated or malformed): %s.\n",
                              path.c_str(), format, why.c_str());
    return false;
  }
  int version = 0;
  int rc = -1;
  if (pcd)
    rc = pcl::PCDReader().read(path, cloud, origin, orientation, version);
  else {
    // Read as a cloud (no faces, or an empty face element, as Open3D's point-cloud PLYs
    // have): PCL's warnings about the face element's list property are noise here.
    const auto level = pcl::console::getVerbosityLevel();
    if (level < pcl::console::L_DEBUG)
      pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
    rc = pcl::PLYReader().read(path, cloud, origin, orientation, version);
    pcl::console::setVerbosityLevel(level);
  }
  if (rc < 0) {
    pcl::console::print_error("Cannot parse %s as a %s file (truncated or malformed).\n",
                              path.c_str(), format);
    return false;
  }
  return true;
}

} // namespace

// loadCloud: the checks in the order a user meets them (extension, file, emptiness, header,
// PCL's reader, declared against real sizes, doubles), each with its own message.
bool
loadCloud(const std::string& path,
          pcl::PCLPointCloud2& cloud,
          Eigen::Vector4f* origin,
          Eigen::Quaternionf* orientation)
{
  Eigen::Vector4f origin_read = Eigen::Vector4f::Zero();
  Eigen::Quaternionf orientation_read = Eigen::Quaternionf::Identity();
  const std::string ext = lowerExtension(path);
  if (!checkCloudFile(path, ext) || !readCloudFile(path, ext, cloud, origin_read, orientation_read))
    return false;
  if (static_cast<std::size_t>(cloud.width) * cloud.height * cloud.point_step > cloud.data.size()) {
    pcl::console::print_error("Input file %s declares more points than it holds.\n",
                              path.c_str());
    return false;
  }
  convertDoubleFields(cloud, path);
  if (origin)
    *origin = origin_read;
  if (orientation)
    *orientation = orientation_read;
  return true;
}

bool
hasField(const pcl::PCLPointCloud2& cloud, const std::string& name)
{
  for (const auto& f : cloud.fields)
    if (f.name == name)
      return true;
  return false;
}

bool
checkFloatField(const pcl::PCLPointCloud2& cloud, const std::string& path, const std::string& name)
{
  for (const auto& f : cloud.fields)
    if (f.name == name) {
      if (f.datatype != pcl::PCLPointField::FLOAT32 || f.count != 1) {
        pcl::console::print_error("Input %s: field '%s' is not one 4-byte float (datatype %d, "
                                  "count %u); expected a float or double (SIZE 4 or 8, TYPE "
                                  "F, COUNT 1).\n",
                                  path.c_str(), name.c_str(), static_cast<int>(f.datatype),
                                  f.count);
        return false;
      }
      if (f.offset + 4 > cloud.point_step) {
        pcl::console::print_error("Input %s: field '%s' lies outside the point record.\n",
                                  path.c_str(), name.c_str());
        return false;
      }
      return true;
    }
  return false;
}

bool
checkFields(const pcl::PCLPointCloud2& cloud, const std::string& path, bool need_normals)
{
  for (const char* f : {"x", "y", "z"}) {
    if (!hasField(cloud, f)) {
      pcl::console::print_error("Input %s has no '%s' field.\n", path.c_str(), f);
      return false;
    }
    if (!checkFloatField(cloud, path, f))
      return false;
  }
  if (need_normals)
    for (const char* f : {"normal_x", "normal_y", "normal_z"}) {
      if (!hasField(cloud, f)) {
        pcl::console::print_error(
            "Input %s has no '%s' field: this tool needs outward normals "
            "(normal_x normal_y normal_z) on every point; estimate and orient them first.\n",
            path.c_str(), f);
        return false;
      }
      if (!checkFloatField(cloud, path, f))
        return false;
    }
  return true;
}

int
normalFieldCount(const pcl::PCLPointCloud2& cloud)
{
  return hasField(cloud, "normal_x") + hasField(cloud, "normal_y") + hasField(cloud, "normal_z");
}

void
fromBlobPositionsOnly(const pcl::PCLPointCloud2& blob, pcl::PointCloud<pcl::PointNormal>& cloud)
{
  // x y z straight from the records into the cloud: no PointXYZ copy in between (at 10M points
  // 160 MB and a third of the loading time), the cloud's storage advised for huge pages.
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  const char* const names[3] = {"x", "y", "z"};
  std::uint32_t offset[3] = {0, 0, 0};
  int found = 0;
  for (const auto& f : blob.fields)
    for (int c = 0; c < 3; ++c)
      if (f.name == names[c] && f.datatype == pcl::PCLPointField::FLOAT32 &&
          f.offset + 4 <= blob.point_step) {
        offset[c] = f.offset;
        found |= 1 << c;
      }
  cloud.clear();
  if (n == 0 || found != 7 || blob.data.size() < n * blob.point_step) {
    if (n > 0)
      throw std::invalid_argument("the cloud's x y z are not 4-byte floats within its records");
    return;
  }
  core::reserveHuge(cloud.points, n);
  cloud.points.resize(n); // PointNormal's constructor zeroes the normal and curvature
  const std::uint8_t* record = blob.data.data();
  for (std::size_t i = 0; i < n; ++i, record += blob.point_step) {
    auto& p = cloud.points[i];
    std::memcpy(&p.x, record + offset[0], 4);
    std::memcpy(&p.y, record + offset[1], 4);
    std::memcpy(&p.z, record + offset[2], 4);
  }
  cloud.width = blob.width;
  cloud.height = blob.height;
  cloud.is_dense = blob.is_dense;
}

namespace {

/** Where each field of a merged record comes from: base's record or extra's, at which offset. */
struct MergedLayout {
  struct Source {
    bool from_extra;
    std::uint32_t offset; ///< in the source's record
    std::size_t bytes;
  };
  std::vector<Source> sources; ///< in the merged record's order
  std::vector<pcl::PCLPointField> fields;
  std::uint32_t point_step = 0;
};

/** A field of base that extra also has keeps its place and takes extra's values; extra's other
 * fields follow base's. */
MergedLayout
mergedLayout(const std::vector<pcl::PCLPointField>& base, const std::vector<pcl::PCLPointField>& extra)
{
  auto bytesOf = [](const pcl::PCLPointField& f) {
    return static_cast<std::size_t>(pcl::getFieldSize(f.datatype)) * std::max<std::uint32_t>(1, f.count);
  };
  MergedLayout out;
  auto add = [&](const pcl::PCLPointField& f, bool from_extra) {
    pcl::PCLPointField g = f;
    g.offset = out.point_step;
    out.sources.push_back({from_extra, f.offset, bytesOf(f)});
    out.point_step += static_cast<std::uint32_t>(bytesOf(f));
    out.fields.push_back(g);
  };
  std::vector<bool> placed(extra.size(), false);
  for (const auto& f : base) {
    bool replaced = false;
    for (std::size_t k = 0; k < extra.size() && !replaced; ++k)
      if (extra[k].name == f.name) {
        add(extra[k], true);
        placed[k] = replaced = true;
      }
    if (!replaced)
      add(f, false);
  }
  for (std::size_t k = 0; k < extra.size(); ++k)
    if (!placed[k])
      add(extra[k], true);
  return out;
}

/** Records [0, count) of the merged layout from base's records at \a b and extra's at \a e. */
void
mergeRecords(const MergedLayout& layout, const std::uint8_t* b, std::size_t b_step, const std::uint8_t* e,
             std::size_t e_step, std::size_t count, std::uint8_t* out)
{
  for (std::size_t i = 0; i < count; ++i)
    for (const auto& src : layout.sources)
      out = std::copy_n((src.from_extra ? e + i * e_step : b + i * b_step) + src.offset, src.bytes, out);
}

} // namespace

void
mergeFields(const pcl::PCLPointCloud2& base, const pcl::PCLPointCloud2& extra,
            pcl::PCLPointCloud2& out)
{
  const MergedLayout layout = mergedLayout(base.fields, extra.fields);
  out = pcl::PCLPointCloud2();
  out.header = base.header;
  out.width = base.width;
  out.height = base.height;
  out.is_bigendian = base.is_bigendian;
  out.is_dense = base.is_dense && extra.is_dense;
  out.fields = layout.fields;
  out.point_step = layout.point_step;
  out.row_step = out.point_step * out.width;
  const std::size_t n = static_cast<std::size_t>(base.width) * base.height;
  out.data.resize(n * out.point_step);
  mergeRecords(layout, base.data.data(), base.point_step, extra.data.data(), extra.point_step, n,
               out.data.data());
}

bool
writeMergedBinary(const std::string& path,
                  const pcl::PCLPointCloud2& base,
                  const std::vector<pcl::PCLPointField>& extra_fields,
                  std::uint32_t extra_step,
                  const std::function<void(std::size_t, std::size_t, std::uint8_t*)>& fill,
                  const Eigen::Vector4f& origin,
                  const Eigen::Quaternionf& orientation)
{
  const MergedLayout layout = mergedLayout(base.fields, extra_fields);
  const std::size_t n = static_cast<std::size_t>(base.width) * base.height;
  if (base.data.size() < n * base.point_step) {
    pcl::console::print_error("Cannot write %s: the cloud holds %zu bytes for %zu points of %u "
                              "bytes.\n", path.c_str(), base.data.size(), n, base.point_step);
    return false;
  }
  pcl::PCLPointCloud2 shape; // the header's fields and size, without the data
  shape.width = base.width;
  shape.height = base.height;
  shape.fields = layout.fields;
  shape.point_step = layout.point_step;
  shape.row_step = shape.point_step * shape.width;
  const std::string header =
      pcl::PCDWriter().generateHeaderBinary(shape, origin, orientation) + "DATA binary\n";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    pcl::console::print_error("Cannot write %s: %s.\n", path.c_str(), std::strerror(errno));
    return false;
  }
  bool ok = std::fwrite(header.data(), 1, header.size(), f) == header.size();
  constexpr std::size_t kBlock = 1 << 16; // points merged and written at a time
  std::vector<std::uint8_t> extra(kBlock * extra_step), merged(kBlock * layout.point_step);
  for (std::size_t b = 0; b < n && ok; b += kBlock) {
    const std::size_t e = std::min(n, b + kBlock);
    fill(b, e, extra.data());
    mergeRecords(layout, base.data.data() + b * base.point_step, base.point_step, extra.data(),
                 extra_step, e - b, merged.data());
    const std::size_t bytes = (e - b) * layout.point_step;
    ok = std::fwrite(merged.data(), 1, bytes, f) == bytes;
  }
  const int err = ok ? 0 : errno;
  if (std::fclose(f) != 0 && ok) {
    ok = false;
    pcl::console::print_error("Cannot write %s: %s.\n", path.c_str(), std::strerror(errno));
  }
  else if (!ok)
    pcl::console::print_error("Cannot write %s: %s.\n", path.c_str(),
                              err ? std::strerror(err) : "short write");
  return ok;
}

} // namespace io
} // namespace pcl_astar
