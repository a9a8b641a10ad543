// libFuzzer harness: thresholds JSON (cf::rules::load_thresholds_json).
#include <cstddef>
#include <cstdint>
#include <string>

#include "cf/rules/serialize.hpp"
#include "fuzz_contract.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto r = cf::rules::load_thresholds_json(text, "fuzz.json");
  cf::fuzz::check_contract(r.ok(), r.diagnostics(), "fuzz.json");
  return 0;
}
