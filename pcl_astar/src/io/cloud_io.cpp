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

/** The whitespace-separated words of a header line. */
std::vector<std::string>
headerWords(const std::string& l)
{
  std::vector<std::string> w;
  std::string cur;
  for (const char c : l) {
    if (c == ' ' || c == '\t' || c == '\r') {
      if (!cur.empty())
        w.push_back(cur);
      cur.clear();
    }
    else
      cur += c;
  }
  if (!cur.empty())
    w.push_back(cur);
  return w;
}

/** A non-negative whole number of at most 18 digits. */
bool
headerInteger(const std::string& w, long long& v)
{
  if (w.empty() || w.size() > 18)
    return false;
  for (const char c : w)
    if (c < '0' || c > '9')
      return false;
  v = std::stoll(w);
  return true;
}

/** Whether \a w holds a VIEWPOINT's 7 numbers, each finite as a float. */
bool
viewpointWords(const std::vector<std::string>& w)
{
  if (w.size() != 7)
    return false;
  for (const std::string& s : w) {
    double v = 0.0;
    const char* b = s.data() + (s.size() > 1 && s[0] == '+' && s[1] != '-' ? 1 : 0); // (streams take "+1")
    const auto r = std::from_chars(b, s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v) ||
        std::abs(v) > std::numeric_limits<float>::max())
      return false;
  }
  return true;
}

/** What a PCD header declares. */
struct PcdHeader {
  std::vector<std::string> fields, sizes, types, counts;
  long long width = -1, height = -1, points = -1;
  std::string data;
  std::size_t bytes = 0; ///< length of the header, up to and with the DATA line
};

/** The header lines up to DATA, each checked as it is read. */
bool
readPcdHeader(std::istream& in, PcdHeader& h, std::string& error)
{
  std::string line;
  while (h.bytes < (1u << 20) && std::getline(in, line)) {
    h.bytes += line.size() + 1;
    const auto w = headerWords(line);
    if (w.empty() || w[0][0] == '#')
      continue;
    const std::string& key = w[0];
    const std::vector<std::string> rest(w.begin() + 1, w.end());
    if (key == "VERSION")
      continue;
    if (key == "VIEWPOINT") {
      // PCL reads it with a stream: "nan" or 1e39 there stops the stream, and the sensor's
      // pose comes out as whatever was in memory (a sensor at (0, 8.4e-45, 0) for "nan 0 0").
      if (!viewpointWords(rest)) {
        error = "VIEWPOINT must be 7 finite numbers (the sensor's x y z and its orientation's "
                "quaternion w x y z, as floats: within 3.4e38)";
        return false;
      }
      continue;
    }
    if (key == "FIELDS" || key == "COLUMNS")
      h.fields = rest;
    else if (key == "SIZE")
      h.sizes = rest;
    else if (key == "TYPE")
      h.types = rest;
    else if (key == "COUNT")
      h.counts = rest;
    else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      long long v = 0;
      if (rest.size() != 1 || !headerInteger(rest[0], v)) {
        error = key + " must be one non-negative whole number";
        return false;
      }
      (key == "WIDTH" ? h.width : key == "HEIGHT" ? h.height : h.points) = v;
    }
    else if (key == "DATA") {
      if (rest.size() != 1 || (rest[0] != "ascii" && rest[0] != "binary" &&
                               rest[0] != "binary_compressed")) {
        error = "DATA must be ascii, binary or binary_compressed";
        return false;
      }
      h.data = rest[0];
      return true;
    }
    else {
      error = "unknown header line '" + key + "'";
      return false;
    }
  }
  error = "no DATA line in the header";
  return false;
}

/** No header keyword right after DATA. PCL 1.13's reader does not stop at DATA: it goes on
 * taking lines as header lines while their first word begins with a header keyword (matched as
 * a prefix: "COLUMNS.975" is a FIELDS line). Such a line redefines the fields behind the
 * validated header (an empty field list made PCL's ASCII reader crash:
 * shared/data/bad/columns_line_segfault.pcd). Empty lines, comments and VERSION lines PCL
 * skips, and so does this. */
bool
nothingAfterData(std::istream& in, std::string& error)
{
  std::string line;
  for (int guard = 0; guard < 4096 && std::getline(in, line); ++guard) {
    const auto w = headerWords(line);
    if (w.empty() || w[0][0] == '#' || w[0].rfind("VERSION", 0) == 0)
      continue;
    for (const char* keyword : {"FIELDS", "COLUMNS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT",
                                "VIEWPOINT", "POINTS", "DATA"})
      if (w[0].rfind(keyword, 0) == 0) {
        error = "a header line '" + w[0].substr(0, 40) + "' follows the DATA line (PCL would "
                "read it as part of the header)";
        return false;
      }
    break;
  }
  return true;
}

/** The fields' SIZE, TYPE and COUNT; \a step gets the bytes of one point. */
bool
checkPcdFields(const PcdHeader& h, long long& step, std::string& error)
{
  if (h.fields.empty() || h.sizes.size() != h.fields.size() || h.types.size() != h.fields.size() ||
      (!h.counts.empty() && h.counts.size() != h.fields.size())) {
    error = "FIELDS, SIZE, TYPE and COUNT must be present and list as many entries";
    return false;
  }
  step = 0;
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    long long size = 0, count = 1;
    if (!headerInteger(h.sizes[i], size) || (size != 1 && size != 2 && size != 4 && size != 8)) {
      error = "SIZE of field '" + h.fields[i] + "' must be 1, 2, 4 or 8";
      return false;
    }
    if (h.types[i] != "F" && h.types[i] != "I" && h.types[i] != "U") {
      error = "TYPE of field '" + h.fields[i] + "' must be F, I or U";
      return false;
    }
    if (!h.counts.empty() && (!headerInteger(h.counts[i], count) || count < 1 || count > 1000000)) {
      error = "COUNT of field '" + h.fields[i] + "' must be a positive whole number";
      return false;
    }
    step += size * count;
  }
  return true;
}

} // namespace

bool
validatePcdHeader(const std::string& path, std::string& error)
{
  std::ifstream in(path, std::ios::binary);
  PcdHeader h;
  long long step = 0;
  if (!readPcdHeader(in, h, error) || !nothingAfterData(in, error) ||
      !checkPcdFields(h, step, error))
    return false;
  if (h.width < 0 || h.height < 0 || h.points < 0) {
    error = "WIDTH, HEIGHT and POINTS must all be given";
    return false;
  }
  if (h.width * h.height != h.points) {
    error = "WIDTH x HEIGHT differs from POINTS";
    return false;
  }
  if (h.data == "binary") { // the declared points must fit in the file
    in.clear();
    in.seekg(0, std::ios::end);
    const long long file = static_cast<long long>(in.tellg());
    if (h.points > 0 && file - static_cast<long long>(h.bytes) < h.points * step) {
      error = "the binary data is shorter than POINTS x the point size (truncated)";
      return false;
    }
  }
  return true;
}

namespace {

/** Bytes of a PLY scalar type; 0 for an unknown one. */
int
plyTypeSize(const std::string& t)
{
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8")
    return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16")
    return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32")
    return 4;
  if (t == "double" || t == "float64")
    return 8;
  return 0;
}

/** A PLY header read line by line: a property line belongs to the element line before it. */
class PlyHeader {
public:
  bool binary = false, seen_format = false, ended = false;
  long long faces = 0;

  /** One header line (without its end of line); false with \a error naming what is wrong. */
  bool
  read(const std::string& line, std::string& error)
  {
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (key.empty() || key == "comment" || key == "obj_info")
      return true;
    if (key == "format")
      return format(ss, error);
    if (key == "element")
      return element(ss, error);
    if (key == "property")
      return property(ss, error);
    if (key == "end_header") {
      ended = true;
      return true;
    }
    error = "unknown header line '" + key + "'";
    return false;
  }

  /** The smallest body the elements need: count times the smallest record. */
  long double
  minimumBody() const
  {
    long double need = 0;
    for (const auto& [count, bytes] : elements_)
      need += static_cast<long double>(count) * bytes;
    return need;
  }

private:
  bool
  format(std::istringstream& ss, std::string& error)
  {
    std::string f;
    ss >> f;
    if (f != "ascii" && f != "binary_little_endian" && f != "binary_big_endian") {
      error = "unknown format '" + f + "'";
      return false;
    }
    binary = f != "ascii";
    seen_format = true;
    return true;
  }

  bool
  element(std::istringstream& ss, std::string& error)
  {
    std::string name, count;
    ss >> name >> count;
    if (count.empty() || count.size() > 12 ||
        count.find_first_not_of("0123456789") != std::string::npos) {
      error = "element '" + name + "' has no valid count";
      return false;
    }
    elements_.push_back({std::stoll(count), 0});
    if (name == "face")
      faces = elements_.back().first;
    return true;
  }

  bool
  property(std::istringstream& ss, std::string& error)
  {
    if (elements_.empty()) {
      error = "a property comes before any element";
      return false;
    }
    std::string type;
    ss >> type;
    int size = 0;
    if (type == "list") {
      std::string count_type, item_type;
      ss >> count_type >> item_type;
      if (!plyTypeSize(count_type) || !plyTypeSize(item_type)) {
        error = "unknown list property types";
        return false;
      }
      size = plyTypeSize(count_type);
    }
    else {
      size = plyTypeSize(type);
      if (!size) {
        error = "unknown property type '" + type + "'";
        return false;
      }
    }
    // ASCII: at least one digit and a separator per value.
    elements_.back().second += binary ? size : 2;
    return true;
  }

  std::vector<std::pair<long long, long long>> elements_; ///< count, smallest record in bytes
};

} // namespace

bool
validatePlyHeader(const std::string& path, std::string& error, long long* faces)
{
  // The header line by line (PlyHeader; each message names the line at fault), then each
  // element's smallest possible size against the bytes that follow the header.
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0) {
    error = "it does not start with 'ply'";
    return false;
  }
  std::size_t header_bytes = line.size() + 1;
  if (faces)
    *faces = 0;
  PlyHeader header;
  while (header_bytes < (1u << 20) && !header.ended && std::getline(in, line)) {
    header_bytes += line.size() + 1;
    if (!line.empty() && line.back() == '\r')
      line.pop_back();
    if (!header.read(line, error))
      return false;
    if (faces)
      *faces = header.faces;
  }
  if (!header.seen_format || !header.ended) {
    error = "the header has no format line or no end_header";
    return false;
  }
  in.seekg(0, std::ios::end);
  const long double body = static_cast<long double>(in.tellg()) - header_bytes;
  if (header.minimumBody() > body + 1) {
    error = "the header declares more data than the file holds";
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
