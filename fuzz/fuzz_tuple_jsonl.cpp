// libFuzzer harness: tuple JSONL as `cfgen audit` / `cfgen eval` read it (cf::core::read_tuples_jsonl).
// Contract per line: a line counted invalid has an error diagnostic on that line.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "cf/core/audit.hpp"
#include "fuzz_contract.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto tf = cf::core::read_tuples_jsonl(text, "fuzz.jsonl");
  cf::fuzz::check_contract(tf.lines_invalid == 0, tf.diagnostics, "fuzz.jsonl");
  return 0;
}
