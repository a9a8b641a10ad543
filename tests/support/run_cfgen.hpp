#pragma once
// Runs the built cfgen binary (CF_CFGEN_BIN) through the shell and captures stdout, stderr and the exit code.

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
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

/// `name` inside a per-process scratch directory `<tmp>/<prefix>_<pid>` (created).
inline std::filesystem::path scratch(const std::string& prefix, const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / (prefix + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d / name;
}

}  // namespace cf::cli::testing
