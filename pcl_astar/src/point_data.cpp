/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_astar/core/impl/point_data.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace pcl_astar {
namespace core {

std::string
scaleProblem(const float* positions, std::size_t n, int dim)
{
  double largest = 0.0, d2 = 0.0;
  for (int j = 0; j < dim; ++j) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t i = 0; i < n; ++i) {
      const double v = positions[i * static_cast<std::size_t>(dim) + static_cast<std::size_t>(j)];
      if (!std::isfinite(v))
        continue;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
      largest = std::max(largest, std::abs(v));
    }
    if (lo <= hi)
      d2 += (hi - lo) * (hi - lo);
  }
  char text[64];
  if (largest > kMaxCoordinate) {
    std::snprintf(text, sizeof text, "%.3g", largest);
    return std::string("a coordinate reaches ") + text + " in absolute value; beyond 1e18 the "
           "method's single-precision squared distances overflow: scale the points down (other units)";
  }
  const double span = std::sqrt(d2);
  if (span > 0.0 && span < kMinSpan) {
    std::snprintf(text, sizeof text, "%.3g", span);
    return std::string("the points span only ") + text + " (their bounding box's diagonal); "
           "below 1e-12 the method's single-precision squared distances lose the sample "
           "spacing: scale the points up (other units)";
  }
  return {};
}

template class PointData<2>;
template class PointData<3>;
template class PointData<4>;
} // namespace core
} // namespace pcl_astar
