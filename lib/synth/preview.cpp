#include "synth/preview.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "synth/noise.hpp"
#include "synth/world.hpp"

namespace noctua::synth {

namespace {

// Percentiles over the pixels that see a surface: the sky of a thermal image is so
// much colder than the ground that including it would flatten the scene.
cv::Mat stretched(const cv::Mat& img, const cv::Mat& ids) {
  cv::Mat f;
  img.convertTo(f, CV_32F);
  std::vector<float> v;
  for (int y = 0; y < f.rows; ++y)
    for (int x = 0; x < f.cols; ++x)
      if (ids.at<uint16_t>(y, x) != kSkyId) v.push_back(f.at<float>(y, x));
  if (v.empty()) v.assign(f.begin<float>(), f.end<float>());
  std::sort(v.begin(), v.end());
  float lo = v[v.size() / 100], hi = v[v.size() * 99 / 100];
  cv::Mat g;
  f.convertTo(g, CV_8U, hi > lo ? 255.0 / (hi - lo) : 1.0, hi > lo ? -lo * 255.0 / (hi - lo) : 0.0);
  cv::Mat rgb;
  cv::cvtColor(g, rgb, cv::COLOR_GRAY2RGB);
  return rgb;
}

// Turbo from `lo` (or 0 for disparity) to the maximum; NaN black.
cv::Mat turbo(const cv::Mat& d, bool from_min = false) {
  double hi = -1e300, lo = from_min ? 1e300 : 0.0;
  for (auto it = d.begin<float>(); it != d.end<float>(); ++it)
    if (std::isfinite(*it)) hi = std::max(hi, double(*it)), lo = from_min ? std::min(lo, double(*it)) : lo;
  cv::Mat g(d.size(), CV_8U), bgr, rgb;
  for (int y = 0; y < d.rows; ++y)
    for (int x = 0; x < d.cols; ++x) {
      float v = d.at<float>(y, x);
      g.at<uint8_t>(y, x) =
          std::isfinite(v) && hi > lo ? static_cast<uint8_t>(std::clamp((v - lo) / (hi - lo), 0.0, 1.0) * 255) : 0;
    }
  cv::applyColorMap(g, bgr, cv::COLORMAP_TURBO);
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  rgb.setTo(cv::Scalar::all(0), ~(d == d));  // NaN != NaN: no surface
  return rgb;
}

cv::Mat id_colours(const cv::Mat& ids) {
  cv::Mat rgb(ids.size(), CV_8UC3);
  for (int y = 0; y < ids.rows; ++y)
    for (int x = 0; x < ids.cols; ++x) {
      uint16_t id = ids.at<uint16_t>(y, x);
      uint64_t h = mix64(id);
      rgb.at<cv::Vec3b>(y, x) = id == 0 ? cv::Vec3b(0, 0, 0)
                                        : cv::Vec3b(64 + (h & 0xbf), 64 + ((h >> 8) & 0xbf), 64 + ((h >> 16) & 0xbf));
    }
  return rgb;
}

cv::Mat resized(const cv::Mat& p, int width) {
  const int h = std::max(1, static_cast<int>(std::lround(double(width) * p.rows / p.cols)));
  cv::Mat out;
  cv::resize(p, out, cv::Size(width, h), 0, 0, cv::INTER_AREA);
  return out;
}

}  // namespace

cv::Mat map_preview(const ElevationMap& m) {
  static const cv::Vec3b colours[] = {{0, 0, 0}, {150, 150, 150}, {220, 40, 40}, {40, 80, 230}, {40, 200, 60}};
  cv::Mat cls(m.classes.size(), CV_8UC3);
  for (int r = 0; r < cls.rows; ++r)
    for (int c = 0; c < cls.cols; ++c) cls.at<cv::Vec3b>(r, c) = colours[std::min<int>(m.classes.at<uint8_t>(r, c), 4)];
  std::vector<cv::Mat> panels{turbo(m.elevation, true), cls};
  cv::Mat strip;
  for (auto& p : panels) cv::flip(p, p, 0);  // row 0 is the grid's lowest y: put it at the bottom
  cv::hconcat(panels, strip);
  return strip;
}

cv::Mat preview_strip(const RigFrame& f, int panel_width) {
  cv::Mat mask;
  cv::cvtColor(f.nonocc, mask, cv::COLOR_GRAY2RGB);
  // Raw rigs have no disparity: their strip shows both raw images and the left depth.
  std::vector<cv::Mat> panels =
      f.disparity.empty()
          ? std::vector<cv::Mat>{stretched(f.left, f.ids), stretched(f.right, f.ids), turbo(f.depth, true), mask}
          : std::vector<cv::Mat>{stretched(f.left, f.ids), turbo(f.disparity), id_colours(f.ids), mask};
  for (auto& p : panels) p = resized(p, panel_width);
  cv::Mat strip;
  cv::hconcat(panels, strip);
  return strip;
}

}  // namespace noctua::synth
