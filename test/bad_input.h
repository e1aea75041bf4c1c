/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * What the bad-input tests share: the tools, the bundled comb, and the BadInput fixture (a
 * scratch folder per test, checked to hold only the files a case expects).
 */
#pragma once

#include "pcl_shapes.h"
#include "tool_runner.h"

#include <pcl_astar/core/bucket_grid.h>
#include <pcl_astar/visibility_filter.h>
#include <pcl_astar/star_decomposition.h>

#include <pcl/common/io.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <iterator>
#include <vector>
#include <csignal>
#include <fcntl.h>
#include <fstream>
#include <iostream>
#include <sys/wait.h>
#include <limits>
#include <string>

using namespace pcl_astar_test;
using pcl_astar::test::extracted;

namespace {

const std::string kDecomp = PCL_ASTAR_DECOMP_TOOL;
const std::string kComb = std::string(PCL_ASTAR_SOURCE_DIR) + "/data/comb.pcd";

pcl::PointCloud<pcl::PointNormal>
comb()
{
  pcl::PointCloud<pcl::PointNormal> c;
  pcl::io::loadPCDFile(kComb, c);
  return c;
}

/** Guards reported in the tool's output line "..., N guards, ...", or -1. */
int
guardsIn(const std::string& out)
{
  auto at = out.find(" guards, lower bound");
  if (at == std::string::npos)
    at = out.find(" guard, lower bound");
  if (at == std::string::npos)
    return -1;
  auto start = out.rfind(' ', at - 1);
  return std::stoi(out.substr(start + 1, at - start - 1));
}

/** Reverses the normal of every \a step-th point of \a c, from the first. */
inline void
flipNormals(pcl::PointCloud<pcl::PointNormal>& c, std::size_t step = 1)
{
  for (std::size_t i = 0; i < c.size(); i += step)
    c[i].getNormalVector3fMap() *= -1.f;
}

/** The x y z of \a c without its normals. */
inline pcl::PointCloud<pcl::PointXYZ>
positionsOf(const pcl::PointCloud<pcl::PointNormal>& c)
{
  pcl::PointCloud<pcl::PointXYZ> xyz;
  pcl::copyPointCloud(c, xyz);
  return xyz;
}

class BadInput : public ToolTest {
protected:
  RunResult
  decomp(const std::string& input, const std::string& extra = "")
  {
    return runTool(kDecomp, "'" + input + "' '" + path("out.pcd") + "' -quiet " + extra);
  }
  template <typename PointT>
  void
  save(const std::string& name, const pcl::PointCloud<PointT>& c)
  {
    pcl::io::savePCDFileBinary(path(name), c);
  }
  /** The tool on a file \a name of \a text (with \a extra options). */
  RunResult
  decompText(const std::string& name, const std::string& text, const std::string& extra = "")
  {
    std::ofstream(path(name), std::ios::binary) << text;
    return decomp(path(name), extra);
  }
  /** \a cloud saved as \a name makes the tool fail with \a message, leaving no other file. */
  void
  expectCloudRefused(const std::string& name,
                     const pcl::PointCloud<pcl::PointNormal>& cloud,
                     const std::string& message)
  {
    save(name, cloud);
    const auto r = decomp(path(name));
    EXPECT_NE(r.code, 0);
    EXPECT_NE(r.output.find(message), std::string::npos) << r.output;
    expectOnlyFiles({name});
  }
  /** Each (options, message) pair makes the tool fail on \a input with that message, and no
   * file is left behind. */
  template <std::size_t N>
  void
  expectRefused(const std::string& input, const std::pair<const char*, const char*> (&bad)[N])
  {
    for (const auto& [o, msg] : bad) {
      const auto r = decomp(input, o);
      EXPECT_NE(r.code, 0) << o;
      EXPECT_NE(r.output.find(msg), std::string::npos) << o << "\n" << r.output;
    }
    expectOnlyFiles({});
  }
};

} // namespace

namespace {

std::string
slurpFile(const std::string& p)
{
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

} // namespace
