// RuleResult -> JSON (fixed key order, shortest round-trip numbers, +inf as null).

#include "cf/rules/serialize.hpp"

namespace cf::rules {

std::string result_json(const RuleResult& r) {
  std::string s;
  s.append("{\"rule\":").append(json_string(r.rule));
  s.append(",\"verdict\":").append(json_string(to_string(r.verdict)));
  s.append(",\"measured\":").append(format_number(r.measured));
  s.append(",\"threshold\":").append(format_number(r.threshold));
  s.append(",\"unit\":").append(json_string(r.unit));
  s.append(",\"first_violation_us\":")
      .append(r.first_violation_us ? std::to_string(*r.first_violation_us) : std::string("null"));
  s.append(",\"ids\":[");
  for (std::size_t i = 0; i < r.ids.size(); ++i) {
    if (i) s.push_back(',');
    s.append(json_string(r.ids[i]));
  }
  s.append("],\"detail\":").append(json_string(r.detail));
  s.append(",\"internal_error\":").append(r.internal_error ? "true" : "false");
  s.append(",\"evidence\":[");
  for (std::size_t i = 0; i < r.evidence.size(); ++i) {
    if (i) s.push_back(',');
    s.append("[").append(format_number(r.evidence[i].first)).append(",");
    s.append(format_number(r.evidence[i].second)).append("]");
  }
  s.append("]}");
  return s;
}

std::string results_json(const std::vector<RuleResult>& results) {
  std::string s = "[";
  for (std::size_t i = 0; i < results.size(); ++i) {
    if (i) s.push_back(',');
    s.append(result_json(results[i]));
  }
  s.push_back(']');
  return s;
}

}  // namespace cf::rules
