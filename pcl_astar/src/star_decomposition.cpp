/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_astar/star_decomposition.h>
#ifndef PCL_NO_PRECOMPILE
#include <pcl_astar/impl/star_decomposition.hpp>

PCL_INSTANTIATE_StarDecomposition(pcl::PointNormal, pcl::PointNormal)
PCL_INSTANTIATE_StarDecomposition(pcl::PointXYZRGBNormal, pcl::PointXYZRGBNormal)
PCL_INSTANTIATE_StarDecomposition(pcl::PointXYZINormal, pcl::PointXYZINormal)
PCL_INSTANTIATE_StarDecomposition(pcl::PointXYZ, pcl::Normal)
PCL_INSTANTIATE_StarDecomposition(pcl::PointXYZRGB, pcl::Normal)
PCL_INSTANTIATE_StarDecomposition(pcl::PointXYZRGBA, pcl::Normal)
PCL_INSTANTIATE_StarDecomposition(pcl::PointXYZI, pcl::Normal)
#endif
