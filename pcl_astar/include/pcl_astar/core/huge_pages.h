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

/** \brief Storage for at least \a n elements in \a v, advised for huge pages
 * (adviseHugePages) before it is written; the elements \a v holds are kept. A vector with room
 * enough keeps its storage. */
template <typename Vector>
void
reserveHuge(Vector& v, std::size_t n)
{
  if (v.capacity() >= n)
    return;
  Vector fresh;
  fresh.reserve(n);
  adviseHugePages(fresh.data(), n * sizeof(typename Vector::value_type));
  fresh.insert(fresh.end(), v.begin(), v.end());
  v.swap(fresh);
}

/** \brief v.resize(n), with any new storage from reserveHuge. */
template <typename Vector>
void
resizeHuge(Vector& v, std::size_t n)
{
  reserveHuge(v, n);
  v.resize(n);
}

/** \brief v.assign(n, value), with any new storage from reserveHuge. */
template <typename Vector, typename T>
void
assignHuge(Vector& v, std::size_t n, const T& value)
{
  v.clear();
  reserveHuge(v, n);
  v.assign(n, value);
}

} // namespace core
} // namespace pcl_astar
