#pragma once
// Plain POSIX ustar archives (IEEE 1003.1-1988), written by hand so that shards are byte-identical across
// runs and machines: regular files only, mode 0644, uid/gid 0, mtime 0, empty uname/gname, no pax headers.

#include <cstdint>
#include <string>
#include <string_view>

namespace cf::exporting {

/// Largest member size an octal ustar size field holds (11 octal digits: 8 GiB - 1 byte).
inline constexpr std::uint64_t kUstarMaxSize = 077777777777ULL;

/// True when `name` fits a ustar header (<= 100 bytes, or split at a '/' into a prefix <= 155 bytes and a
/// name <= 100 bytes) and is a relative path without "." or ".." components.
bool ustar_name_ok(std::string_view name);

/// The 512-byte header block of a regular file member. Preconditions: ustar_name_ok(name), size <= kUstarMaxSize
/// (throws std::invalid_argument otherwise).
std::string ustar_header(std::string_view name, std::uint64_t size);

/// Zero bytes that pad a member of `size` bytes to a 512-byte boundary.
std::string ustar_padding(std::uint64_t size);

/// The end-of-archive marker: two zero blocks.
std::string ustar_end();

/// Bytes one member occupies in the archive (header + data + padding).
inline std::uint64_t ustar_member_bytes(std::uint64_t size) { return 512 + (size + 511) / 512 * 512; }

}  // namespace cf::exporting
