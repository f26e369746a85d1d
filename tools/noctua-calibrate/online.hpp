#pragma once
// noctua-calibrate --online.input raw|rectified: decalibration detection and online
// re-calibration of a stereo rig over a sequence (lib/calib/decalibration.hpp).
#include "app/tool.hpp"

namespace noctua::calibrate_tool {

// Declares online.*, online.fit.* and residual.* (once, for CLI and config).
void declare_online(app::Tool& tool);
bool online_requested(const OptionSet& o);
// The run: reads the sequence and the calibration, writes --out (the updated
// calibration) and <stem>.online.json (per-frame report); returns the exit code.
int run_online(app::Tool& tool);
// <stem of out>.online.json: the per-frame report beside the calibration.
std::string online_report_path(const std::string& out);

}  // namespace noctua::calibrate_tool
