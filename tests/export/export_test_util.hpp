#pragma once
// Helpers for the export tests: temp dirs, running an export over a tuple file, reading files.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cf/export/exporter.hpp"
#include "cf/export/sha256.hpp"

namespace cf::exporting::test {

namespace fs = std::filesystem;

inline std::string tuples_file() { return std::string(CF_TEST_DATA_DIR) + "/export/tuples.jsonl"; }

inline std::string read_file(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_text(const std::string& p, const std::string& s) {
  fs::create_directories(fs::path(p).parent_path());
  std::ofstream(p, std::ios::binary) << s;
}

inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string l;
  while (std::getline(ss, l)) out.push_back(l);
  return out;
}

/// A fresh directory under the system temp dir, removed by the destructor.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag) {
    path = fs::temp_directory_path() / ("cf_export_" + tag + "_" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string str(const std::string& sub = "") const { return sub.empty() ? path.string() : (path / sub).string(); }
};

/// Options for exporting the test tuples; the input is fingerprinted under a checkout-independent name.
inline ExportOptions options_for(Format f, const std::string& out, int num_shards, std::optional<int> index = {}) {
  ExportOptions o;
  o.format = f;
  o.out_dir = out;
  o.name = "t";
  o.shards.num_shards = num_shards;
  o.shards.index = index;
  o.tool_version = "cfgen test";
  FileDigest d;
  hash_file(tuples_file(), d);
  o.inputs = {{"tests/data/export/tuples.jsonl", d.bytes, d.sha256}};
  return o;
}

/// Feeds `text` (JSONL) to a new exporter; returns the finish() result (errors are diagnostics).
inline Result<ExportSummary> run_export(const ExportOptions& o, const std::string& text, const std::string& file = "in.jsonl") {
  auto ex = Exporter::create(o);
  if (!ex) return ex.diagnostics();
  int n = 0;
  for (const auto& l : lines_of(text)) (*ex)->add(l, file, ++n);
  return (*ex)->finish();
}

/// Every regular file under `dir` (relative path -> bytes).
inline std::map<std::string, std::string> tree(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = read_file(e.path().string());
  return out;
}

/// Runs a command, returns its stdout; `rc` receives the exit status.
inline std::string run_command(const std::string& cmd, int& rc) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) {
    rc = -1;
    return out;
  }
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int st = ::pclose(p);
  rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return out;
}

}  // namespace cf::exporting::test
