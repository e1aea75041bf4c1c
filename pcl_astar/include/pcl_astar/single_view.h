/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Single views: a scan taken from one sensor position is an open surface whose outward side is
 * the side facing the sensor. This is what PCL's own normal estimation assumes (it flips
 * normals toward the viewpoint); for such clouds it is the right orientation, and for closed
 * shapes it is wrong. The helpers here turn normals toward a viewpoint and measure whether a
 * cloud looks like a single view from one.
 */
#pragma once

#include <pcl_astar/core/bucket_grid.h>

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <unordered_map>
#include <vector>

namespace pcl_astar {

/** True when a cloud's sensor pose is PCL's default (origin 0 and the identity rotation):
 * then the pose says nothing about where the sensor was. */
inline bool
isDefaultSensorPose(const Eigen::Vector4f& origin, const Eigen::Quaternionf& orientation)
{
  return origin.head<3>().squaredNorm() == 0.f && orientation.w() == 1.f &&
         orientation.vec().squaredNorm() == 0.f;
}

/** Turn every finite normal toward \a viewpoint (n . (v - p) >= 0), as
 * pcl::flipNormalTowardsViewpoint does; returns how many were flipped. */
template <typename PointT>
std::size_t
orientTowardViewpoint(pcl::PointCloud<PointT>& cloud, const Eigen::Vector3f& viewpoint)
{
  std::size_t flipped = 0;
  for (auto& p : cloud.points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) ||
        !std::isfinite(p.normal_x) || !std::isfinite(p.normal_y) || !std::isfinite(p.normal_z))
      continue;
    const float dot = (viewpoint[0] - p.x) * p.normal_x + (viewpoint[1] - p.y) * p.normal_y +
                      (viewpoint[2] - p.z) * p.normal_z;
    if (dot < 0.f) {
      p.normal_x = -p.normal_x;
      p.normal_y = -p.normal_y;
      p.normal_z = -p.normal_z;
      ++flipped;
    }
  }
  return flipped;
}

/** How much a cloud with consistently oriented normals looks like one view from \a viewpoint. */
struct SingleViewEvidence {
  std::size_t points = 0;     ///< finite points with a finite normal looked at
  double facing = 0.0;        ///< fraction whose normal faces the viewpoint
  double behind = 1.0;        ///< fraction lying well behind a nearer point in the same direction
  double concentration = 0.0; ///< length of the mean viewing direction (1: a narrow field of view)
  /** Consistent normals that nearly all face the viewpoint, one surface per direction, and a
   * field of view narrower than a hemisphere: what one scan from there gives. A closed shape
   * fails the first two (half its outward normals face away, rays cross it twice), a cloud
   * around the viewpoint the last. */
  bool
  singleView() const
  {
    return points >= 10 && facing >= 0.95 && behind < 0.05 && concentration > 0.5;
  }
  /** One line for logs. */
  std::string
  summary() const
  {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "%.1f%% of the normals face it, %.1f%% of the points lie behind others, mean "
                  "viewing direction %.2f",
                  100.0 * facing, 100.0 * behind, concentration);
    return buf;
  }
};

namespace detail {

/** singleViewEvidence's sample: every stride-th point with a finite position and normal_x, so
 * that up to 20,000 are taken, except those at \a viewpoint, into \a pts; per sample in
 * \a faces, whether its normal faces the viewpoint. */
template <typename PointT>
void
sampleFromViewpoint(const pcl::PointCloud<PointT>& cloud,
                    const Eigen::Vector3f& viewpoint,
                    pcl::PointCloud<pcl::PointXYZ>& pts,
                    std::vector<char>& faces)
{
  std::size_t finite = 0;
  for (const auto& p : cloud.points)
    finite += std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) &&
              std::isfinite(p.normal_x);
  const std::size_t stride = std::max<std::size_t>(1, finite / 20000);
  std::size_t k = 0;
  for (const auto& p : cloud.points) {
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) &&
          std::isfinite(p.normal_x)))
      continue;
    if (k++ % stride)
      continue;
    const Eigen::Vector3f d(p.x - viewpoint[0], p.y - viewpoint[1], p.z - viewpoint[2]);
    if (!(d.squaredNorm() > 0.f))
      continue;
    pts.push_back(pcl::PointXYZ(p.x, p.y, p.z));
    faces.push_back(d[0] * p.normal_x + d[1] * p.normal_y + d[2] * p.normal_z < 0.f);
  }
}

/** singleViewEvidence: each sample's distance from \a viewpoint into \a r, and \a ev's facing
 * and concentration. */
inline void
facingAndConcentration(const pcl::PointCloud<pcl::PointXYZ>& pts,
                       const std::vector<char>& faces,
                       const Eigen::Vector3f& viewpoint,
                       std::vector<double>& r,
                       SingleViewEvidence& ev)
{
  const std::size_t n = pts.size();
  Eigen::Vector3d mean_dir = Eigen::Vector3d::Zero();
  r.resize(n);
  std::size_t facing = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d = (pts[i].getVector3fMap() - viewpoint).cast<double>();
    r[i] = d.norm();
    mean_dir += d / r[i];
    facing += faces[i];
  }
  ev.facing = static_cast<double>(facing) / static_cast<double>(n);
  ev.concentration = mean_dir.norm() / static_cast<double>(n);
}

/** singleViewEvidence's sample spacing: over up to 2,000 of the samples (an even stride), the
 * medians of the distance to the nearest other sample (\a spacing) and of that distance over
 * the sample's distance \a r from the viewpoint (\a ratio, an angle). False when no sample has
 * another at a distance above 0. */
inline bool
medianSpacing(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& pts,
              const std::vector<double>& r,
              double& ratio,
              double& spacing)
{
  const std::size_t n = pts->size();
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(pts);
  std::vector<double> ratios, spacings;
  pcl::Indices nn(2);
  std::vector<float> d2(2);
  const std::size_t probe_stride = std::max<std::size_t>(1, n / 2000);
  for (std::size_t i = 0; i < n; i += probe_stride)
    if (tree.nearestKSearch((*pts)[i], 2, nn, d2) == 2 && d2[1] > 0.f) {
      spacings.push_back(std::sqrt(static_cast<double>(d2[1])));
      ratios.push_back(spacings.back() / r[i]);
    }
  if (ratios.empty())
    return false;
  std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
  std::nth_element(spacings.begin(), spacings.begin() + spacings.size() / 2, spacings.end());
  ratio = ratios[ratios.size() / 2];
  spacing = spacings[spacings.size() / 2];
  return true;
}

/** singleViewEvidence's "behind": the fraction of the samples farther from \a viewpoint than
 * the nearest one in their direction bucket (buckets \a alpha wide) by more than
 * 4 alpha r + 3 \a s. */
inline double
behindFraction(const pcl::PointCloud<pcl::PointXYZ>& pts,
               const std::vector<double>& r,
               const Eigen::Vector3f& viewpoint,
               double alpha,
               double s)
{
  const std::size_t n = pts.size();
  const core::BucketGrid<3> grid(alpha);
  std::unordered_map<std::int64_t, double> nearest;
  std::vector<std::int64_t> bucket(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double d[3] = {pts[i].x - static_cast<double>(viewpoint[0]),
                         pts[i].y - static_cast<double>(viewpoint[1]),
                         pts[i].z - static_cast<double>(viewpoint[2])};
    bucket[i] = grid.bucketOf(d);
    auto it = nearest.emplace(bucket[i], r[i]).first;
    it->second = std::min(it->second, r[i]);
  }
  std::size_t behind = 0;
  for (std::size_t i = 0; i < n; ++i)
    behind += r[i] - nearest[bucket[i]] > 4.0 * alpha * r[i] + 3.0 * s;
  return static_cast<double>(behind) / static_cast<double>(n);
}

} // namespace detail

/** Measures SingleViewEvidence on up to 20,000 points of \a cloud (an even stride). "Behind":
 * directions from the viewpoint are put in buckets of three times the median angular sample
 * spacing, and a point counts when it is farther than the bucket's nearest point by four bucket
 * widths plus three spacings (slanted surfaces stay within that). */
template <typename PointT>
SingleViewEvidence
singleViewEvidence(const pcl::PointCloud<PointT>& cloud, const Eigen::Vector3f& viewpoint)
{
  // The sample, then the measures in the order they are reported: facing and concentration,
  // the sample spacing, behind.
  SingleViewEvidence ev;
  typename pcl::PointCloud<pcl::PointXYZ>::Ptr pts(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<char> faces;
  detail::sampleFromViewpoint(cloud, viewpoint, *pts, faces);
  const std::size_t n = pts->size();
  ev.points = n;
  if (n < 10)
    return ev;
  std::vector<double> r;
  detail::facingAndConcentration(*pts, faces, viewpoint, r, ev);
  double ratio = 0.0, s = 0.0;
  if (!detail::medianSpacing(pts, r, ratio, s)) {
    ev.behind = 1.0;
    return ev;
  }
  const double alpha = std::min(10.0 * M_PI / 180.0,
                                std::max(core::BucketGrid<3>::minimumEpsilon(), 3.0 * ratio));
  ev.behind = detail::behindFraction(*pts, r, viewpoint, alpha, s);
  return ev;
}

} // namespace pcl_astar
