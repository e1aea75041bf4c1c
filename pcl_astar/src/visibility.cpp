/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_astar/core/impl/visibility.hpp>

namespace pcl_astar {
namespace core {
template class EpsilonVisibilityQuery<2>;
template class EpsilonVisibilityQuery<3>;
template class EpsilonVisibilityQuery<4>;
} // namespace core
} // namespace pcl_astar
