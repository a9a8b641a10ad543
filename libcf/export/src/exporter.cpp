// Exporter: canonical tuples -> per-shard learner files + manifests (docs/export.md).
//
// Order: within a shard, records keep input order; shard files are numbered by shard index. A single-process
// run writes every shard in one pass, a worker writes one, and the bytes are the same either way.

#include "cf/export/exporter.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "cf/base/atomic_file.hpp"
#include "cf/base/output_lock.hpp"
#include "cf/export/preprocess.hpp"
#include "cf/export/sha256.hpp"
#include "cf/export/shards.hpp"
#include "cf/export/ustar.hpp"
#include "json_util.hpp"

namespace cf::exporting {
namespace fs = std::filesystem;
using detail::OJson;
using detail::make_error;

std::string_view format_name(Format f) {
  switch (f) {
    case Format::kInternVl: return "internvl";
    case Format::kWebDataset: return "webdataset";
    case Format::kLlava: return "llava";
    case Format::kJsonl: return "jsonl";
  }
  return "internvl";
}

std::optional<Format> parse_format(std::string_view name) {
  for (Format f : {Format::kInternVl, Format::kWebDataset, Format::kLlava, Format::kJsonl})
    if (format_name(f) == name) return f;
  return std::nullopt;
}

Result<std::vector<InputFingerprint>> fingerprint_inputs(const std::vector<std::string>& paths) {
  std::vector<InputFingerprint> out;
  std::vector<Diagnostic> errors;
  for (const auto& p : paths) {
    FileDigest d;
    if (!hash_file(p, d)) {
      errors.push_back(make_error(p, 0, "", "cannot read file"));
      continue;
    }
    out.push_back({p, d.bytes, d.sha256});
  }
  if (!errors.empty()) return errors;
  return out;
}

namespace {

struct Sensor {
  std::string channel;
  std::int64_t t_us = 0;
  std::string path;
};

struct Tuple {
  std::string tuple_id, scene_id, prompt, instruction, class_id, origin, thresholds_digest, tool_version;
  OJson path, speed;
  bool executable = false;
  std::vector<Sensor> sensors;
};

// A data file being written: temporary until commit, hashed as written.
struct OutFile {
  std::string rel, kind;
  std::unique_ptr<AtomicFile> file;
  Sha256 sha;
  std::uint64_t bytes = 0;
  std::int64_t records = 0;
  void write(std::string_view s) {
    file->write(s);
    sha.update(s);
    bytes += s.size();
  }
};

struct WdsSample {
  std::string scene_id;
  std::vector<std::string> frame_paths;  // source paths, first-seen order
  OJson records = OJson::array();
};

struct ShardState {
  int index = 0;
  std::vector<std::unique_ptr<OutFile>> files;  // data files in canonical order
  OutFile* main = nullptr;                      // jsonl / annotation / llava file, or current tar part
  int tar_parts = 0;
  std::vector<ManifestFile> images;             // tiles written (committed immediately, removed on failure)
  std::set<std::string> tiled;                  // source paths already tiled
  std::set<std::string> scenes;
  std::int64_t tuples = 0, executable = 0, image_count = 0;
  std::set<std::string> digests, versions;
  std::optional<WdsSample> sample;
};

bool valid_name(const std::string& n) {
  if (n.empty() || n.size() > 64) return false;
  return std::all_of(n.begin(), n.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

// A top-level data file or manifest of the shard whose files start with `base` ("<name>-<iiiii>").
bool is_shard_file(const std::string& base, const std::string& file) {
  if (file == base + ".jsonl" || file == base + ".json" || file == base + ".manifest.json") return true;
  if (file.size() <= base.size() + 5 || file.compare(0, base.size() + 1, base + "-") != 0 ||
      file.compare(file.size() - 4, 4, ".tar") != 0)
    return false;
  const std::string part = file.substr(base.size() + 1, file.size() - base.size() - 5);
  return part.size() >= 3 && std::all_of(part.begin(), part.end(), [](char c) { return c >= '0' && c <= '9'; });
}

bool safe_relative(const std::string& p) {
  if (p.empty() || p.front() == '/') return false;
  std::stringstream ss(p);
  std::string c;
  while (std::getline(ss, c, '/'))
    if (c.empty() || c == "." || c == "..") return false;
  return true;
}

// WebDataset key: bytes outside [A-Za-z0-9_-] as %XX, so keys never contain dots or slashes.
std::string wds_key(const std::string& id) {
  static const char* kHex = "0123456789ABCDEF";
  std::string k;
  for (unsigned char c : id) {
    if (std::isalnum(c) || c == '_' || c == '-') {
      k += static_cast<char>(c);
    } else {
      k += '%';
      k += kHex[c >> 4];
      k += kHex[c & 15];
    }
  }
  return k;
}

// Member extension of frame k: "f<k>.<ext>".
std::string frame_member(std::size_t k, const std::string& ext) {
  std::string s(1, 'f');
  s += std::to_string(k);
  s += '.';
  s += ext;
  return s;
}

std::string image_ext(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  if (!ext.empty()) ext.erase(0, 1);
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext.empty() || ext.size() > 8 || !std::all_of(ext.begin(), ext.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)); }))
    return "bin";
  return ext;
}

// The scene id of a line without a full parse (generate writes it unescaped near the front); nullopt when the
// cheap scan is not conclusive.
std::optional<std::string> quick_scene_id(std::string_view line) {
  const auto k = line.find("\"scene_id\":");
  if (k == std::string_view::npos) return std::nullopt;
  std::size_t i = k + 11;
  while (i < line.size() && line[i] == ' ') ++i;
  if (i >= line.size() || line[i] != '"') return std::nullopt;
  const auto end = line.find('"', i + 1);
  if (end == std::string_view::npos) return std::nullopt;
  const std::string_view v = line.substr(i + 1, end - i - 1);
  if (v.find('\\') != std::string_view::npos) return std::nullopt;
  return std::string(v);
}

}  // namespace

struct Exporter::Impl {
  ExportOptions opt;
  std::string options_json;
  std::vector<int> pending;
  std::map<int, ShardState> shards;          // pending shards being written
  std::vector<ShardReport> reused;
  std::vector<Diagnostic> diags;
  std::set<std::string> tuple_ids;
  std::map<std::string, std::pair<int, int>> image_sizes;  // full path -> (w, h); (-1, -1) = unreadable
  std::int64_t lines_read = 0, lines_other = 0;
  bool finished = false;
  std::map<int, ShardManifest> old_manifests_;  // previous manifests of pending shards
  std::vector<std::unique_ptr<OutputLock>> locks;  // one per selected shard, held until destruction

  // Takes shard i's lock ("<name>-<iiiii>.lock") and removes the temporaries dead writers of its files left.
  void claim_shard(int i) {
    const std::string b = shard_base(i);
    locks.push_back(std::make_unique<OutputLock>(abs(b + ".lock"), "shard " + std::to_string(i) + " of \"" +
                                                                      opt.name + "\" in " + opt.out_dir));
    remove_stale_temporaries(opt.out_dir, [&](const std::string& t) { return is_shard_file(b, t); });
    remove_stale_temporaries(abs(b), [](const std::string&) { return true; }, true);  // InternVL tiles
  }

  std::string shard_base(int i) const { return opt.name + "-" + shard_number(i); }
  std::string abs(const std::string& rel) const { return (fs::path(opt.out_dir) / rel).string(); }

  OutFile& open_file(ShardState& s, const std::string& rel, const std::string& kind) {
    auto f = std::make_unique<OutFile>();
    f->rel = rel;
    f->kind = kind;
    f->file = std::make_unique<AtomicFile>(abs(rel));
    s.files.push_back(std::move(f));
    return *s.files.back();
  }

  ShardState& state(int i) {
    auto it = shards.find(i);
    if (it != shards.end()) return it->second;
    ShardState& s = shards[i];
    s.index = i;
    const std::string b = shard_base(i);
    switch (opt.format) {
      case Format::kInternVl: s.main = &open_file(s, b + ".jsonl", "annotation"); break;
      case Format::kJsonl: s.main = &open_file(s, b + ".jsonl", "tuples"); break;
      case Format::kLlava:
        s.main = &open_file(s, b + ".json", "llava");
        s.main->write("[\n");
        break;
      case Format::kWebDataset: break;  // parts open on the first sample
    }
    return s;
  }

  void error(const std::string& file, int line, const std::string& field, const std::string& msg) {
    diags.push_back(make_error(file, line, field, msg));
  }

  // ---- parsing -------------------------------------------------------------------------------------------
  bool parse_tuple(const OJson& j, const std::string& file, int line, Tuple& t) {
    const std::size_t before = diags.size();
    auto str = [&](const OJson& o, const char* key, const std::string& ptr, std::string& out) {
      if (!o.contains(key)) return error(file, line, ptr + "/" + key, "required field missing");
      if (!o[key].is_string()) return error(file, line, ptr + "/" + key, "expected a string");
      out = o[key].get<std::string>();
    };
    auto numbers = [&](const OJson& o, const char* key, int depth, OJson& out) {
      const std::string ptr = std::string("/") + key;
      if (!o.contains(key)) return error(file, line, ptr, "required field missing");
      const OJson& a = o[key];
      if (!a.is_array() || a.size() != 8) return error(file, line, ptr, "expected an array of 8 entries");
      for (std::size_t i = 0; i < 8; ++i) {
        const std::string p = ptr + "/" + std::to_string(i);
        if (depth == 1) {
          if (!a[i].is_number()) return error(file, line, p, "expected a number");
        } else if (!a[i].is_array() || a[i].size() != 2 || !a[i][0].is_number() || !a[i][1].is_number()) {
          return error(file, line, p, "expected [x_m, y_m]");
        }
      }
      out = a;
    };
    if (!j.is_object()) {
      error(file, line, "", "expected a JSON object (one canonical tuple per line)");
      return false;
    }
    if (!j.contains("format") || j["format"] != "cfgen.tuple")
      error(file, line, "/format", "expected \"cfgen.tuple\" (schemas/tuple.schema.json)");
    str(j, "tuple_id", "", t.tuple_id);
    str(j, "scene_id", "", t.scene_id);
    str(j, "prompt", "", t.prompt);
    str(j, "thresholds_digest", "", t.thresholds_digest);
    str(j, "tool_version", "", t.tool_version);
    str(j, "origin", "", t.origin);
    if (!j.contains("instruction") || !j["instruction"].is_object()) {
      error(file, line, "/instruction", "required object missing");
    } else {
      str(j["instruction"], "text", "/instruction", t.instruction);
      str(j["instruction"], "class_id", "/instruction", t.class_id);
    }
    numbers(j, "path", 2, t.path);
    numbers(j, "speed", 1, t.speed);
    if (!j.contains("executable") || !j["executable"].is_boolean())
      error(file, line, "/executable", "expected a boolean");
    else
      t.executable = j["executable"].get<bool>();
    if (!j.contains("sensors") || !j["sensors"].is_array()) {
      error(file, line, "/sensors", "expected an array");
    } else {
      const OJson& a = j["sensors"];
      for (std::size_t i = 0; i < a.size(); ++i) {
        const std::string p = "/sensors/" + std::to_string(i);
        Sensor s;
        if (!a[i].is_object()) {
          error(file, line, p, "expected an object");
          continue;
        }
        str(a[i], "channel", p, s.channel);
        str(a[i], "path", p, s.path);
        if (!a[i].contains("t_us") || !a[i]["t_us"].is_number_integer())
          error(file, line, p + "/t_us", "expected an integer (microseconds relative to t0)");
        else
          s.t_us = a[i]["t_us"].get<std::int64_t>();
        t.sensors.push_back(s);
      }
    }
    return diags.size() == before;
  }

  // Front-camera frames (indices into t.sensors), oldest first: the sensor nearest each wanted time.
  std::vector<std::size_t> select_frames(const Tuple& t) const {
    std::vector<std::size_t> out;
    const ImageOptions& io = opt.images;
    for (int k = 0; k < io.frames; ++k) {
      const std::int64_t want = -static_cast<std::int64_t>(io.frames - 1 - k) * io.frame_step_us;
      std::optional<std::size_t> best;
      std::int64_t best_d = 0;
      for (std::size_t i = 0; i < t.sensors.size(); ++i) {
        if (t.sensors[i].channel != io.channel) continue;
        const std::int64_t d = std::llabs(t.sensors[i].t_us - want);
        if (d <= io.tolerance_us && (!best || d < best_d)) {
          best = i;
          best_d = d;
        }
      }
      if (best && std::find(out.begin(), out.end(), *best) == out.end()) out.push_back(*best);
    }
    return out;
  }

  // ---- records -------------------------------------------------------------------------------------------
  struct Images {
    std::vector<std::string> paths;  // as written into the record
    std::vector<int> widths, heights;
    int per_frame = 1;
  };

  // Raw frames: existence and size when an image root is given. Tiles: written once per shard.
  bool frame_images(ShardState& s, const Tuple& t, const std::vector<std::size_t>& frames, const std::string& file,
                    int line, Images& im) {
    const ImageOptions& io = opt.images;
    const bool need_files = !io.image_root.empty();
    bool ok = true;
    for (std::size_t fi : frames) {
      const Sensor& sn = t.sensors[fi];
      const std::string ptr = "/sensors/" + std::to_string(fi) + "/path";
      if (need_files && !safe_relative(sn.path)) {
        error(file, line, ptr, "image path must be relative to the image root, without '.' or '..': \"" + sn.path + "\"");
        ok = false;
        continue;
      }
      const std::string full = need_files ? (fs::path(io.image_root) / sn.path).string() : sn.path;
      if (!io.preprocess) {
        im.paths.push_back(sn.path);
        if (!need_files) continue;
        auto it = image_sizes.find(full);
        if (it == image_sizes.end()) {
          int w = -1, h = -1;
          std::error_code ec;
          if (!fs::is_regular_file(full, ec) || !read_image_size(full, w, h)) w = h = -1;
          it = image_sizes.emplace(full, std::make_pair(w, h)).first;
        }
        if (it->second.first < 0) {
          error(file, line, ptr, "image not found or not a PNG/JPEG file: " + full);
          ok = false;
          continue;
        }
        im.widths.push_back(it->second.first);
        im.heights.push_back(it->second.second);
        continue;
      }
      im.per_frame = 2;
      const std::string stem = (fs::path(shard_base(s.index)) / fs::path(sn.path).replace_extension()).string();
      const std::string l = stem + "_l.jpg", r = stem + "_r.jpg";
      if (!s.tiled.count(sn.path)) {
        FrontTiles tiles;
        std::string err;
        if (!make_front_tiles(full, io.jpeg_quality, tiles, err)) {
          error(file, line, ptr, err);
          ok = false;
          continue;
        }
        for (const auto& [rel, bytes] : {std::pair{l, &tiles.left_jpg}, std::pair{r, &tiles.right_jpg}}) {
          fs::create_directories(fs::path(abs(rel)).parent_path());
          write_file_atomic(abs(rel), *bytes);
          s.images.push_back({rel, bytes->size(), sha256_hex(*bytes), "image", 0});
          ++s.image_count;
        }
        s.tiled.insert(sn.path);
      }
      for (const auto& p : {l, r}) {
        im.paths.push_back(p);
        im.widths.push_back(kTilePx);
        im.heights.push_back(kTilePx);
      }
    }
    return ok;
  }

  std::string human_value(const Tuple& t, const Images& im) const {
    std::string v;
    const std::size_t frames = im.paths.size() / static_cast<std::size_t>(im.per_frame);
    for (std::size_t k = 0; k < frames; ++k) {
      const std::string f = "Frame-" + std::to_string(k + 1);
      if (im.per_frame == 2)
        v += f + " left: <image>\n" + f + " right: <image>\n";
      else
        v += f + ": <image>\n";
    }
    return v + t.prompt;
  }

  // InternVL/LLaVA record (docs/export.md): id, image(s), sizes, conversations, action targets.
  OJson chat_record(const Tuple& t, const Images& im, bool with_images) const {
    OJson r;
    r["id"] = t.tuple_id;
    if (with_images && im.paths.size() == 1) {
      r["image"] = im.paths[0];
      if (!im.widths.empty()) {
        r["width"] = im.widths[0];
        r["height"] = im.heights[0];
      }
    } else if (with_images && !im.paths.empty()) {
      r["image"] = im.paths;
      if (!im.widths.empty()) {
        r["width_list"] = im.widths;
        r["height_list"] = im.heights;
      }
    }
    r["conversations"] = OJson::array({OJson{{"from", "human"}, {"value", human_value(t, im)}},
                                       OJson{{"from", "gpt"}, {"value", t.instruction}}});
    r["path"] = t.path;
    r["speed"] = t.speed;
    r["executable"] = t.executable;
    r["scene_id"] = t.scene_id;
    r["class_id"] = t.class_id;
    r["origin"] = t.origin;
    return r;
  }

  // ---- WebDataset ------------------------------------------------------------------------------------------
  void flush_sample(ShardState& s) {
    if (!s.sample) return;
    WdsSample smp = std::move(*s.sample);
    s.sample.reset();
    const std::string key = wds_key(smp.scene_id);
    std::vector<std::pair<std::string, std::string>> members;  // name, bytes
    OJson j;
    j["scene_id"] = smp.scene_id;
    const bool embed = opt.wds_embed_images && !opt.images.image_root.empty();
    j["frames"] = OJson::array();
    for (std::size_t k = 0; k < smp.frame_paths.size(); ++k)
      j["frames"].push_back(embed ? frame_member(k, image_ext(smp.frame_paths[k])) : smp.frame_paths[k]);
    j["tuples"] = std::move(smp.records);
    members.emplace_back(key + ".json", detail::dump(j));
    if (embed)
      for (std::size_t k = 0; k < smp.frame_paths.size(); ++k) {
        std::ifstream in((fs::path(opt.images.image_root) / smp.frame_paths[k]).string(), std::ios::binary);
        std::ostringstream ss;
        ss << in.rdbuf();
        members.emplace_back(key + "." + frame_member(k, image_ext(smp.frame_paths[k])), ss.str());
        ++s.image_count;
      }
    std::uint64_t size = 0;
    for (const auto& [n, b] : members) size += ustar_member_bytes(b.size());
    if (s.main && s.main->records > 0 && s.main->bytes + size + 1024 > opt.wds_shard_bytes) {
      s.main->write(ustar_end());
      s.main = nullptr;
    }
    if (!s.main) {
      std::string part = std::to_string(s.tar_parts++);
      if (part.size() < 3) part.insert(0, 3 - part.size(), '0');
      s.main = &open_file(s, shard_base(s.index) + "-" + part + ".tar", "tar");
    }
    for (const auto& [n, b] : members) {
      s.main->write(ustar_header(n, b.size()));
      s.main->write(b);
      s.main->write(ustar_padding(b.size()));
    }
    ++s.main->records;
  }

  // ---- add ---------------------------------------------------------------------------------------------------
  void add(std::string_view line, const std::string& file, int line_no) {
    if (line.find_first_not_of(" \t\r") == std::string_view::npos) return;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    ++lines_read;
    if (auto sid = quick_scene_id(line)) {
      const int sh = shard_of(*sid, opt.shards.num_shards);
      if (std::find(pending.begin(), pending.end(), sh) == pending.end()) {
        ++lines_other;
        return;
      }
    }
    OJson j;
    try {
      j = OJson::parse(line);
    } catch (const nlohmann::json::parse_error& e) {
      // e.what() is "[json.exception.parse_error.101] parse error at line 1, column 3: <reason>".
      std::string why = e.what();
      if (const auto c = why.find("column "); c != std::string::npos)
        if (const auto colon = why.find(": ", c); colon != std::string::npos) why = why.substr(colon + 2);
      Diagnostic d = make_error(file, line_no, "", "invalid JSON: " + why);
      d.column = static_cast<int>(e.byte);
      diags.push_back(d);
      return;
    } catch (const nlohmann::json::exception& e) {  // out_of_range: a number beyond double (1e999)
      diags.push_back(make_error(file, line_no, "", std::string("invalid JSON: ") + e.what()));
      return;
    }
    Tuple t;
    if (!parse_tuple(j, file, line_no, t)) return;
    const int sh = shard_of(t.scene_id, opt.shards.num_shards);
    if (std::find(pending.begin(), pending.end(), sh) == pending.end()) {
      ++lines_other;
      return;
    }
    if (!tuple_ids.insert(t.tuple_id).second) {
      error(file, line_no, "/tuple_id", "duplicate tuple id \"" + t.tuple_id + "\"");
      return;
    }
    ShardState& s = state(sh);
    const bool new_scene = s.scenes.insert(t.scene_id).second;
    const std::vector<std::size_t> frames = select_frames(t);
    Images im;
    if (opt.format != Format::kJsonl && !frame_images(s, t, frames, file, line_no, im)) return;
    ++s.tuples;
    if (t.executable) ++s.executable;
    s.digests.insert(t.thresholds_digest);
    s.versions.insert(t.tool_version);
    switch (opt.format) {
      case Format::kJsonl:
        s.main->write(line);
        s.main->write("\n");
        ++s.main->records;
        break;
      case Format::kInternVl:
        s.main->write(detail::dump(chat_record(t, im, true)));
        s.main->write("\n");
        ++s.main->records;
        break;
      case Format::kLlava:
        s.main->write(s.main->records ? ",\n" : "");
        s.main->write(detail::dump(chat_record(t, im, true)));
        ++s.main->records;
        break;
      case Format::kWebDataset: {
        if (!s.sample || s.sample->scene_id != t.scene_id) {
          if (!new_scene) {
            error(file, line_no, "/scene_id",
                  "tuples of scene \"" + t.scene_id + "\" are not consecutive (a WebDataset sample is one scene)");
            return;
          }
          flush_sample(s);
          s.sample = WdsSample{t.scene_id, {}, OJson::array()};
        }
        const bool embed = opt.wds_embed_images && !opt.images.image_root.empty();
        std::vector<std::string> refs;
        for (const auto& p : im.paths) {
          auto it = std::find(s.sample->frame_paths.begin(), s.sample->frame_paths.end(), p);
          std::size_t k = static_cast<std::size_t>(it - s.sample->frame_paths.begin());
          if (it == s.sample->frame_paths.end()) s.sample->frame_paths.push_back(p);
          refs.push_back(embed ? frame_member(k, image_ext(p)) : p);
        }
        Images ref_im = im;
        ref_im.paths = refs;
        s.sample->records.push_back(chat_record(t, ref_im, true));
        break;
      }
    }
  }

  void discard_all() {
    for (auto& [i, s] : shards) {
      for (auto& f : s.files) f->file->abort();
      for (const auto& img : s.images) {
        std::error_code ec;
        fs::remove(abs(img.path), ec);
      }
    }
  }
};

Exporter::Exporter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Exporter::~Exporter() {
  if (impl_ && !impl_->finished) impl_->discard_all();
}

const std::vector<int>& Exporter::pending_shards() const { return impl_->pending; }
const std::vector<Diagnostic>& Exporter::diagnostics() const { return impl_->diags; }

void Exporter::add(std::string_view line, const std::string& file, int line_no) {
  if (impl_->finished) throw std::logic_error("Exporter::add after finish");
  impl_->add(line, file, line_no);
}

namespace {

bool same_inputs(const std::vector<InputFingerprint>& a, const std::vector<InputFingerprint>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].path != b[i].path || a[i].bytes != b[i].bytes || a[i].sha256 != b[i].sha256) return false;
  return true;
}

ShardReport report_of(const ShardManifest& m, bool reused) {
  ShardReport r;
  r.index = m.shard_index;
  r.reused = reused;
  r.tuples = m.tuples;
  r.scenes = m.scenes;
  r.executable = m.executable;
  r.images = m.images;
  for (const auto& f : m.files) {
    r.bytes += f.bytes;
    if (f.kind != "image") r.files.push_back(f.path);
  }
  return r;
}

}  // namespace

Result<std::unique_ptr<Exporter>> Exporter::create(ExportOptions options) {
  using R = Result<std::unique_ptr<Exporter>>;
  auto fail = [](const std::string& field, const std::string& msg) { return R::failure(make_error("", 0, field, msg)); };
  if (options.out_dir.empty()) return fail("--output", "an output directory is required");
  if (!valid_name(options.name)) return fail("--name", "dataset name must be 1-64 characters of [A-Za-z0-9_-]");
  const ImageOptions& io = options.images;
  if (io.frames < 1 || io.frames > 64) return fail("--frames", "must be in [1, 64]");
  if (io.frame_step_us <= 0) return fail("--frame-step-us", "must be > 0");
  if (io.tolerance_us < 0 || 2 * io.tolerance_us >= io.frame_step_us)
    return fail("--frame-tolerance-us", "must be >= 0 and less than half the frame step");
  if (io.preprocess && options.format != Format::kInternVl)
    return fail("--preprocess", "image preprocessing is available for --format internvl only");
  if (io.preprocess && io.image_root.empty()) return fail("--preprocess", "needs --image-root (where sensor paths resolve)");
  if (io.jpeg_quality < 1 || io.jpeg_quality > 100) return fail("--jpeg-quality", "must be in [1, 100]");
  if (options.format == Format::kWebDataset && options.wds_shard_bytes < (1u << 20))
    return fail("--shard-size-mb", "the WebDataset shard size target must be at least 1 MiB");
  if (options.shards.num_shards < 1) return fail("--num-shards", "must be >= 1");
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (!fs::is_directory(options.out_dir, ec))
    return R::failure(make_error(options.out_dir, 0, "", "cannot create the output directory"));

  auto impl = std::make_unique<Impl>();
  impl->opt = std::move(options);
  const ExportOptions& o = impl->opt;
  impl->options_json = detail::dump(detail::options_object(o));

  // The directory must not hold the same dataset name laid out differently (format or shard count).
  for (const auto& e : fs::directory_iterator(o.out_dir, ec)) {
    const std::string fn = e.path().filename().string();
    const std::string prefix = o.name + "-";
    if (fn.rfind(prefix, 0) != 0 || fn.size() < 14 || fn.compare(fn.size() - 14, 14, ".manifest.json") != 0) continue;
    const std::string digits = fn.substr(prefix.size(), fn.size() - 14 - prefix.size());
    if (digits.empty() || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
      continue;
    auto m = read_manifest(e.path().string());
    if (!m) continue;  // unreadable: that shard is simply redone when selected
    if (m->format != o.format || m->num_shards != o.shards.num_shards)
      return R::failure(make_error(e.path().string(), 0, "",
                                   "the output directory already holds dataset \"" + o.name + "\" as " +
                                       std::string(format_name(m->format)) + " with " + std::to_string(m->num_shards) +
                                       " shard(s); this run wants " + std::string(format_name(o.format)) + " with " +
                                       std::to_string(o.shards.num_shards) + ": use another directory or --name"));
  }

  std::vector<int> selected;
  if (o.shards.index)
    selected.push_back(*o.shards.index);
  else
    for (int i = 0; i < o.shards.num_shards; ++i) selected.push_back(i);
  try {
    for (int i : selected) impl->claim_shard(i);
  } catch (const OutputError& e) {
    return R::failure(make_error(o.out_dir, 0, "", e.what()));
  }
  for (int i : selected) {
    const std::string mp = manifest_path(o.out_dir, o.name, i);
    std::optional<ShardManifest> old;
    if (fs::exists(mp, ec))
      if (auto m = read_manifest(mp)) old = *m;
    const bool reusable = o.resume && old && old->options_json == impl->options_json && old->name == o.name &&
                          old->tool_version == o.tool_version && same_inputs(old->inputs, o.inputs) &&
                          verify_manifest_files(o.out_dir, *old).empty();
    if (reusable) {
      impl->reused.push_back(report_of(*old, true));
    } else {
      impl->pending.push_back(i);
      if (old) impl->old_manifests_[i] = *old;
    }
  }
  return std::unique_ptr<Exporter>(new Exporter(std::move(impl)));
}

Result<ExportSummary> Exporter::finish() {
  Impl& m = *impl_;
  if (m.finished) throw std::logic_error("Exporter::finish called twice");
  m.finished = true;
  if (has_errors(m.diags)) {
    m.discard_all();
    return m.diags;
  }
  ExportSummary sum;
  sum.lines_read = m.lines_read;
  sum.lines_other_shards = m.lines_other;
  try {
    for (int i : m.pending) {
      ShardState& s = m.state(i);  // opens the files of an empty shard too: every shard has its files
      if (m.opt.format == Format::kWebDataset) {
        m.flush_sample(s);
        if (!s.main) {
          s.main = &m.open_file(s, m.shard_base(i) + "-000.tar", "tar");
          s.tar_parts = 1;
        }
        s.main->write(ustar_end());
      } else if (m.opt.format == Format::kLlava) {
        s.main->write(s.main->records ? "\n]\n" : "]\n");
      }
    }
    for (int i : m.pending) {
      ShardState& s = m.shards.at(i);
      const std::string mp = manifest_path(m.opt.out_dir, m.opt.name, i);
      std::error_code ec;
      fs::remove(mp, ec);  // the shard reads as incomplete until its new manifest lands
      ShardManifest man;
      man.name = m.opt.name;
      man.format = m.opt.format;
      man.shard_index = i;
      man.num_shards = m.opt.shards.num_shards;
      man.options_json = m.options_json;
      man.tool_version = m.opt.tool_version;
      man.inputs = m.opt.inputs;
      man.tuples = s.tuples;
      man.scenes = static_cast<std::int64_t>(s.scenes.size());
      man.executable = s.executable;
      man.images = s.image_count;
      man.thresholds_digests.assign(s.digests.begin(), s.digests.end());
      man.tuple_tool_versions.assign(s.versions.begin(), s.versions.end());
      for (auto& f : s.files) {
        f->file->commit();
        man.files.push_back({f->rel, f->bytes, f->sha.hex_digest(), f->kind, f->records});
      }
      man.files.insert(man.files.end(), s.images.begin(), s.images.end());
      write_file_atomic(mp, manifest_json(man));
      // Files of the previous attempt that this one did not rewrite.
      if (auto it = m.old_manifests_.find(i); it != m.old_manifests_.end()) {
        std::set<std::string> now;
        for (const auto& f : man.files) now.insert(f.path);
        for (const auto& f : it->second.files)
          if (!now.count(f.path) && safe_relative(f.path)) fs::remove(m.abs(f.path), ec);
      }
      sum.shards.push_back(report_of(man, false));
    }
  } catch (const std::exception& e) {
    m.discard_all();
    return Result<ExportSummary>::failure(make_error(m.opt.out_dir, 0, "", std::string("write failed: ") + e.what()));
  }
  sum.shards.insert(sum.shards.end(), m.reused.begin(), m.reused.end());
  std::sort(sum.shards.begin(), sum.shards.end(), [](const auto& a, const auto& b) { return a.index < b.index; });
  return sum;
}

}  // namespace cf::exporting
