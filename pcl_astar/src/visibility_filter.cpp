/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_astar/visibility_filter.h>
#ifndef PCL_NO_PRECOMPILE
#include <pcl_astar/impl/visibility_filter.hpp>
#include <pcl_astar/pcl_adaptor.h>

#include <pcl/filters/impl/filter_indices.hpp>

PCL_ASTAR_FOR_EACH_CLOUD_AND_NORMALS(PCL_INSTANTIATE_VisibilityFilter)
#endif
