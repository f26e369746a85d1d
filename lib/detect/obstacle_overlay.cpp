#include "detect/obstacle_overlay.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace noctua::detect {
namespace {

// Distinct hues for neighbouring region ids (golden-angle steps).
cv::Vec3b region_colour(int id) {
  const double h = std::fmod(id * 137.508, 360.0) / 60.0;
  const double x = 1 - std::abs(std::fmod(h, 2.0) - 1);
  double r = 0, g = 0, b = 0;
  switch (int(h)) {
    case 0: r = 1, g = x; break;
    case 1: r = x, g = 1; break;
    case 2: g = 1, b = x; break;
    case 3: g = x, b = 1; break;
    case 4: r = x, b = 1; break;
    default: r = 1, b = x;
  }
  return {uint8_t(40 + 215 * r), uint8_t(40 + 215 * g), uint8_t(40 + 215 * b)};
}

}  // namespace

void rasterize_regions(const Foveation& fov, const std::vector<int>& label, cv::Mat& out) {
  out.create(fov.image_size(), CV_32SC1);
  out.setTo(-1);
  int* px = out.ptr<int>();
  for (int n = 0; n < fov.nodes() && size_t(n) < label.size(); ++n) {
    const int* p = fov.pixels(n);
    for (int k = 0; k < fov.pixel_count(n); ++k) px[p[k]] = label[size_t(n)];
  }
}

void draw_regions(cv::Mat& rgb, const cv::Mat& pixel_region, const std::vector<RegionSummary>& regions) {
  CV_Assert(rgb.type() == CV_8UC3 && pixel_region.type() == CV_32SC1 && rgb.size() == pixel_region.size());
  std::vector<double> alpha;
  for (const auto& s : regions) {
    if (size_t(std::max(0, s.region)) >= alpha.size()) alpha.resize(size_t(std::max(0, s.region)) + 1, 0.15);
    if (s.region >= 0) alpha[size_t(s.region)] = s.verdict == "obstacle" ? 0.55 : 0.15;
  }
  for (int v = 0; v < rgb.rows; ++v) {
    cv::Vec3b* o = rgb.ptr<cv::Vec3b>(v);
    const int* l = pixel_region.ptr<int>(v);
    for (int u = 0; u < rgb.cols; ++u) {
      if (l[u] < 0) continue;
      const double a = size_t(l[u]) < alpha.size() ? alpha[size_t(l[u])] : 0.15;
      const cv::Vec3b c = region_colour(l[u]);
      for (int k = 0; k < 3; ++k) o[u][k] = uint8_t(std::lround((1 - a) * o[u][k] + a * c[k]));
    }
  }
}

void draw_obstacles(cv::Mat& rgb, const std::vector<ObstacleObservation>& observations,
                    const std::vector<int>& observation_track, const std::vector<Track>& tracks) {
  const double scale = std::clamp(rgb.cols / 1000.0, 0.3, 1.0);
  for (size_t i = 0; i < observations.size(); ++i) {
    const ObstacleObservation& o = observations[i];
    const int id = i < observation_track.size() ? observation_track[i] : -1;
    const auto t = std::find_if(tracks.begin(), tracks.end(), [&](const Track& k) { return k.id == id; });
    cv::Scalar colour(170, 170, 170);
    std::string text = id < 0 ? "-" : "#" + std::to_string(id);
    if (t != tracks.end()) {
      if (t->collision) colour = cv::Scalar(230, 30, 30);
      else if (t->is_hypothesis) colour = cv::Scalar(240, 210, 0);
      char buf[48];
      std::snprintf(buf, sizeof buf, " %.1f m", t->range_m);
      text += buf;
    }
    const cv::Point c(int(std::lround(o.centre_px.x)), int(std::lround(o.centre_px.y)));
    const cv::Size axes(std::max(1, int(std::lround(o.semi_major_px))), std::max(1, int(std::lround(o.semi_minor_px))));
    cv::ellipse(rgb, c, axes, o.angle_rad * 180 / CV_PI, 0, 360, colour, 2, cv::LINE_AA);
    const cv::Point at(c.x + axes.width + 3, c.y);
    cv::putText(rgb, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(rgb, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
  }
}

}  // namespace noctua::detect
