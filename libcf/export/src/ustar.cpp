// ustar header layout (POSIX.1-1988 "ustar Interchange Format"): name[100] mode[8] uid[8] gid[8] size[12]
// mtime[12] chksum[8] typeflag[1] linkname[100] magic[6]="ustar\0" version[2]="00" uname[32] gname[32]
// devmajor[8] devminor[8] prefix[155], padded to 512. The checksum is the byte sum of the header with the
// checksum field taken as eight spaces, written as six octal digits, NUL, space.

#include "cf/export/ustar.hpp"

#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace cf::exporting {
namespace {

void put_octal(std::string& h, std::size_t off, std::size_t width, std::uint64_t v) {
  // width - 1 octal digits, zero padded, then NUL.
  for (std::size_t i = width - 1; i-- > 0;) {
    h[off + i] = static_cast<char>('0' + (v & 7));
    v >>= 3;
  }
  h[off + width - 1] = '\0';
}

bool components_ok(std::string_view name) {
  if (name.empty() || name.front() == '/' || name.back() == '/') return false;
  std::size_t start = 0;
  while (start <= name.size()) {
    std::size_t end = name.find('/', start);
    if (end == std::string_view::npos) end = name.size();
    const std::string_view c = name.substr(start, end - start);
    if (c.empty() || c == "." || c == "..") return false;
    start = end + 1;
  }
  return name.find('\0') == std::string_view::npos;
}

// Split point: index of the '/' separating prefix and name, or npos when the name fits alone.
bool split_name(std::string_view name, std::size_t& split) {
  split = std::string_view::npos;
  if (name.size() <= 100) return true;
  for (std::size_t i = name.size(); i-- > 0;) {
    if (name[i] != '/') continue;
    if (name.size() - i - 1 > 100) return false;
    if (i <= 155) {
      split = i;
      return true;
    }
  }
  return false;
}

}  // namespace

bool ustar_name_ok(std::string_view name) {
  std::size_t split = 0;
  return components_ok(name) && split_name(name, split);
}

std::string ustar_header(std::string_view name, std::uint64_t size) {
  std::size_t split = 0;
  if (!components_ok(name) || !split_name(name, split))
    throw std::invalid_argument("ustar_header: member name does not fit a ustar header: " + std::string(name));
  if (size > kUstarMaxSize) throw std::invalid_argument("ustar_header: member larger than 8 GiB: " + std::string(name));
  std::string h(512, '\0');
  const std::string_view base = split == std::string_view::npos ? name : name.substr(split + 1);
  std::memcpy(h.data(), base.data(), base.size());
  if (split != std::string_view::npos) std::memcpy(h.data() + 345, name.data(), split);
  put_octal(h, 100, 8, 0644);
  put_octal(h, 108, 8, 0);
  put_octal(h, 116, 8, 0);
  put_octal(h, 124, 12, size);
  put_octal(h, 136, 12, 0);
  h[156] = '0';
  std::memcpy(h.data() + 257, "ustar", 6);
  h[263] = '0';
  h[264] = '0';
  std::memset(h.data() + 148, ' ', 8);
  unsigned sum = 0;
  for (unsigned char c : h) sum += c;
  put_octal(h, 148, 7, sum);
  h[155] = ' ';
  return h;
}

std::string ustar_padding(std::uint64_t size) { return std::string((512 - size % 512) % 512, '\0'); }

std::string ustar_end() { return std::string(1024, '\0'); }

}  // namespace cf::exporting
