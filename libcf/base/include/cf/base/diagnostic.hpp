#pragma once
// Diagnostics for bad input: collected, never thrown, printed compiler-style by the CLI.

#include <cstdint>
#include <string>
#include <vector>

namespace cf {

enum class Severity { kError, kWarning, kNote };

/// One problem found in an input file.
/// `field` is a JSON pointer (/agents/3/pose/yaw) or, for XML, an element path; `line`/`column` are
/// 1-based and 0 when unknown.
struct Diagnostic {
  Severity severity = Severity::kError;
  std::string file;
  int line = 0;
  int column = 0;
  std::string field;
  std::string message;
};

/// Compiler-style rendering: `file:line:column: /json/pointer: message` (parts that are unknown are omitted;
/// warnings and notes carry a `warning:`/`note:` tag before the message).
inline std::string format_diagnostic(const Diagnostic& d) {
  std::string s = d.file.empty() ? std::string("<input>") : d.file;
  if (d.line > 0) {
    s += ":" + std::to_string(d.line);
    if (d.column > 0) s += ":" + std::to_string(d.column);
  }
  s += ": ";
  if (!d.field.empty()) s += d.field + ": ";
  if (d.severity == Severity::kWarning) s += "warning: ";
  if (d.severity == Severity::kNote) s += "note: ";
  s += d.message;
  return s;
}

inline bool has_errors(const std::vector<Diagnostic>& ds) {
  for (const auto& d : ds)
    if (d.severity == Severity::kError) return true;
  return false;
}

}  // namespace cf
