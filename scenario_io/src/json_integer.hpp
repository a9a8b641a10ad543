#pragma once
// The value of a JSON integer within a range, for the readers (nlohmann's get<int>() of a float or of an
// integer beyond int is undefined behaviour: the fuzz_map_cache finding of docs/reliability.md).

#include <cstdint>
#include <optional>

namespace cf::io::detail {

/// `j`'s value when it is a JSON integer (signed or unsigned) within [lo, hi], else nullopt (a float, another
/// type, or an integer outside the range). Works for nlohmann::json and nlohmann::ordered_json.
template <typename Json>
std::optional<std::int64_t> integer_in(const Json& j, std::int64_t lo, std::int64_t hi) {
  if (j.is_number_unsigned()) {
    const auto u = j.template get<std::uint64_t>();
    if (hi < 0 || u > static_cast<std::uint64_t>(hi)) return std::nullopt;
    const auto v = static_cast<std::int64_t>(u);
    return v < lo ? std::nullopt : std::optional<std::int64_t>(v);
  }
  if (!j.is_number_integer()) return std::nullopt;
  const auto v = j.template get<std::int64_t>();
  return v < lo || v > hi ? std::nullopt : std::optional<std::int64_t>(v);
}

}  // namespace cf::io::detail
