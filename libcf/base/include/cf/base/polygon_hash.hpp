#pragma once
// FNV-1a hash of a polygon's coordinates (in-memory keys of the map and drivable-area caches; never written).

#include <cstdint>
#include <cstring>

#include "cf/base/pose.hpp"

namespace cf {

inline constexpr std::uint64_t kFnvOffset = 1469598103934665603ull;

/// Continues the FNV-1a hash `h` over the bytes of every coordinate of `p` (outer ring, then holes), with one
/// separator per ring, so that two polygons hash equal only if their rings are equal bit for bit (or collide).
inline std::uint64_t hash_polygon(const PolygonWithHoles2& p, std::uint64_t h = kFnvOffset) {
  constexpr std::uint64_t kPrime = 1099511628211ull;
  auto ring = [&](const Polygon2& r) {
    for (const auto& v : r.vertices)
      for (double c : {v.x(), v.y()}) {
        std::uint64_t bits = 0;
        std::memcpy(&bits, &c, sizeof bits);
        h = (h ^ bits) * kPrime;
      }
    h = (h ^ 0x9e3779b97f4a7c15ull) * kPrime;
  };
  ring(p.outer);
  for (const auto& r : p.holes) ring(r);
  return h;
}

}  // namespace cf
