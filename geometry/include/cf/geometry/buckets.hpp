#pragma once
// Compressed bucket lists (CSR), the index behind the uniform grids of the geometry and rule queries: for
// items 0..n-1 and buckets 0..m-1, `start` holds m + 1 offsets into `items`, and bucket b lists the items
// start[b] .. start[b + 1] - 1, ascending.

#include <algorithm>
#include <cstddef>
#include <vector>

namespace cf::geometry {

struct Buckets {
  std::vector<int> start;  ///< size m + 1
  std::vector<int> items;  ///< ascending within each bucket
};

/// `visit(i, add)` must call `add(b)` once for every bucket b (0 <= b < m) that item i belongs to; it is called
/// twice per item (count, then fill) and must report the same buckets both times.
template <typename Visit>
Buckets build_buckets(std::size_t n_items, std::size_t n_buckets, Visit&& visit) {
  Buckets out;
  std::vector<int> count(n_buckets + 1, 0);
  for (std::size_t i = 0; i < n_items; ++i) visit(i, [&](std::size_t b) { ++count[b + 1]; });
  out.start = count;
  for (std::size_t b = 1; b < out.start.size(); ++b) out.start[b] += out.start[b - 1];
  out.items.assign(static_cast<std::size_t>(out.start.back()), 0);
  std::fill(count.begin(), count.end(), 0);
  for (std::size_t i = 0; i < n_items; ++i)
    visit(i, [&](std::size_t b) { out.items[static_cast<std::size_t>(out.start[b] + count[b]++)] = static_cast<int>(i); });
  return out;
}

}  // namespace cf::geometry
