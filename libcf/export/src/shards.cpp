// Shard manifests, dataset verification and merge (docs/export.md, "Resume, verify, merge").

#include "cf/export/shards.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>

#include "cf/base/atomic_file.hpp"
#include "cf/base/output_lock.hpp"
#include "cf/export/sha256.hpp"
#include "json_util.hpp"

namespace cf::exporting {
namespace fs = std::filesystem;
using detail::OJson;

std::string manifest_path(const std::string& dir, const std::string& name, int index) {
  return (fs::path(dir) / (name + "-" + shard_number(index) + ".manifest.json")).string();
}

namespace {

// Sealed JSON (manifest version 2): the text ends with `"self_sha256": "<64 hex>"\n}\n`, the SHA-256 of the
// whole text with those 64 digits written as '0'. Every changed, added or removed byte breaks the seal.
constexpr std::string_view kSealKey = "\"self_sha256\": \"";
constexpr std::string_view kSealEnd = "\"\n}\n";
constexpr std::size_t kSealHex = 64;

std::string sealed_json(OJson j) {
  j["self_sha256"] = std::string(kSealHex, '0');
  std::string t = j.dump(1) + "\n";
  t.replace(t.size() - kSealEnd.size() - kSealHex, kSealHex, sha256_hex(t));
  return t;
}

}  // namespace

std::optional<std::string> seal_problem(const std::string& text) {
  const std::size_t need = kSealKey.size() + kSealHex + kSealEnd.size();
  if (text.size() < need || text.compare(text.size() - kSealEnd.size(), kSealEnd.size(), kSealEnd) != 0 ||
      text.compare(text.size() - need, kSealKey.size(), kSealKey) != 0)
    return std::string("truncated or damaged: it does not end with its \"self_sha256\" seal");
  const std::size_t at = text.size() - kSealEnd.size() - kSealHex;
  std::string zeroed = text;
  zeroed.replace(at, kSealHex, kSealHex, '0');
  if (sha256_hex(zeroed) != text.substr(at, kSealHex))
    return std::string("damaged: its contents do not match its \"self_sha256\" seal");
  return std::nullopt;
}

std::string manifest_json(const ShardManifest& m) {
  OJson j;
  j["format"] = "cfgen.export.shard";
  j["version"] = 2;
  j["name"] = m.name;
  j["export_format"] = std::string(format_name(m.format));
  j["shard_index"] = m.shard_index;
  j["num_shards"] = m.num_shards;
  j["options"] = OJson::parse(m.options_json);
  j["tool_version"] = m.tool_version;
  j["inputs"] = OJson::array();
  for (const auto& in : m.inputs) j["inputs"].push_back(OJson{{"path", in.path}, {"bytes", in.bytes}, {"sha256", in.sha256}});
  j["counts"] = OJson{{"tuples", m.tuples}, {"scenes", m.scenes}, {"executable", m.executable}, {"images", m.images}};
  j["thresholds_digests"] = m.thresholds_digests;
  j["tuple_tool_versions"] = m.tuple_tool_versions;
  j["files"] = OJson::array();
  for (const auto& f : m.files)
    j["files"].push_back(OJson{{"path", f.path}, {"bytes", f.bytes}, {"sha256", f.sha256}, {"kind", f.kind}, {"records", f.records}});
  return sealed_json(std::move(j));
}

namespace {

bool read_text(const std::string& path, std::string& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  out = ss.str();
  return true;
}

// Strict field access for manifests: collects "wrong or missing" diagnostics by JSON pointer.
struct Reader {
  std::string file;
  std::vector<Diagnostic> errors;
  const OJson* get(const OJson& o, const std::string& key, const std::string& ptr) {
    if (!o.is_object() || !o.contains(key)) {
      errors.push_back(detail::make_error(file, 0, ptr + "/" + key, "missing"));
      return nullptr;
    }
    return &o.at(key);
  }
  std::string str(const OJson& o, const std::string& key, const std::string& ptr) {
    const OJson* v = get(o, key, ptr);
    if (v && v->is_string()) return v->get<std::string>();
    if (v) errors.push_back(detail::make_error(file, 0, ptr + "/" + key, "expected a string"));
    return {};
  }
  std::int64_t num(const OJson& o, const std::string& key, const std::string& ptr) {
    const OJson* v = get(o, key, ptr);
    if (v && v->is_number_integer()) return v->get<std::int64_t>();
    if (v) errors.push_back(detail::make_error(file, 0, ptr + "/" + key, "expected an integer"));
    return 0;
  }
  std::vector<std::string> strs(const OJson& o, const std::string& key, const std::string& ptr) {
    std::vector<std::string> out;
    const OJson* v = get(o, key, ptr);
    if (!v) return out;
    if (!v->is_array()) {
      errors.push_back(detail::make_error(file, 0, ptr + "/" + key, "expected an array of strings"));
      return out;
    }
    for (std::size_t i = 0; i < v->size(); ++i) {
      if ((*v)[i].is_string())
        out.push_back((*v)[i].get<std::string>());
      else
        errors.push_back(detail::make_error(file, 0, ptr + "/" + key + "/" + std::to_string(i), "expected a string"));
    }
    return out;
  }
};

}  // namespace

Result<ShardManifest> read_manifest(const std::string& path) {
  std::string text;
  if (!read_text(path, text)) return Result<ShardManifest>::failure(detail::make_error(path, 0, "", "cannot read file"));
  OJson j;
  try {
    j = OJson::parse(text);
  } catch (const nlohmann::json::exception& e) {  // also out_of_range: a number beyond double (1e999)
    return Result<ShardManifest>::failure(detail::make_error(path, 0, "", std::string("invalid JSON: ") + e.what()));
  }
  Reader r{path, {}};
  ShardManifest m;
  if (r.str(j, "format", "") != "cfgen.export.shard" && r.errors.empty())
    r.errors.push_back(detail::make_error(path, 0, "/format", "expected \"cfgen.export.shard\""));
  const std::int64_t version = r.num(j, "version", "");
  if (version != 1 && version != 2 && r.errors.empty())
    r.errors.push_back(detail::make_error(path, 0, "/version", "unsupported version (expected 1 or 2)"));
  // Version 2 is sealed; a version-1 manifest (unsealed, older cfgen) is read as it is unless it has a seal.
  if (r.errors.empty() && (version != 1 || j.contains("self_sha256")))
    if (auto p = seal_problem(text)) return Result<ShardManifest>::failure(detail::make_error(path, 0, "", *p));
  m.name = r.str(j, "name", "");
  const std::string fmt = r.str(j, "export_format", "");
  if (auto f = parse_format(fmt)) {
    m.format = *f;
  } else if (r.errors.empty()) {
    r.errors.push_back(detail::make_error(path, 0, "/export_format", "unknown format \"" + fmt + "\""));
  }
  m.shard_index = static_cast<int>(r.num(j, "shard_index", ""));
  m.num_shards = static_cast<int>(r.num(j, "num_shards", ""));
  if (const OJson* o = r.get(j, "options", "")) m.options_json = detail::dump(*o);
  m.tool_version = r.str(j, "tool_version", "");
  if (const OJson* in = r.get(j, "inputs", ""); in && in->is_array()) {
    for (std::size_t i = 0; i < in->size(); ++i) {
      const std::string p = "/inputs/" + std::to_string(i);
      InputFingerprint f;
      f.path = r.str((*in)[i], "path", p);
      f.bytes = static_cast<std::uint64_t>(r.num((*in)[i], "bytes", p));
      f.sha256 = r.str((*in)[i], "sha256", p);
      m.inputs.push_back(f);
    }
  }
  if (const OJson* c = r.get(j, "counts", "")) {
    m.tuples = r.num(*c, "tuples", "/counts");
    m.scenes = r.num(*c, "scenes", "/counts");
    m.executable = r.num(*c, "executable", "/counts");
    m.images = r.num(*c, "images", "/counts");
  }
  m.thresholds_digests = r.strs(j, "thresholds_digests", "");
  m.tuple_tool_versions = r.strs(j, "tuple_tool_versions", "");
  if (const OJson* fl = r.get(j, "files", ""); fl && fl->is_array()) {
    for (std::size_t i = 0; i < fl->size(); ++i) {
      const std::string p = "/files/" + std::to_string(i);
      ManifestFile f;
      f.path = r.str((*fl)[i], "path", p);
      f.bytes = static_cast<std::uint64_t>(r.num((*fl)[i], "bytes", p));
      f.sha256 = r.str((*fl)[i], "sha256", p);
      f.kind = r.str((*fl)[i], "kind", p);
      f.records = r.num((*fl)[i], "records", p);
      if (f.path.empty() || f.path.find("..") != std::string::npos || f.path.front() == '/')
        r.errors.push_back(detail::make_error(path, 0, p + "/path", "file path must be relative, without '..'"));
      m.files.push_back(f);
    }
  } else if (r.errors.empty()) {
    r.errors.push_back(detail::make_error(path, 0, "/files", "expected an array"));
  }
  if (r.errors.empty() && (m.num_shards < 1 || m.shard_index < 0 || m.shard_index >= m.num_shards))
    r.errors.push_back(detail::make_error(path, 0, "/shard_index", "outside [0, num_shards)"));
  if (!r.errors.empty()) return r.errors;
  return m;
}

std::vector<std::string> verify_manifest_files(const std::string& dir, const ShardManifest& m) {
  std::vector<std::string> problems;
  for (const auto& f : m.files) {
    const std::string p = (fs::path(dir) / f.path).string();
    std::error_code ec;
    const auto size = fs::file_size(p, ec);
    if (ec) {
      problems.push_back(f.path + ": missing");
      continue;
    }
    if (size != f.bytes) {
      problems.push_back(f.path + ": size " + std::to_string(size) + " bytes, manifest says " + std::to_string(f.bytes));
      continue;
    }
    FileDigest d;
    if (!hash_file(p, d)) {
      problems.push_back(f.path + ": cannot read");
    } else if (d.sha256 != f.sha256) {
      problems.push_back(f.path + ": sha256 " + d.sha256.substr(0, 16) + "... differs from the manifest's " +
                         f.sha256.substr(0, 16) + "...");
    }
  }
  return problems;
}

std::vector<int> DatasetStatus::bad_indices() const {
  std::vector<int> out;
  for (const auto& s : shards)
    if (s.state != ShardStatus::State::kOk) out.push_back(s.index);
  return out;
}

namespace {

// "<name>-<digits>.manifest.json" -> (name, index).
bool parse_manifest_name(const std::string& file, std::string& name, int& index) {
  static const std::string kSuffix = ".manifest.json";
  if (file.size() <= kSuffix.size() || file.compare(file.size() - kSuffix.size(), kSuffix.size(), kSuffix) != 0)
    return false;
  const std::string stem = file.substr(0, file.size() - kSuffix.size());
  const auto dash = stem.rfind('-');
  if (dash == std::string::npos || dash == 0 || dash + 1 >= stem.size()) return false;
  const std::string digits = stem.substr(dash + 1);
  if (digits.size() > 9 || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return false;
  name = stem.substr(0, dash);
  index = std::stoi(digits);
  return true;
}

std::string layout_key(const ShardManifest& m) {
  std::string k = std::string(format_name(m.format)) + "|" + std::to_string(m.num_shards) + "|" + m.options_json + "|" +
                  m.tool_version;
  for (const auto& in : m.inputs) k += "|" + in.path + ":" + std::to_string(in.bytes) + ":" + in.sha256;
  return k;
}

}  // namespace

namespace {

// Problems of "<name>.dataset.json" (written by merge; absent before the first merge): its seal, and whether the
// shard manifests it lists are the ones in the directory now.
std::string dataset_manifest_problem(const std::string& dir, const std::string& name, const DatasetStatus& st) {
  const std::string path = (fs::path(dir) / (name + ".dataset.json")).string();
  std::error_code ec;
  if (!fs::exists(path, ec)) return {};
  std::string text;
  if (!read_text(path, text)) return path + ": cannot read file";
  if (auto p = seal_problem(text)) return path + ": " + *p;
  OJson ds;
  try {
    ds = OJson::parse(text);
  } catch (const nlohmann::json::exception& e) {  // also out_of_range: a number beyond double (1e999)
    return path + ": invalid JSON: " + e.what();
  }
  if (!ds.contains("shards") || !ds["shards"].is_array()) return path + ": /shards missing";
  if (static_cast<int>(ds["shards"].size()) != st.num_shards)
    return path + ": lists " + std::to_string(ds["shards"].size()) + " shard(s), the directory has " +
           std::to_string(st.num_shards) + "; rerun cfgen shards merge";
  for (const auto& e : ds["shards"]) {
    if (!e.is_object() || !e.contains("manifest") || !e["manifest"].is_string() || !e.contains("manifest_sha256"))
      return path + ": malformed /shards entry";
    std::string m;
    if (!read_text((fs::path(dir) / e["manifest"].get<std::string>()).string(), m) || sha256_hex(m) != e["manifest_sha256"])
      return path + ": shard manifest " + e["manifest"].get<std::string>() +
             " changed since the merge; rerun cfgen shards merge";
  }
  return {};
}

}  // namespace

Result<DatasetStatus> verify_dataset(const std::string& dir, const std::string& name_in) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    return Result<DatasetStatus>::failure(detail::make_error(dir, 0, "", "not a directory"));
  std::map<std::string, std::map<int, std::string>> found;  // name -> index -> file
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    std::string n;
    int i = 0;
    if (e.is_regular_file() && parse_manifest_name(e.path().filename().string(), n, i)) found[n][i] = e.path().string();
  }
  std::string name = name_in;
  if (name.empty()) {
    if (found.size() != 1) {
      std::string names;
      for (const auto& [n, _] : found) names += (names.empty() ? "" : ", ") + n;
      return Result<DatasetStatus>::failure(detail::make_error(
          dir, 0, "", found.empty() ? "no shard manifests (*-NNNNN.manifest.json) found"
                                    : "several datasets (" + names + "): choose one with --name"));
    }
    name = found.begin()->first;
  }
  const auto it = found.find(name);
  if (it == found.end())
    return Result<DatasetStatus>::failure(detail::make_error(dir, 0, "", "no shard manifests of dataset \"" + name + "\""));

  // Read every manifest; the layout most shards agree on (ties: the lowest index's) is the dataset's.
  std::map<int, Result<ShardManifest>> read;
  std::map<std::string, std::pair<int, int>> votes;  // layout -> (count, -lowest index)
  for (const auto& [i, file] : it->second) {
    auto m = read_manifest(file);
    if (m && (m->shard_index != i || m->name != name)) {
      m = Result<ShardManifest>::failure(detail::make_error(file, 0, "/shard_index", "manifest names another shard"));
    }
    if (m) {
      auto& v = votes[layout_key(*m)];
      if (v.first == 0) v.second = -i;
      ++v.first;
    }
    read.emplace(i, std::move(m));
  }
  DatasetStatus st;
  st.name = name;
  if (votes.empty()) {
    std::vector<Diagnostic> errors;
    for (auto& [i, m] : read)
      for (const auto& d : m.diagnostics()) errors.push_back(d);
    errors.push_back(detail::make_error(dir, 0, "", "no readable shard manifest of dataset \"" + name + "\""));
    return errors;
  }
  const auto best = std::max_element(votes.begin(), votes.end(),
                                     [](const auto& a, const auto& b) { return a.second < b.second; });
  const std::string layout = best->first;
  const ShardManifest* ref = nullptr;
  for (auto& [i, m] : read)
    if (m && layout_key(*m) == layout) {
      ref = &*m;
      break;
    }
  st.format = ref->format;
  st.num_shards = ref->num_shards;
  for (int i = 0; i < st.num_shards; ++i) {
    ShardStatus s;
    s.index = i;
    const auto r = read.find(i);
    if (r == read.end()) {
      s.state = ShardStatus::State::kMissing;
      s.detail = "no manifest";
    } else if (!r->second) {
      s.state = ShardStatus::State::kCorrupt;
      s.detail = format_diagnostic(r->second.diagnostics().front());
    } else if (layout_key(*r->second) != layout) {
      s.state = ShardStatus::State::kStale;
      s.detail = "made with other options, inputs or tool version than the other shards";
    } else {
      const auto problems = verify_manifest_files(dir, *r->second);
      if (problems.empty()) {
        s.state = ShardStatus::State::kOk;
        st.manifests.push_back(*r->second);
      } else {
        s.state = ShardStatus::State::kCorrupt;
        for (const auto& p : problems) s.detail += (s.detail.empty() ? "" : "; ") + p;
      }
    }
    st.shards.push_back(s);
  }
  st.dataset_manifest_problem = dataset_manifest_problem(dir, name, st);
  return st;
}

namespace {

// Streams the records of each shard file into `out` in shard order; llava strips the array brackets.
void concat_records(const std::string& dir, const DatasetStatus& st, const std::string& kind, AtomicFile& out,
                    bool json_array) {
  bool first = true;
  if (json_array) out.write("[\n");
  for (const auto& m : st.manifests)
    for (const auto& f : m.files) {
      if (f.kind != kind) continue;
      std::ifstream in((fs::path(dir) / f.path).string(), std::ios::binary);
      std::string line;
      while (std::getline(in, line)) {
        if (json_array) {
          if (line == "[" || line == "]") continue;
          if (!line.empty() && line.back() == ',') line.pop_back();
          out.write(first ? "" : ",\n");
          out.write(line);
        } else {
          out.write(line);
          out.write("\n");
        }
        first = false;
      }
    }
  if (json_array) out.write(first ? "]\n" : "\n]\n");
}

std::string join_prefix(const std::string& prefix, const std::string& p) {
  if (prefix.empty()) return p;
  return (fs::path(prefix) / p).string();
}

}  // namespace

Result<MergeSummary> merge_dataset(const std::string& dir, const MergeOptions& options) {
  auto vs = verify_dataset(dir, options.name);
  if (!vs) return vs.diagnostics();
  MergeSummary out;
  out.status = std::move(vs).value();
  const DatasetStatus& st = out.status;
  // One merger per dataset: "<name>.lock"; stale temporaries of the merged files of dead mergers go.
  std::unique_ptr<OutputLock> lock;
  try {
    lock = std::make_unique<OutputLock>((fs::path(dir) / (st.name + ".lock")).string(),
                                        "the merged files of \"" + st.name + "\" in " + dir);
  } catch (const OutputError& e) {
    return Result<MergeSummary>::failure(detail::make_error(dir, 0, "", e.what()));
  }
  remove_stale_temporaries(dir, [&](const std::string& t) {
    for (const char* ext : {".jsonl", ".llava.json", ".meta.json", ".wids.json", ".dataset.json"})
      if (t == st.name + ext) return true;
    return false;
  });
  if (!st.ok()) {
    std::vector<Diagnostic> errors;
    for (const auto& s : st.shards)
      if (s.state != ShardStatus::State::kOk)
        errors.push_back(detail::make_error(manifest_path(dir, st.name, s.index), 0, "",
                                            std::string(s.state == ShardStatus::State::kMissing ? "missing"
                                                        : s.state == ShardStatus::State::kStale ? "stale"
                                                                                                : "corrupt") +
                                                " shard " + std::to_string(s.index) + ": " + s.detail));
    errors.push_back(detail::make_error(dir, 0, "", "nothing merged; rerun the shards with --array=" +
                                                        array_ranges(st.bad_indices())));
    return errors;
  }
  // Thresholds must agree: a dataset labelled with two threshold sets is not one dataset.
  std::set<std::string> digests, tool_versions;
  for (const auto& m : st.manifests) {
    digests.insert(m.thresholds_digests.begin(), m.thresholds_digests.end());
    tool_versions.insert(m.tuple_tool_versions.begin(), m.tuple_tool_versions.end());
  }
  if (digests.size() > 1)
    return Result<MergeSummary>::failure(detail::make_error(
        dir, 0, "", "shards were labelled with " + std::to_string(digests.size()) +
                        " different thresholds digests; regenerate the tuples with one thresholds file"));
  const ShardManifest& m0 = st.manifests.front();
  const OJson opts = OJson::parse(m0.options_json);
  const std::string base = (fs::path(dir) / st.name).string();

  OJson ds;
  ds["format"] = "cfgen.export.dataset";
  ds["version"] = 2;
  ds["name"] = st.name;
  ds["export_format"] = std::string(format_name(st.format));
  ds["num_shards"] = st.num_shards;
  ds["options"] = opts;
  ds["tool_version"] = m0.tool_version;
  ds["inputs"] = OJson::array();
  for (const auto& in : m0.inputs) ds["inputs"].push_back(OJson{{"path", in.path}, {"bytes", in.bytes}, {"sha256", in.sha256}});
  std::int64_t tuples = 0, scenes = 0, executable = 0, images = 0;
  OJson shards = OJson::array();
  OJson files = OJson::array();
  for (const auto& m : st.manifests) {
    tuples += m.tuples;
    scenes += m.scenes;
    executable += m.executable;
    images += m.images;
    const std::string mp = manifest_path(dir, st.name, m.shard_index);
    FileDigest d;
    hash_file(mp, d);
    shards.push_back(OJson{{"index", m.shard_index}, {"manifest", fs::path(mp).filename().string()},
                           {"manifest_sha256", d.sha256}, {"tuples", m.tuples}, {"scenes", m.scenes}});
    for (const auto& f : m.files)
      if (f.kind != "image") files.push_back(OJson{{"path", f.path}, {"kind", f.kind}, {"records", f.records}});
  }
  out.tuples = tuples;
  ds["counts"] = OJson{{"tuples", tuples}, {"scenes", scenes}, {"executable", executable}, {"images", images}};
  ds["thresholds_digests"] = std::vector<std::string>(digests.begin(), digests.end());
  ds["tuple_tool_versions"] = std::vector<std::string>(tool_versions.begin(), tool_versions.end());
  ds["order"] = "shard index, then input order within a shard";
  ds["shards"] = shards;
  ds["files"] = files;

  // Format-specific indexes first, the dataset manifest last.
  if (st.format == Format::kInternVl) {
    OJson meta;
    const bool tiles = opts["images"]["preprocess"].get<bool>();
    std::string root = opts["images"]["meta_root_set"].get<bool>() ? opts["images"]["meta_root"].get<std::string>()
                       : tiles                                     ? std::string()
                                                                   : opts["images"]["image_root"].get<std::string>();
    if (tiles && !opts["images"]["meta_root_set"].get<bool>()) root = options.root_prefix;
    for (const auto& m : st.manifests)
      for (const auto& f : m.files) {
        if (f.kind != "annotation") continue;
        OJson e;
        e["root"] = root;
        e["annotation"] = join_prefix(options.root_prefix, f.path);
        e["data_augment"] = false;
        e["repeat_time"] = 1;
        e["length"] = f.records;
        if (tiles) e["max_dynamic_patch"] = 1;
        meta[st.name + "-" + shard_number(m.shard_index)] = e;
      }
    write_file_atomic(base + ".meta.json", meta.dump(1) + "\n");
    out.written.push_back(st.name + ".meta.json");
  } else if (st.format == Format::kWebDataset) {
    OJson w;
    w["__kind__"] = "wids-shard-index-v1";
    w["wids_version"] = 1;
    w["name"] = st.name;
    w["shardlist"] = OJson::array();
    for (const auto& m : st.manifests)
      for (const auto& f : m.files)
        if (f.kind == "tar") w["shardlist"].push_back(OJson{{"url", f.path}, {"nsamples", f.records}, {"filesize", f.bytes}});
    write_file_atomic(base + ".wids.json", w.dump(1) + "\n");
    out.written.push_back(st.name + ".wids.json");
  } else if (st.format == Format::kJsonl) {
    AtomicFile f(base + ".jsonl");
    concat_records(dir, st, "tuples", f, false);
    f.commit();
    out.written.push_back(st.name + ".jsonl");
  } else {
    AtomicFile f(base + ".llava.json");
    concat_records(dir, st, "llava", f, true);
    f.commit();
    out.written.push_back(st.name + ".llava.json");
  }
  write_file_atomic(base + ".dataset.json", sealed_json(std::move(ds)));
  out.written.push_back(st.name + ".dataset.json");
  return out;
}

}  // namespace cf::exporting
