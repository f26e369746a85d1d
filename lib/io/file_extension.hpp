#pragma once
// A path's extension, lower-cased, with its dot (".png" for "dir/A.PNG"; "" for none).
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string>

namespace noctua::io {

inline std::string lower_ext(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e;
}

}  // namespace noctua::io
