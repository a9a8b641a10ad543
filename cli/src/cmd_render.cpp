// cfgen render: bird's-eye picture of a scene (and its tuples' candidate paths), or a contact sheet of a
// dataset with --grid. Output PNG written atomically. Exit codes: 0 ok, 1 input diagnostics, 2 internal error.
#include <cmath>
#include <iostream>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "cf/render/render.hpp"
#include "commands.hpp"
#include "tuple_inputs.hpp"

namespace cf::cli {
namespace {

struct RenderArgs {
  std::string scene;
  std::vector<std::string> tuples;
  std::string output;
  int size = 800;
  double range = 80.0;
  int grid = 0;
};

int run_render(const RenderArgs& a) {
  // Tuples (no digest or version check: drawing does not depend on them), by scene id, in file order.
  core::TupleFile tf;
  if (!a.tuples.empty()) {
    if (!load_tuple_files(a.tuples, {}, tf)) return 1;
    if (tf.lines_invalid > 0) {
      std::cerr << "cfgen render: " << tf.lines_invalid << " invalid tuple line(s); nothing written\n";
      return 1;
    }
  }
  std::map<std::string, std::vector<const core::TupleRecord*>> by_scene;
  for (const auto& t : tf.tuples) by_scene[t.scene_id].push_back(&t);

  render::RenderOptions opt;
  opt.size_px = a.size;
  opt.range_m = a.range;

  if (a.grid <= 0) {
    auto sc = io::read_scene_file(a.scene);
    if (!sc) {
      for (const auto& d : sc.diagnostics()) std::cerr << format_diagnostic(d) << "\n";
      return 1;
    }
    const auto it = by_scene.find(sc->id);
    if (!a.tuples.empty() && it == by_scene.end())
      std::cerr << "cfgen render: warning: no tuple of scene \"" << sc->id << "\" in the --tuples files\n";
    const auto overlays = it == by_scene.end() ? std::vector<render::PathOverlay>{} : tuple_overlays(it->second);
    write_png(a.output, render::render_scene(*sc, overlays, opt));
    std::cerr << "wrote " << a.output << "\n";
    return 0;
  }

  // Contact sheet: the first N scene files of the directory (sorted by path).
  const ExpandedInputs in = expand_inputs({a.scene}, {".json"});
  if (!in.missing.empty()) {
    std::cerr << a.scene << ": error: no such file or directory\n";
    return 1;
  }
  std::vector<render::Image> tiles;
  bool errors = false;
  for (const auto& f : in.files) {
    if (static_cast<int>(tiles.size()) == a.grid) break;
    auto sc = io::read_scene_file(f);
    if (!sc) {
      for (const auto& d : sc.diagnostics()) std::cerr << format_diagnostic(d) << "\n";
      errors = true;
      continue;
    }
    const auto it = by_scene.find(sc->id);
    tiles.push_back(render::render_scene(
        *sc, it == by_scene.end() ? std::vector<render::PathOverlay>{} : tuple_overlays(it->second), opt));
  }
  if (errors) {
    std::cerr << "cfgen render: invalid scene file(s); nothing written\n";
    return 1;
  }
  if (tiles.empty()) {
    std::cerr << "cfgen render: no scene files (*.json) in " << a.scene << "\n";
    return 1;
  }
  const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(tiles.size()))));
  write_png(a.output, render::contact_sheet(tiles, cols, a.size));
  std::cerr << "wrote " << a.output << " (" << tiles.size() << " scenes)\n";
  return 0;
}

}  // namespace

void add_render_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* sub = app.add_subcommand(
      "render",
      "Draw a bird's-eye picture of a scene with its tuples' candidate paths (coloured by label), or with --grid a "
      "contact sheet of N scenes of a directory.");
  sub->add_option("scene", args->scene, "Scene file (cfgen.scene JSON), or a directory with --grid")->required();
  sub->add_option("--tuples", args->tuples, "Tuple files (.jsonl): draw the candidates of the scene's tuples");
  sub->add_option("-o,--output", args->output, "Output PNG, written atomically")->required();
  sub->add_option("--size", args->size, "Map panel size in pixels (default 800)")->check(CLI::Range(64, 8192));
  sub->add_option("--range", args->range, "Metres covered by the map panel width (default 80)")->check(CLI::PositiveNumber);
  sub->add_option("--grid", args->grid, "Contact sheet of the first N scenes of the directory")->check(CLI::PositiveNumber);
  sub->callback([args, &exit_code] { exit_code = run_render(*args); });
}

}  // namespace cf::cli
