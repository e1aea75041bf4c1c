/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_astar/subsample.h>
#ifndef PCL_NO_PRECOMPILE
#include <pcl_astar/impl/subsample.hpp>

PCL_INSTANTIATE_StarSubsample(pcl::PointXYZ)
PCL_INSTANTIATE_StarSubsample(pcl::PointXYZI)
PCL_INSTANTIATE_StarSubsample(pcl::PointXYZRGB)
PCL_INSTANTIATE_StarSubsample(pcl::PointXYZRGBA)
PCL_INSTANTIATE_StarSubsample(pcl::PointNormal)
PCL_INSTANTIATE_StarSubsample(pcl::PointXYZRGBNormal)
PCL_INSTANTIATE_StarSubsample(pcl::PointXYZINormal)
#endif
