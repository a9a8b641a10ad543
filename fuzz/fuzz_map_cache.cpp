// libFuzzer harness: the converted-map cache (`*.cfmap`, cf::io::parse_map_cache) as `cfgen map info --cache`,
// `--map-cache` and the Python loaders read it. Contract: a rejected document has an error naming the file
// and the header's JSON pointer or the map element being decoded (line 1 for a header that is not JSON);
// an accepted document round-trips (serialize then parse gives the same bytes again). Allocation is bounded
// by the bytes present (libFuzzer's -rss_limit_mb / -malloc_limit_mb make an oversized one a finding).
#include <cstddef>
#include <cstdint>
#include <string>

#include "cf/io/opendrive_cache.hpp"
#include "fuzz_contract.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const cf::io::OpenDriveOptions opt;
  const auto r = cf::io::parse_map_cache(text, "fuzz.cfmap", opt);
  cf::fuzz::check_contract(r.ok(), r.diagnostics(), "fuzz.cfmap");
  if (!r.ok()) return 0;
  const std::string again = cf::io::serialize_map_cache(*r, opt);
  const auto back = cf::io::parse_map_cache(again, "again.cfmap", opt);
  if (!back.ok() || cf::io::serialize_map_cache(*back, opt) != again)
    cf::fuzz::contract_violation("an accepted map cache does not round-trip", nullptr);
  return 0;
}
