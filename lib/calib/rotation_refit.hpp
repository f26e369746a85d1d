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
//
// Yaw hold (`yaw_sigma_max_deg`): the three-axis fit is done first; when its yaw
// 1-sigma exceeds the bound, the fit is done again with yaw held at the
// calibration's value (every update, and the RANSAC model of 2-match samples, has
// no y component; the composed dR keeps a y component of second order only, from
// products of pitch and roll steps: 0.00002 degrees on the CLI test's roll turn).
// Why hold rather than keep a noisy estimate: a yaw change leaves no vertical
// residual to first order, so whatever triggered the fit was pitch or roll, and
// fitting yaw from the u v / f corner term adds its own error to a rotation that
// was right in yaw: on the 480 x 360 synth drive of the CLI test a 1-sigma of 0.022
// degrees and errors of 0.00-0.07 degrees (matching biases that the u v / f term
// picks up; pooling 9 frames instead of 3 brings the sigma to 0.013 but leaves a
// 0.05-degree error). Pitch and roll barely correlate with yaw, so holding it
// leaves them as they were. The cost: a real yaw change is not corrected until the
// fit can see it (a larger image, or features reaching the corners, bring its
// 1-sigma under the bound).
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
  // Yaw (y) is re-estimated only when the three-axis fit's yaw 1-sigma is at most
  // this; otherwise it is held at the calibration's value. 0.01: half the 0.02-degree
  // accuracy asked of a re-calibration, so a refit yaw is within it at 2 sigma.
  double yaw_sigma_max_deg = 0.01;

  template <class V>
  void visit(V& v) {
    v("inlier_px", inlier_px, Meta("RANSAC / refit inlier threshold on the rectified vertical error").in("px").range(0.05, 100));
    v("ransac_iterations", ransac_iterations, Meta("RANSAC samples of 3 matches").range(1, 100000));
    v("min_inliers", min_inliers, Meta("A fit needs at least this many inlier matches").range(3, 1000000));
    v("refine_rounds", refine_rounds, Meta("Levenberg-Marquardt refits, each with re-selected inliers").range(1, 20));
    v("seed", seed, Meta("Seed of the RANSAC sampling").range(0, 2147483647));
    v("yaw_sigma_max_deg", yaw_sigma_max_deg,
      Meta("Yaw (right camera y axis) is refit only when its 1-sigma in the three-axis fit is at most this; "
           "otherwise held at the calibration's value (0: always held, 180: always refit)")
          .in("deg")
          .range(0, 180));
  }
};

struct RotationFit {
  bool ok = false;
  std::string failure;          // why not, when !ok
  cv::Matx33d dR = cv::Matx33d::eye();  // right-camera rotation change (R' = dR R)
  cv::Vec3d rvec_deg;           // dR as a rotation vector (right camera x, y, z axes), degrees
  double angle_deg = 0;         // |rvec|
  cv::Vec3d std_deg;            // 1-sigma of each rvec component from the inlier scatter (0 for a held axis)
  bool yaw_refit = true;        // false: yaw held at the calibration's value
  cv::Vec3d free_std_deg;       // 1-sigma of the three-axis fit (its [1] decided the yaw hold)
  int matches = 0, inliers = 0;
  double median_before_px = 0;  // median |dy| of the inliers before / after
  double median_after_px = 0;
  double rms_after_px = 0;
};

// Rectified vertical error of one match for the rotation change dR of the right camera.
double rotation_residual(const RayMatch& m, const Calibration& c, const cv::Matx33d& dR);

// The fit above: all three axes, then with yaw held when its 1-sigma exceeds
// options.yaw_sigma_max_deg.
RotationFit fit_right_rotation(const std::vector<RayMatch>& matches, const Calibration& c,
                               const RotationFitOptions& options);

// The calibration with the right camera turned by dR (R' = dR R, T' = dR T) and the
// rectification recomputed with the same alpha and size.
Calibration rotate_right_camera(const Calibration& c, const cv::Matx33d& dR);

// Angle of a rotation matrix, degrees.
double rotation_angle_deg(const cv::Matx33d& R);

}  // namespace noctua::calib
