#pragma once
// The native scene format `cfgen.scene` version 1 (docs/scene-format.md, schemas/scene.schema.json):
// reader with full diagnostics and a deterministic writer.

#include <map>
#include <string>
#include <string_view>

#include "cf/base/result.hpp"
#include "cf/scene/scene.hpp"

namespace cf::io {

/// Most diagnostics reported for one file; further problems are summarised in one trailing note.
inline constexpr std::size_t kMaxDiagnosticsPerFile = 50;

/// Reads a `cfgen.scene` JSON document.
///
/// `file_name` is only used to label diagnostics. On success the scene is complete: every defaulted field
/// is filled, id-keyed collections are sorted by id (`cf::scene::sort_by_id`), polygon rings are oriented
/// (outer counter-clockwise, holes clockwise), yaw angles outside (-pi, pi] are wrapped, and agents given
/// by a current `state` carry an explicit constant-velocity prediction 0..4 s at 0.1 s (`predicted` true).
/// On failure the result holds EVERY problem found (up to kMaxDiagnosticsPerFile errors, then a note), each
/// `file:line:column` with the JSON pointer of the offending value, sorted by position; never a partial
/// scene. Problems detected: JSON syntax errors, wrong types, missing required and unknown keys, unknown
/// enum values, non-finite numbers, non-positive sizes, non-increasing timestamps, degenerate or
/// self-intersecting polygons, duplicate ids, and references to unknown lanes or signals.
cf::Result<cf::scene::Scene> read_scene_json(std::string_view text, const std::string& file_name);

/// Reads a `cfgen.scene` file (see read_scene_json); a missing or unreadable file is one diagnostic.
cf::Result<cf::scene::Scene> read_scene_file(const std::string& path);

/// Writes a scene as a `cfgen.scene` version 1 document: fixed key order (the order of
/// docs/scene-format.md), shortest round-trip numbers, two-space indentation with points and poses on one
/// line, a trailing newline. Deterministic: equal scenes give identical bytes. Optional fields that are
/// absent are omitted; defaulted fields are written. Agents are always written with a `trajectory`.
/// read_scene_json(write_scene_json(s)) reproduces `s` exactly when `s` was itself read by
/// read_scene_json (sorted, oriented, wrapped).
std::string write_scene_json(const cf::scene::Scene& scene);

/// The object keys the reader accepts, per object type: type name (as in the schema's `$defs`, "Scene"
/// for the document root) -> key -> required. The reader validates against this table; the schema tests
/// check that schemas/scene.schema.json agrees with it.
const std::map<std::string, std::map<std::string, bool>>& native_scene_key_table();

}  // namespace cf::io
