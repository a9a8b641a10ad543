// libFuzzer harness: native trajectory JSON (cf::io::read_trajectory_json).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "cf/io/native_trajectory.hpp"
#include "fuzz_contract.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto r = cf::io::read_trajectory_json(text, "fuzz.json");
  cf::fuzz::check_contract(r.ok(), r.diagnostics(), "fuzz.json");
  return 0;
}
