#pragma once
// The reader contract every harness checks (docs/reliability.md): the reader returns (no crash, no hang, no
// leak: ASan/LSan and libFuzzer's -timeout/-rss_limit_mb watch those), and a failure carries at least one
// error, every error naming the input file and a location in it (line or JSON pointer / element path).
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cf/base/diagnostic.hpp"

namespace cf::fuzz {

inline void contract_violation(const char* what, const cf::Diagnostic* d) {
  std::fprintf(stderr, "reader contract violated: %s%s%s\n", what, d ? ": " : "",
               d ? cf::format_diagnostic(*d).c_str() : "");
  std::abort();
}

/// `ok` is the reader's verdict, `diags` its diagnostics, `file` the name it was given. `container_errors`:
/// a compressed container (gzip) that cannot be decoded has no line or pointer; its error names the file
/// only (with the byte position in the message).
inline void check_contract(bool ok, const std::vector<cf::Diagnostic>& diags, const std::string& file,
                           bool container_errors = false) {
  if (!ok && !cf::has_errors(diags)) contract_violation("failure without an error diagnostic", nullptr);
  for (const auto& d : diags) {
    if (d.severity != cf::Severity::kError) continue;
    if (d.file != file) contract_violation("error does not name the input file", &d);
    if (d.line <= 0 && d.field.empty() && !container_errors)
      contract_violation("error without a line or a pointer", &d);
    if (d.message.empty()) contract_violation("error without a message", &d);
  }
}

}  // namespace cf::fuzz
