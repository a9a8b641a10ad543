// cfgen render: bird's-eye picture of a scene (and its tuples' candidate paths), or a contact sheet of a
// dataset with --grid. Output PNG written atomically. Exit codes: 0 ok, 1 input diagnostics, 2 internal error.
// --json prints what was drawn and the world -> pixel mapping of the map panel (so that a caller can find a
// world position in the picture).
#include <cmath>
#include <iostream>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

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
  bool json = false;
};

nlohmann::ordered_json overlay_counts(const std::vector<render::PathOverlay>& overlays) {
  nlohmann::ordered_json j = {{"executable", 0}, {"rejected", 0}, {"reference", 0}, {"fallback", 0}};
  for (const auto& o : overlays) {
    switch (o.kind) {
      case render::PathOverlay::Kind::kExecutable: j["executable"] = j["executable"].get<int>() + 1; break;
      case render::PathOverlay::Kind::kRejected: j["rejected"] = j["rejected"].get<int>() + 1; break;
      case render::PathOverlay::Kind::kReference: j["reference"] = j["reference"].get<int>() + 1; break;
      case render::PathOverlay::Kind::kFallback: j["fallback"] = j["fallback"].get<int>() + 1; break;
    }
  }
  return j;
}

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
    if (!a.tuples.empty() && it == by_scene.end()) {
      // Tuples of other scenes only: almost certainly the wrong file; drawing the bare scene would hide that.
      std::string ids;
      for (const auto& [id, ts] : by_scene) ids += (ids.empty() ? "" : ", ") + ("\"" + id + "\"");
      std::cerr << a.scene << ": error: no tuple of scene \"" << sc->id << "\" in the --tuples files (they hold "
                << (ids.empty() ? std::string("no tuples") : "scenes " + ids) << "); nothing written\n";
      return 1;
    }
    const auto overlays = it == by_scene.end() ? std::vector<render::PathOverlay>{} : tuple_overlays(it->second);
    const render::Image img = render::render_scene(*sc, overlays, opt);
    if (!write_png_checked(a.output, img)) return 1;
    std::cerr << "wrote " << a.output << "\n";
    if (a.json) {
      const render::WorldToPixel w2p = render::world_to_pixel(*sc, opt);
      nlohmann::ordered_json j;
      j["output"] = a.output;
      j["scene_id"] = sc->id;
      j["width"] = img.width;
      j["height"] = img.height;
      j["map_size_px"] = w2p.size_px();
      j["range_m"] = opt.range_m;
      j["pixels_per_metre"] = w2p.pixels_per_metre();
      j["center_m"] = {w2p.center().x(), w2p.center().y()};
      j["mapping"] = "col = (x - center_x) * pixels_per_metre + map_size_px / 2, row = map_size_px / 2 - (y - center_y) * "
                     "pixels_per_metre (pixel centres at integer + 0.5; legend panel below row map_size_px)";
      j["tuples"] = it == by_scene.end() ? 0 : static_cast<int>(it->second.size());
      j["overlays"] = overlay_counts(overlays);
      std::cout << j.dump() << "\n";
    }
    return 0;
  }

  // Contact sheet: the first N scene files of the directory (sorted by path).
  const ExpandedInputs in = expand_inputs({a.scene}, {".json"}, {std::string(io::kMapFileSuffix)});
  if (!in.missing.empty()) {
    std::cerr << a.scene << ": error: no such file or directory\n";
    return 1;
  }
  std::vector<render::Image> tiles;
  std::vector<std::pair<std::string, std::string>> tile_scenes;  // (file, scene id)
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
    tile_scenes.emplace_back(f, sc->id);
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
  const render::Image sheet = render::contact_sheet(tiles, cols, a.size);
  if (!write_png_checked(a.output, sheet)) return 1;
  std::cerr << "wrote " << a.output << " (" << tiles.size() << " scenes)\n";
  if (a.json) {
    nlohmann::ordered_json j;
    j["output"] = a.output;
    j["width"] = sheet.width;
    j["height"] = sheet.height;
    j["columns"] = cols;
    j["rows"] = (static_cast<int>(tiles.size()) + cols - 1) / cols;
    j["tile_px"] = a.size;
    j["gap_px"] = 4;
    nlohmann::ordered_json ts = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < tiles.size(); ++i)
      ts.push_back({{"file", tile_scenes[i].first}, {"scene_id", tile_scenes[i].second}, {"width", tiles[i].width},
                    {"height", tiles[i].height}});
    j["tiles"] = ts;
    std::cout << j.dump() << "\n";
  }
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
  sub->add_flag("--json", args->json,
                "After writing, print what was drawn as JSON: image size, the map panel's world -> pixel mapping "
                "(centre, pixels per metre), overlay counts; with --grid the sheet layout and its tiles");
  sub->callback([args, &exit_code] { exit_code = run_render(*args); });
}

}  // namespace cf::cli
