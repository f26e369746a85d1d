#pragma once
// Re-estimation of the stereo extrinsic rotation from feature matches, intrinsics
// and the baseline fixed. Model: the right camera turned about its own centre by
// dR (a bump on its mount), so in the calibration's convention
//   R' = dR R,  T' = dR T   (the right camera centre -R^T T stays where it was).
// With that model the rectification of the old calibration stays valid once the
// right rays are turned back: R2 dR^T x_right sits on the row of R1 x_left. The
// residual of a match is that vertical difference in rectified pixels,
//   r = fy_rect (y/z of R1 x_left  -  y/z of R2 dR^T x_right),
// i.e. the rectified vertical error the verification measures. dR is found by
// RANSAC over 3-match samples of the linearised model (one Gauss-Newton step from
// dR = I), then Levenberg-Marquardt on the inliers, inliers re-selected and refined
// again. Rotation vectors are about the right camera's axes: x (pitch: shifts the
// rows), y (yaw: mostly a horizontal shift, seen in dy only as u v / f at the image
// corners), z (roll: dy grows with x).
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "calib/camera_model.hpp"
#include "calib/stereo_rays.hpp"
#include "core/option_binding.hpp"

namespace noctua::calib {

struct RotationFitOptions {
  double inlier_px = 1.0;   // |rectified dy| below this is an inlier
  int ransac_iterations = 300;
  int min_inliers = 30;     // fewer inliers: no fit
  int refine_rounds = 2;    // LM + re-selection of the inliers
  int seed = 1;             // RANSAC samples (fixed: the same input gives the same fit)

  template <class V>
  void visit(V& v) {
    v("inlier_px", inlier_px, Meta("RANSAC / refit inlier threshold on the rectified vertical error").in("px").range(0.05, 100));
    v("ransac_iterations", ransac_iterations, Meta("RANSAC samples of 3 matches").range(1, 100000));
    v("min_inliers", min_inliers, Meta("A fit needs at least this many inlier matches").range(3, 1000000));
    v("refine_rounds", refine_rounds, Meta("Levenberg-Marquardt refits, each with re-selected inliers").range(1, 20));
    v("seed", seed, Meta("Seed of the RANSAC sampling").range(0, 2147483647));
  }
};

struct RotationFit {
  bool ok = false;
  std::string failure;          // why not, when !ok
  cv::Matx33d dR = cv::Matx33d::eye();  // right-camera rotation change (R' = dR R)
  cv::Vec3d rvec_deg;           // dR as a rotation vector (right camera x, y, z axes), degrees
  double angle_deg = 0;         // |rvec|
  cv::Vec3d std_deg;            // 1-sigma of each rvec component from the inlier scatter
  int matches = 0, inliers = 0;
  double median_before_px = 0;  // median |dy| of the inliers before / after
  double median_after_px = 0;
  double rms_after_px = 0;
};

// Rectified vertical error of one match for the rotation change dR of the right camera.
double rotation_residual(const RayMatch& m, const Calibration& c, const cv::Matx33d& dR);

RotationFit fit_right_rotation(const std::vector<RayMatch>& matches, const Calibration& c,
                               const RotationFitOptions& options);

// The calibration with the right camera turned by dR (R' = dR R, T' = dR T) and the
// rectification recomputed with the same alpha and size.
Calibration rotate_right_camera(const Calibration& c, const cv::Matx33d& dR);

// Angle of a rotation matrix, degrees.
double rotation_angle_deg(const cv::Matx33d& R);

}  // namespace noctua::calib
