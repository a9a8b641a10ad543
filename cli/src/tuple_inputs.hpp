#pragma once
// Shared by cmd_audit / cmd_eval / cmd_render: reading tuple JSONL files and a directory of native scenes.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cf/core/audit.hpp"
#include "cf/io/native_map.hpp"
#include "cf/io/native_scene.hpp"
#include "cf/render/render.hpp"
#include "cf/rules/serialize.hpp"
#include "cf/base/atomic_file.hpp"
#include "inputs.hpp"

namespace cf::cli {

inline bool read_text_file(const std::string& path, std::string& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  out = ss.str();
  return true;
}

/// The thresholds of a command's --thresholds option: the paper defaults when `path` is empty, else the
/// file's (its diagnostics printed to stderr and nullopt when it does not load: exit 1).
inline std::optional<rules::Thresholds> load_thresholds_option(const std::string& path) {
  if (path.empty()) return rules::Thresholds{};
  auto t = rules::load_thresholds_file(path);
  if (!t) {
    for (const auto& d : t.diagnostics()) std::cerr << format_diagnostic(d) << "\n";
    return std::nullopt;
  }
  return *t;
}

/// Reads every tuple file (files or directories of *.jsonl), printing each diagnostic to stderr. A tuple id
/// repeated across files is an error on the later line. Returns false when an input does not exist.
inline bool load_tuple_files(const std::vector<std::string>& args, const core::TupleReadOptions& opt,
                             core::TupleFile& all) {
  const ExpandedInputs in = expand_inputs(args, {".jsonl"});
  for (const auto& m : in.missing) std::cerr << m << ": error: no such file or directory\n";
  if (!in.missing.empty()) return false;
  std::map<std::string, std::pair<std::string, int>> seen;
  for (const auto& f : in.files) {
    std::string text;
    if (!read_text_file(f, text)) {
      std::cerr << f << ": error: cannot read file\n";
      return false;
    }
    core::TupleFile tf = core::read_tuples_jsonl(text, f, opt);
    for (const auto& d : tf.diagnostics) std::cerr << format_diagnostic(d) << "\n";
    all.lines_read += tf.lines_read;
    all.lines_invalid += tf.lines_invalid;
    all.diagnostics.insert(all.diagnostics.end(), tf.diagnostics.begin(), tf.diagnostics.end());
    for (auto& t : tf.tuples) {
      auto [it, fresh] = seen.emplace(t.tuple_id, std::make_pair(t.file, t.line));
      if (!fresh) {
        Diagnostic d;
        d.file = t.file;
        d.line = t.line;
        d.field = "/tuple_id";
        d.message = "duplicate tuple id \"" + t.tuple_id + "\" (first in " + it->second.first + ":" +
                    std::to_string(it->second.second) + ")";
        std::cerr << format_diagnostic(d) << "\n";
        all.diagnostics.push_back(d);
        ++all.lines_invalid;
        continue;
      }
      all.tuples.push_back(std::move(t));
    }
  }
  return true;
}

/// Scenes of a directory (searched recursively for *.json), by scene id. Only ids in `wanted` are kept
/// (all when `wanted` is empty). Invalid scene files are reported on stderr and counted; a repeated id keeps
/// the first file (sorted by path) with a warning.
struct SceneIndex {
  std::map<std::string, scene::Scene> scenes;
  std::map<std::string, std::string> files;  ///< id -> path
  int invalid_files = 0;
};

inline bool load_scene_dir(const std::string& dir, const std::set<std::string>& wanted, SceneIndex& out) {
  const ExpandedInputs in = expand_inputs({dir}, {".json"}, {std::string(io::kMapFileSuffix)});
  if (!in.missing.empty()) {
    std::cerr << dir << ": error: no such file or directory\n";
    return false;
  }
  for (const auto& f : in.files) {
    auto sc = io::read_scene_file(f);
    if (!sc) {
      for (const auto& d : sc.diagnostics()) std::cerr << format_diagnostic(d) << "\n";
      ++out.invalid_files;
      continue;
    }
    if (!wanted.empty() && !wanted.count(sc->id)) continue;
    if (out.files.count(sc->id)) {
      std::cerr << f << ": warning: scene id \"" << sc->id << "\" already read from " << out.files[sc->id]
                << "; ignored\n";
      continue;
    }
    out.files[sc->id] = f;
    out.scenes.emplace(sc->id, std::move(sc).value());
  }
  return true;
}

/// Overlays for the tuples of one scene: each candidate coloured by its label, the fallback (the target of
/// the first tuple that used it) once.
inline std::vector<render::PathOverlay> tuple_overlays(const std::vector<const core::TupleRecord*>& tuples) {
  std::vector<render::PathOverlay> out;
  const core::TupleRecord* fallback = nullptr;
  for (const auto* t : tuples) {
    render::PathOverlay o;
    o.path_ego_m.assign(t->candidate.path.begin(), t->candidate.path.end());
    const auto hash = t->tuple_id.rfind('#');
    o.label = (hash == std::string::npos ? t->tuple_id : t->tuple_id.substr(hash));
    if (t->reference) {
      o.kind = render::PathOverlay::Kind::kReference;
    } else if (t->executable) {
      o.kind = render::PathOverlay::Kind::kExecutable;
    } else {
      o.kind = render::PathOverlay::Kind::kRejected;
      o.deciding_rule = core::deciding_rule(t->rules);
    }
    if (t->fallback_used && !fallback) fallback = t;
    out.push_back(std::move(o));
  }
  if (fallback) {
    render::PathOverlay o;
    o.path_ego_m.assign(fallback->target.path.begin(), fallback->target.path.end());
    o.kind = render::PathOverlay::Kind::kFallback;
    o.label = "conservative fallback";
    if (fallback->fallback_executable && !*fallback->fallback_executable) o.label += " (fails its own checks)";
    out.push_back(std::move(o));
  }
  return out;
}

/// Encodes and writes a PNG atomically; false (with a diagnostic naming the file) when it cannot be written.
inline bool write_png_checked(const std::string& path, const render::Image& img) {
  try {
    write_file_atomic(path, render::encode_png(img));
  } catch (const std::exception& e) {
    std::cerr << path << ": error: cannot write the picture: " << e.what() << "\n";
    return false;
  }
  return true;
}

/// A file-name-safe form of a tuple id.
inline std::string safe_file_name(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.') ? c : '_';
  return out;
}

}  // namespace cf::cli
