#pragma once
// Seeded helpers for the geometry property tests: our own engine-to-double mapping (std::uniform_*_distribution
// differs between standard libraries) and max_digits10 printing so failing inputs paste into a test.

#include <cstdint>
#include <iomanip>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include "cf/geometry/box.hpp"

namespace cf::geometry::test {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : eng_(seed) {}
  /// Uniform in [lo, hi): the top 53 bits of one engine draw.
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(eng_() >> 11) * (1.0 / 9007199254740992.0);
  }
  std::uint64_t bits() { return eng_(); }

 private:
  std::mt19937_64 eng_;
};

inline std::string repr(double v) {
  std::ostringstream os;
  os << std::setprecision(std::numeric_limits<double>::max_digits10) << v;
  return os.str();
}
inline std::string repr(const Eigen::Vector2d& p) { return "{" + repr(p.x()) + ", " + repr(p.y()) + "}"; }
/// C++ initialiser for an OrientedBox, e.g. `OrientedBox{{1, 2}, 0.5, 2.4, 1}`.
inline std::string repr(const OrientedBox& b) {
  return "OrientedBox{" + repr(b.center) + ", " + repr(b.yaw_rad) + ", " + repr(b.half_length_m) + ", " +
         repr(b.half_width_m) + "}";
}

/// Ranges of random_box's draws, each uniform in [lo, hi).
struct BoxDraw {
  double x0, x1, y0, y1;  ///< centre
  double yaw0, yaw1;
  double hl0, hl1, hw0, hw1;  ///< half length, half width
};

/// A random box, drawn in the order centre x, centre y, yaw, half length, half width.
inline OrientedBox random_box(Rng& r, const BoxDraw& d) {
  OrientedBox b;
  b.center = {r.uniform(d.x0, d.x1), r.uniform(d.y0, d.y1)};
  b.yaw_rad = r.uniform(d.yaw0, d.yaw1);
  b.half_length_m = r.uniform(d.hl0, d.hl1);
  b.half_width_m = r.uniform(d.hw0, d.hw1);
  return b;
}

inline OrientedBox random_box(Rng& r, double range_m, double max_half_m) {
  return random_box(r, BoxDraw{-range_m, range_m, -range_m, range_m, -3.14159, 3.14159, 0.05, max_half_m, 0.05, max_half_m});
}

}  // namespace cf::geometry::test
