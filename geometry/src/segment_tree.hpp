#pragma once
// A static bounding-volume hierarchy over 2-D segments (an AABB tree): built once in O(n log n) by median
// splits, queried by branch and bound. The queries visit every segment that can matter, whatever the order
// of the visit, so results that are minima or "any" tests equal the linear scan's bit for bit.

#include <cstddef>
#include <limits>
#include <vector>

#include "internal.hpp"

namespace cf::geometry::detail {

struct TreeSegment {
  Eigen::Vector2d a, b;
  Aabb box;
};

class SegmentTree {
 public:
  /// Segments per leaf.
  static constexpr int kLeafSize = 4;

  SegmentTree() = default;
  /// Builds over `segs` (reordered: segments() holds them in tree order). O(n log n).
  explicit SegmentTree(std::vector<TreeSegment> segs);

  const std::vector<TreeSegment>& segments() const { return segs_; }
  bool empty() const { return segs_.empty(); }

  /// Branch and bound for a minimum over the segments. `lower2(box)` is a lower bound of the squared value
  /// (squared distance, m^2) of every segment inside `box`; `visit(segment)` considers one segment and returns
  /// the current minimum (m). A node or segment is skipped only when lower2 exceeds (minimum + slack_m)^2, so
  /// with a slack above the rounding of lower2 and of the values every segment that could lower the minimum is
  /// visited. The nearer child is visited first; the search stops when visit returns 0.
  ///
  /// With `below_m` (> 0) only a minimum below it is wanted: the search starts with that limit, so every segment
  /// that could give a value below `below_m` is still visited (the minimum is exact when it is below `below_m`),
  /// and the others may be skipped.
  template <class Lower2, class Visit>
  void minimum(Lower2&& lower2, Visit&& visit, double slack_m,
               double below_m = std::numeric_limits<double>::infinity()) const {
    if (nodes_.empty()) return;
    double lim2 = initial_limit2(slack_m, below_m);
    struct Entry {
      int node;
      double lower2;
    };
    Entry stack[kMaxDepth];
    int top = 0;
    stack[top++] = {0, lower2(nodes_.front().box)};
    while (top > 0) {
      const Entry e = stack[--top];
      if (e.lower2 > lim2) continue;
      const Node& nd = nodes_[static_cast<std::size_t>(e.node)];
      if (nd.count > 0) {
        if (scan_leaf(nd, lower2, visit, slack_m, lim2)) return;
        continue;
      }
      const int l = stack_index(nd, true), r = stack_index(nd, false);
      const double dl = lower2(nodes_[static_cast<std::size_t>(l)].box), dr = lower2(nodes_[static_cast<std::size_t>(r)].box);
      if (dl <= dr) {
        if (dr <= lim2) stack[top++] = {r, dr};
        if (dl <= lim2) stack[top++] = {l, dl};
      } else {
        if (dl <= lim2) stack[top++] = {l, dl};
        if (dr <= lim2) stack[top++] = {r, dr};
      }
    }
  }

  /// The leaves (node indices, in tree order) whose box has lower2(box) <= lim2, every node on the way
  /// likewise: a superset of the leaves any minimum() with a smaller limit and a lower2 that is never below
  /// this one visits.
  template <class Lower2>
  void leaves_within(Lower2&& lower2, double lim2, std::vector<int>& out) const {
    if (nodes_.empty()) return;
    int stack[kMaxDepth];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const int i = stack[--top];
      const Node& nd = nodes_[static_cast<std::size_t>(i)];
      if (lower2(nd.box) > lim2) continue;
      if (nd.count > 0) {
        out.push_back(i);
        continue;
      }
      stack[top++] = stack_index(nd, false);
      stack[top++] = stack_index(nd, true);
    }
  }

  /// minimum() over the segments of `leaves` only (each leaf's box tested against the limit first, then its
  /// segments as minimum() tests them). Where every segment outside them has lower2 above the limit
  /// throughout (leaves_within with a limit at least minimum()'s first one), the minimum is minimum()'s: the
  /// same segments can lower it, only the order differs.
  template <class Lower2, class Visit>
  void minimum_over(const std::vector<int>& leaves, Lower2&& lower2, Visit&& visit, double slack_m,
                    double below_m = std::numeric_limits<double>::infinity()) const {
    double lim2 = initial_limit2(slack_m, below_m);
    for (const int i : leaves) {
      const Node& nd = nodes_[static_cast<std::size_t>(i)];
      if (lower2(nd.box) > lim2) continue;
      if (scan_leaf(nd, lower2, visit, slack_m, lim2)) return;
    }
  }

  /// True when `test(segment)` holds for some segment whose box meets `query` (boxes tested with overlaps()).
  template <class Test>
  bool any_overlapping(const Aabb& query, Test&& test) const {
    if (nodes_.empty()) return false;
    int stack[kMaxDepth];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& nd = nodes_[static_cast<std::size_t>(stack[--top])];
      if (!nd.box.overlaps(query)) continue;
      if (nd.count > 0) {
        for (int k = nd.first; k < nd.first + nd.count; ++k) {
          const TreeSegment& s = segs_[static_cast<std::size_t>(k)];
          if (s.box.overlaps(query) && test(s)) return true;
        }
        continue;
      }
      stack[top++] = stack_index(nd, false);
      stack[top++] = stack_index(nd, true);
    }
    return false;
  }

 private:
  /// Median splits halve the count, so the depth is at most log2(n) + 1 and the stack holds depth + 1 entries.
  static constexpr int kMaxDepth = 128;
  struct Node {
    Aabb box;
    int first = 0;  ///< leaf: first segment; inner: index of the right child (the left child is the next node)
    int count = 0;  ///< leaf: number of segments (> 0); inner: 0
  };
  int stack_index(const Node& nd, bool left) const {
    return left ? static_cast<int>(&nd - nodes_.data()) + 1 : nd.first;
  }
  int build(std::vector<int>& order, const std::vector<TreeSegment>& in, int lo, int hi);

  /// The squared search limit before any visit: (below + slack)^2, or infinity without a bound.
  static double initial_limit2(double slack_m, double below_m) {
    if (!(below_m < std::numeric_limits<double>::infinity())) return std::numeric_limits<double>::infinity();
    return (below_m + slack_m) * (below_m + slack_m);
  }
  /// One leaf of minimum() / minimum_over(): visits its segments whose box is within the limit, lowering the limit
  /// to (minimum + slack)^2 after each visit. True when a visit returned 0 (nothing can be lower: stop).
  template <class Lower2, class Visit>
  bool scan_leaf(const Node& nd, Lower2& lower2, Visit& visit, double slack_m, double& lim2) const {
    for (int k = nd.first; k < nd.first + nd.count; ++k) {
      const TreeSegment& s = segs_[static_cast<std::size_t>(k)];
      if (lower2(s.box) > lim2) continue;
      const double best = visit(s);
      if (best == 0.0) return true;
      lim2 = (best + slack_m) * (best + slack_m);
    }
    return false;
  }

  std::vector<TreeSegment> segs_;
  std::vector<Node> nodes_;
};

}  // namespace cf::geometry::detail
