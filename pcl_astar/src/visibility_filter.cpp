/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_astar/visibility_filter.h>
#ifndef PCL_NO_PRECOMPILE
#include <pcl_astar/impl/visibility_filter.hpp>

#include <pcl/filters/impl/filter_indices.hpp>

PCL_INSTANTIATE_VisibilityFilter(pcl::PointNormal, pcl::PointNormal)
PCL_INSTANTIATE_VisibilityFilter(pcl::PointXYZRGBNormal, pcl::PointXYZRGBNormal)
PCL_INSTANTIATE_VisibilityFilter(pcl::PointXYZINormal, pcl::PointXYZINormal)
PCL_INSTANTIATE_VisibilityFilter(pcl::PointXYZ, pcl::Normal)
PCL_INSTANTIATE_VisibilityFilter(pcl::PointXYZRGB, pcl::Normal)
PCL_INSTANTIATE_VisibilityFilter(pcl::PointXYZRGBA, pcl::Normal)
PCL_INSTANTIATE_VisibilityFilter(pcl::PointXYZI, pcl::Normal)
#endif
