#pragma once
// Private: running SUMO's command-line tools and a self-removing temporary work directory.
#include <string>
#include <vector>

namespace cf::synth::detail {

/// mkdtemp `<root>/cfgen-synth-XXXXXX`, held with a flock on the directory itself for its whole life and
/// removed (recursively) by the destructor. A writer killed with kill -9 cannot remove it, but the kernel
/// releases its flock: the constructor first removes every `cfgen-synth-*` directory under `root` whose flock
/// it can take (its owner is dead), so stale work directories do not pile up (docs/reliability.md).
class TempDir {
 public:
  explicit TempDir(const std::string& root);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
  int fd_ = -1;  ///< the directory, flocked
};

/// Removes the work directories under `root` that no live TempDir holds. Returns how many were removed.
int remove_stale_work_dirs(const std::string& root);

struct ProcessResult {
  int exit_code = -1;     ///< -1 when it could not be started or was killed by a signal
  std::string output;     ///< stdout + stderr (from a log file in the work directory)
};

/// Runs argv[0] (an absolute path or a name searched in PATH) in `cwd` with extra environment entries
/// ("NAME=value"), capturing stdout and stderr into `log_file`. Never throws for a failing program.
ProcessResult run_process(const std::vector<std::string>& argv, const std::string& cwd,
                          const std::vector<std::string>& env, const std::string& log_file);

/// Full path of an executable: `name` itself when it contains '/', else the first match in PATH; "" when
/// not found or not executable.
std::string find_executable(const std::string& name);

/// The last `n` non-empty lines of `text`, joined with "; " (for diagnostics).
std::string last_lines(const std::string& text, int n);

}  // namespace cf::synth::detail
