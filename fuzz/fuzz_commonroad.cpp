// libFuzzer harness: CommonRoad XML (cf::io::parse_commonroad), then the conversion of an accepted scenario
// into scenes (every scene the converter emits must be complete; its loops are bounded by the data, so a
// hang here is a finding). Conversion diagnostics obey the same contract as parse errors.
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "cf/io/commonroad.hpp"
#include "fuzz_contract.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view xml(reinterpret_cast<const char*>(data), size);
  const auto r = cf::io::parse_commonroad(xml, "fuzz.xml");
  cf::fuzz::check_contract(r.ok(), r.diagnostics(), "fuzz.xml");
  if (!r.ok()) return 0;
  cf::io::CommonRoadConverter conv;
  std::vector<cf::Diagnostic> diags;
  const bool ok = conv.convert(
      *r, [](cf::scene::Scene&&) { return true; }, [&](const cf::Diagnostic& d) { diags.push_back(d); });
  cf::fuzz::check_contract(ok, diags, "fuzz.xml");
  return 0;
}
