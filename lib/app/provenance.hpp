#pragma once
// The provenance block of a sidecar: tool, version, git revision, effective
// options and their hash, inputs with sha256, start time and duration.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/tool.hpp"

namespace noctua::app {

// Fields that legitimately differ between two identical runs (timings), so tests
// and users comparing sidecars know what to ignore.
inline const std::vector<std::string> kTimingKeys = {"started", "seconds", "timings"};

// `options` is the output-affecting configuration the hash was computed from.
nlohmann::json provenance(const Tool& tool, const nlohmann::json& options, const std::string& options_hash,
                          const std::vector<std::string>& inputs, const std::string& started,
                          double seconds);

}  // namespace noctua::app
