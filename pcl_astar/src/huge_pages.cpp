/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_astar/core/huge_pages.h>

#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace pcl_astar {
namespace core {

void
adviseHugePages(void* p, std::size_t bytes)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::size_t kHuge = std::size_t(2) << 20;
  if (p == nullptr || bytes < 4 * kHuge)
    return;
  const auto begin = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t first = (begin + kHuge - 1) & ~(std::uintptr_t(kHuge) - 1);
  const std::uintptr_t last = (begin + bytes) & ~(std::uintptr_t(kHuge) - 1);
  if (last > first)
    // Advice only: refused (no THP in this kernel, a seccomp filter) it changes nothing.
    (void)madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

} // namespace core
} // namespace pcl_astar
