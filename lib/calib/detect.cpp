#include "calib/detect.hpp"

#include <algorithm>
#include <numeric>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "calib/charuco.hpp"
#include "calib/saddle_refine.hpp"
#include "calib/thermal_frontend.hpp"
#include "core/error.hpp"

namespace noctua::calib {

std::vector<std::string> DetectOptions::violations() const {
  std::vector<std::string> v;
  if (!(stretch_low_pct < stretch_high_pct))
    v.push_back("detect.stretch_low_pct = " + std::to_string(stretch_low_pct) + ": must be below stretch_high_pct");
  return v;
}

cv::Mat to_8bit(const cv::Mat& gray, double low_pct, double high_pct) {
  if (gray.depth() == CV_8U) return gray;
  // Histogram percentiles over the full 16-bit range: exact and O(pixels).
  std::vector<int> hist(65536, 0);
  for (int y = 0; y < gray.rows; ++y) {
    const uint16_t* p = gray.ptr<uint16_t>(y);
    for (int x = 0; x < gray.cols; ++x) ++hist[p[x]];
  }
  const double n = static_cast<double>(gray.total());
  auto percentile = [&](double pct) {
    double want = pct / 100.0 * n, acc = 0;
    for (int v = 0; v < 65536; ++v)
      if ((acc += hist[v]) >= want) return v;
    return 65535;
  };
  const int lo = percentile(low_pct), hi = std::max(percentile(high_pct), lo + 1);
  cv::Mat out;
  gray.convertTo(out, CV_8U, 255.0 / (hi - lo), -lo * 255.0 / (hi - lo));
  return out;
}

void refine_corners(const cv::Mat& img8, cv::Size pattern, std::vector<cv::Point2f>& corners, int half_window) {
  // The window must stay inside the corner's own four squares: 0.4 of the smallest
  // spacing between grid neighbours, so a tilted board's short side decides.
  if (half_window <= 0) half_window = std::clamp(static_cast<int>(0.4 * grid_spacing(corners, pattern)), 2, 11);
  cv::cornerSubPix(img8, corners, cv::Size(half_window, half_window), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 0.001));
}

Detection detect_chessboard_8u(const cv::Mat& img8, cv::Size pattern, const DetectOptions& o) {
  Detection d;
  std::vector<cv::Point2f> corners;
  // Classic first: with cornerSubPix it is as accurate on sharp boards and tens of
  // times faster; SB finds blurred, noisy and partly lit boards the classic one misses.
  if (o.detector != "sb" &&
      cv::findChessboardCorners(img8, pattern, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
    refine_corners(img8, pattern, corners, o.subpix_half_window);
    d.method = "classic";
  } else if (o.detector != "classic" &&
             cv::findChessboardCornersSB(img8, pattern, corners,
                                         cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_ACCURACY |
                                             (o.exhaustive ? cv::CALIB_CB_EXHAUSTIVE : 0))) {
    d.method = "sb";
  } else {
    return d;
  }
  d.found = true;
  d.points = std::move(corners);
  d.ids.resize(d.points.size());
  std::iota(d.ids.begin(), d.ids.end(), 0);
  return d;
}

Detection detect_target(const cv::Mat& gray, const TargetSpec& target, const DetectOptions& o) {
  if (gray.channels() != 1 || (gray.depth() != CV_8U && gray.depth() != CV_16U))
    throw_usage("detect", "", "image", "type " + std::to_string(gray.type()), "expected one-channel 8- or 16-bit");
  if (o.frontend == "thermal") {
    if (target.type != "chessboard") throw_usage("detect", "", "detect.frontend", "thermal", "needs a chessboard target");
    ThermalOptions t;
    t.saddle_refine = o.thermal_saddle;
    t.symmetry_refine = o.thermal_symmetry;
    return detect_thermal_chessboard(gray, target.pattern_size(), o, t);
  }
  cv::Mat img8 = to_8bit(gray, o.stretch_low_pct, o.stretch_high_pct);
  if (target.type == "chessboard") return detect_chessboard_8u(img8, target.pattern_size(), o);
  if (target.type == "charuco") return detect_charuco(img8, target, o.charuco_min_corners);
  Detection d;
  std::vector<cv::Point2f> centres;
  int flags = target.type == "acircles" ? cv::CALIB_CB_ASYMMETRIC_GRID : cv::CALIB_CB_SYMMETRIC_GRID;
  if (cv::findCirclesGrid(img8, target.pattern_size(), centres, flags)) {
    d.found = true;
    d.points = std::move(centres);
    d.ids.resize(d.points.size());
    std::iota(d.ids.begin(), d.ids.end(), 0);
    d.method = "circles";
  }
  return d;
}

}  // namespace noctua::calib
