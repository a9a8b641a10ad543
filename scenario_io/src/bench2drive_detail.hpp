#pragma once
// Private helpers of the Bench2Drive reader (not part of the public API).

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "cf/base/result.hpp"

namespace cf::io::detail {

/// Parses Python-json text: strict JSON plus the bare tokens NaN, Infinity, -Infinity outside strings,
/// which become sentinel strings (see `sentinel_value`). Errors carry the original line:column.
Result<nlohmann::json> parse_python_json(std::string_view text, const std::string& file);

/// NaN / +inf / -inf when `j` is one of the sentinels written by `parse_python_json`, else nullopt.
std::optional<double> sentinel_value(const nlohmann::json& j);

/// Decompresses gzip data (all members); truncated or corrupt data is an error naming `file`.
Result<std::string> gunzip(std::string_view data, const std::string& file);

/// 1-based line and column (in bytes) of a 0-based byte offset.
void line_column(std::string_view text, std::size_t offset, int& line, int& column);

}  // namespace cf::io::detail
