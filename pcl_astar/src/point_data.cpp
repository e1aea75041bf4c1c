/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_astar/core/impl/point_data.hpp>

namespace pcl_astar {
namespace core {
template class PointData<2>;
template class PointData<3>;
template class PointData<4>;
} // namespace core
} // namespace pcl_astar
