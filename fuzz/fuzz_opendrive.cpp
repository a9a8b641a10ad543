// libFuzzer harness: OpenDRIVE XML (cf::io::read_opendrive_string), then the scene map built from an accepted
// map (the conversion loops are bounded by the data: a hang here is a finding).
#include <cstddef>
#include <cstdint>
#include <string>

#include "cf/io/opendrive.hpp"
#include "fuzz_contract.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  cf::io::OpenDriveOptions opt;
  const auto r = cf::io::read_opendrive_string(xml, "fuzz.xodr", opt);
  cf::fuzz::check_contract(r.ok(), r.diagnostics(), "fuzz.xodr");
  if (r.ok()) (void)cf::io::to_scene_map(*r, opt);
  return 0;
}
