#pragma once
// Number formatting shared by the modules' human-readable texts (planner notes, prompts, rule details).

#include <charconv>
#include <string>

namespace cf {

/// `v` with one decimal, fixed: exactly what printf("%.1f") or a fixed ostream with precision 1 prints in the C
/// locale, without a stream or printf's cost per call. The buffer holds any double (DBL_MAX has 309 digits).
inline std::string fixed1(double v) {
  char buf[400];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 1);
  return std::string(buf, r.ptr);
}

}  // namespace cf
