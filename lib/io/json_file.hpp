#pragma once
#include <nlohmann/json.hpp>
#include <string>

namespace noctua::io {
// Parses a JSON file; a missing or malformed file throws an Error naming the file
// (usage error: JSON files are configs, manifests and sidecars the user supplies).
nlohmann::json read_json_file(const std::string& path);
// Pretty-printed (2 spaces), atomic.
void write_json_atomic(const std::string& path, const nlohmann::json& j);
}  // namespace noctua::io
