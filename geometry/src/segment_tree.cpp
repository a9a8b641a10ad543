// SegmentTree construction: recursive median split along the longer side of the segment centres' box
// (nth_element, O(n) per level, O(n log n) in all), nodes in depth-first order.
#include "segment_tree.hpp"

#include <algorithm>
#include <numeric>

namespace cf::geometry::detail {

SegmentTree::SegmentTree(std::vector<TreeSegment> segs) {
  if (segs.empty()) return;
  const int n = static_cast<int>(segs.size());
  std::vector<int> order(segs.size());
  std::iota(order.begin(), order.end(), 0);
  nodes_.reserve(2 * segs.size() / kLeafSize + 2);
  build(order, segs, 0, n);
  segs_.reserve(segs.size());
  for (const int i : order) segs_.push_back(segs[static_cast<std::size_t>(i)]);
}

int SegmentTree::build(std::vector<int>& order, const std::vector<TreeSegment>& in, int lo, int hi) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Aabb box, centres;
  for (int k = lo; k < hi; ++k) {
    const TreeSegment& s = in[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])];
    box.add(s.box);
    centres.add(0.5 * (s.box.lo + s.box.hi));
  }
  nodes_[static_cast<std::size_t>(index)].box = box;
  if (hi - lo <= kLeafSize) {
    nodes_[static_cast<std::size_t>(index)].first = lo;
    nodes_[static_cast<std::size_t>(index)].count = hi - lo;
    return index;
  }
  const int axis = (centres.hi.x() - centres.lo.x()) >= (centres.hi.y() - centres.lo.y()) ? 0 : 1;
  const int mid = lo + (hi - lo) / 2;
  // A total order (centre, then index): the tree does not depend on the nth_element implementation.
  auto key = [&](int i) {
    const Aabb& b = in[static_cast<std::size_t>(i)].box;
    return b.lo[axis] + b.hi[axis];
  };
  std::nth_element(order.begin() + lo, order.begin() + mid, order.begin() + hi, [&](int x, int y) {
    const double kx = key(x), ky = key(y);
    return kx < ky || (kx == ky && x < y);
  });
  build(order, in, lo, mid);
  const int right = build(order, in, mid, hi);
  nodes_[static_cast<std::size_t>(index)].first = right;
  nodes_[static_cast<std::size_t>(index)].count = 0;
  return index;
}

}  // namespace cf::geometry::detail
