#pragma once
// Tunnelling-free contact refinement between two dense states: bisection on the tolerance::kRefine_us grid.

#include <cstdint>
#include <optional>

#include "cf/geometry/tolerance.hpp"

namespace cf::geometry::detail {

/// Earliest time in (t0_us, t1_us] on the kRefine_us grid (relative to t0_us) at which the swept test
/// `may_hit(f0, f1)` (fractions of the interval) still reports a possible contact over a leaf interval of at
/// most kRefine_us, or nullopt when bisection proves every leaf free. `may_hit` must be conservative (true
/// whenever the objects touch somewhere in [f0, f1]); then no contact is ever missed, and a reported time is at
/// most one leaf later than the true first contact. The caller checks the state at t0_us itself.
template <class MayHit>
std::optional<std::int64_t> refine_contact(std::int64_t t0_us, std::int64_t t1_us, const MayHit& may_hit) {
  const double span = static_cast<double>(t1_us - t0_us);
  struct Rec {
    std::int64_t t0, t1;
    double span;
    const MayHit& f;
    std::optional<std::int64_t> run(std::int64_t a, std::int64_t b) const {
      if (!f(static_cast<double>(a - t0) / span, static_cast<double>(b - t0) / span)) return std::nullopt;
      if (b - a <= tolerance::kRefine_us) return b;
      std::int64_t half = (b - a) / 2;
      if (b - a >= 2 * tolerance::kRefine_us) half = (half / tolerance::kRefine_us) * tolerance::kRefine_us;
      const std::int64_t mid = a + half;
      if (auto r = run(a, mid)) return r;
      return run(mid, b);
    }
  };
  if (t1_us <= t0_us) return std::nullopt;
  return Rec{t0_us, t1_us, span, may_hit}.run(t0_us, t1_us);
}

}  // namespace cf::geometry::detail
