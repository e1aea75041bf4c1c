/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * What the command-line tools share besides the library: the argument check. Loading lives in
 * pcl_astar_io (pcl_astar/io/cloud_io.h, mesh_io.h), safe writing in safe_output.h.
 */
#pragma once

#include <pcl_astar/io/cloud_io.h>
#include <pcl_astar/io/mesh_io.h>

#include <pcl/io/pcd_io.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include <cctype>
#include <cmath>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <set>
#include <string>
#include <vector>

namespace pcl_astar {
namespace tools {

/** The value of flag \a name (its first occurrence) as three numbers "x,y,z", each read whole
 * by strtod: false for a missing value and for anything else ("a,b,c", "1x,2,3", two or four
 * numbers), which PCL's parse_3x_arguments would read as zeros or prefixes. */
inline bool
parseTriple(int argc, char** argv, const char* name, double& x, double& y, double& z)
{
  const int at = pcl::console::find_argument(argc, argv, name);
  if (at < 0 || at + 1 >= argc)
    return false;
  const std::string text = argv[at + 1];
  double v[3];
  std::size_t start = 0;
  for (int k = 0; k < 3; ++k) {
    const std::size_t end = k < 2 ? text.find(',', start) : text.size();
    if (end == std::string::npos || end == start)
      return false;
    const std::string field = text.substr(start, end - start);
    char* stop = nullptr;
    v[k] = std::strtod(field.c_str(), &stop);
    if (stop != field.c_str() + field.size() || std::isspace(static_cast<unsigned char>(field[0])))
      return false;
    start = end + 1;
  }
  x = v[0];
  y = v[1];
  z = v[2];
  return true;
}

/** The start of every tool's main: with no argument, -h or --help, print the help and return
 * the exit code (1 without arguments, 0 when asked for); else -1, and the tool goes on. */
/** Whether \a v is finite and stays finite as a float (1e39 would become inf): the tools'
 * viewpoints are floats. */
inline bool
finiteAsFloat(double v)
{
  return std::isfinite(v) && std::abs(v) <= std::numeric_limits<float>::max();
}

/** \a v as printf's %g does it (6 significant digits, an exponent for large and small ones),
 * for messages: std::to_string's %f shows a voxel of 1e-7 as 0.000000. */
inline std::string
shortNumber(double v)
{
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

/** \a v in the fewest digits that read back as the same double (std::to_chars), for the JSON:
 * -voxel 0.05 is 0.05, 1e-7 is 1e-07. */
inline std::string
exactNumber(double v)
{
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, v).ptr;
  return std::string(text, end);
}

inline int
helpExitCode(int argc, char** argv, void (*print_help)(const char*))
{
  if (argc >= 2 && !pcl::console::find_switch(argc, argv, "-h") &&
      !pcl::console::find_switch(argc, argv, "--help"))
    return -1;
  print_help(argv[0]);
  return argc < 2 ? 1 : 0;
}

/** Options: each known flag with whether it takes a value. Returns false (and prints) on an
 * unknown flag; collects the positional arguments. */
inline bool
splitArguments(int argc,
               char** argv,
               const std::set<std::string>& flags_with_value,
               const std::set<std::string>& switches,
               std::vector<std::string>& positional)
{
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.size() > 1 && a[0] == '-' && !std::isdigit(static_cast<unsigned char>(a[1])) &&
        a[1] != '.') {
      if (flags_with_value.count(a)) {
        if (i + 1 >= argc) {
          pcl::console::print_error("Option %s needs a value.\n", a.c_str());
          return false;
        }
        ++i;
        continue;
      }
      if (switches.count(a))
        continue;
      pcl::console::print_error("Unknown option %s (see -h).\n", a.c_str());
      return false;
    }
    positional.push_back(a);
  }
  return true;
}

} // namespace tools
} // namespace pcl_astar
