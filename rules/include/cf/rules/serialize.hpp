#pragma once
// JSON forms of thresholds and results (deterministic: fixed key order, shortest round-trip numbers).

#include <string>
#include <string_view>
#include <vector>

#include "cf/base/result.hpp"
#include "cf/rules/rule.hpp"
#include "cf/rules/thresholds.hpp"

namespace cf::rules {

/// Loads a thresholds file (JSON, the schema in schemas/thresholds.schema.json). Keys missing from the file
/// keep the paper defaults; unknown keys, wrong types, out-of-range values and syntax errors are errors
/// (Diagnostics naming the file, the line/column for syntax errors, and the JSON pointer of the field).
cf::Result<Thresholds> load_thresholds_file(const std::string& path);
/// Same, from text; `name` is the file name used in diagnostics.
cf::Result<Thresholds> load_thresholds_json(const std::string& text, const std::string& name);

/// Canonical JSON of the whole struct (one line, fixed key order, every field written).
std::string thresholds_json(const Thresholds& t);
/// Lower-case hex SHA-256 of thresholds_json(t).
std::string thresholds_digest(const Thresholds& t);

/// Shortest decimal text that reads back as exactly `v` ("null" for non-finite values).
std::string format_number(double v);
/// JSON string literal with escapes.
std::string json_string(const std::string& s);
/// Append forms of format_number / json_string (same text, no temporary strings).
void append_number(std::string& out, double v);
void append_json_string(std::string& out, std::string_view s);

/// One result as a JSON object with keys, in order: rule, verdict, measured (null = +infinity), threshold,
/// unit, first_violation_us (null when absent), ids, detail, internal_error, evidence ([[a, b], ...]).
std::string result_json(const RuleResult& r);
/// A JSON array of result_json objects.
std::string results_json(const std::vector<RuleResult>& results);
/// Append forms of result_json / results_json (same text).
void append_result_json(std::string& out, const RuleResult& r);
void append_results_json(std::string& out, const std::vector<RuleResult>& results);

/// Lower-case hex SHA-256 of a byte string.
std::string sha256_hex(const std::string& bytes);

}  // namespace cf::rules
