#pragma once
// The contract between segmentation (lib/detect/segment_*) and tracking
// (lib/detect/tracker): one obstacle region seen in one frame.
//
// Frames (DESIGN.md): camera x right, y down, z forward, metres; image pixels
// of the full-resolution rectified left image.
#include <opencv2/core.hpp>

#include <cstddef>

namespace noctua::detect {

struct ObstacleObservation {
  int region = -1;  // the region's id in this frame's segmentation
  // Image ellipse fitted to the region's boundary pixels.
  cv::Point2d centre_px{0, 0};
  double semi_major_px = 0, semi_minor_px = 0;
  double angle_rad = 0;  // major axis from image +x towards +y
  // Bounding ellipsoid of the boundary's 3D points (camera frame): centre,
  // semi-axes along the columns of `axes` (orthonormal), and the centre's
  // covariance from the stereo error model (sigma_z = z^2 sigma_d / (f B)).
  cv::Vec3d centre_m{0, 0, 0};
  cv::Vec3d semi_axes_m{0, 0, 0};
  cv::Matx33d axes = cv::Matx33d::eye();
  cv::Matx33d centre_cov = cv::Matx33d::zeros();
  double mean_intensity = 0;          // of the region's pixels, input units
  double boundary_disparity = 0;      // median valid disparity on the boundary, px
  double boundary_disparity_var = 0;  // its variance, px^2 (edge-consistency statistic)
  size_t boundary_points = 0;         // boundary pixels with valid disparity
};

}  // namespace noctua::detect
