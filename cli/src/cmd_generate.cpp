// cfgen generate: scenes -> canonical tuple JSONL (Algorithm 1), streamed, parallel, deterministic.
#include <algorithm>
#include <condition_variable>
#include <deque>
#include <exception>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cf/base/atomic_file.hpp"
#include "cf/base/output_lock.hpp"
#include "cf/base/ordered_parallel.hpp"
#include "cf/core/generate.hpp"
#include "cf/core/instruction_library.hpp"
#include "cf/core/scene_limits.hpp"
#include "cf/io/native_map.hpp"
#include "cf/io/native_scene.hpp"
#include "cf/rules/serialize.hpp"
#include "bench2drive_inputs.hpp"
#include "commands.hpp"
#include "commonroad_inputs.hpp"
#include "inputs.hpp"
#ifdef CF_HAVE_EXPORT
#include "cf/export/exporter.hpp"
#include "cf/export/shard.hpp"
#include "export_inputs.hpp"
#endif
#include "progress.hpp"

namespace cf::cli {
namespace {

struct GenerateArgs {
  std::vector<std::string> inputs;
  Bench2DriveArgs b2d;
  CommonRoadArgs cr;
#ifdef CF_HAVE_EXPORT
  ExportCliArgs ex;
#endif
  std::string output;
  unsigned jobs = 0;
  std::string thresholds;
  std::vector<std::string> classes;
  bool no_reference = false;
  bool all_classes = false;
  bool skip_invalid = false;
  core::SceneLimits limits;
  bool quiet = false;
  bool json = false;
  std::string summary_json;
};

/// One input: a native scene file (read by the worker), or a scene converted from a log.
struct WorkIn {
  std::string file;
  std::optional<scene::Scene> scene;
};

/// What a worker hands back for one input: the scene's tuples, or why the scene was skipped.
struct WorkOut {
  std::string file;
  std::optional<core::SceneTuples> tuples;
  std::vector<Diagnostic> diagnostics;
  std::string skip_reason;
  bool other_shard = false;
};

/// A bounded hand-over from the log-converter thread to the generator: memory stays bounded by `capacity`
/// scenes whatever the clip length.
class SceneQueue {
 public:
  explicit SceneQueue(std::size_t capacity) : capacity_(capacity) {}
  /// Blocks while full; false once closed (the consumer gave up).
  bool push(scene::Scene&& s) {
    std::unique_lock<std::mutex> lk(mu_);
    cv_.wait(lk, [&] { return closed_ || q_.size() < capacity_; });
    if (closed_) return false;
    q_.push_back(std::move(s));
    cv_.notify_all();
    return true;
  }
  /// Blocks while empty; nullopt once closed and drained.
  std::optional<scene::Scene> pop() {
    std::unique_lock<std::mutex> lk(mu_);
    cv_.wait(lk, [&] { return closed_ || !q_.empty(); });
    if (q_.empty()) return std::nullopt;
    scene::Scene s = std::move(q_.front());
    q_.pop_front();
    cv_.notify_all();
    return s;
  }
  void close() {
    std::lock_guard<std::mutex> lk(mu_);
    closed_ = true;
    cv_.notify_all();
  }

 private:
  std::size_t capacity_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<scene::Scene> q_;
  bool closed_ = false;
};

/// Where the tuple lines go: one JSONL file, or (with --format) the learner exporter.
struct TupleOutput {
  std::function<void(const std::string& line)> write;
  std::function<bool(const std::string& scene_id)> wanted = [](const std::string&) { return true; };
  std::function<int()> commit;  ///< exit code
  std::function<void()> abort;
};

std::string summary_text(const core::GenerateSummary& s, const std::string& output) {
  std::ostringstream os;
  os << "scenes: " << s.scenes_read << " read, " << s.scenes_skipped << " skipped\n";
  for (const auto& [reason, n] : s.skipped_by_reason) os << "  skipped (" << reason << "): " << n << "\n";
  if (s.scenes_other_shards) os << "  left to other shards: " << s.scenes_other_shards << "\n";
  os << "tuples: " << s.tuples << " (" << s.reference_tuples << " reference, " << (s.tuples - s.reference_tuples)
     << " counterfactual";
  if (s.forced_tuples) os << ", " << s.forced_tuples << " of them forced by --all-classes";
  os << "), executable " << s.executable << " ("
     << rules::format_number(std::round(1000.0 * s.executable_ratio()) / 10.0) << "%)\n";
  if (s.fallback_failed_scenes)
    os << "warning: the fallback failed its own checks in " << s.fallback_failed_scenes << " scene(s)\n";
  os << "per class (tuples / executable):\n";
  for (const auto& cls : core::instruction_library()) {
    auto it = s.per_class.find(std::string(cls.id));
    if (it == s.per_class.end()) continue;
    auto ex = s.per_class_exec.find(std::string(cls.id));
    os << "  " << cls.number << ". " << cls.text << ": " << it->second << " / "
       << (ex == s.per_class_exec.end() ? 0 : ex->second) << "\n";
  }
  if (!s.rule_failures.empty()) {
    os << "rule failures (counterfactual candidates):\n";
    for (const auto& [rule, n] : s.rule_failures) os << "  " << rule << ": " << n << "\n";
  }
  if (!output.empty()) os << "wrote " << output << "\n";
  return os.str();
}

int run_generate(const GenerateArgs& a) {
  // Options.
  core::GeneratorOptions opt;
  opt.tool_version = std::string("cfgen ") + CF_VERSION;
  opt.include_reference = !a.no_reference;
  opt.all_classes = a.all_classes;
  if (!a.thresholds.empty()) {
    auto t = rules::load_thresholds_file(a.thresholds);
    if (!t) {
      for (const auto& d : t.diagnostics()) std::cerr << format_diagnostic(d) << "\n";
      return 1;
    }
    opt.thresholds = *t;
  }
  for (const auto& c : a.classes) {
    const core::InstructionClass* cls = core::find_class(c);
    if (!cls) {
      int n = 0;
      try {
        n = std::stoi(c);
      } catch (...) {
      }
      cls = n ? core::find_class(n) : nullptr;
    }
    if (!cls) {
      std::cerr << "cfgen generate: --classes: unknown class '" << c << "' (see `cfgen library`)\n";
      return 1;
    }
    opt.classes.insert(std::string(cls->id));
  }
  const bool from_commonroad = !a.cr.files.empty();
  const bool from_logs = !a.b2d.clips.empty() || from_commonroad;
  if (!a.b2d.clips.empty() && from_commonroad) {
    std::cerr << "cfgen generate: give either --bench2drive clips or --commonroad files, not both\n";
    return 1;
  }
  if (from_logs && !a.inputs.empty()) {
    std::cerr << "cfgen generate: give either scene files or --bench2drive clips / --commonroad files, not both\n";
    return 1;
  }
  ExpandedInputs in;
  std::vector<std::string> clips;
  std::vector<std::string> cr_files;
  if (from_commonroad) {
    std::vector<std::string> missing, clashes;
    cr_files = expand_commonroad_files(a.cr.files, missing, clashes);
    for (const auto& m : missing) std::cerr << m << ": error: no such file or directory\n";
    for (const auto& m : clashes) std::cerr << "cfgen generate: " << m << "\n";
    if (!missing.empty() || !clashes.empty()) return 1;
    if (cr_files.empty()) {
      std::cerr << "cfgen generate: no CommonRoad files (*.xml) in the inputs\n";
      return 1;
    }
  } else if (from_logs) {
    std::vector<std::string> missing;
    clips = expand_bench2drive_clips(a.b2d.clips, missing);
    for (const auto& m : missing) std::cerr << m << ": not a Bench2Drive clip folder (no anno/) and contains none\n";
    if (!missing.empty()) return 1;
  } else {
    if (a.inputs.empty()) {
      std::cerr << "cfgen generate: no inputs: give scene files/directories, --bench2drive CLIP... or --commonroad FILE...\n";
      return 1;
    }
    in = expand_inputs(a.inputs, {".json"}, {std::string(io::kMapFileSuffix)});
    for (const auto& m : in.missing) std::cerr << m << ": error: no such file or directory\n";
    if (!in.missing.empty()) return 1;
    if (in.files.empty()) {
      std::cerr << "cfgen generate: no scene files (*.json) in the inputs\n";
      return 1;
    }
  }
  std::unique_ptr<io::Bench2DriveConverter> conv;
  std::unique_ptr<io::CommonRoadConverter> cr_conv;
  if (from_commonroad) {
    cr_conv = make_commonroad_converter(a.cr);
    if (!cr_conv) return 1;
  } else if (from_logs) {
    conv = make_bench2drive_converter(a.b2d);
    if (!conv) return 1;
  }

  // Output: JSONL file, or learner shards.
  TupleOutput out;
  std::unique_ptr<AtomicFile> jsonl;
  std::unique_ptr<OutputLock> jsonl_lock;
#ifdef CF_HAVE_EXPORT
  std::optional<exporting::ExportOptions> ex_opt;
  std::unique_ptr<exporting::Exporter> exporter;
  int export_line = 0;
  if (!a.ex.format.empty()) {
    std::vector<std::string> fingerprinted = in.files;
    fingerprinted.insert(fingerprinted.end(), cr_files.begin(), cr_files.end());
    if (from_logs && !from_commonroad) {
      namespace fs = std::filesystem;
      for (const auto& clip : clips) {
        std::vector<std::string> frames = expand_inputs({(fs::path(clip) / "anno").string()}, {".json", ".json.gz"}).files;
        fingerprinted.insert(fingerprinted.end(), frames.begin(), frames.end());
      }
      fingerprinted.insert(fingerprinted.end(), a.b2d.maps.begin(), a.b2d.maps.end());
      if (!a.b2d.routes.empty()) fingerprinted.push_back(a.b2d.routes);
    }
    if (!a.thresholds.empty()) fingerprinted.push_back(a.thresholds);
    auto fps = exporting::fingerprint_inputs(fingerprinted);
    if (!fps) {
      for (const auto& d : fps.diagnostics()) std::cerr << format_diagnostic(d) << "\n";
      return 1;
    }
    ex_opt = make_export_options(a.ex, "cfgen generate", a.output, *fps);
    if (!ex_opt) return 1;
    auto created = exporting::Exporter::create(*ex_opt);
    if (!created) {
      for (const auto& d : created.diagnostics()) std::cerr << format_diagnostic(d) << "\n";
      return 1;
    }
    exporter = std::move(created).value();
    const std::vector<int> pending = exporter->pending_shards();
    const int num_shards = ex_opt->shards.num_shards;
    out.write = [&](const std::string& line) { exporter->add(line, "generate", ++export_line); };
    out.wanted = [pending, num_shards](const std::string& id) {
      const int sh = exporting::shard_of(id, num_shards);
      return std::find(pending.begin(), pending.end(), sh) != pending.end();
    };
    out.abort = [&] { exporter.reset(); };  // an unfinished exporter discards every file it started
    out.commit = [&]() {
      auto sum = exporter->finish();
      for (const auto& d : sum.diagnostics()) std::cerr << format_diagnostic(d) << "\n";
      if (!sum) {
        std::cerr << "cfgen generate: nothing exported (" << sum.diagnostics().size() << " problem(s))\n";
        return 1;
      }
      if (!a.quiet) print_export_summary(*ex_opt, *sum, a.ex.format, a.output);
      return 0;
    };
  }
#endif
  if (!out.write) {
    try {
      jsonl_lock = std::make_unique<OutputLock>(a.output + ".lock", a.output);
      const std::string target = std::filesystem::path(a.output).filename().string();
      const std::string parent = std::filesystem::path(a.output).parent_path().string();
      remove_stale_temporaries(parent.empty() ? "." : parent, [&](const std::string& t) { return t == target; });
      jsonl = std::make_unique<AtomicFile>(a.output);
    } catch (const OutputError& e) {
      std::cerr << "cfgen generate: " << e.what() << "\n";
      return 1;
    }
    out.write = [&](const std::string& line) {
      jsonl->write(line);
      jsonl->write("\n");
    };
    out.abort = [&] { jsonl->abort(); };
    out.commit = [&] {
      jsonl->commit();
      return 0;
    };
  }

  const core::Generator gen(opt);
  const unsigned jobs = a.jobs ? a.jobs : std::max(1u, std::thread::hardware_concurrency());
  core::GenerateSummary summary;
  Progress progress("generate", from_logs ? 0 : static_cast<std::int64_t>(in.files.size()), !a.quiet);
  std::mutex stderr_mu;  // converter diagnostics come from its own thread
  std::size_t next_index = 0;
  std::int64_t done = 0;
  bool input_errors = false;

  // Logs: the converter runs on its own thread and hands scenes over through a bounded queue.
  SceneQueue queue(8 * static_cast<std::size_t>(jobs) + 8);
  std::thread converter;
  std::exception_ptr converter_error;
  bool converter_stopped = false;
  auto print_log_diagnostic = [&](const Diagnostic& d, bool verbose) {
    if (d.severity == Severity::kWarning && !verbose) return;
    std::lock_guard<std::mutex> lk(stderr_mu);
    progress.finish();
    std::cerr << format_diagnostic(d) << "\n";
  };
  if (from_commonroad) {
    converter = std::thread([&] {
      try {
        for (const auto& f : cr_files) {
          const bool ok = cr_conv->convert_file(
              f, [&](scene::Scene&& sc) { return queue.push(std::move(sc)); },
              [&](const Diagnostic& d) { print_log_diagnostic(d, a.cr.verbose); });
          if (!ok && a.cr.strict) {
            converter_stopped = true;
            break;
          }
        }
      } catch (...) {
        converter_error = std::current_exception();
      }
      queue.close();
    });
  } else if (from_logs) {
    converter = std::thread([&] {
      try {
        for (const auto& clip : clips) {
          const bool ok = conv->convert_clip(
              clip, [&](scene::Scene&& sc) { return queue.push(std::move(sc)); },
              [&](const Diagnostic& d) {
                if (d.severity != Severity::kError && !a.b2d.verbose) return;
                std::lock_guard<std::mutex> lk(stderr_mu);
                progress.finish();
                std::cerr << format_diagnostic(d) << "\n";
              });
          if (!ok && a.b2d.strict) {
            converter_stopped = true;
            break;
          }
        }
      } catch (...) {
        converter_error = std::current_exception();
      }
      queue.close();
    });
  }
  // Stops the converter (closing the queue unblocks it) and waits for it; also on an exception from the workers.
  struct JoinConverter {
    SceneQueue& q;
    std::thread& t;
    void operator()() {
      q.close();
      if (t.joinable()) t.join();
    }
    ~JoinConverter() { (*this)(); }
  } join_converter{queue, converter};

  ordered_parallel<WorkIn, WorkOut>(
      [&]() -> std::optional<WorkIn> {
        if (from_logs) {
          auto sc = queue.pop();
          if (!sc) return std::nullopt;
          WorkIn w;
          w.file = sc->id;
          w.scene = std::move(*sc);
          return w;
        }
        if (next_index >= in.files.size()) return std::nullopt;
        return WorkIn{in.files[next_index++], std::nullopt};
      },
      [&](WorkIn& item) {
        WorkOut w;
        w.file = item.file;
        if (!item.scene) {
          auto sc = io::read_scene_file(item.file);
          if (!sc) {
            w.diagnostics = sc.diagnostics();
            w.skip_reason = "invalid scene file";
            return w;
          }
          item.scene = std::move(sc).value();
        }
        if (!out.wanted(item.scene->id)) {
          w.other_shard = true;
          return w;
        }
        if (auto too_large = core::check_scene_limits(*item.scene, a.limits, item.file); !too_large.empty()) {
          w.diagnostics = std::move(too_large);
          w.skip_reason = "scene too large";
          return w;
        }
        w.tuples = gen.run(*item.scene);
        return w;
      },
      [&](WorkOut& w) {
        ++done;
        if (w.other_shard) {
          ++summary.scenes_other_shards;
        } else if (!w.tuples) {
          std::lock_guard<std::mutex> lk(stderr_mu);
          progress.finish();
          for (const auto& d : w.diagnostics) std::cerr << format_diagnostic(d) << "\n";
          ++summary.scenes_skipped;
          ++summary.skipped_by_reason[w.skip_reason];
          input_errors = true;
        } else {
          summary.add(*w.tuples);
          for (const auto& t : w.tuples->tuples) out.write(t.json);
        }
        std::lock_guard<std::mutex> lk(stderr_mu);
        progress.update(done, std::to_string(summary.tuples) + " tuples");
      },
      jobs);
  join_converter();
  if (converter_error) std::rethrow_exception(converter_error);
  progress.finish();

  const std::int64_t too_large = summary.skipped_by_reason.count("scene too large") ? summary.skipped_by_reason.at("scene too large") : 0;
  std::int64_t error_inputs = summary.scenes_skipped - too_large;  // native: every other skipped scene file is invalid
  if (from_commonroad) {
    const auto& st = cr_conv->stats();
    for (const auto& [reason, n] : st.skipped) {
      summary.scenes_skipped += n;
      summary.skipped_by_reason["commonroad " + reason] += n;
    }
    if (st.errors > 0) input_errors = true;
    error_inputs = st.errors;
    if (!a.quiet) {
      std::lock_guard<std::mutex> lk(stderr_mu);
      std::cerr << "commonroad: " << st.files << " file(s), " << st.egos << " ego(s), " << st.decision_steps
                << " decision steps, " << st.converted << " converted, " << st.errors << " error(s), " << st.warnings
                << " warning(s)" << (a.cr.verbose || !st.warnings ? "" : " (-v prints them)") << "\n";
      if (converter_stopped) std::cerr << "  stopped at the first error (--strict)\n";
    }
  } else if (from_logs) {
    const auto& st = conv->stats();
    for (const auto& [reason, n] : st.skipped) {
      summary.scenes_skipped += n;
      summary.skipped_by_reason["bench2drive " + reason] += n;
    }
    if (st.errors > 0) input_errors = true;
    error_inputs = st.errors;
    if (!a.quiet) {
      std::lock_guard<std::mutex> lk(stderr_mu);
      std::cerr << "bench2drive: " << st.clips << " clip(s), " << st.frames_read << " frames read, "
                << st.decision_frames << " decision frames, " << st.converted << " converted, " << st.errors
                << " error(s), " << st.warnings << " warning(s)" << (a.b2d.verbose || !st.warnings ? "" : " (-v prints them)")
                << "\n";
      for (const auto& [k, v] : st.bad_frames) std::cerr << "  bad frames (" << k << "): " << v << "\n";
      if (converter_stopped) std::cerr << "  stopped at the first bad frame (--strict)\n";
    }
  }

  if ((input_errors && !a.skip_invalid) || converter_stopped) {
    out.abort();
    std::cerr << "cfgen generate: ";
    if (error_inputs > 0 || too_large == 0)
      std::cerr << error_inputs
                << (from_commonroad ? " error(s) in the CommonRoad files" : from_logs ? " error(s) in the clips" : " invalid scene file(s)")
                << (too_large > 0 ? ", " : "");
    if (too_large > 0) std::cerr << too_large << " scene(s) too large";
    std::cerr << "; nothing written"
              << (converter_stopped ? " (--strict)" : " (use --skip-invalid to skip and count them)") << "\n";
    return 1;
  }
  const int rc = out.commit();
  if (rc != 0) return rc;
  if (!a.summary_json.empty()) write_file_atomic(a.summary_json, summary.to_json() + "\n");
  if (a.json)
    std::cout << summary.to_json() << "\n";
  else if (!a.quiet)
    std::cerr << summary_text(summary, a.output);
  return 0;
}

}  // namespace

void add_generate_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<GenerateArgs>();
  CLI::App* sub = app.add_subcommand(
      "generate",
      "Generate counterfactual, executability-labelled instruction-action tuples (MALT-Drive Algorithm 1) from "
      "scenes, one canonical tuple per JSONL line (schemas/tuple.schema.json).");
  sub->add_option("scenes", args->inputs, "Scene files (cfgen.scene JSON) or directories (searched recursively)");
  sub->add_option("-o,--output", args->output,
                  "Output tuples file (.jsonl), written atomically; with --format, the output directory of the shards")
      ->required();
  sub->add_option("-j,--jobs", args->jobs, "Worker threads (default: all cores); output is identical for any value");
  sub->add_option("--thresholds", args->thresholds, "Thresholds JSON (schemas/thresholds.schema.json); default: paper values");
  sub->add_option("--classes", args->classes, "Only these counterfactual classes (ids or numbers 1-30, see `cfgen library`)")
      ->delimiter(',');
  sub->add_flag("--no-reference", args->no_reference, "Do not emit the expert (reference) tuple");
  sub->add_flag("--all-classes", args->all_classes,
                "Instantiate every class (or every --classes class) in every scene, whatever its cues: dense "
                "counterfactuals, mostly rejected; a class the cues would not activate records \"forced: inactive: "
                "<why>\" as its activation");
  sub->add_flag("--skip-invalid", args->skip_invalid,
                "Skip invalid scene files / bad log frames (reported and counted) instead of failing without output");
  // Size limits (docs/performance.md, "Scaling (issue 17)"): a larger scene is refused like an invalid one.
  sub->add_option("--max-drivable-vertices", args->limits.max_drivable_vertices,
                  "Refuse a scene whose drivable rings have more vertices than this in all (0: no limit)")
      ->capture_default_str();
  sub->add_option("--max-polygon-vertices", args->limits.max_polygon_vertices,
                  "Refuse a scene with a map ring or polyline (drivable ring, lane line, crosswalk, zone, stop line) of "
                  "more vertices than this (0: no limit)")
      ->capture_default_str();
  sub->add_option("--max-lanes", args->limits.max_lanes, "Refuse a scene with more lanes than this (0: no limit)")
      ->capture_default_str();
  sub->add_option("--max-agents", args->limits.max_agents, "Refuse a scene with more agents than this (0: no limit)")
      ->capture_default_str();
  sub->add_option("--summary-json", args->summary_json, "Also write the summary as JSON to this file");
  sub->add_flag("--json", args->json, "Print the summary as JSON on stdout");
  sub->add_flag("-q,--quiet", args->quiet, "No progress bar and no summary text");
  // Logs instead of native scenes (docs/bench2drive.md).
  sub->add_option("--bench2drive", args->b2d.clips,
                  "Generate from Bench2Drive clip folders (or folders of clips) instead of scene files; converted on "
                  "the fly, one scene per decision time (see `cfgen convert`)");
  add_bench2drive_options(sub, args->b2d);
  // CommonRoad scenarios (docs/commonroad.md); --every, --map-radius, --allow-partial, --strict, -v are shared.
  sub->add_option("--commonroad", args->cr.files,
                  "Generate from CommonRoad XML files (or folders of them) instead of scene files; converted on the fly, "
                  "one scene per ego and decision step (see `cfgen convert`)");
  add_commonroad_options(sub, args->cr, false);
#ifdef CF_HAVE_EXPORT
  // Learner shards directly (docs/export.md).
  add_export_options(sub, args->ex,
                     "Write learner shards instead of one JSONL: internvl | webdataset | llava | jsonl (-o is then a "
                     "directory; see `cfgen export`)");
#endif
  sub->callback([args, sub, &exit_code] {
    take_shared_options(sub, args->b2d, args->cr);
    exit_code = run_generate(*args);
  });
}

}  // namespace cf::cli
