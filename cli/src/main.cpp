// cfgen: argument parsing, exit codes, nothing else. Exit codes: 0 ok, 1 input diagnostics, 2 internal error.
#include <exception>
#include <iostream>

#include "cf/base/atomic_file.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"cfgen: counterfactual, executability-labelled instruction-action data for driving VLA models"};
  app.set_version_flag("--version", std::string("cfgen ") + CF_VERSION);
  app.require_subcommand(1);
  int exit_code = 0;
  cf::cli::add_validate_command(app, exit_code);
  cf::cli::add_info_command(app, exit_code);
  cf::cli::add_audit_command(app, exit_code);
  cf::cli::add_eval_command(app, exit_code);
  cf::cli::add_render_command(app, exit_code);
  cf::cli::add_generate_command(app, exit_code);
  cf::cli::add_library_command(app, exit_code);
  cf::cli::add_normalize_command(app, exit_code);
  cf::cli::add_check_command(app, exit_code);
  cf::cli::add_map_command(app, exit_code);
  cf::cli::add_convert_command(app, exit_code);
#ifdef CF_HAVE_SYNTH
  cf::cli::add_synth_command(app, exit_code);
#endif
#ifdef CF_HAVE_EXPORT
  cf::cli::add_export_command(app, exit_code);
  cf::cli::add_shards_command(app, exit_code);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 1;
  } catch (const cf::OutputError& e) {  // full disk, file-size limit, locked output
    std::cerr << "cfgen: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "cfgen: internal error: " << e.what() << "\n";
    return 2;
  }
  return exit_code;
}
