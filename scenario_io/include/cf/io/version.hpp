#pragma once

namespace cf::io {
/// Version of the native scene format (`cfgen.scene`) this build reads and writes.
int native_scene_format_version();
}  // namespace cf::io
