#pragma once
// noctua-evaluate --report: gathers what a run directory holds (the layout of
// docs/pipeline.md: run.json, rect/, disp/, filt/, grid/, detect/, eval/) into
// an eval::RunReport. Only file reading and decoding lives here; statistics and
// HTML are lib/eval's. A stage that is absent or unreadable becomes a note in
// the report, never an error: the report describes whatever the run produced.
#include <string>

#include <nlohmann/json.hpp>

#include "eval/run_report.hpp"

namespace noctua::evaluate {

struct ReportSettings {
  eval::RangeBins bins;         // range histogram and accuracy bins
  int worst_frames = 4;         // thumbnails of this many worst frames
  double bad_threshold = 2.0;   // px: the error maps' threshold and the ranking metric bad_<t>
  int thumbnail_width = 320;    // px
};

// `evaluation`: the noctua-evaluate report scored in this invocation, or null to
// read <run_dir>/eval/report.json when it exists.
eval::RunReport gather_run_report(const std::string& run_dir, const nlohmann::json& evaluation,
                                  const ReportSettings& settings);

}  // namespace noctua::evaluate
