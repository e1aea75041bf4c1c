/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_astar/pcl_astar_core_export.h>

#include <cstddef>

namespace pcl_astar {
namespace core {

/** \brief Asks the kernel to back the whole 2 MB pages inside [p, p + bytes) with transparent
 * huge pages, where it grants them on request (Linux with
 * /sys/kernel/mm/transparent_hugepage/enabled at "madvise" or "always", Debian's default being
 * madvise); a no-op elsewhere, and for ranges under 8 MB. Call it before the memory is first
 * written: the first write then faults in 2 MB at a time instead of 4 kB. On 1M points the
 * normals' neighbour lists, pairs and sorts fill about 600 MB of fresh memory, and the page
 * faults were a fifth of their time (docs/benchmarks.md). */
PCL_ASTAR_CORE_EXPORTS void
adviseHugePages(void* p, std::size_t bytes);

/** \brief v.resize(n), with the new storage advised for huge pages (adviseHugePages) before it
 * is written. For a vector that is empty or about to be overwritten whole (a reallocation would
 * copy, and an existing allocation is left as it is). */
template <typename Vector>
void
resizeHuge(Vector& v, std::size_t n)
{
  if (v.capacity() < n) {
    Vector fresh;
    fresh.reserve(n);
    adviseHugePages(fresh.data(), n * sizeof(typename Vector::value_type));
    v.swap(fresh);
  }
  v.resize(n);
}

/** \brief v.assign(n, value), as resizeHuge. */
template <typename Vector, typename T>
void
assignHuge(Vector& v, std::size_t n, const T& value)
{
  if (v.capacity() < n) {
    Vector fresh;
    fresh.reserve(n);
    adviseHugePages(fresh.data(), n * sizeof(typename Vector::value_type));
    v.swap(fresh);
  }
  v.assign(n, value);
}

/** \brief v.reserve(n), as resizeHuge (for vectors filled by push_back). */
template <typename Vector>
void
reserveHuge(Vector& v, std::size_t n)
{
  if (v.capacity() < n) {
    Vector fresh;
    fresh.reserve(n);
    adviseHugePages(fresh.data(), n * sizeof(typename Vector::value_type));
    fresh.insert(fresh.end(), v.begin(), v.end());
    v.swap(fresh);
  }
}

} // namespace core
} // namespace pcl_astar
