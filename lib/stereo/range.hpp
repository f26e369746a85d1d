#pragma once
// Range products of the disparity stage: metric depth, its first-order
// uncertainty, and back-projected 3-D points. Pure functions on images; no files.
//
// Conventions (DESIGN.md): disparity d = x_left - x_right in pixels of the images'
// own pyramid level; depth Z = f B / (d + doffs) with f = fx, B = baseline_m and
// doffs = cx_right - cx_left (Middlebury calib.txt; 0 after standard
// rectification). Points are in the left camera frame: x right, y down,
// z forward, metres. Pixel (u, v) = (column, row) is the pixel centre (OpenCV).
//
// lib/stereo knows nothing of files, so the camera arrives as StereoGeometry; a
// tool fills it from io::CameraModel (same field names and meaning).
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/option_binding.hpp"

namespace noctua::stereo {

// Rectified pinhole pair, values for the images at hand (already scaled for
// their pyramid level).
struct StereoGeometry {
  double fx = 0, fy = 0;  // focal lengths, pixels; > 0
  double cx = 0, cy = 0;  // principal point of the left image, pixels
  double baseline_m = 0;  // metres; > 0
  double doffs = 0;       // cx_right - cx_left, pixels

  // Every violation as "<key> = <value>: <why>" (empty when valid): fx, fy,
  // baseline_m finite and > 0; cx, cy, doffs finite.
  std::vector<std::string> violations() const;
};

// Options of the range stage, declared under "range.".
//
// max_range_m defaults to 100 m, not "no limit": as d + doffs -> 0 depth grows
// without bound (d = 0.01 px is 100x the range of d = 1 px), and sigma_z grows as
// Z^2, so the far tail of any real disparity map is mostly noise that would
// dominate a point cloud's extent and a grid's far cells. 100 m is beyond the
// useful range of a typical robot rig (f B ~ 100 px m: Z = 100 m at d = 1 px with
// sigma_z ~ 25 m at sigma_d = 0.25 px). Long-baseline rigs raise it explicitly.
// There is no "0 = unlimited" sentinel; use a large value instead.
struct RangeOptions {
  double min_range_m = 0;     // depths below this become NaN (metres; 0 keeps all)
  double max_range_m = 100;   // depths above this become NaN (metres; > min_range_m)
  double sigma_d_px = 0.25;   // 1-sigma sub-pixel disparity error used for sigma_z (pixels)

  template <class V>
  void visit(V& v) {
    v("min_range_m", min_range_m, Meta("Nearest depth kept; nearer points become invalid").in("m").min(0));
    v("max_range_m", max_range_m,
      Meta("Farthest depth kept; farther points become invalid (raise for long baselines; no 0 = unlimited)")
          .in("m").min(0));
    v("sigma_d_px", sigma_d_px, Meta("1-sigma disparity error for the depth uncertainty map").in("px").min(0));
  }
  // Every violation as "<prefix><key> = <value>: <why>" (empty when valid): all
  // finite, min_range_m >= 0, max_range_m > min_range_m, sigma_d_px >= 0.
  std::vector<std::string> violations(const std::string& prefix = "range.") const;
};

// Depth in metres (CV_32FC1, same size) from a CV_32FC1 disparity in pixels.
// Computed in double as fx * baseline_m / (d + doffs) and rounded once to float.
// NaN where d is not finite, d + doffs <= 0, the depth is not a finite float, or
// the depth is outside [min_range_m, max_range_m] (both ends kept).
// Throws a usage Error ("range: baseline_m = 0: must be > 0") listing every
// violation of geometry and options, or naming a wrong input type.
cv::Mat depth_from_disparity(const cv::Mat& disparity, const StereoGeometry& geometry,
                             const RangeOptions& options);

// First-order 1-sigma depth uncertainty in metres (CV_32FC1, same size):
//   sigma_z = |dZ/dd| sigma_d = Z^2 sigma_d / (fx baseline_m)
// (doffs only shifts d, so it drops out given Z). NaN where depth is NaN; depth
// must be CV_32FC1. sigma_d in pixels, finite and >= 0 (RangeOptions::sigma_d_px).
cv::Mat depth_sigma(const cv::Mat& depth, const StereoGeometry& geometry, double sigma_d);

// Valid pixels of a depth map as 3-D points in the left camera frame.
struct PointCloud {
  std::vector<cv::Point3f> xyz;  // metres, camera frame (x right, y down, z forward)
  std::vector<float> intensity;  // one per point, or empty when no intensity was given
};

// Back-projects every pixel with finite depth Z > 0, in row-major order (so the
// output is deterministic): X = (u - cx) Z / fx, Y = (v - cy) Z / fy, Z.
// intensity is optional: empty, or one channel CV_8U / CV_16U / CV_32F of the
// depth's size; values are copied unscaled (0..255, 0..65535 or as stored), so a
// viewer maps them to colour. Throws a usage Error for invalid geometry or a
// mismatched intensity image.
PointCloud points_from_depth(const cv::Mat& depth, const cv::Mat& intensity,
                             const StereoGeometry& geometry);

}  // namespace noctua::stereo
