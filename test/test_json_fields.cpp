/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * docs/json.md and pcl_astar_decomp's JSON summary list the same fields: the tool runs on four
 * inputs that between them write every nullable object (given normals: sign_check; epsilon-
 * visibility: the epsilon fields; positions only, subsampled: normal_orientation,
 * single_view_check, subsample; an organized scan: the viewpoint rule), and every key written,
 * nested ones as parent.child, must be a row of the document's tables, and every row a key
 * written by some run.
 */
#include "bad_input.h"

#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

/** Every key of the JSON text \a js, those of nested objects as parent.child; \a error says
 * what the scanner could not read (an object inside an array, unbalanced braces). */
std::set<std::string>
keysOf(const std::string& js, std::string& error)
{
  std::set<std::string> keys;
  std::vector<std::string> open; // per open object, its key with a dot ("" for the top one)
  std::string last;              // the last key read, with its parents
  int arrays = 0;
  for (std::size_t i = 0; i < js.size(); ++i) {
    const char c = js[i];
    if (c == '"') {
      std::string s;
      for (++i; i < js.size() && js[i] != '"'; ++i)
        s += js[i] == '\\' ? js[++i] : js[i];
      const std::size_t next = js.find_first_not_of(" \t\r\n", i + 1);
      if (next != std::string::npos && js[next] == ':' && !open.empty()) {
        last = open.back() + s;
        keys.insert(last);
      }
    }
    else if (c == '{') {
      if (arrays > 0)
        error += "an object inside an array; ";
      open.push_back(open.empty() ? "" : last + ".");
    }
    else if (c == '}') {
      if (open.empty())
        error += "a '}' too many; ";
      else
        open.pop_back();
    }
    else if (c == '[')
      ++arrays;
    else if (c == ']')
      --arrays;
  }
  if (!open.empty() || arrays != 0)
    error += "unclosed object or array; ";
  if (js.find_first_not_of(" \t\r\n") == std::string::npos || js[js.find_first_not_of(" \t\r\n")] != '{')
    error += "not one JSON object; ";
  return keys;
}

/** The fields of docs/json.md's tables: the rows that start with "| `field` |". */
std::set<std::string>
documentedFields(const std::string& md)
{
  std::set<std::string> fields;
  const std::regex row("^\\| `([^`]+)` \\|");
  std::istringstream in(md);
  std::string line;
  std::smatch m;
  while (std::getline(in, line))
    if (std::regex_search(line, m, row))
      fields.insert(m[1]);
  return fields;
}

/** A 40 x 30 organized cloud without normals, a shallow V seen from the origin: one view from
 * its sensor. */
pcl::PointCloud<pcl::PointXYZ>
organizedScan()
{
  pcl::PointCloud<pcl::PointXYZ> c(40, 30);
  for (int v = 0; v < 30; ++v)
    for (int u = 0; u < 40; ++u) {
      auto& p = c.at(u, v);
      p.x = 0.01f * static_cast<float>(u - 20);
      p.y = 0.01f * static_cast<float>(v - 15);
      p.z = 1.f + 0.2f * std::abs(p.x);
    }
  return c;
}

} // namespace

TEST_F(BadInput, JsonFieldsAreAllDocumented)
{
  const std::string md = slurpFile(std::string(PCL_ASTAR_SOURCE_DIR) + "/docs/json.md");
  ASSERT_FALSE(md.empty()) << "docs/json.md missing";
  const std::set<std::string> documented = documentedFields(md);
  ASSERT_GT(documented.size(), 50u);

  save("positions.pcd", positionsOf(comb()));
  save("organized.pcd", organizedScan());
  const std::pair<std::string, std::string> runs[] = {
      {kComb, ""},
      {kComb, "-visibility epsilon"},
      {path("positions.pcd"), "-max-points 1000"},
      {path("organized.pcd"), ""}};
  std::set<std::string> written;
  for (const auto& [input, options] : runs) {
    SCOPED_TRACE(input + " " + options);
    const std::string json = path("summary.json");
    const auto r = decomp(input, options + " -json '" + json + "'");
    ASSERT_EQ(r.code, 0) << r.output;
    std::string error;
    const std::set<std::string> keys = keysOf(slurpFile(json), error);
    EXPECT_EQ(error, "");
    for (const auto& k : keys)
      EXPECT_TRUE(documented.count(k)) << "`" << k << "` is written but is no row of docs/json.md";
    written.insert(keys.begin(), keys.end());
  }
  for (const auto& f : documented)
    EXPECT_TRUE(written.count(f)) << "docs/json.md documents `" << f << "`, which no run wrote";
}
