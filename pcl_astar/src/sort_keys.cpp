/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_astar/core/huge_pages.h>
#include <pcl_astar/core/sort_keys.h>

#include <algorithm>

namespace pcl_astar {
namespace core {

void
sortKeyed(std::vector<std::pair<std::uint64_t, std::uint32_t>>& keyed)
{
  const std::size_t n = keyed.size();
  auto by_key = [](const std::pair<std::uint64_t, std::uint32_t>& a,
                   const std::pair<std::uint64_t, std::uint32_t>& b) { return a.first < b.first; };
  if (std::is_sorted(keyed.begin(), keyed.end(), by_key))
    return;
  if (n < (1u << 16)) {
    std::stable_sort(keyed.begin(), keyed.end(), by_key);
    return;
  }
  constexpr std::size_t kDigits = 4, kBuckets = 1u << 16;
  std::vector<std::size_t> count(kDigits * kBuckets, 0);
  for (const auto& e : keyed)
    for (std::size_t d = 0; d < kDigits; ++d)
      ++count[d * kBuckets + ((e.first >> (16 * d)) & 0xffffu)];
  std::vector<std::pair<std::uint64_t, std::uint32_t>> other;
  for (std::size_t d = 0; d < kDigits; ++d) {
    std::size_t* c = count.data() + d * kBuckets;
    if (c[(keyed[0].first >> (16 * d)) & 0xffffu] == n)
      continue; // every key has this digit
    std::size_t sum = 0;
    for (std::size_t b = 0; b < kBuckets; ++b)
      sum += std::exchange(c[b], sum);
    if (other.empty())
      resizeHuge(other, n);
    for (const auto& e : keyed)
      other[c[(e.first >> (16 * d)) & 0xffffu]++] = e;
    keyed.swap(other);
  }
}

} // namespace core
} // namespace pcl_astar
