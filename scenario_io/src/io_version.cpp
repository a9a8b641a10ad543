// Format versions written and accepted by cf_io.
#include "cf/io/version.hpp"

namespace cf::io {
int native_scene_format_version() { return 1; }
}  // namespace cf::io
