#pragma once
// The provenance block of a sidecar: tool, version, git revision, effective
// options and their hash, inputs with sha256, start time and duration.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/tool.hpp"

namespace noctua::app {

// Fields that legitimately differ between two identical runs (timings), so tests
// and users comparing sidecars know what to ignore. In reproducible mode
// (app/reproducible.hpp, SOURCE_DATE_EPOCH) "started" is fixed and the others are
// left out, so the files are byte-identical instead.
inline const std::vector<std::string> kTimingKeys = {"started",   "seconds",       "timings",
                                                     "insert_ms", "update_ms",     "vegetation_ms",
                                                     "ms_total",  "ms_per_frame",  "insert_ms_total",
                                                     "insert_ms_per_frame", "update_ms_total",
                                                     "update_ms_per_frame"};

// `options` is the output-affecting configuration the hash was computed from.
// `started` and `seconds` follow the reproducible mode (app::started_stamp,
// app::put_measured): with SOURCE_DATE_EPOCH set, started is that time and
// seconds is left out.
nlohmann::json provenance(const Tool& tool, const nlohmann::json& options, const std::string& options_hash,
                          const std::vector<std::string>& inputs, const std::string& started,
                          double seconds);

}  // namespace noctua::app
