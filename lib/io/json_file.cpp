#include "io/json_file.hpp"

#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace noctua::io {

nlohmann::json read_json_file(const std::string& path) {
  std::string text;
  try {
    text = read_text_file(path);
  } catch (const Error& e) {
    throw Error(ExitCode::kUsage, e.what());
  }
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    // parse_error, and out_of_range for a number such as 1e999 (no double holds it).
    // nlohmann's message starts with "[json.exception.parse_error.101] parse error at ...".
    std::string m = e.what();
    auto pos = m.find("] ");
    throw_usage("", path, "", "", "invalid JSON: " + (pos == std::string::npos ? m : m.substr(pos + 2)));
  }
}

void write_json_atomic(const std::string& path, const nlohmann::json& j) {
  write_text_atomic(path, j.dump(2) + "\n");
}

}  // namespace noctua::io
