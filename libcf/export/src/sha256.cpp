// Hashing files in chunks with cf_base's incremental SHA-256.

#include "cf/export/sha256.hpp"

#include <cstdio>
#include <vector>

namespace cf::exporting {

bool hash_file(const std::string& path, FileDigest& out) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  Sha256 h;
  std::vector<char> buf(1 << 20);
  std::uint64_t total = 0;
  for (;;) {
    const std::size_t n = std::fread(buf.data(), 1, buf.size(), f);
    if (n) h.update(std::string_view(buf.data(), n));
    total += n;
    if (n < buf.size()) break;
  }
  const bool bad = std::ferror(f) != 0;
  std::fclose(f);
  if (bad) return false;
  out.bytes = total;
  out.sha256 = h.hex_digest();
  return true;
}

}  // namespace cf::exporting
