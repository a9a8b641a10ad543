#pragma once
// SHA-256 for shard checksums and the scene-to-shard hash: the incremental implementation of cf_base
// (cf/base/sha256.hpp), plus hashing a file in chunks.

#include <cstdint>
#include <string>

#include "cf/base/sha256.hpp"

namespace cf::exporting {

using cf::Sha256;
using cf::sha256_hex;

/// Size and SHA-256 of a file's contents.
struct FileDigest {
  std::uint64_t bytes = 0;
  std::string sha256;
};

/// Hashes a file in 1 MiB chunks. Returns false (and leaves `out` untouched) when it cannot be read.
bool hash_file(const std::string& path, FileDigest& out);

}  // namespace cf::exporting
