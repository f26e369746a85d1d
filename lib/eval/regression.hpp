#pragma once
// Metric regression: compares the scores of a run against a versioned baseline
// with one-sided tolerances. Getting better never fails; getting worse by more
// than the tolerance does. Pure: the caller reads both JSON files and decides
// what to print and which exit code to use.
//
// Both documents have the shape written by the evaluation tool:
//   {"aggregate": {"<metric>": number|null, ...},
//    "frames": [{"id": "<frame id>", "metrics": {"<metric>": number|null, ...}}, ...]}
// with metric keys as in disparity_metrics.hpp (e.g. "bad_2.0", "d1_all",
// "density"). "frames" is optional.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace noctua::eval {

// Largest allowed worsening of one aggregate metric, in the metric's own unit
// (percentage points for rates such as "bad_2.0", pixels for "avgerr").
struct Tolerance {
  std::string metric;
  double value = 0.0;  // >= 0, finite
};

// Parses specs of the form "<metric>=<value>", e.g. "bad_2.0=0.1" or
// "density=0.5". Whitespace is not allowed. Throws noctua::Error (kUsage) naming
// the spec when it has no '=', an empty metric, a value that is not a number or
// is negative or not finite, or a metric named twice.
std::vector<Tolerance> parse_tolerances(const std::vector<std::string>& specs);

struct RegressionResult {
  bool passed = false;                // failures.empty()
  std::vector<std::string> failures;  // one line per reason to fail
  // Human-readable report, one line per compared metric ("... ok" or
  // "... WORSE"), per-frame notes and skipped keys, in a stable order.
  std::vector<std::string> lines;
};

// Compares `current` against `baseline` (named `baseline_name` in messages).
//
// Which aggregate metrics are checked:
//   - If `tolerances` is non-empty: exactly the metrics it names, each with its
//     own tolerance. A named metric missing from either "aggregate" is a failure.
//   - If `tolerances` is empty: every key present in both "aggregate" objects,
//     with tolerance 0, except count keys (is_count_metric(): "n_frames",
//     "n_valid", ...), which are listed as skipped. Keys present in only one
//     document are listed in `lines`, not failures. No key in common is a failure.
// A checked metric is worse when
//     lower_is_better(metric) ? current > baseline + tol : current < baseline - tol.
// A checked metric whose value is null or not a number in either document is a
// failure (undefined scores are never silently accepted).
//
// Frames: when both documents have "frames", the sets of frame ids must be
// equal (a frame missing from, or added to, the current run is a failure, since
// the aggregates would then not describe the same data). For each checked
// metric, frames that are worse than their baseline by more than the tolerance
// are listed in `lines` for diagnosis; they do not fail the check by themselves.
//
// Throws noctua::Error (kRuntime) when a document is not an object, has no
// "aggregate" object, or has a malformed "frames" entry (no string "id" or no
// "metrics" object, or a repeated id).
RegressionResult check_regression(const nlohmann::json& current, const nlohmann::json& baseline,
                                  const std::vector<Tolerance>& tolerances,
                                  const std::string& baseline_name);

}  // namespace noctua::eval
