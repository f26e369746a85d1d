#pragma once
// Window-based avoidance decisions of a ground robot (issue 8): the disparity
// image is split into 3 or 5 vertical windows over a band of rows, and one of
// three methods turns the windows' statistics into a decision (forward, left,
// right, turn_around) and a steering angle.
//
// Window geometry: n windows side by side over the full width; the centre one
// is centre_ratio times as wide as each side window (1 = equal widths). Column
// edges are rounded to whole pixels (edge k = round(W * cumulative width /
// total width)), so the windows tile the image exactly. Rows: the band
// [round(band_top H), round(band_bottom H)) — put band_bottom above the floor
// near the robot, whose disparity is large in every window.
//
// Statistics per window, over the band's pixels (pixels = all of them, valid or
// not): valid = valid disparity (disparity_validity.hpp: 0 <= d <= width; NaN,
// inf, negative and larger values are not); missing = pixels - valid; near =
// valid pixels with d > threshold_px (strictly above: d == T is not near); mean
// = mean valid disparity (undefined without valid pixels); near_rate = near /
// pixels; blocked_score = (near + missing_weight missing) / pixels.
//
// Blind windows (the safety rule, the same for every method): a window is blind
// when fewer than min_valid_fraction (default 0.5: most of it must be seen; at
// exactly the fraction it is sighted) of its pixels, and always when none, hold
// a valid disparity. Missing disparity is no evidence of free space, so a blind
// window is blocked in every method and is never a steering target, whatever
// near_rate or blocked_score say; a blind band (no valid disparity anywhere, or
// too little in every window) is turn_around in every method.
//
// Methods (only sighted windows, i.e. not blind, are free or steering targets):
//   mean       steer to the sighted window with the smallest mean disparity (farthest).
//   threshold  the centre is clear when it is sighted and its near_rate < rate
//              (at rate it is not); then forward, else steer to the side (the
//              sighted windows left of the centre pooled against those right of
//              it) with the lower mean valid disparity, to that side's sighted
//              window with the smallest mean.
//   multi_threshold  each window is blocked when blind or blocked_score >= rate,
//              so a missing pixel weighs missing_weight (default 30 %) of a near
//              one; forward when the centre is free, else the free window with
//              the lowest score; turn_around when every window is blocked.
// Ties go to the window nearer the centre, then to the left. When no window
// qualifies (every window blind; for threshold: no sighted window on either
// side) the decision is turn_around.
//
// Rates are ratios of pixel counts; a rate within kRateTolerance of `rate`
// counts as equal to it, so that the rounding of 0.3 x missing cannot move an
// exact tie to either side.
//
// Steering angle: atan((u - cx) / fx) at the chosen window's centre column u =
// (x0 + x1 - 1) / 2 (pixel centres), radians, positive to the right (camera x);
// undefined for turn_around.
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/option_binding.hpp"
#include "stereo/range.hpp"

namespace noctua::detect {

inline constexpr double kRateTolerance = 1e-9;

struct AvoidanceOptions {
  std::string method = "threshold";  // mean | threshold | multi_threshold
  int windows = 3;                   // 3 or 5 vertical windows
  double centre_ratio = 1.0;         // centre window width / side window width
  double band_top = 0.0;             // first row of the band, fraction of the height
  double band_bottom = 1.0;          // end of the band (exclusive), fraction of the height
  double threshold_px = 20.0;        // T: a valid pixel with d > T is near (disparity px of the image's level)
  double rate = 0.1;                 // r: share of a window's pixels that blocks it
  double missing_weight = 0.3;       // multi_threshold: a missing pixel counts this much of a near one
  double min_valid_fraction = 0.5;   // share of a window's pixels with valid disparity below which it is blind

  template <class V>
  void visit(V& v) {
    v("method", method, Meta("Decision method").one_of({"mean", "threshold", "multi_threshold"}));
    v("windows", windows, Meta("Number of vertical windows (3 or 5)").range(3, 5));
    v("centre_ratio", centre_ratio, Meta("Width of the centre window over that of a side window").range(0.25, 8));
    v("band_top", band_top, Meta("Top of the row band the windows cover, fraction of the image height").range(0, 1));
    v("band_bottom", band_bottom,
      Meta("Bottom (exclusive) of the row band, fraction of the image height; keep the near floor out").range(0, 1));
    v("threshold_px", threshold_px, Meta("T: valid pixels with disparity above this are near").in("px").min(0));
    v("rate", rate, Meta("r: share of a window's pixels (near, or weighted near + missing) that blocks it").range(0, 1));
    v("missing_weight", missing_weight,
      Meta("multi_threshold: weight of a pixel without disparity relative to a near pixel").range(0, 1));
    v("min_valid_fraction", min_valid_fraction,
      Meta("A window with valid disparity on fewer of its pixels is blind: blocked, never a steering target")
          .range(0.01, 1));
  }
  // Every violation "<prefix><key> = <value>: <why>": windows 3 or 5, band_top <
  // band_bottom, rate > 0, min_valid_fraction > 0, and the numeric ranges above.
  std::vector<std::string> violations(const std::string& prefix = "avoid.") const;
};

enum class Decision { forward, left, right, turn_around };
const char* decision_name(Decision d);

// Column and row extents of the windows on an image of `size`, left to right.
// Throws a usage Error "avoid: <source>: avoid.<key> = <value>: ..." when a
// window or the band would be less than one pixel on this image.
std::vector<cv::Rect> window_layout(cv::Size size, const AvoidanceOptions& options, const std::string& source);

struct WindowStats {
  cv::Rect rect;                // the window's pixels
  double centre_u = 0;          // centre column, pixels
  size_t pixels = 0, valid = 0, missing = 0, near = 0;
  std::optional<double> mean;   // mean valid disparity, px; none without valid pixels
  double near_rate = 0;         // near / pixels
  double blocked_score = 0;     // (near + missing_weight missing) / pixels
  bool blind = false;           // valid < min_valid_fraction pixels (or none): see above
  // blind, or else multi_threshold: blocked_score >= rate; the other methods:
  // near_rate >= rate (what threshold tests on the centre; for mean only reported).
  bool blocked = false;
};

struct AvoidanceResult {
  Decision decision = Decision::turn_around;
  int window = -1;                         // chosen window, -1 for turn_around
  std::optional<double> steer_angle_rad;   // none for turn_around
  std::vector<WindowStats> windows;        // left to right
};

// `disparity`: CV_32FC1 in pixels of its own level; invalid values (NaN, inf,
// negative, wider than the image) count as missing.
// `geometry`: its camera model (fx, cx for the angle). Throws a usage Error on
// a wrong type, invalid options or a layout that does not fit (see above).
AvoidanceResult decide_avoidance(const cv::Mat& disparity, const stereo::StereoGeometry& geometry,
                                 const AvoidanceOptions& options, const std::string& source);

// Draws the windows (red when blocked, green when free, thick for the chosen
// one), the decision's arrow and its name onto `rgb` (CV_8UC3, the disparity's
// size or larger: rows beyond it, such as a legend strip, stay untouched).
void draw_avoidance(cv::Mat& rgb, const AvoidanceResult& result);

}  // namespace noctua::detect
