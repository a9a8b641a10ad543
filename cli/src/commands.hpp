#pragma once
// Each cfgen subcommand lives in its own cmd_<name>.cpp and registers itself on the app here.
// A command's callback stores its exit code in `exit_code` (0 ok, 1 input diagnostics, 2 internal error).

#include <CLI/CLI.hpp>

namespace cf::cli {

void add_validate_command(CLI::App& app, int& exit_code);
void add_info_command(CLI::App& app, int& exit_code);

}  // namespace cf::cli
