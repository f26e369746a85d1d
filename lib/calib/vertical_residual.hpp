#pragma once
// Verification of a rectified pair: features matched between the left and right
// images should lie on the same row. The residual |y_left - y_right| of the matches
// (AKAZE or ORB, ratio test, mutual best, disparity x_left - x_right in
// [0, max_disparity_px]) is reported as median and 95th percentile; a good
// calibration gives a median well under 0.5 px. AKAZE is the default: its keypoints
// are sub-pixel, ORB's sit on the integer grid of their pyramid level.
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <string>
#include <vector>

#include "core/option_binding.hpp"

namespace noctua::calib {

struct ResidualOptions {
  std::string features = "akaze";  // akaze or orb
  int max_features = 3000;       // ORB only
  double ratio = 0.75;           // Lowe's ratio test
  // Matches with |dy| above this are counted as outliers, not residuals (wrong
  // matches on repetitive texture would otherwise dominate the 95th percentile).
  double gate_px = 16;
  double max_disparity_px = 0;  // matches outside [0, this] are wrong whatever their dy (0 = image width)
  // Local band-pass normalisation box before feature detection (0 = a global
  // percentile stretch only): LWIR frames are too flat for ORB otherwise.
  int bandpass_box = 31;

  template <class V>
  void visit(V& v) {
    v("features", features, Meta("Feature detector for the vertical residual check").one_of({"akaze", "orb"}));
    v("max_features", max_features, Meta("ORB features per image").range(100, 100000));
    v("ratio", ratio, Meta("Ratio test threshold (best / second-best distance)").range(0.1, 1.0));
    v("gate_px", gate_px, Meta("Matches with larger |dy| count as outliers").in("px").range(0.5, 10000));
    v("max_disparity_px", max_disparity_px, Meta("Matches outside disparity [0, this] are ignored (0 = image width)").in("px").range(0, 100000));
    v("bandpass_box", bandpass_box,
      Meta("Band-pass normalisation box before feature detection (0 = percentile stretch)").in("px").range(0, 501));
  }
};

struct VerticalResidual {
  int matches = 0;        // matches within the gate
  int outliers = 0;       // matches beyond the gate (dy or disparity)
  double median_px = 0;   // median |dy| of the matches within the gate
  double p95_px = 0;      // 95th percentile |dy|
  double mean_dy_px = 0;  // signed mean y_left - y_right (a constant offset shows here)
};

// One feature correspondence, in the pixel coordinates of the two images.
struct FeatureMatch {
  cv::Point2f left, right;
};

// Keypoints and binary descriptors (options.features) of one 8-bit grey image.
struct Features {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
};
Features detect_features(const cv::Mat& image8, const ResidualOptions& options);

// The correspondences vertical_residual() starts from: features (options.features)
// of both 8-bit grey images, ratio test and mutual best, no geometric gate.
std::vector<FeatureMatch> match_features(const cv::Mat& left8, const cv::Mat& right8, const ResidualOptions& options);
std::vector<FeatureMatch> match_features(const Features& left, const Features& right, const ResidualOptions& options);

// The gate and statistics of vertical_residual() over matches given in rectified
// pixels (dy = y_left - y_right, disparity = x_left - x_right; a disparity in
// [0, max_disparity_px], 0 meaning `width`). `kept` (optional) receives the index
// of every match inside the gate.
VerticalResidual residual_of_matches(const std::vector<FeatureMatch>& rectified, int width,
                                     const ResidualOptions& options, std::vector<size_t>* kept = nullptr);

// 8-bit grey images of the same size: match_features + residual_of_matches.
VerticalResidual vertical_residual(const cv::Mat& left8, const cv::Mat& right8, const ResidualOptions& options);

// One-channel CV_8U / CV_16U image -> the 8-bit image features are detected on
// (band-pass normalised with options.bandpass_box, or percentile-stretched).
cv::Mat prepare_for_features(const cv::Mat& gray, const ResidualOptions& options);

}  // namespace noctua::calib
