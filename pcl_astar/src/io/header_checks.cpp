/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The header checks that run before PCL's readers see a file (validatePcdHeader,
 * validatePlyHeader): PCL 1.13's readers crash or allocate without bound on some malformed
 * headers (found by fuzz/fuzz_load_decompose), so each header is read line by line here first.
 */
#include <pcl_astar/io/cloud_io.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <vector>

namespace pcl_astar {
namespace io {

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

} // namespace io
} // namespace pcl_astar
