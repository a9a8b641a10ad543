#pragma once
#include <stdexcept>
#include <string>

namespace cf::geometry {

/// Thrown when a geometric precondition is broken (degenerate or invalid input). The message names the
/// function and prints the offending coordinates with max_digits10 so it can be pasted into a test.
class GeometryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace cf::geometry
