#pragma once
// Each cfgen subcommand lives in its own cmd_<name>.cpp and registers itself on the app here.
// A command's callback stores its exit code in `exit_code` (0 ok, 1 input diagnostics, 2 internal error).

#include <CLI/CLI.hpp>

namespace cf::cli {

void add_validate_command(CLI::App& app, int& exit_code);
void add_info_command(CLI::App& app, int& exit_code);
void add_audit_command(CLI::App& app, int& exit_code);
void add_eval_command(CLI::App& app, int& exit_code);
void add_render_command(CLI::App& app, int& exit_code);
void add_library_command(CLI::App& app, int& exit_code);
void add_normalize_command(CLI::App& app, int& exit_code);
void add_check_command(CLI::App& app, int& exit_code);
void add_generate_command(CLI::App& app, int& exit_code);
void add_map_command(CLI::App& app, int& exit_code);
void add_convert_command(CLI::App& app, int& exit_code);
void add_synth_command(CLI::App& app, int& exit_code);
void add_export_command(CLI::App& app, int& exit_code);
void add_shards_command(CLI::App& app, int& exit_code);

}  // namespace cf::cli
