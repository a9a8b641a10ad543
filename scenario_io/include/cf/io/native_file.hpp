#pragma once
// Small file helpers shared by the native readers and the CLI.

#include <string>
#include <string_view>

#include "cf/base/result.hpp"

namespace cf::io {

/// The whole content of a file. Failure (missing file, a directory, unreadable) is one diagnostic naming
/// the path.
cf::Result<std::string> read_text_file(const std::string& path);

/// The value of the top-level "format" member when `text` is a JSON object with a string "format"
/// (e.g. "cfgen.scene", "cfgen.trajectory"); "" otherwise (including for invalid JSON).
std::string detect_native_format(std::string_view text);

}  // namespace cf::io
