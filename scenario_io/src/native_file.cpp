#include "cf/io/native_file.hpp"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace cf::io {

cf::Result<std::string> read_text_file(const std::string& path) {
  Diagnostic d;
  d.file = path;
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    d.message = "cannot open file: no such file";
    return cf::Result<std::string>::failure(d);
  }
  if (std::filesystem::is_directory(status)) {
    d.message = "cannot open file: it is a directory";
    return cf::Result<std::string>::failure(d);
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  if (in) ss << in.rdbuf();
  if (!in || in.bad()) {
    d.message = "cannot read file";
    return cf::Result<std::string>::failure(d);
  }
  return ss.str();
}

std::string detect_native_format(std::string_view text) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return "";
  const auto it = j.find("format");
  if (it == j.end() || !it->is_string()) return "";
  return it->get<std::string>();
}

}  // namespace cf::io
