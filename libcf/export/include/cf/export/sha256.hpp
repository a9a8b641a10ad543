#pragma once
// Streaming SHA-256 (FIPS 180-4) for shard checksums and the scene-to-shard hash. cf::rules::sha256_hex is
// one-shot over an in-memory string; shard files are hashed while they are written and verified by reading
// them back in chunks, so this module needs the incremental form.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace cf::exporting {

/// Incremental SHA-256. `update` any number of times, then `digest` once (the object is then spent).
class Sha256 {
 public:
  Sha256();
  void update(std::string_view bytes);
  /// The 32-byte digest. Precondition: called once.
  std::array<std::uint8_t, 32> digest();
  /// Lower-case hex of `digest()`.
  std::string hex_digest();

 private:
  void block(const std::uint8_t* p);
  std::array<std::uint32_t, 8> h_;
  std::array<std::uint8_t, 64> buf_{};
  std::size_t buf_len_ = 0;
  std::uint64_t total_ = 0;
};

/// Lower-case hex SHA-256 of a byte string.
std::string sha256_hex(std::string_view bytes);

/// Size and SHA-256 of a file's contents.
struct FileDigest {
  std::uint64_t bytes = 0;
  std::string sha256;
};

/// Hashes a file in 1 MiB chunks. Returns false (and leaves `out` untouched) when it cannot be read.
bool hash_file(const std::string& path, FileDigest& out);

}  // namespace cf::exporting
