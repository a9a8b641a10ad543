// `cfgen normalize "TEXT"... [--json] [--strict]`: map free-text instructions to library classes.
// Without TEXT arguments, one instruction per line is read from standard input.
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cf/core/normalize.hpp"
#include "commands.hpp"

namespace cf::cli {

namespace {

using OJ = nlohmann::ordered_json;

OJ result_json(const std::string& text, const core::NormalizeResult& r) {
  OJ j;
  j["text"] = text;
  j["status"] = std::string(core::to_string(r.status));
  j["class_id"] = r.cls ? OJ(std::string(r.cls->id)) : OJ(nullptr);
  j["class_number"] = r.cls ? OJ(r.cls->number) : OJ(nullptr);
  j["canonical_text"] = r.cls ? OJ(std::string(r.cls->text)) : OJ(nullptr);
  j["side_hint"] = r.side_hint ? OJ(std::string(core::to_string(*r.side_hint))) : OJ(nullptr);
  OJ cands = OJ::array();
  for (auto id : r.candidates) cands.push_back(std::string(id));
  j["candidates"] = cands;
  j["normalized_text"] = r.normalized_text;
  j["rule"] = r.rule;
  j["explanation"] = r.explanation;
  return j;
}

std::string result_line(const std::string& text, const core::NormalizeResult& r) {
  std::string s = "\"" + text + "\": " + std::string(core::to_string(r.status));
  if (r.cls) s += " " + std::string(r.cls->id) + " (\"" + std::string(r.cls->text) + "\")";
  if (r.side_hint) s += " side=" + std::string(core::to_string(*r.side_hint));
  if (!r.candidates.empty()) {
    s += " {";
    for (std::size_t i = 0; i < r.candidates.size(); ++i) s += (i ? ", " : "") + std::string(r.candidates[i]);
    s += "}";
  }
  s += ": " + r.explanation;
  return s;
}

}  // namespace

void add_normalize_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "normalize", "Normalise free-text control instructions to canonical classes (stdin lines if no TEXT)");
  auto texts = std::make_shared<std::vector<std::string>>();
  auto json = std::make_shared<bool>(false);
  auto strict = std::make_shared<bool>(false);
  cmd->add_option("text", *texts, "Instructions to normalise");
  cmd->add_flag("--json", *json, "Print a JSON array of results");
  cmd->add_flag("--strict", *strict, "Exit with 1 when any instruction is ambiguous or unsupported");
  cmd->callback([texts, json, strict, &exit_code] {
    std::vector<std::string> inputs = *texts;
    if (inputs.empty())
      for (std::string line; std::getline(std::cin, line);) inputs.push_back(line);
    OJ all = OJ::array();
    bool all_matched = true;
    for (const auto& t : inputs) {
      const auto r = core::normalize_instruction(t);
      all_matched = all_matched && r.is_matched();
      if (*json) all.push_back(result_json(t, r));
      else std::cout << result_line(t, r) << "\n";
    }
    if (*json) std::cout << all.dump(2) << "\n";
    exit_code = (*strict && !all_matched) ? 1 : 0;
  });
}

}  // namespace cf::cli
