#pragma once
// Reproducible mode, after reproducible-builds.org's SOURCE_DATE_EPOCH: when the
// environment sets SOURCE_DATE_EPOCH (seconds since 1970-01-01 UTC), two runs of
// the same tools on the same inputs write byte-identical outputs and sidecars,
// whether they ran on one machine, as GNU parallel shards or as a Slurm job array.
// Then provenance.started is that time instead of the clock, and every measured
// duration (provenance.seconds, "timings", per-step "seconds" and "*_ms") is left
// out of the files. Logs (--log-json, stderr) keep their clock times: they are
// not outputs. Unset or empty: the normal mode, with measured times.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace noctua::app {

// SOURCE_DATE_EPOCH as read from `value` (the variable's text, nullptr when unset).
// nullopt when unset or empty; throws a usage Error
// "SOURCE_DATE_EPOCH = <value>: expected ..." when it is not a decimal integer >= 0.
std::optional<long long> parse_source_date_epoch(const char* value);

// The process's SOURCE_DATE_EPOCH (read once; throws like parse_source_date_epoch).
std::optional<long long> source_date_epoch();
inline bool reproducible() { return source_date_epoch().has_value(); }

// ISO-8601 UTC ("1970-01-01T00:00:00Z") of `epoch_seconds`.
std::string iso8601_utc(long long epoch_seconds);

// The "started" stamp of an output: SOURCE_DATE_EPOCH when set, `clock_now` otherwise.
std::string started_stamp(const std::string& clock_now);

// j[key] = value, unless reproducible(): for measured durations only.
void put_measured(nlohmann::json& j, const std::string& key, nlohmann::json value);

}  // namespace noctua::app
