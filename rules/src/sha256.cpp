// The thresholds digest uses the shared SHA-256 of cf_base.
#include "cf/base/sha256.hpp"
#include "cf/rules/serialize.hpp"

namespace cf::rules {

std::string sha256_hex(const std::string& bytes) { return cf::sha256_hex(bytes); }

}  // namespace cf::rules
