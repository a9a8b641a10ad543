#pragma once
// Expands command-line inputs: files are taken as given, directories recursively for files ending in one
// of `extensions`, sorted by path so that every run sees the same order.
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace cf::cli {

struct ExpandedInputs {
  std::vector<std::string> files;
  std::vector<std::string> missing;  ///< arguments that name nothing
};

inline bool has_extension(const std::string& name, const std::vector<std::string>& exts) {
  for (const auto& e : exts)
    if (name.size() >= e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0) return true;
  return false;
}

/// Files found in directories whose names end in one of `excluded` are left out (e.g. shared map documents,
/// `*.map.json`, among scene files); files given by name are always taken.
inline ExpandedInputs expand_inputs(const std::vector<std::string>& args, const std::vector<std::string>& extensions,
                                    const std::vector<std::string>& excluded = {}) {
  namespace fs = std::filesystem;
  ExpandedInputs out;
  for (const auto& a : args) {
    std::error_code ec;
    if (fs::is_directory(a, ec)) {
      std::vector<std::string> found;
      for (auto it = fs::recursive_directory_iterator(a, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
        if (it->is_regular_file() && has_extension(it->path().filename().string(), extensions) &&
            !has_extension(it->path().filename().string(), excluded))
          found.push_back(it->path().string());
      std::sort(found.begin(), found.end());
      out.files.insert(out.files.end(), found.begin(), found.end());
    } else if (fs::is_regular_file(a, ec)) {
      out.files.push_back(a);
    } else {
      out.missing.push_back(a);
    }
  }
  return out;
}

}  // namespace cf::cli
