#include "process.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace cf::synth::detail {

namespace {

constexpr const char* kWorkPrefix = "cfgen-synth-";

/// Opens `path` as a directory and takes its flock without waiting; -1 when it is held (or not a directory).
int lock_dir(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return -1;
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

}  // namespace

int remove_stale_work_dirs(const std::string& root) {
  namespace fs = std::filesystem;
  int removed = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(root, ec)) {
    const std::string name = e.path().filename().string();
    std::error_code ec2;
    if (name.rfind(kWorkPrefix, 0) != 0 || !e.is_directory(ec2) || e.is_symlink(ec2)) continue;
    const int fd = lock_dir(e.path().string());
    if (fd < 0) continue;  // a live synth works in it
    if (fs::remove_all(e.path(), ec2) != static_cast<std::uintmax_t>(-1)) ++removed;
    ::close(fd);
  }
  return removed;
}

TempDir::TempDir(const std::string& root) {
  remove_stale_work_dirs(root);
  // Between mkdtemp and flock another synth's sweep may take the new directory for a dead one and remove
  // it: after locking, check that the path still names the locked directory, else start over.
  for (int attempt = 0; attempt < 100; ++attempt) {
    std::string tmpl = root + "/" + kWorkPrefix + "XXXXXX";
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    if (!::mkdtemp(buf.data()))
      throw std::runtime_error("cannot create a temporary directory in " + root + ": " + std::strerror(errno));
    const std::string path = buf.data();
    const int fd = lock_dir(path);
    struct stat held {}, now {};
    if (fd >= 0 && ::fstat(fd, &held) == 0 && ::stat(path.c_str(), &now) == 0 && held.st_ino == now.st_ino &&
        held.st_dev == now.st_dev) {
      path_ = path;
      fd_ = fd;
      return;
    }
    if (fd >= 0) ::close(fd);
  }
  throw std::runtime_error("cannot create a temporary directory in " + root + ": it keeps being removed");
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
  if (fd_ >= 0) ::close(fd_);
}

std::string find_executable(const std::string& name) {
  if (name.find('/') != std::string::npos) return ::access(name.c_str(), X_OK) == 0 ? name : "";
  const char* path = std::getenv("PATH");
  std::istringstream is(path ? path : "/usr/local/bin:/usr/bin:/bin");
  std::string dir;
  while (std::getline(is, dir, ':')) {
    if (dir.empty()) continue;
    const std::string p = dir + "/" + name;
    if (::access(p.c_str(), X_OK) == 0) return p;
  }
  return "";
}

ProcessResult run_process(const std::vector<std::string>& argv, const std::string& cwd,
                          const std::vector<std::string>& env, const std::string& log_file) {
  ProcessResult r;
  const std::string exe = find_executable(argv.at(0));
  if (exe.empty()) {
    r.output = argv[0] + ": not found";
    return r;
  }
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::vector<std::string> env_strings;
  for (char** e = environ; e && *e; ++e) {
    const std::string s(*e);
    bool overridden = false;
    for (const auto& x : env)
      if (s.compare(0, x.find('=') + 1, x, 0, x.find('=') + 1) == 0) overridden = true;
    if (!overridden) env_strings.push_back(s);
  }
  env_strings.insert(env_strings.end(), env.begin(), env.end());
  std::vector<char*> envp;
  for (auto& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);

  // fork + exec: the child changes directory and redirects its output before exec. It dies with this thread
  // (PR_SET_PDEATHSIG; the thread waits for it below), so a synth killed with kill -9 leaves no SUMO tool
  // running in a work directory that the next synth removes.
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    r.output = std::string("fork failed: ") + std::strerror(errno);
    return r;
  }
  if (pid == 0) {
    if (::prctl(PR_SET_PDEATHSIG, SIGKILL) != 0 || ::getppid() != parent) ::_exit(127);
    const int fd = ::open(log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (fd < 0 || devnull < 0 || ::chdir(cwd.c_str()) != 0) ::_exit(127);
    ::dup2(devnull, 0);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execve(exe.c_str(), args.data(), envp.data());
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(log_file);
  std::stringstream ss;
  ss << in.rdbuf();
  r.output = ss.str();
  return r;
}

std::string last_lines(const std::string& text, int n) {
  std::vector<std::string> lines;
  std::istringstream is(text);
  std::string l;
  while (std::getline(is, l))
    if (l.find_first_not_of(" \t\r") != std::string::npos) lines.push_back(l);
  std::string out;
  const std::size_t from = lines.size() > static_cast<std::size_t>(n) ? lines.size() - static_cast<std::size_t>(n) : 0;
  for (std::size_t i = from; i < lines.size(); ++i) out += (out.empty() ? "" : "; ") + lines[i];
  return out;
}

}  // namespace cf::synth::detail
