// `cfgen library [--json]`: the 30 canonical control-instruction classes (MALT-Drive Table 2).
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "cf/core/instruction_library.hpp"
#include "commands.hpp"

namespace cf::cli {

namespace {

using OJ = nlohmann::ordered_json;

OJ class_json(const core::InstructionClass& c) {
  OJ j;
  j["number"] = c.number;
  j["id"] = std::string(c.id);
  j["text"] = std::string(c.text);
  j["group"] = std::string(core::to_string(c.group));
  j["maneuver"] = std::string(core::to_string(c.maneuver));
  j["modulation"] = std::string(core::to_string(c.modulation));
  j["condition"] = std::string(core::to_string(c.condition));
  j["side_from_scene"] = c.side_from_scene;
  j["iac"] = OJ{{"maneuver", std::string(core::to_string(c.iac.maneuver))},
                {"speed", std::string(core::to_string(c.iac.speed))},
                {"executable", c.iac.executable}};
  j["rationale"] = std::string(c.rationale);
  return j;
}

void print_table(std::ostream& os) {
  char line[512];
  std::snprintf(line, sizeof line, "%-3s %-40s %-15s %-14s %-21s %-22s %-16s %-17s %s\n", "no", "id", "group",
                "maneuver", "modulation", "condition", "iac_maneuver", "iac_speed", "text");
  os << line;
  for (const auto& c : core::instruction_library()) {
    std::string man(core::to_string(c.maneuver));
    if (c.side_from_scene) man += "*";
    std::snprintf(line, sizeof line, "%-3d %-40s %-15s %-14s %-21s %-22s %-16s %-17s %s\n", c.number,
                  std::string(c.id).c_str(), std::string(core::to_string(c.group)).c_str(), man.c_str(),
                  std::string(core::to_string(c.modulation)).c_str(),
                  std::string(core::to_string(c.condition)).c_str(),
                  std::string(core::to_string(c.iac.maneuver)).c_str(),
                  std::string(core::to_string(c.iac.speed)).c_str(), std::string(c.text).c_str());
    os << line;
  }
  os << "* side from scene: the maneuver is stated for the left side and mirrored to the side the scene offers.\n"
        "Non-executable classes are supervised with the fallback target, hence their IAC labels.\n";
}

}  // namespace

void add_library_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("library", "List the 30 canonical control-instruction classes (Table 2)");
  auto json = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json, "Print JSON instead of a table");
  cmd->callback([json, &exit_code] {
    if (*json) {
      OJ out;
      out["library_size"] = core::kLibrarySize;
      OJ classes = OJ::array();
      for (const auto& c : core::instruction_library()) classes.push_back(class_json(c));
      out["classes"] = classes;
      std::cout << out.dump(2) << "\n";
    } else {
      print_table(std::cout);
    }
    exit_code = 0;
  });
}

}  // namespace cf::cli
