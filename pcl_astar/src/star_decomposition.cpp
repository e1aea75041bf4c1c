/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_astar/star_decomposition.h>
#ifndef PCL_NO_PRECOMPILE
#include <pcl_astar/impl/star_decomposition.hpp>
#include <pcl_astar/pcl_adaptor.h>

PCL_ASTAR_FOR_EACH_CLOUD_AND_NORMALS(PCL_INSTANTIATE_StarDecomposition)
#endif
