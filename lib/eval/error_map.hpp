#pragma once
// A colour picture of where an estimate is right, wrong or missing, for looking
// at a frame's scores. Inputs follow the conventions of disparity_metrics.hpp
// (CV_32FC1 disparities, non-finite = invalid, CV_8UC1 mask, nonzero = evaluate).
#include <opencv2/core.hpp>

namespace noctua::eval {

// Colours of render_error_map(), BGR. For an evaluated pixel (gt finite and mask
// empty or nonzero) with a valid estimate and err = |est - gt|:
//   err <= T : green, (0, g, 0) with g = round(255 - 155 * err / T), so 255 at
//              err = 0 down to 100 at err = T (brighter = more accurate);
//   err >  T : kErrorMapBad (pure red).
// An evaluated pixel whose estimate is non-finite: kErrorMapInvalid (pure blue).
// A pixel that is not evaluated (no ground truth, or masked out):
// kErrorMapNotEvaluated (black).
inline const cv::Vec3b kErrorMapBad{0, 0, 255};
inline const cv::Vec3b kErrorMapInvalid{255, 0, 0};
inline const cv::Vec3b kErrorMapNotEvaluated{0, 0, 0};
inline const cv::Vec3b kErrorMapLegendBackground{48, 48, 48};

// Height in pixels of the legend strip that render_error_map() appends below an
// image `width` pixels wide. The legend's four entries ("|err| <= T px",
// "bad > T px", "no estimate", "not evaluated", each after a colour swatch) flow
// left to right and wrap onto further lines when the image is too narrow, so the
// height grows for narrow images. An entry wider than the image is clipped.
int error_map_legend_height(int width, double bad_threshold);

// Returns a CV_8UC3 BGR image of est.cols x (est.rows + error_map_legend_height())
// pixels: rows [0, est.rows) are the per-pixel colours above, the rows below are
// the legend (background kErrorMapLegendBackground, white text naming the
// threshold formatted by threshold_key(), e.g. "bad > 2.0 px").
//
// Throws noctua::Error (kUsage) on bad input (see check_disparity_inputs() in
// disparity_metrics.hpp) or when bad_threshold is not finite and > 0. An empty
// evaluated set is allowed here (the picture part is then all black).
cv::Mat render_error_map(const cv::Mat& est, const cv::Mat& gt, const cv::Mat& mask,
                         double bad_threshold);

}  // namespace noctua::eval
