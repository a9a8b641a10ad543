// libFuzzer harness: Bench2Drive annotation frames, plain JSON (parse_bench2drive_frame) and gzip (inputs
// starting with the gzip magic go through read_maybe_gzip_file from a scratch file).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

#include "cf/io/bench2drive_frame.hpp"
#include "fuzz_contract.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  if (size >= 2 && data[0] == 0x1f && data[1] == 0x8b) {
    static const std::string path = "/tmp/cfgen_fuzz_frame_" + std::to_string(::getpid()) + ".json.gz";
    if (FILE* f = std::fopen(path.c_str(), "wb")) {
      std::fwrite(data, 1, size, f);
      std::fclose(f);
    }
    const auto r = cf::io::read_bench2drive_frame_file(path, 0);
    cf::fuzz::check_contract(r.ok(), r.diagnostics(), path, /*container_errors=*/true);
    return 0;
  }
  const auto r = cf::io::parse_bench2drive_frame(bytes, "fuzz.json", 0);
  cf::fuzz::check_contract(r.ok(), r.diagnostics(), "fuzz.json");
  return 0;
}
