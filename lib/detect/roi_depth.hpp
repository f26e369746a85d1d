#pragma once
// Depth of detector boxes (issue 8 "ROI depth"): for each box of an object
// detector, the median and mean of the valid disparity inside it, converted to
// depth with the camera model (Z = fx B / (d + doffs)), and whether the box
// lies in the robot's path.
//
// Box file format (any detector's output, converted): one JSON object
//   {"frames": {"<frame id>": [{"label": "person", "score": 0.87,
//                               "box": [x0, y0, x1, y1]}, ...], ...}}
// with box corners in pixels of the full-resolution (level 0) left rectified
// image, edge coordinates (pixel column c spans [c, c + 1)), x0 < x1, y0 < y1.
// label (string) and score (number) are optional; no other keys are allowed.
// A frame missing from "frames" has no boxes.
//
// Pixels of a box: those of the disparity (level L) whose centre (c + 0.5,
// r + 0.5) 2^L lies in [x0, x1) x [y0, y1). Boxes are clipped to the image (in
// double, before any integer conversion: a box of [0, 0, 3e9, 3e9] or +-1e300
// covers the whole image or nothing, as its clipped extent says). Valid: as
// disparity_validity.hpp (0 <= d <= width) with d + doffs > 0.
//
// In the path:
//   corridor        the box's lateral extent at its median depth, X = (x - cx) Z / fx
//                   for its left and right edges, overlaps the corridor
//                   |X| <= corridor_width_m / 2 straight ahead of the camera;
//                   unknown without valid disparity.
//   centre_window   the box's pixel columns overlap the avoidance centre window.
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/option_binding.hpp"
#include "stereo/range.hpp"

namespace noctua::detect {

struct DetectorBox {
  std::string label;
  std::optional<double> score;
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // level-0 edge coordinates, pixels
};

// Every frame's boxes of a box file (format above). Throws a usage Error
// "<source>: frames.<id>[k].box = <value>: <why>" naming the first bad entry.
std::map<std::string, std::vector<DetectorBox>> boxes_from_json(const nlohmann::json& j, const std::string& source);

struct RoiDepthOptions {
  std::string path = "corridor";   // corridor | centre_window
  double corridor_width_m = 0.8;   // width of the straight corridor ahead (corridor)

  template <class V>
  void visit(V& v) {
    v("path", path, Meta("What counts as the path: a corridor of corridor_width_m ahead, or the avoidance centre "
                         "window").one_of({"corridor", "centre_window"}));
    v("corridor_width_m", corridor_width_m, Meta("Width of the corridor straight ahead of the camera").in("m")
                                                .range(0.01, 100));
  }
  // "<prefix><key> = <value>: <why>" for each violation.
  std::vector<std::string> violations(const std::string& prefix = "roi.") const;
};

struct BoxDepth {
  DetectorBox box;
  cv::Rect pixels_rect;    // the box's pixels on the disparity (may be empty)
  size_t pixels = 0, valid = 0;
  std::optional<double> median_disparity, mean_disparity;  // px
  std::optional<double> median_depth_m, mean_depth_m;      // Z of the median / mean disparity
  std::optional<double> lateral_min_m, lateral_max_m;      // X of the clipped box's edges at the median depth
  std::optional<bool> in_path;                             // none when unknown
};

// `disparity`: CV_32FC1 at pyramid `level` (NaN invalid); `geometry` its camera
// model; `centre_window` the avoidance centre window's pixels (centre_window path).
BoxDepth roi_depth(const cv::Mat& disparity, int level, const stereo::StereoGeometry& geometry,
                   const DetectorBox& box, const RoiDepthOptions& options, const cv::Rect& centre_window);

// Draws the boxes (orange in the path, cyan not, grey unknown) with label and
// median depth onto `rgb` (CV_8UC3, at least the disparity's size).
void draw_boxes(cv::Mat& rgb, const std::vector<BoxDepth>& boxes);

}  // namespace noctua::detect
