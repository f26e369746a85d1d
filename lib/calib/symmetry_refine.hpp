#pragma once
// Sub-pixel chessboard corners by point symmetry, on the input image (not the
// band-pass normalised one). Around a corner p, two straight edges cross, and any
// X-junction of straight edges is symmetric under the 180-degree turn about p:
// f(p + u) = f(p - u), whatever the angle between the edges (perspective), the
// square contrast or a symmetric blur. A heated board adds a smooth temperature
// field: its constant and quadratic parts are even in u and cancel in
// f(p + u) - f(p - u), its linear part (a ramp r) does not and is estimated with p:
//   minimise  sum_u w(u) (f(p + u) - f(p - u) - 2 r.u)^2   over p and r
// (Gauss-Newton, Gaussian weights over a window of `window_frac` x the corner
// spacing). Why not on the normalised image: the local mean and deviation that
// normalise it vary fastest where the box reaches past the board into the cold
// sky, so the outer row and column of corners of a small board come out shifted
// inwards, by up to 1.2 px on the 13-15 px squares of calib-lwir's far views (its
// focal length then 1.6 % short); the symmetry fit on the raw frame keeps them
// within 0.1 px of the visible-light corners.
#include <opencv2/core.hpp>
#include <vector>

namespace noctua::calib {

struct SymmetryOptions {
  double window_frac = 0.4;  // half window = this x corner spacing (at least 3 px): inside the corner's four squares
  double blur_sigma = 1.0;   // Gaussian pre-smoothing, px (noise; symmetric, so no bias)
  int iterations = 30;
  double max_step = 0.5;     // Gauss-Newton steps are clipped to this, px (a blurred edge is linear over ~1 px only)
  double max_shift = 2.5;    // a corner that would move further keeps its input position, px
  double tolerance = 0.01;   // converged when a step is below this, px
};

// Refines `corners` in place on `image` (any depth, one channel). Returns how many
// converged; the others keep their input position.
int refine_symmetric_corners(const cv::Mat& image, std::vector<cv::Point2f>& corners, double spacing,
                             const SymmetryOptions& options);

}  // namespace noctua::calib
