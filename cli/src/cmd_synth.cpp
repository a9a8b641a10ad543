// cfgen synth: SUMO scene synthesis (docs/sumo.md) -> native scene files, optionally piped straight into
// the generator (--then-generate, core::Generator in-process).
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cf/base/atomic_file.hpp"
#include "cf/base/output_lock.hpp"
#include "cf/core/generate.hpp"
#include "cf/io/native_map.hpp"
#include "cf/io/native_scene.hpp"
#include "cf/synth/synth.hpp"
#include "commands.hpp"
#include "progress.hpp"

namespace cf::cli {
namespace {

struct SynthArgs {
  std::string net;
  std::string output;
  std::string then_generate;
  bool all_classes = false;
  synth::SynthOptions opt;
  bool no_pedestrians = false;
  bool no_cyclists = false;
  bool embed_map = false;
  bool quiet = false;
  bool json = false;
};

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

int run_synth(SynthArgs& a) {
  synth::SynthOptions& o = a.opt;
  if (a.net == "grid") {
    o.net = synth::NetSource::kGrid;
  } else if (a.net == "spider") {
    o.net = synth::NetSource::kSpider;
  } else if (ends_with(a.net, ".net.xml")) {
    o.net = synth::NetSource::kNetFile;
    o.net_file = a.net;
  } else if (ends_with(a.net, ".xodr")) {
    o.net = synth::NetSource::kOpenDrive;
    o.net_file = a.net;
  } else {
    std::cerr << "cfgen synth: --net: expected grid, spider, FILE.net.xml or FILE.xodr, got '" << a.net << "'\n";
    return 1;
  }
  o.pedestrians = !a.no_pedestrians;
  o.cyclists = !a.no_cyclists;
  if (a.all_classes && a.then_generate.empty()) {
    std::cerr << "cfgen synth: --all-classes needs --then-generate\n";
    return 1;
  }

  std::error_code ec;
  std::filesystem::create_directories(a.output, ec);
  if (ec) {
    std::cerr << a.output << ": error: cannot create the output directory: " << ec.message() << "\n";
    return 1;
  }

  // One synth per output directory (".cfgen-synth.lock") and per tuples file ("<file>.lock", as `cfgen
  // generate`); while holding them, the temporaries dead writers of those outputs left are removed.
  std::unique_ptr<OutputLock> dir_lock, tuples_lock;
  std::unique_ptr<core::Generator> gen;
  std::unique_ptr<AtomicFile> tuples_out;
  core::GenerateSummary gsum;
  try {
    dir_lock = std::make_unique<OutputLock>((std::filesystem::path(a.output) / ".cfgen-synth.lock").string(),
                                            "the scene directory " + a.output);
    remove_stale_temporaries(a.output, [](const std::string& t) { return ends_with(t, ".json"); });
    if (!a.then_generate.empty()) {
      tuples_lock = std::make_unique<OutputLock>(a.then_generate + ".lock", a.then_generate);
      const std::filesystem::path t(a.then_generate);
      const std::string parent = t.parent_path().string(), target = t.filename().string();
      remove_stale_temporaries(parent.empty() ? "." : parent, [&](const std::string& n) { return n == target; });
      core::GeneratorOptions gopt;
      gopt.tool_version = std::string("cfgen ") + CF_VERSION;
      gopt.all_classes = a.all_classes;
      gen = std::make_unique<core::Generator>(gopt);
      tuples_out = std::make_unique<AtomicFile>(a.then_generate);
    }
  } catch (const OutputError& e) {
    std::cerr << "cfgen synth: " << e.what() << "\n";
    return 1;
  }

  std::vector<std::string> written;
  Progress progress("synth", o.scenes, !a.quiet && !a.json);
  const auto start = std::chrono::steady_clock::now();
  std::int64_t done = 0;
  // Shared map (default): the whole network once as <net>.map.json, every scene referencing it.
  std::optional<io::MapSelector> selector;
  io::MapReference map_ref;
  o.on_network_map = [&](const scene::Map& network) {
    if (a.embed_map) return;
    const std::string text = io::write_map_json(network);
    map_ref.path = network.name + std::string(io::kMapFileSuffix);
    map_ref.sha256 = io::map_digest(text);
    const std::string path = (std::filesystem::path(a.output) / map_ref.path).string();
    write_file_atomic(path, text);
    written.push_back(path);
    selector.emplace(network);
  };
  auto invalid = [](const std::string& what, const std::vector<Diagnostic>& ds) {
    std::string msg = what;
    for (const auto& d : ds) msg += "\n  " + format_diagnostic(d);
    return std::runtime_error(msg);
  };
  auto sink = [&](scene::Scene&& s) {
    const std::string path = (std::filesystem::path(a.output) / (s.id + ".json")).string();
    const std::string embedded = io::write_scene_json(s);
    std::string text = embedded;
    if (selector) {
      auto referencing = io::write_scene_json_referencing(s, *selector, map_ref);
      if (!referencing) throw invalid("synthesised scene " + s.id + " cannot reference the network map:", referencing.diagnostics());
      text = std::move(referencing).value();
    }
    // What is written must read back as a valid scene (what `cfgen validate` checks), and the reference form
    // as the very scene the embedded form gives (so the labels cannot differ).
    auto back = io::read_scene_json(text, path);
    if (!back) throw invalid("synthesised scene " + s.id + " is not valid:", back.diagnostics());
    if (selector) {
      auto direct = io::read_scene_json(embedded, path);
      if (!direct) throw invalid("synthesised scene " + s.id + " is not valid:", direct.diagnostics());
      if (io::write_scene_json(*direct) != io::write_scene_json(*back))
        throw std::runtime_error("synthesised scene " + s.id + ": the map reference does not reproduce the embedded map");
    }
    write_file_atomic(path, text);
    written.push_back(path);
    if (gen) {
      const core::SceneTuples t = gen->run(*back);
      gsum.add(t);
      for (const auto& tu : t.tuples) {
        tuples_out->write(tu.json);
        tuples_out->write("\n");
      }
    }
    progress.update(++done, s.id);
  };
  auto remove_written = [&] {
    for (const auto& p : written) std::filesystem::remove(p, ec);
  };
  cf::Result<synth::SynthSummary> r = [&]() -> cf::Result<synth::SynthSummary> {
    try {
      return synth::synthesize(o, sink);
    } catch (...) {
      progress.finish();
      remove_written();
      throw;
    }
  }();
  progress.finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!r) {
    remove_written();
    for (const auto& d : r.diagnostics()) std::cerr << format_diagnostic(d) << "\n";
    return 1;
  }
  for (const auto& w : r->warnings) std::cerr << format_diagnostic(w) << "\n";
  if (tuples_out) tuples_out->commit();

  const synth::SynthSummary& s = *r;
  if (a.json) {
    nlohmann::ordered_json j;
    j["net"] = s.net_name;
    j["seed"] = o.seed;
    j["sumo_version"] = s.sumo_version;
    j["scenes"] = s.scenes;
    j["decision_times"] = s.decision_times;
    j["simulated_s"] = static_cast<double>(s.simulated_us) * 1e-6;
    j["vehicles"] = s.vehicles;
    j["cyclists"] = s.cyclists;
    j["pedestrians"] = s.pedestrians;
    j["lanes"] = s.lanes;
    j["traffic_lights"] = s.traffic_lights;
    j["xodr_marked_lanes"] = s.xodr_marked_lanes;
    j["xodr_lane_change_restrictions"] = s.xodr_lane_change_restrictions;
    j["output"] = a.output;
    j["wall_s"] = wall;
    j["scenes_per_s"] = wall > 0 ? s.scenes / wall : 0.0;
    if (gen) {
      j["tuples_file"] = a.then_generate;
      j["generate"] = nlohmann::ordered_json::parse(gsum.to_json());
    }
    std::cout << j.dump() << "\n";
  } else if (!a.quiet) {
    std::cerr << "synth: " << s.scenes << " scenes from " << s.net_name << " (seed " << o.seed << ", "
              << s.decision_times << " decision times, " << static_cast<double>(s.simulated_us) * 1e-6
              << " s simulated, " << s.vehicles << " vehicles incl. " << s.cyclists << " cyclists, " << s.pedestrians
              << " pedestrians) in " << wall << " s -> " << a.output << "\n";
    if (gen)
      std::cerr << "generate: " << gsum.tuples << " tuples, " << gsum.executable << " executable -> "
                << a.then_generate << "\n";
  }
  return 0;
}

}  // namespace

void add_synth_command(CLI::App& app, int& exit_code) {
  auto a = std::make_shared<SynthArgs>();
  CLI::App* sub = app.add_subcommand(
      "synth",
      "Synthesise scenes with SUMO (in-process libsumo): generated grid/spider networks, a .net.xml or an OpenDRIVE "
      "map; random vehicles, cyclists and pedestrians; one native scene per ego and decision time (docs/sumo.md).");
  sub->add_option("--net", a->net, "grid | spider | FILE.net.xml | FILE.xodr")->required();
  sub->add_option("-o,--output", a->output, "Output directory for the scene files (<scene id>.json) and the network map (<net>.map.json)")->required();
  sub->add_option("--seed", a->opt.seed, "Seed of network, demand, simulation and ego choice (output is identical per seed)")
      ->capture_default_str();
  sub->add_option("--scenes", a->opt.scenes, "Number of scenes to produce")->capture_default_str();
  sub->add_option("--density", a->opt.density,
                  "Demand multiplier (1 = 1.25 vehicles/s, 0.67 pedestrians/s, 0.2 cyclists/s)")
      ->capture_default_str();
  sub->add_option("--duration", a->opt.duration_s, "Seconds of demand (departures); 0 = just enough for --scenes")
      ->capture_default_str();
  sub->add_option("--warmup", a->opt.warmup_s, "First decision time (s)")->capture_default_str();
  sub->add_option("--interval", a->opt.interval_s, "Seconds between decision times (multiple of 0.1)")
      ->capture_default_str();
  sub->add_option("--egos-per-time", a->opt.egos_per_decision, "Egos chosen automatically per decision time")
      ->capture_default_str();
  sub->add_option("--ego", a->opt.ego_ids, "Ego vehicle id (repeatable; replaces the automatic choice)");
  sub->add_option("--radius", a->opt.crop_radius_m, "Map crop radius around the ego (m)")->capture_default_str();
  sub->add_flag("--no-pedestrians", a->no_pedestrians, "No pedestrian demand");
  sub->add_flag("--no-cyclists", a->no_cyclists, "No cyclist demand");
  sub->add_flag("--embed-map", a->embed_map,
                "Embed each scene's map crop in its file instead of writing the network once as <net>.map.json and "
                "scenes that reference it (docs/scene-format.md, \"Shared maps\")");
  sub->add_option("--then-generate", a->then_generate,
                  "Also run the generator on every scene and write tuples to this JSONL file (as `cfgen generate`)");
  sub->add_flag("--all-classes", a->all_classes,
                "With --then-generate: instantiate every class in every scene (as `cfgen generate --all-classes`)");
  sub->add_flag("--json", a->json, "Print the summary as JSON on stdout");
  sub->add_flag("-q,--quiet", a->quiet, "No progress and no summary text");
  sub->callback([a, &exit_code] { exit_code = run_synth(*a); });
}

}  // namespace cf::cli
