/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <algorithm>
#include <thread>

namespace pcl_astar {
namespace core {

/** \brief The one rule for thread counts in pcl_astar: \a requested > 0 is taken as it is,
 * 0 (or less) means every hardware thread (std::thread::hardware_concurrency, at least 1).
 *
 * Every public class resolves setNumberOfThreads() through this, so that 1 means one thread
 * everywhere (OpenMP's own default, OMP_NUM_THREADS, is not consulted). */
inline int
resolveThreads(int requested)
{
  if (requested > 0)
    return requested;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

} // namespace core
} // namespace pcl_astar
