#pragma once
// A human-readable strip of one frame: left image (stretched between the 1st and
// 99th percentiles of the pixels that see a surface), ground-truth disparity (Turbo colour map from 0 to
// the frame's maximum, no surface black), surface ids (one colour per surface, sky
// black) and the non-occlusion mask, each panel scaled to `panel_width` pixels.
// A raw rig's strip (no disparity): left image | right image | left depth (Turbo,
// min to max) | non-occlusion mask.
#include <opencv2/core.hpp>

#include "synth/elevation_map.hpp"
#include "synth/frame.hpp"

namespace noctua::synth {

cv::Mat preview_strip(const RigFrame& f, int panel_width);  // CV_8UC3, RGB

// The ground-truth grid: elevation (Turbo, min to max; NaN black) | classes
// (ground grey, positive obstacle red, negative obstacle blue, sparse vegetation
// green, unknown black), world x to the right and y up, one pixel per cell (scaling
// would blur away one-cell step edges).
cv::Mat map_preview(const ElevationMap& m);

}  // namespace noctua::synth
