#pragma once
// Runs the built cfgen binary (CF_CFGEN_BIN) through the shell and captures stdout, stderr and the exit code.

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace cf::cli::testing {

struct Run {
  int exit_code = -1;
  std::string out;
  std::string err;
  std::vector<std::string> out_lines() const {
    std::vector<std::string> lines;
    std::istringstream in(out);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
  }
};

/// `args` is appended to the binary path verbatim (quote paths with spaces yourself).
inline Run run_cfgen(const std::string& args) {
  const auto err_path = std::filesystem::temp_directory_path() /
                        ("cfgen_test_stderr_" + std::to_string(::getpid()) + ".txt");
  const std::string cmd = std::string("\"") + CF_CFGEN_BIN + "\" " + args + " 2>\"" + err_path.string() + "\"";
  Run r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) r.out.append(buf, n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(err_path);
  std::ostringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  std::filesystem::remove(err_path);
  return r;
}

inline std::string repo(const std::string& rel) { return std::string(CF_REPO_DIR) + "/" + rel; }

/// The bytes of a file ("" when it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The scratch directories this process made, removed when it exits (each test is its own process under
/// ctest, so nothing piles up in TMPDIR); CF_KEEP_TEST_SCRATCH=1 keeps them to look at. Forked children leave
/// with _exit and remove nothing.
struct ScratchRegistry {
  std::set<std::filesystem::path> dirs;
  ~ScratchRegistry() {
    if (const char* keep = std::getenv("CF_KEEP_TEST_SCRATCH"); keep && std::string(keep) == "1") return;
    std::error_code ec;
    for (const auto& d : dirs) std::filesystem::remove_all(d, ec);
  }
};
inline ScratchRegistry& scratch_registry() {
  static ScratchRegistry r;
  return r;
}

/// `name` inside a per-process scratch directory `<tmp>/<prefix>_<pid>` (created; removed at exit).
inline std::filesystem::path scratch(const std::string& prefix, const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / (prefix + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  scratch_registry().dirs.insert(d);
  return d / name;
}

}  // namespace cf::cli::testing
