/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Generated samples (shapes.h) as PCL clouds, for the tests of the PCL classes.
 */
#pragma once

#include "shapes.h"

#include <pcl/PointIndices.h>
#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include <initializer_list>
#include <vector>

namespace pcl_astar {
namespace test {

/** Samples of dimension 2 or 3 as a PointNormal cloud (z = 0 and normal_z = 0 in 2D). */
inline pcl::PointCloud<pcl::PointNormal>::Ptr
toCloud(const Samples& s)
{
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
  for (std::size_t k = 0; k < s.size(); ++k) {
    pcl::PointNormal p;
    p.x = s.pos[s.dim * k];
    p.y = s.pos[s.dim * k + 1];
    p.z = s.dim == 3 ? s.pos[3 * k + 2] : 0.f;
    p.normal_x = s.nrm[s.dim * k];
    p.normal_y = s.nrm[s.dim * k + 1];
    p.normal_z = s.dim == 3 ? s.nrm[3 * k + 2] : 0.f;
    p.curvature = 0.f;
    cloud->push_back(p);
  }
  return cloud;
}

/** The positions of 3D samples as a cloud without normals. */
inline pcl::PointCloud<pcl::PointXYZ>::Ptr
positionsCloud(const Samples& s)
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (std::size_t i = 0; i < s.size(); ++i)
    cloud->push_back(pcl::PointXYZ(s.pos[3 * i], s.pos[3 * i + 1], s.pos[3 * i + 2]));
  return cloud;
}

/** A cloud of the normals of 3D samples, every \a flip_every-th from the second reversed (0: none). */
inline pcl::PointCloud<pcl::Normal>::Ptr
normalsCloud(const Samples& s, std::size_t flip_every = 0)
{
  pcl::PointCloud<pcl::Normal>::Ptr cloud(new pcl::PointCloud<pcl::Normal>);
  for (std::size_t i = 0; i < s.size(); ++i) {
    const float f = flip_every > 0 && i % flip_every == 1 ? -1.f : 1.f;
    cloud->push_back(pcl::Normal(f * s.nrm[3 * i], f * s.nrm[3 * i + 1], f * s.nrm[3 * i + 2]));
  }
  return cloud;
}

/** The L of lShape() sampled with \a n points (seed \a seed), as a cloud. */
inline pcl::PointCloud<pcl::PointNormal>::Ptr
lShapeCloud(std::size_t n, unsigned seed)
{
  return toCloud(sampleBoxUnion(lShape(), n, seed));
}

/** The x y z or the normals of a cloud as one flat array, as the core takes them. */
inline std::vector<float>
flat(const pcl::PointCloud<pcl::PointNormal>& c, bool normals)
{
  std::vector<float> out;
  for (const auto& p : c)
    out.insert(out.end(), normals ? std::initializer_list<float>{p.normal_x, p.normal_y, p.normal_z}
                                  : std::initializer_list<float>{p.x, p.y, p.z});
  return out;
}

/** A cloud's points and normals as two clouds, for the classes that take them apart. */
struct SplitCloud {
  explicit SplitCloud(const pcl::PointCloud<pcl::PointNormal>& c)
  : xyz(new pcl::PointCloud<pcl::PointXYZ>), normals(new pcl::PointCloud<pcl::Normal>)
  {
    for (const auto& p : c) {
      xyz->push_back(pcl::PointXYZ(p.x, p.y, p.z));
      normals->push_back(pcl::Normal(p.normal_x, p.normal_y, p.normal_z));
    }
  }
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz;
  pcl::PointCloud<pcl::Normal>::Ptr normals;
};

/** The components of \a astar's extract() (a pcl::StarDecomposition of any point types). */
template <typename Decomposition>
std::vector<pcl::PointIndices>
extracted(Decomposition& astar)
{
  std::vector<pcl::PointIndices> components;
  astar.extract(components);
  return components;
}

/** A fixture that shows only PCL's errors during each test, then restores the verbosity it found. */
class QuietConsole : public ::testing::Test {
protected:
  void
  SetUp() override
  {
    level_ = pcl::console::getVerbosityLevel();
    pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  }
  void
  TearDown() override
  {
    pcl::console::setVerbosityLevel(level_);
  }
  pcl::console::VERBOSITY_LEVEL level_{};
};

} // namespace test
} // namespace pcl_astar
