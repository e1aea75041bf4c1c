/*
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The former name of impl/visibility_filter.hpp, kept for one release, with the former
 * instantiation macro: PCL_INSTANTIATE_EpsilonVisibility(T, NT) instantiates
 * pcl::VisibilityFilter<T, NT> (an alias cannot be instantiated by its own name). New code uses
 * PCL_INSTANTIATE_VisibilityFilter.
 */
#pragma once

#include <pcl_astar/epsilon_visibility.h>
#include <pcl_astar/impl/visibility_filter.hpp>

#define PCL_INSTANTIATE_EpsilonVisibility(T, NT) PCL_INSTANTIATE_VisibilityFilter(T, NT)
