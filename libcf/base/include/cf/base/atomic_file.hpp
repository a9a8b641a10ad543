#pragma once
// Atomic file output: write to a temporary file beside the target, fsync, then rename over the target.
// A crash or an error leaves either the old file or nothing, never a partial one. The temporary of a writer
// that was killed (kill -9, SIGXFSZ) stays behind as `<target>.tmp.<pid>`; no reader opens such names, and
// the next writer of the same target removes it while holding the target's OutputLock (output_lock.hpp).

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace cf {

/// An output-side failure (cannot create, write, sync or rename; output locked by another process). The
/// message names the target; the CLI prints it as an error and exits 1.
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The suffix every AtomicFile temporary carries after its target's name.
inline std::string temporary_suffix(long pid) { return ".tmp." + std::to_string(pid); }

class AtomicFile {
 public:
  /// Opens `<target>.tmp.<pid>` for writing. Throws OutputError naming the path on failure.
  explicit AtomicFile(std::string target) : target_(std::move(target)) {
    tmp_ = target_ + temporary_suffix(::getpid());
    fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) throw OutputError("cannot create " + tmp_ + ": " + std::strerror(errno));
  }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile() { abort(); }

  void write(std::string_view data) {
    if (!buffer_.empty() && buffer_.size() + data.size() > kBuffer) flush_buffer();
    if (data.size() >= kBuffer) {
      write_all(data);
    } else {
      buffer_.append(data);
    }
    bytes_ += data.size();
  }
  std::size_t bytes_written() const { return bytes_; }

  /// Flushes, fsyncs and renames over the target. Throws on failure (the temporary is removed).
  void commit() {
    flush_buffer();
    if (::fsync(fd_) != 0) fail("fsync");
    if (::close(fd_) != 0) {
      fd_ = -1;
      fail("close");
    }
    fd_ = -1;
    if (std::rename(tmp_.c_str(), target_.c_str()) != 0) fail("rename to " + target_);
    committed_ = true;
  }

  /// Discards the temporary file (also done by the destructor when not committed).
  void abort() noexcept {
    if (committed_) return;
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    ::unlink(tmp_.c_str());
    committed_ = true;
  }

 private:
  static constexpr std::size_t kBuffer = 1 << 20;
  void flush_buffer() {
    if (buffer_.empty()) return;
    write_all(buffer_);
    buffer_.clear();
  }
  void write_all(std::string_view d) {
    while (!d.empty()) {
      const ssize_t n = ::write(fd_, d.data(), d.size());
      if (n < 0) {
        if (errno == EINTR) continue;
        fail("write");
      }
      d.remove_prefix(static_cast<std::size_t>(n));
    }
  }
  [[noreturn]] void fail(const std::string& what) {
    const std::string msg = "cannot write " + target_ + " (" + what + " of " + tmp_ + " failed: " +
                            std::strerror(errno) + "); the temporary was removed, " + target_ + " is unchanged";
    abort();
    throw OutputError(msg);
  }
  std::string target_, tmp_, buffer_;
  int fd_ = -1;
  bool committed_ = false;
  std::size_t bytes_ = 0;
};

/// Writes a whole file atomically.
inline void write_file_atomic(const std::string& path, std::string_view data) {
  AtomicFile f(path);
  f.write(data);
  f.commit();
}

}  // namespace cf
