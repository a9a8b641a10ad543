#pragma once
// A one-line progress display on stderr, shown only when stderr is a terminal (and not --quiet).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace cf::cli {

class Progress {
 public:
  Progress(std::string label, std::int64_t total, bool enabled)
      : label_(std::move(label)), total_(total), enabled_(enabled && ::isatty(2)), start_(Clock::now()) {}
  ~Progress() { finish(); }

  /// Updates the line at most ~10 times a second.
  void update(std::int64_t done, const std::string& extra = "") {
    if (!enabled_) return;
    const auto now = Clock::now();
    if ((total_ <= 0 || done < total_) && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    const double secs = std::chrono::duration<double>(now - start_).count();
    const double rate = secs > 0 ? static_cast<double>(done) / secs : 0.0;
    std::string bar;
    if (total_ > 0) {
      const int width = 24;
      const int fill = static_cast<int>(width * static_cast<double>(done) / static_cast<double>(total_));
      bar = "[" + std::string(fill, '#') + std::string(width - fill, '.') + "] ";
    }
    std::fprintf(stderr, "\r%s %s%lld%s %s  %.0f/s   ", label_.c_str(), bar.c_str(), static_cast<long long>(done),
                 total_ > 0 ? ("/" + std::to_string(total_)).c_str() : "", extra.c_str(), rate);
    std::fflush(stderr);
    drawn_ = true;
  }
  void finish() {
    if (drawn_) std::fputc('\n', stderr);
    drawn_ = false;
  }

 private:
  using Clock = std::chrono::steady_clock;
  std::string label_;
  std::int64_t total_;
  bool enabled_;
  bool drawn_ = false;
  Clock::time_point start_, last_{};
};

}  // namespace cf::cli
