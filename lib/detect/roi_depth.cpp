#include "detect/roi_depth.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "detect/disparity_validity.hpp"

namespace noctua::detect {

using nlohmann::json;

namespace {

[[noreturn]] void bad(const std::string& source, const std::string& key, const json& value, const std::string& why) {
  throw_usage("roi", source, key, value.is_null() ? "missing" : value.dump(), why);
}

DetectorBox box_from_json(const json& e, const std::string& source, const std::string& key) {
  if (!e.is_object()) bad(source, key, e, "expected {\"label\", \"score\", \"box\": [x0, y0, x1, y1]}");
  DetectorBox b;
  for (const auto& [k, v] : e.items()) {
    if (k == "label") {
      if (!v.is_string()) bad(source, key + ".label", v, "expected a string");
      b.label = v.get<std::string>();
    } else if (k == "score") {
      if (!v.is_number() || !std::isfinite(v.get<double>())) bad(source, key + ".score", v, "expected a finite number");
      b.score = v.get<double>();
    } else if (k != "box") {
      bad(source, key + "." + k, v, "unknown key (label, score, box)");
    }
  }
  const json box = e.contains("box") ? e["box"] : json();
  bool ok = box.is_array() && box.size() == 4;
  for (size_t i = 0; ok && i < 4; ++i) ok = box[i].is_number() && std::isfinite(box[i].get<double>());
  if (!ok) bad(source, key + ".box", box, "expected [x0, y0, x1, y1], four finite numbers (level-0 pixels)");
  b.x0 = box[0], b.y0 = box[1], b.x1 = box[2], b.y1 = box[3];
  if (!(b.x0 < b.x1 && b.y0 < b.y1)) bad(source, key + ".box", box, "needs x0 < x1 and y0 < y1");
  return b;
}

double median_of(std::vector<float>& v) {
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + long(m), v.end());
  const double hi = v[m];
  if (v.size() % 2) return hi;
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + long(m)));
}

}  // namespace

std::map<std::string, std::vector<DetectorBox>> boxes_from_json(const json& j, const std::string& source) {
  if (!j.is_object()) bad(source, "", j, "a box file is {\"frames\": {\"<id>\": [boxes]}}");
  for (const auto& [k, v] : j.items())
    if (k != "frames") bad(source, k, v, "unknown key (a box file holds only \"frames\")");
  const json frames = j.contains("frames") ? j["frames"] : json();
  if (!frames.is_object()) bad(source, "frames", frames, "expected an object {\"<id>\": [boxes]}");
  std::map<std::string, std::vector<DetectorBox>> out;
  for (const auto& [id, list] : frames.items()) {
    const std::string key = "frames." + id;
    if (!list.is_array()) bad(source, key, list, "expected an array of boxes");
    auto& boxes = out[id];
    for (size_t k = 0; k < list.size(); ++k)
      boxes.push_back(box_from_json(list[k], source, key + "[" + std::to_string(k) + "]"));
  }
  return out;
}

std::vector<std::string> RoiDepthOptions::violations(const std::string& p) const {
  std::vector<std::string> v;
  if (path != "corridor" && path != "centre_window")
    v.push_back(p + "path = " + path + ": must be one of corridor|centre_window");
  if (!(std::isfinite(corridor_width_m) && corridor_width_m > 0)) {
    std::ostringstream s;
    s << p << "corridor_width_m = " << corridor_width_m << ": must be finite and > 0";
    v.push_back(s.str());
  }
  return v;
}

BoxDepth roi_depth(const cv::Mat& disp, int level, const stereo::StereoGeometry& g, const DetectorBox& box,
                   const RoiDepthOptions& o, const cv::Rect& centre_window) {
  if (disp.type() != CV_32FC1) throw_usage("roi", "", "disparity", "", "must be a one-channel float image");
  throw_violations("roi", o.violations());
  BoxDepth r;
  r.box = box;
  const double s = std::ldexp(1.0, -level);  // level-0 pixels -> this level's pixels
  // Edges clipped to the image in double first: a box of 3e9 or 1e300 px would
  // overflow any int conversion (the corners are finite, boxes_from_json checks).
  auto clip = [](double e, int n) { return std::clamp(e, 0.0, double(n)); };
  const double ex0 = clip(box.x0 * s, disp.cols), ex1 = clip(box.x1 * s, disp.cols);
  const double ey0 = clip(box.y0 * s, disp.rows), ey1 = clip(box.y1 * s, disp.rows);
  // Pixel c is inside when e0 <= c + 0.5 < e1, i.e. c >= e0 - 0.5 (first) and c < e1 - 0.5.
  auto first = [](double e) { return int(std::ceil(e - 0.5)); };
  const int c0 = first(ex0), c1 = first(ex1), r0 = first(ey0), r1 = first(ey1);
  if (c1 > c0 && r1 > r0) r.pixels_rect = cv::Rect(c0, r0, c1 - c0, r1 - r0);
  r.pixels = size_t(r.pixels_rect.area());
  std::vector<float> valid;
  valid.reserve(r.pixels);
  double sum = 0;
  for (int y = r.pixels_rect.y; y < r.pixels_rect.y + r.pixels_rect.height; ++y) {
    const float* row = disp.ptr<float>(y);
    for (int x = r.pixels_rect.x; x < r.pixels_rect.x + r.pixels_rect.width; ++x)
      if (valid_disparity(row[x], disp.cols) && row[x] + g.doffs > 0) valid.push_back(row[x]), sum += row[x];
  }
  r.valid = valid.size();
  if (r.valid) {
    r.median_disparity = median_of(valid);
    r.mean_disparity = sum / double(r.valid);
    auto depth = [&](double d) { return g.fx * g.baseline_m / (d + g.doffs); };
    r.median_depth_m = depth(*r.median_disparity);
    r.mean_depth_m = depth(*r.mean_disparity);
    // The clipped box's edges as rays through its left and right pixel edges, at the median depth.
    const double z = *r.median_depth_m;
    r.lateral_min_m = (ex0 - 0.5 - g.cx) * z / g.fx;
    r.lateral_max_m = (ex1 - 0.5 - g.cx) * z / g.fx;
  }
  if (o.path == "centre_window") {
    r.in_path = r.pixels > 0 && c0 < centre_window.x + centre_window.width && c1 > centre_window.x;
  } else if (r.valid) {
    const double half = o.corridor_width_m / 2;
    r.in_path = *r.lateral_min_m <= half && *r.lateral_max_m >= -half;
  }
  return r;
}

void draw_boxes(cv::Mat& rgb, const std::vector<BoxDepth>& boxes) {
  for (const BoxDepth& b : boxes) {
    if (b.pixels_rect.empty()) continue;
    const cv::Scalar colour = !b.in_path ? cv::Scalar(160, 160, 160)
                              : *b.in_path ? cv::Scalar(255, 150, 0) : cv::Scalar(0, 220, 230);
    cv::rectangle(rgb, b.pixels_rect, colour, 2);
    std::ostringstream s;
    s.precision(2);
    s << std::fixed << (b.box.label.empty() ? "box" : b.box.label);
    if (b.median_depth_m) s << " " << *b.median_depth_m << " m";
    const double scale = std::clamp(rgb.cols / 1400.0, 0.25, 0.8);  // as draw_avoidance's text, a little smaller
    const cv::Point at{b.pixels_rect.x + 2, std::max(int(20 * scale), b.pixels_rect.y - 3)};
    cv::putText(rgb, s.str(), at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(rgb, s.str(), at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
  }
}

}  // namespace noctua::detect
