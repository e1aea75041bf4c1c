/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace pcl_astar {

/** \brief The colour of component label l (1..K; 0 = not covered: grey). Golden-angle hues, so
 * neighbouring labels get distant colours; the same label always gets the same colour. */
inline std::array<std::uint8_t, 3>
labelColour(std::uint32_t l)
{
  if (l == 0)
    return {128, 128, 128};
  const double h = std::fmod(static_cast<double>(l) * 137.50776405, 360.0) / 60.0;
  const double s = (l % 3 == 0) ? 0.55 : 0.8, v = (l % 2 == 0) ? 0.8 : 0.95, c = v * s;
  const double x = c * (1.0 - std::abs(std::fmod(h, 2.0) - 1.0));
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
  case 0: r = c; g = x; break;
  case 1: r = x; g = c; break;
  case 2: g = c; b = x; break;
  case 3: g = x; b = c; break;
  case 4: r = x; b = c; break;
  default: r = c; b = x; break;
  }
  const double m = v - c;
  return {static_cast<std::uint8_t>(std::lround(255.0 * (r + m))),
          static_cast<std::uint8_t>(std::lround(255.0 * (g + m))),
          static_cast<std::uint8_t>(std::lround(255.0 * (b + m)))};
}

} // namespace pcl_astar
