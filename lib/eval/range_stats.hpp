#pragma once
// Range statistics of disparity maps for the run report:
//  - a range histogram normalised by the number of frames (pixels per frame per
//    bin), so that runs over different frame counts or frame rates compare;
//  - empirical against theoretical range accuracy: the RMS depth error per range
//    bin, measured against ground-truth disparity, beside the first-order
//    prediction dz = z^2 dp / (f B) (rig::depth_error_m) with dp the measured RMS
//    disparity error.
// Disparities are CV_32FC1 at the level of the camera model given (f in pixels
// of that level), non-finite = invalid; depth z = f B / (d + doffs); pixels with
// d + doffs <= 0 have no depth and are left out. Pure functions, no I/O.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace noctua::eval {

// Camera of a disparity image (its sidecar's "camera": fx, baseline_m, doffs).
struct RangeCamera {
  double focal_px = 0;    // f at the disparity's level, pixels; > 0
  double baseline_m = 0;  // B, metres; > 0
  double doffs = 0;       // cx_right - cx_left, pixels
};

// Equal-width range bins [min_m + i w, min_m + (i+1) w), w = (max_m - min_m) / bins.
struct RangeBins {
  double min_m = 0, max_m = 50;  // metres, min_m < max_m
  int bins = 50;                 // > 0
  double centre(int i) const { return min_m + (i + 0.5) * (max_m - min_m) / bins; }
  // Bin of depth z, or -1 outside [min_m, max_m).
  int index(double z) const;
};

struct RangeHistogram {
  RangeBins bins;
  std::vector<std::int64_t> counts;  // pixels per bin over every frame added
  std::int64_t outside = 0;          // valid depths outside the bins
  int frames = 0;                    // frames added
  // counts[i] / frames (0 for no frames): what "normalised by frame count" means.
  std::vector<double> per_frame() const;
};

// An empty histogram over `bins`; throws noctua::Error (kUsage) on bad bins.
RangeHistogram make_range_histogram(const RangeBins& bins);
// Adds one frame's valid depths. Throws (kUsage) on a bad camera or a non-CV_32FC1 image.
void add_frame(RangeHistogram& h, const cv::Mat& disparity, const RangeCamera& camera);

struct RangeAccuracy {
  RangeBins bins;  // binned by ground-truth depth
  std::vector<std::int64_t> n;           // scored pixels per bin
  std::vector<double> sum_sq_depth_err;  // sum (z_est - z_gt)^2 per bin, m^2
  double sum_sq_disp_err = 0;            // sum (d_est - d_gt)^2 over every scored pixel, px^2
  std::int64_t n_total = 0;
  double focal_px = 0, baseline_m = 0;  // of the first frame added (the theory curve's f B)
  // sqrt(sum_sq_disp_err / n_total), px: the dp of the theoretical curve (NaN with no pixel).
  double disparity_rms_px() const;
  // RMS depth error of bin i (NaN when the bin is empty), metres.
  double empirical_dz(int i) const;
  // rig::depth_error_m(centre(i), f, B, disparity_rms_px()), metres.
  double theoretical_dz(int i) const;
};

RangeAccuracy make_range_accuracy(const RangeBins& bins);
// Scores the pixels where both `estimate` and `gt` are valid with a depth
// (d + doffs > 0); throws (kUsage) on size or type mismatch or a bad camera.
void add_frame(RangeAccuracy& a, const cv::Mat& estimate, const cv::Mat& gt, const RangeCamera& camera);

}  // namespace noctua::eval
