#include "io/json_file.hpp"

#include <iostream>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/input_file.hpp"

namespace noctua::io {
namespace {

// nlohmann parses iteratively, but dump(), the destructor of older releases and
// our own flatten_json recurse once per level: the depth is bounded before any of
// them runs. Brackets inside strings do not count.
void check_depth(const std::string& text, const std::string& source) {
  int depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth)
        throw_usage("", source, "", "", "invalid JSON: nested deeper than " + std::to_string(kMaxJsonDepth) +
                                            " levels at byte " + std::to_string(i));
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

}  // namespace

nlohmann::json parse_json(const std::string& text, const std::string& source) {
  if (text.size() > kMaxJsonBytes)
    throw_usage("", source, "", "", "invalid JSON: " + std::to_string(text.size()) + " bytes exceed the " +
                                        std::to_string(kMaxJsonBytes >> 20) + " MiB limit");
  check_depth(text, source);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    // "[json.exception.parse_error.101] parse error at ...", or out_of_range.406 for 1e999.
    std::string m = e.what();
    auto pos = m.find("] ");
    throw_usage("", source, "", "", "invalid JSON: " + shorten_value(pos == std::string::npos ? m : m.substr(pos + 2)));
  }
}

// Standard input, read up to one byte past the limit: a pipe from --print-config
// is a documented use, and `< /dev/zero` must end at the limit, not at the OOM killer.
std::string read_stdin_bounded(const std::string& path) {
  std::string text;
  char buf[1 << 16];
  while (text.size() <= kMaxJsonBytes && std::cin.read(buf, sizeof buf).gcount() > 0)
    text.append(buf, static_cast<size_t>(std::cin.gcount()));
  if (text.size() > kMaxJsonBytes)
    throw_usage("", path, "", "", "more than " + std::to_string(kMaxJsonBytes >> 20) +
                                      " MiB: JSON inputs are limited to " + std::to_string(kMaxJsonBytes >> 20) + " MiB");
  return text;
}

nlohmann::json read_json_file(const std::string& path) {
  if (path == "/dev/stdin") return parse_json(read_stdin_bounded(path), path);
  std::string text;
  try {
    const uint64_t size = check_input_file(path);
    if (size > kMaxJsonBytes)
      throw_usage("", path, "", "", std::to_string(size) + " bytes: JSON inputs are limited to " +
                                        std::to_string(kMaxJsonBytes >> 20) + " MiB");
    text = read_text_file(path);
  } catch (const Error& e) {
    throw Error(ExitCode::kUsage, e.what());
  }
  return parse_json(text, path);
}

void write_json_atomic(const std::string& path, const nlohmann::json& j) {
  write_text_atomic(path, j.dump(2) + "\n");
}

}  // namespace noctua::io
