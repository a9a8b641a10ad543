#pragma once
// Helpers shared by the end-to-end tests of `cfgen audit`, `cfgen eval` and `cfgen render`: a per-test
// scratch directory, JSONL reading/writing, and the tuples `cfgen generate` makes from examples/scenes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "run_cfgen.hpp"

namespace cf::cli::testing {

namespace fs = std::filesystem;
using nlohmann::json;

using CliRun = Run;  // inside TEST bodies `Run` names testing::Test::Run

inline void write_text(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

/// A fresh directory for the running test (removed on destruction).
class Scratch {
 public:
  explicit Scratch(const std::string& tag) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("cfgen_" + tag + "_" + std::to_string(::getpid()) + "_" +
                                        (info ? std::string(info->name()) : std::string("x")));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
  fs::path operator/(const std::string& name) const { return dir_ / name; }
  const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
};

inline std::vector<json> read_jsonl(const fs::path& p) {
  std::vector<json> out;
  std::istringstream in(slurp(p));
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) out.push_back(json::parse(l));
  return out;
}

inline void write_jsonl(const fs::path& p, const std::vector<json>& rows) {
  std::string text;
  for (const auto& r : rows) text += r.dump() + "\n";
  write_text(p, text);
}

/// Runs `cfgen generate` on `scenes` (extra args appended) and returns the tuples written to `out`.
inline std::vector<json> generate(const std::string& scenes, const fs::path& out, const std::string& extra = "") {
  const CliRun r = run_cfgen("generate " + scenes + " -o " + out.string() + " -q " + extra);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return read_jsonl(out);
}

/// The recorded result of `rule` in a tuple's candidate rules, or nullptr.
inline const json* rule_result(const json& tuple, const std::string& rule) {
  for (const auto& r : tuple.at("rules"))
    if (r.at("rule") == rule) return &r;
  return nullptr;
}

/// A rule result that fails its candidate: verdict fail or internal error.
inline bool result_fails(const json& r) { return r.at("internal_error").get<bool>() || r.at("verdict") == "fail"; }

/// The label an audit compares with: executable (counterfactual) or reference_rules_executable (reference).
inline bool audited_label(const json& t) {
  return t.at("origin") == "reference" ? t.at("reference_rules_executable").get<bool>() : t.at("executable").get<bool>();
}

/// Number of lines of `text` that contain `needle`.
inline int lines_containing(const std::string& text, const std::string& needle) {
  int n = 0;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (l.find(needle) != std::string::npos) ++n;
  return n;
}

}  // namespace cf::cli::testing
