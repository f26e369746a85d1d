#pragma once
// Feature matches as rays in the two physical camera frames, so that one estimator
// serves raw pairs and pairs that were already rectified: a raw pixel is undistorted
// with the camera's intrinsics (cv::undistortPoints / cv::fisheye::undistortPoints);
// a pixel of an image rectified with (R1, P1) / (R2, P2) is taken back through the
// rectified camera matrix and the rectifying rotation (ray = R^T K_rect^-1 p).
// Either way the ray is in the camera frame of the calibration's extrinsics
// (x_right = R x_left + T), and a ray can be looked at through any later
// rectification of the same cameras (rectified_pixel).
#include <opencv2/core.hpp>
#include <vector>

#include "calib/camera_model.hpp"
#include "calib/vertical_residual.hpp"

namespace noctua::calib {

// How the pixels of the input images relate to the cameras.
struct PairGeometry {
  bool rectified = false;  // false: raw images of `cameras`; true: images rectified with `rect`
  Calibration cameras;     // intrinsics (and distortion) of the raw cameras
  Rectification rect;      // the rectification the input images were made with (rectified only)

  static PairGeometry raw(const Calibration& c);
  static PairGeometry rectified_with(const Calibration& c, const Rectification& r);
};

struct RayMatch {
  cv::Vec3d left, right;  // normalised rays (z = 1 in front of a pinhole camera) in each camera's frame
};

// One ray per match, in order.
std::vector<RayMatch> rays_of_matches(const std::vector<FeatureMatch>& matches, const PairGeometry& g);

// Where a left / right camera ray lands in the rectified images of `r`.
cv::Point2d rectified_pixel(const cv::Vec3d& ray, const Rectification& r, bool right);

// The matches in the rectified pixels of `r` (for residual_of_matches).
std::vector<FeatureMatch> rectified_matches(const std::vector<RayMatch>& rays, const Rectification& r);

}  // namespace noctua::calib
