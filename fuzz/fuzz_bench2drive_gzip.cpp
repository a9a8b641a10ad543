// libFuzzer harness: Bench2Drive `.json.gz` frames with a meaningful payload. The input is the frame text; the
// harness gzips it (zlib, level 1) and reads it back with read_bench2drive_frame_file, so the mutations reach
// the JSON parser through the gzip path (fuzz_bench2drive_frame mutates the compressed bytes themselves).
// Contract: the decompressed path accepts exactly what the plain path accepts, with the same diagnostics.
#include <unistd.h>
#include <zlib.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>

#include "cf/io/bench2drive_frame.hpp"
#include "fuzz_contract.hpp"

namespace {

std::string gzip(std::string_view text) {
  z_stream zs;
  std::memset(&zs, 0, sizeof zs);
  if (deflateInit2(&zs, 1, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY) != Z_OK) std::abort();
  std::string out(deflateBound(&zs, static_cast<uLong>(text.size())), '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(text.data()));
  zs.avail_in = static_cast<uInt>(text.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  if (deflate(&zs, Z_FINISH) != Z_STREAM_END) std::abort();
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  static const std::string path = "/tmp/cfgen_fuzz_gz_" + std::to_string(::getpid()) + ".json.gz";
  const std::string gz = gzip(text);
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(gz.data(), 1, gz.size(), f);
  std::fclose(f);
  const auto r = cf::io::read_bench2drive_frame_file(path, 0);
  cf::fuzz::check_contract(r.ok(), r.diagnostics(), path);
  const auto plain = cf::io::parse_bench2drive_frame(text, path, 0);
  if (plain.ok() != r.ok() || plain.diagnostics().size() != r.diagnostics().size())
    cf::fuzz::contract_violation("the gzip and the plain path disagree", nullptr);
  return 0;
}
