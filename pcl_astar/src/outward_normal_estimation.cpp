/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_astar/outward_normal_estimation.h>
#ifndef PCL_NO_PRECOMPILE
#include <pcl_astar/impl/outward_normal_estimation.hpp>

PCL_INSTANTIATE_OutwardNormalEstimation(pcl::PointXYZ, pcl::Normal)
PCL_INSTANTIATE_OutwardNormalEstimation(pcl::PointXYZ, pcl::PointNormal)
PCL_INSTANTIATE_OutwardNormalEstimation(pcl::PointXYZRGB, pcl::Normal)
PCL_INSTANTIATE_OutwardNormalEstimation(pcl::PointXYZRGBA, pcl::Normal)
PCL_INSTANTIATE_OutwardNormalEstimation(pcl::PointXYZRGB, pcl::PointXYZRGBNormal)
PCL_INSTANTIATE_OutwardNormalEstimation(pcl::PointXYZI, pcl::Normal)
PCL_INSTANTIATE_OutwardNormalEstimation(pcl::PointXYZI, pcl::PointXYZINormal)
PCL_INSTANTIATE_OutwardNormalEstimation(pcl::PointNormal, pcl::PointNormal)
#endif
