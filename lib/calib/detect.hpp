#pragma once
// Finds a calibration target in one grey image (CV_8U or CV_16U). 16-bit data is
// mapped to 8 bits by a percentile stretch before OpenCV's detectors (which take
// 8-bit only); the thermal front end (thermal_frontend.hpp) replaces that mapping
// with local band-pass normalisation and several attempts for heated boards.
//
// Chessboards: OpenCV's classic detector (findChessboardCorners + cornerSubPix with a
// window sized from the corner spacing, so it never spans two corners) and/or the
// sector-based one (findChessboardCornersSB, sub-pixel by itself). Circle grids:
// findCirclesGrid. ChArUco: marker detection + corner interpolation (partial views).
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calib/target.hpp"
#include "core/option_binding.hpp"

namespace noctua::calib {

struct DetectOptions {
  std::string detector = "auto";     // chessboards: auto (classic, then SB), classic, sb
  std::string frontend = "standard";  // standard, or thermal (heated boards, 16-bit raw)
  int subpix_half_window = 0;        // classic cornerSubPix half window, px (0 = from corner spacing)
  double stretch_low_pct = 0.5;      // 16-bit -> 8-bit stretch: percentile mapped to 0
  double stretch_high_pct = 99.5;    // ... and to 255
  int charuco_min_corners = 6;       // ChArUco: fewer interpolated corners = not found
  bool exhaustive = false;           // SB detector's exhaustive search (slower; finds harder boards)
  // Thermal front end: saddle-point refinement of the corners. Off by default: on the
  // VIMS LWIR frames the SB detector's own sub-pixel corners fit better (stereo RMS
  // 0.39 px with all 8 pairs vs 0.42 px with 7, both measured before thermal_symmetry);
  // it helps on strongly blurred boards.
  bool thermal_saddle = false;
  // Thermal front end: point-symmetry refinement of the corners on the input frame
  // (thermal_frontend.hpp step 4): without it calib-lwir's fx comes out 1.6 % short.
  bool thermal_symmetry = true;

  template <class V>
  void visit(V& v) {
    v("detector", detector, Meta("Chessboard detector: classic then SB, or only one").one_of({"auto", "classic", "sb"}));
    v("frontend", frontend,
      Meta("Image preparation: standard (stretch), or thermal (band-pass normalisation, polarity, scales)")
          .one_of({"standard", "thermal"}));
    v("subpix_half_window", subpix_half_window,
      Meta("cornerSubPix half window of the classic detector (0 = 0.4 x corner spacing)").in("px").range(0, 30));
    v("stretch_low_pct", stretch_low_pct, Meta("16-bit to 8-bit: percentile mapped to 0").in("%").range(0, 50));
    v("stretch_high_pct", stretch_high_pct, Meta("16-bit to 8-bit: percentile mapped to 255").in("%").range(50, 100));
    v("exhaustive", exhaustive, Meta("SB detector: exhaustive search (several times slower, finds harder boards)"));
    v("thermal_saddle", thermal_saddle, Meta("Thermal front end: refine corners as saddle points of the smoothed image"));
    v("thermal_symmetry", thermal_symmetry,
      Meta("Thermal front end: refine corners by point symmetry on the input frame (after the saddle refinement when "
           "both are on)"));
    v("charuco_min_corners", charuco_min_corners, Meta("ChArUco views with fewer corners are dropped").range(4, 10000));
  }
  std::vector<std::string> violations() const;
};

struct Detection {
  bool found = false;
  std::vector<cv::Point2f> points;  // image positions, px (pixel centres at integers)
  std::vector<int> ids;             // index of each point into TargetSpec::object_points()
  std::string method;               // which detector / attempt found it (for reports)
};

// Throws a usage Error for an image that is not one-channel CV_8U / CV_16U.
Detection detect_target(const cv::Mat& gray, const TargetSpec& target, const DetectOptions& options);

// 8-bit copy of a CV_8U / CV_16U image: CV_8U as is, CV_16U percentile-stretched.
cv::Mat to_8bit(const cv::Mat& gray, double low_pct, double high_pct);

// Chessboard detection on an 8-bit image with the chosen detector (used by the
// front ends); `points` are in that image's coordinates.
Detection detect_chessboard_8u(const cv::Mat& img8, cv::Size pattern, const DetectOptions& options);

// Refines chessboard corners with cornerSubPix, half window from their spacing.
void refine_corners(const cv::Mat& img8, cv::Size pattern, std::vector<cv::Point2f>& corners, int half_window);

}  // namespace noctua::calib
