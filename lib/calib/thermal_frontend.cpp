#include "calib/thermal_frontend.hpp"

#include <cmath>
#include <numeric>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace noctua::calib {

cv::Mat bandpass_normalise(const cv::Mat& gray, int box, double gain, bool invert, double sigma) {
  cv::Mat f, mean, dev, var, out;
  gray.convertTo(f, CV_32F);
  if (sigma > 0) cv::GaussianBlur(f, f, cv::Size(0, 0), sigma);
  cv::boxFilter(f, mean, CV_32F, cv::Size(box, box), cv::Point(-1, -1), true, cv::BORDER_REFLECT);
  dev = f - mean;
  cv::boxFilter(dev.mul(dev), var, CV_32F, cv::Size(box, box), cv::Point(-1, -1), true, cv::BORDER_REFLECT);
  cv::sqrt(var, var);
  // The floor keeps flat background (sensor noise only) from being blown up to full contrast.
  double floor_sd = std::max(1e-3, 0.1 * cv::mean(var)[0]);
  cv::Mat n = dev / (var + floor_sd);
  n.convertTo(out, CV_8U, invert ? -gain : gain, 128);
  return out;
}

bool grid_is_consistent(const std::vector<cv::Point2f>& c, cv::Size pattern) {
  // Second differences along rows and columns are small next to the local spacing:
  // perspective and lens distortion bend a grid slowly, a wrong corner does not.
  auto check = [&](int i0, int step, int count) {
    for (int k = 1; k + 1 < count; ++k) {
      cv::Point2f a = c[i0 + (k - 1) * step], b = c[i0 + k * step], d = c[i0 + (k + 1) * step];
      double span = cv::norm(d - a) / 2;
      if (span < 2 || cv::norm(a + d - 2 * b) > 0.25 * span) return false;
    }
    return true;
  };
  for (int r = 0; r < pattern.height; ++r)
    if (!check(r * pattern.width, 1, pattern.width)) return false;
  for (int k = 0; k < pattern.width; ++k)
    if (!check(k, pattern.width, pattern.height)) return false;
  return true;
}

Detection detect_thermal_chessboard(const cv::Mat& gray, cv::Size pattern, const DetectOptions& detect,
                                    const ThermalOptions& t) {
  for (double sigma : t.denoise)
  for (int box : t.boxes)
    for (bool invert : {false, true}) {
      cv::Mat norm = bandpass_normalise(gray, box, t.gain, invert, sigma);
      for (double scale : t.scales) {
        cv::Mat img = norm;
        if (scale != 1.0) cv::resize(norm, img, cv::Size(), scale, scale, cv::INTER_LINEAR);
        Detection d = detect_chessboard_8u(img, pattern, detect);
        if (!d.found) continue;
        // Back to input pixels (centres at integers: x0 = (x + 0.5) / s - 0.5).
        for (auto& p : d.points) p = cv::Point2f((p.x + 0.5f) / scale - 0.5f, (p.y + 0.5f) / scale - 0.5f);
        if (t.saddle_refine) refine_saddle_points(norm, d.points, grid_spacing(d.points, pattern), t.saddle);
        if (t.symmetry_refine) refine_symmetric_corners(gray, d.points, grid_spacing(d.points, pattern), t.symmetry);
        if (!grid_is_consistent(d.points, pattern)) continue;
        std::ostringstream m;
        m << "thermal sigma=" << sigma << " box=" << box << (invert ? " inv" : "") << " scale=" << scale << " " << d.method;
        d.method = m.str();
        return d;
      }
    }
  return Detection{};
}

}  // namespace noctua::calib
