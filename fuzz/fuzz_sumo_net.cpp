// libFuzzer harness: SUMO .net.xml as `cfgen synth --net FILE.net.xml` reads it itself (pugixml, no libsumo:
// cf::synth::detail::read_sumo_net, compiled into the harness from libcf/synth/src/sumo_net.cpp). The reader
// takes a path, so each input goes through a scratch file.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "fuzz_contract.hpp"
#include "sumo_net.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/cfgen_fuzz_net_" + std::to_string(::getpid()) + ".net.xml";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  const auto r = cf::synth::detail::read_sumo_net(path, "fuzz.net.xml");
  cf::fuzz::check_contract(r.ok(), r.diagnostics(), "fuzz.net.xml");
  return 0;
}
