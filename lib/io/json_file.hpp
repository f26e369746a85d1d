#pragma once
// Every JSON document Noctua reads (configs, manifests, sidecars, boxes, rigs,
// calibrations, journals) goes through parse_json, and every JSON file through
// read_json_file, so that one place bounds what a hostile or corrupt file can do:
//   - size:  a file over kMaxJsonBytes (64 MiB) is refused from its stat(2) size,
//            before it is read;
//   - depth: arrays/objects nested deeper than kMaxJsonDepth (200) are refused by
//            a bracket pre-scan before the parser (or a later dump / destructor /
//            flatten, all recursive) sees them;
//   - kind:  only regular files are opened (a FIFO or /dev/zero is a usage error),
//            except "/dev/stdin": standard input, read up to the size limit;
//   - numbers out of double range (1e999) and every other library exception are
//            a usage Error naming the file, never a raw nlohmann exception.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace noctua::io {

inline constexpr uint64_t kMaxJsonBytes = uint64_t{64} << 20;
inline constexpr int kMaxJsonDepth = 200;

// Parses `text`; throws a usage Error "<source>: invalid JSON: <why>" (why cut to a
// few hundred characters) when it is malformed, too deep or too large.
nlohmann::json parse_json(const std::string& text, const std::string& source);

// Parses a JSON file; a missing, non-regular, oversized or malformed file throws
// a usage Error naming the file (JSON files are configs, manifests and sidecars the
// user supplies).
nlohmann::json read_json_file(const std::string& path);
// Pretty-printed (2 spaces), atomic.
void write_json_atomic(const std::string& path, const nlohmann::json& j);
}  // namespace noctua::io
