/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_astar/epsilon_visibility.h>
#ifndef PCL_NO_PRECOMPILE
#include <pcl_astar/impl/epsilon_visibility.hpp>

#include <pcl/filters/impl/filter_indices.hpp>

PCL_INSTANTIATE_EpsilonVisibility(pcl::PointNormal, pcl::PointNormal)
PCL_INSTANTIATE_EpsilonVisibility(pcl::PointXYZRGBNormal, pcl::PointXYZRGBNormal)
PCL_INSTANTIATE_EpsilonVisibility(pcl::PointXYZINormal, pcl::PointXYZINormal)
PCL_INSTANTIATE_EpsilonVisibility(pcl::PointXYZ, pcl::Normal)
PCL_INSTANTIATE_EpsilonVisibility(pcl::PointXYZRGB, pcl::Normal)
PCL_INSTANTIATE_EpsilonVisibility(pcl::PointXYZRGBA, pcl::Normal)
PCL_INSTANTIATE_EpsilonVisibility(pcl::PointXYZI, pcl::Normal)
#endif
