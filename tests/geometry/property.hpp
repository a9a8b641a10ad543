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

inline OrientedBox random_box(Rng& r, double range_m, double max_half_m) {
  OrientedBox b;
  b.center = {r.uniform(-range_m, range_m), r.uniform(-range_m, range_m)};
  b.yaw_rad = r.uniform(-3.14159, 3.14159);
  b.half_length_m = r.uniform(0.05, max_half_m);
  b.half_width_m = r.uniform(0.05, max_half_m);
  return b;
}

}  // namespace cf::geometry::test
