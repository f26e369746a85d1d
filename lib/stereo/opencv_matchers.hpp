#pragma once
// OpenCV's StereoBM and StereoSGBM as Noctua matchers ("opencv-bm", "opencv-sgbm"),
// every parameter exposed under OpenCV's own name. Defaults are the reference
// configuration the shared benchmark numbers were measured with; where that
// differs from OpenCV's create() default, the option's help says so.
//
// Disparity range: OpenCV searches numDisparities values from minDisparity, with
// numDisparities a multiple of 16. Noctua sets minDisparity = range.min and
// numDisparities = (range.max - range.min) rounded up to a multiple of 16.
// Output: OpenCV's fixed-point CV_16S / 16 as float; OpenCV's invalid value
// ((minDisparity - 1) * 16) becomes NaN. Disparity range.min itself is valid.
#include "core/option_binding.hpp"
#include "stereo/matcher.hpp"

namespace noctua::stereo {

struct OpenCvBmOptions {
  int blockSize = 9;                    // SAD window, odd
  std::string preFilterType = "xsobel";
  int preFilterSize = 9;
  int preFilterCap = 31;
  int textureThreshold = 10;
  int uniquenessRatio = 10;
  int speckleWindowSize = 100;
  int speckleRange = 32;
  int disp12MaxDiff = 1;

  template <class V>
  void visit(V& v) {
    v("blockSize", blockSize, Meta("SAD window size (odd)").in("px").range(5, 255));
    v("preFilterType", preFilterType,
      Meta("Pre-filter: x-Sobel or normalized response").one_of({"xsobel", "normalized_response"}));
    v("preFilterSize", preFilterSize, Meta("Pre-filter window (odd; normalized_response only)").in("px").range(5, 255));
    v("preFilterCap", preFilterCap, Meta("Pre-filter output clip").range(1, 63));
    v("textureThreshold", textureThreshold, Meta("Minimum window texture (sum of |x-Sobel|); below -> invalid").min(0));
    v("uniquenessRatio", uniquenessRatio, Meta("Best cost must beat the second best by this margin (OpenCV default 15)").in("%").range(0, 100));
    v("speckleWindowSize", speckleWindowSize, Meta("Speckle filter max region (0 = off; OpenCV default 0)").in("px").min(0));
    v("speckleRange", speckleRange, Meta("Speckle filter max disparity step x16 (OpenCV default 0)").min(0));
    v("disp12MaxDiff", disp12MaxDiff, Meta("Left-right check tolerance (-1 = off; OpenCV default -1)").in("px").min(-1));
  }
  std::vector<std::string> violations() const;
};

struct OpenCvSgbmOptions {
  std::string mode = "3way";
  int blockSize = 5;
  int P1 = 200;          // 8 * channels * blockSize^2
  int P2 = 800;          // 32 * channels * blockSize^2
  int disp12MaxDiff = 1;
  int preFilterCap = 63;
  int uniquenessRatio = 10;
  int speckleWindowSize = 100;
  int speckleRange = 32;

  template <class V>
  void visit(V& v) {
    v("mode", mode, Meta("SGBM variant: 5-path, 3-way, full 8-path (hh) or hh4").one_of({"sgbm", "3way", "hh", "hh4"}));
    v("blockSize", blockSize, Meta("Matched block size (odd; OpenCV default 3)").in("px").range(1, 51));
    v("P1", P1, Meta("Penalty for a disparity change of 1 px between neighbours (OpenCV default 0)").min(0));
    v("P2", P2, Meta("Penalty for larger disparity changes, > P1 (OpenCV default 0)").min(0));
    v("disp12MaxDiff", disp12MaxDiff, Meta("Left-right check tolerance (-1 = off; OpenCV default 0)").in("px").min(-1));
    v("preFilterCap", preFilterCap, Meta("Clip of the x-derivative pre-filter (OpenCV default 0)").range(1, 63));
    v("uniquenessRatio", uniquenessRatio, Meta("Best cost must beat the second best by this margin (OpenCV default 0)").in("%").range(0, 100));
    v("speckleWindowSize", speckleWindowSize, Meta("Speckle filter max region (0 = off; OpenCV default 0)").in("px").min(0));
    v("speckleRange", speckleRange, Meta("Speckle filter max disparity step x16 (OpenCV default 0)").min(0));
  }
  std::vector<std::string> violations() const;
};

MatcherInfo opencv_bm_info();
MatcherInfo opencv_sgbm_info();

// OpenCV's numDisparities for a Noctua range (see above).
int opencv_num_disparities(const DisparityRange& range);

// CV_16S fixed-point disparity (x16) to float pixels, NaN below minDisparity.
cv::Mat opencv_fixed_to_float(const cv::Mat& fixed16, int min_disparity);

}  // namespace noctua::stereo
