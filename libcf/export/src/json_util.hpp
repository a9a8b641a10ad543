#pragma once
// Private: JSON helpers shared by the exporter and the manifest code (nlohmann stays out of public headers).

#include <nlohmann/json.hpp>
#include <string>

#include "cf/base/diagnostic.hpp"
#include "cf/export/exporter.hpp"

namespace cf::exporting::detail {

using OJson = nlohmann::ordered_json;

/// Compact dump, UTF-8 errors replaced (inputs are validated UTF-8 by the parser anyway).
inline std::string dump(const OJson& j) { return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace); }

/// The options that shape the output (what a rerun must match to reuse a shard).
inline OJson options_object(const ExportOptions& o) {
  OJson j;
  j["format"] = std::string(format_name(o.format));
  j["name"] = o.name;
  j["num_shards"] = o.shards.num_shards;
  OJson im;
  im["channel"] = o.images.channel;
  im["frames"] = o.images.frames;
  im["frame_step_us"] = o.images.frame_step_us;
  im["tolerance_us"] = o.images.tolerance_us;
  im["image_root"] = o.images.image_root;
  im["preprocess"] = o.images.preprocess;
  im["jpeg_quality"] = o.images.jpeg_quality;
  im["meta_root"] = o.images.meta_root;
  im["meta_root_set"] = o.images.meta_root_set;
  j["images"] = im;
  if (o.format == Format::kWebDataset) {
    j["wds_shard_bytes"] = o.wds_shard_bytes;
    j["wds_embed_images"] = o.wds_embed_images;
  }
  return j;
}

inline Diagnostic make_error(const std::string& file, int line, const std::string& field, const std::string& msg) {
  Diagnostic d;
  d.file = file;
  d.line = line;
  d.field = field;
  d.message = msg;
  return d;
}

}  // namespace cf::exporting::detail
