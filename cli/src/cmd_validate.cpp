// `cfgen validate FILE|DIR...`: checks native scene (and trajectory) files and reports every problem.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cf/io/native_file.hpp"
#include "cf/io/native_map.hpp"
#include "cf/io/native_scene.hpp"
#include "cf/io/native_trajectory.hpp"
#include "commands.hpp"

namespace cf::cli {

namespace {

struct FileReport {
  std::string path;
  std::string format;  ///< "cfgen.scene", "cfgen.map", "cfgen.trajectory", or "" when unreadable
  std::string id;      ///< scene id when valid
  std::vector<cf::Diagnostic> diagnostics;
  bool valid = false;
};

// Directories are searched recursively for *.json, sorted by path; files are taken as given.
std::vector<FileReport> collect(const std::vector<std::string>& args) {
  namespace fs = std::filesystem;
  std::vector<FileReport> out;
  for (const auto& a : args) {
    std::error_code ec;
    if (fs::is_directory(a, ec)) {
      std::vector<std::string> found;
      for (auto it = fs::recursive_directory_iterator(a, ec); !ec && it != fs::recursive_directory_iterator();
           it.increment(ec))
        if (it->is_regular_file(ec) && it->path().extension() == ".json") found.push_back(it->path().string());
      std::sort(found.begin(), found.end());
      if (ec || found.empty()) {
        FileReport r;
        r.path = a;
        cf::Diagnostic d;
        d.file = a;
        d.message = ec ? "cannot list directory: " + ec.message() : "no *.json files in directory";
        r.diagnostics.push_back(d);
        out.push_back(r);
      }
      for (auto& f : found) out.push_back(FileReport{f, "", "", {}, false});
    } else {
      out.push_back(FileReport{a, "", "", {}, false});
    }
  }
  return out;
}

void check(FileReport& r) {
  if (!r.diagnostics.empty()) return;  // a directory problem found while collecting
  const auto text = cf::io::read_text_file(r.path);
  if (!text) {
    r.diagnostics = text.diagnostics();
    return;
  }
  r.format = cf::io::detect_native_format(*text);
  if (r.format == "cfgen.trajectory") {
    const auto t = cf::io::read_trajectory_json(*text, r.path);
    r.valid = t.ok();
    r.diagnostics = t.diagnostics();
    return;
  }
  if (r.format == "cfgen.map") {  // a shared map document (docs/scene-format.md, "Shared maps")
    const auto m = cf::io::read_map_json(*text, r.path);
    r.valid = m.ok();
    r.diagnostics = m.diagnostics();
    return;
  }
  const auto s = cf::io::read_scene_json(*text, r.path);
  r.valid = s.ok();
  r.diagnostics = s.diagnostics();
  if (s.ok()) {
    r.format = "cfgen.scene";
    r.id = s->id;
  }
}

const char* severity_name(cf::Severity s) {
  switch (s) {
    case cf::Severity::kError: return "error";
    case cf::Severity::kWarning: return "warning";
    default: return "note";
  }
}

int run(const std::vector<std::string>& paths, bool json) {
  std::vector<FileReport> reports = collect(paths);
  std::size_t valid = 0;
  for (auto& r : reports) {
    check(r);
    valid += r.valid ? 1 : 0;
  }
  const std::size_t invalid = reports.size() - valid;
  if (json) {
    nlohmann::ordered_json j = nlohmann::ordered_json::object();
    j["files"] = nlohmann::ordered_json::array();
    for (const auto& r : reports) {
      nlohmann::ordered_json f = nlohmann::ordered_json::object();
      f["path"] = r.path;
      f["valid"] = r.valid;
      f["format"] = r.format;
      if (!r.id.empty()) f["id"] = r.id;
      f["diagnostics"] = nlohmann::ordered_json::array();
      for (const auto& d : r.diagnostics) {
        nlohmann::ordered_json e = nlohmann::ordered_json::object();
        e["severity"] = severity_name(d.severity);
        e["file"] = d.file;
        e["line"] = d.line;
        e["column"] = d.column;
        e["pointer"] = d.field;
        e["message"] = d.message;
        f["diagnostics"].push_back(e);
      }
      j["files"].push_back(f);
    }
    j["summary"] = {{"files", reports.size()}, {"valid", valid}, {"invalid", invalid}};
    std::cout << j.dump(2) << "\n";
  } else {
    for (const auto& r : reports) {
      std::cout << (r.valid ? "OK   " : "FAIL ") << r.path;
      if (!r.id.empty()) std::cout << " (scene " << r.id << ")";
      else if (r.valid) std::cout << " (" << r.format << ")";
      std::cout << "\n";
      for (const auto& d : r.diagnostics) std::cout << cf::format_diagnostic(d) << "\n";
    }
    std::cout << reports.size() << (reports.size() == 1 ? " file: " : " files: ") << valid << " valid, " << invalid
              << " invalid\n";
  }
  return invalid == 0 ? 0 : 1;
}

}  // namespace

void add_validate_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "validate",
      "Check native scene files (cfgen.scene) and trajectory files (cfgen.trajectory) against the format "
      "(docs/scene-format.md) and report every problem, compiler-style. Exit code 0 when all are valid, 1 otherwise.");
  auto paths = std::make_shared<std::vector<std::string>>();
  auto json = std::make_shared<bool>(false);
  cmd->add_option("paths", *paths, "Files, or directories searched recursively for *.json")->required();
  cmd->add_flag("--json", *json, "Print a machine-readable JSON report instead of text");
  cmd->callback([paths, json, &exit_code] { exit_code = run(*paths, *json); });
}

}  // namespace cf::cli
