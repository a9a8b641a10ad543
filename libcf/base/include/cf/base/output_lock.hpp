#pragma once
// One writer per output: an advisory lock file (flock) held while a writer produces a target, and the removal
// of temporaries that dead writers of that target left behind (docs/reliability.md).
//
// The lock file `<path>` holds the owner's pid (for the message a second writer gets). flock is released by
// the kernel when its holder dies, kill -9 included, so a lock file left by a killed writer does not block the
// next one. Holding the lock proves that no live process writes the guarded targets, so every
// `<target>.tmp.<digits>` of those targets is stale and may be removed, whatever its pid says (pids are
// reused, and on a shared file system the pid may be another host's).

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "cf/base/atomic_file.hpp"

namespace cf {

/// The target name of an AtomicFile temporary (`<target>.tmp.<digits>` -> `<target>`), nullopt otherwise.
inline std::optional<std::string> temporary_target(const std::string& file_name) {
  const auto k = file_name.rfind(".tmp.");
  if (k == std::string::npos || k == 0 || k + 5 == file_name.size()) return std::nullopt;
  if (!std::all_of(file_name.begin() + static_cast<std::ptrdiff_t>(k + 5), file_name.end(),
                   [](char c) { return c >= '0' && c <= '9'; }))
    return std::nullopt;
  return file_name.substr(0, k);
}

/// Removes the AtomicFile temporaries in `dir` (and below it when `recursive`) whose target name satisfies
/// `ours`. Call it only while holding the OutputLock that guards those targets. Returns how many were removed.
inline std::size_t remove_stale_temporaries(const std::string& dir,
                                            const std::function<bool(const std::string&)>& ours,
                                            bool recursive = false) {
  namespace fs = std::filesystem;
  std::size_t removed = 0;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  auto visit = [&](const fs::directory_entry& e) {
    std::error_code ec2;
    if (!e.is_regular_file(ec2)) return;
    const auto target = temporary_target(e.path().filename().string());
    if (target && ours(*target) && fs::remove(e.path(), ec2)) ++removed;
  };
  if (recursive) {
    for (const auto& e : fs::recursive_directory_iterator(dir, ec)) visit(e);
  } else {
    for (const auto& e : fs::directory_iterator(dir, ec)) visit(e);
  }
  return removed;
}

/// The OutputLock is held by another live process (a subclass, for writers that may skip the write instead,
/// such as a cache whose other writer produces the same bytes).
struct OutputBusy : OutputError {
  using OutputError::OutputError;
};

class OutputLock {
 public:
  /// Takes the lock `path` without waiting. When another live process holds it, throws OutputBusy:
  /// "<what> is being written by another process (pid N, lock file <path>)...".
  OutputLock(std::string path, const std::string& what) : path_(std::move(path)) {
    for (int attempt = 0; attempt < 100; ++attempt) {
      fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
      if (fd_ < 0) throw OutputError("cannot create the lock file " + path_ + ": " + std::strerror(errno));
      if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
        const int err = errno;
        const std::string owner = read_owner();
        ::close(fd_);
        fd_ = -1;
        if (err != EWOULDBLOCK)
          throw OutputError("cannot lock " + path_ + ": " + std::strerror(err));
        throw OutputBusy(what + " is being written by another process (" +
                          (owner.empty() ? std::string("pid unknown") : "pid " + owner) + ", lock file " + path_ +
                          "); wait for it to finish or write elsewhere");
      }
      // The previous holder may have unlinked the file between our open and flock: lock the current one.
      struct stat held {}, now {};
      if (::fstat(fd_, &held) == 0 && ::stat(path_.c_str(), &now) == 0 && held.st_ino == now.st_ino &&
          held.st_dev == now.st_dev) {
        const std::string pid = std::to_string(::getpid()) + "\n";
        if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) < 0) {
          // The pid is only for messages; the lock itself holds.
        }
        return;
      }
      ::close(fd_);
      fd_ = -1;
    }
    throw OutputError("cannot lock " + path_ + ": the lock file keeps being replaced");
  }
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;
  /// Removes the lock file, then releases the lock.
  ~OutputLock() {
    if (fd_ < 0) return;
    ::unlink(path_.c_str());
    ::close(fd_);
  }
  const std::string& path() const { return path_; }

 private:
  std::string read_owner() const {
    char buf[32] = {};
    const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
    std::string s = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    if (!std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; })) s.clear();
    return s;
  }
  std::string path_;
  int fd_ = -1;
};

}  // namespace cf
