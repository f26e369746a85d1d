#pragma once
// The two plots of noctua-rig as SVG documents (see viz/svg_plot.hpp):
//  - range accuracy: dz over depth per pair, drawn over the pair's range field
//    within the ranges.* sweep, with the requirement (max_dz_m line and the
//    max_dz_percent % of Z slope, dashed);
//  - stopping distance over speed, one curve per slope, with a line at each
//    pair's detection range (a speed is safe for a pair while its curve stays below).
#include <string>

#include "rig/rig_analysis.hpp"

namespace noctua::rig {

std::string range_accuracy_svg(const RigAnalysis& a);
std::string stopping_distance_svg(const RigAnalysis& a);

}  // namespace noctua::rig
