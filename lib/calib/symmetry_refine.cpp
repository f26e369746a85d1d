#include "calib/symmetry_refine.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace noctua::calib {

int refine_symmetric_corners(const cv::Mat& image, std::vector<cv::Point2f>& corners, double spacing,
                             const SymmetryOptions& o) {
  cv::Mat f, gx, gy;
  image.convertTo(f, CV_32F);
  if (o.blur_sigma > 0) cv::GaussianBlur(f, f, cv::Size(0, 0), o.blur_sigma);
  // Central differences (Sobel / 8): the derivative of the sampled patch with
  // respect to a shift of p.
  cv::Sobel(f, gx, CV_32F, 1, 0, 3, 1.0 / 8);
  cv::Sobel(f, gy, CV_32F, 0, 1, 3, 1.0 / 8);
  const int hw = std::max(3, static_cast<int>(std::lround(o.window_frac * spacing)));
  const int n = 2 * hw + 1;
  const double s2 = 2.0 * (hw / 2.0) * (hw / 2.0);
  std::vector<double> w(n * n);
  for (int j = 0; j < n; ++j)
    for (int k = 0; k < n; ++k) w[j * n + k] = std::exp(-((k - hw) * (k - hw) + (j - hw) * (j - hw)) / s2);

  int converged = 0;
  cv::Mat P, X, Y;
  for (auto& corner : corners) {
    cv::Point2f p = corner;
    bool ok = false;
    for (int it = 0; it < o.iterations && !ok; ++it) {
      if (p.x < hw + 2 || p.y < hw + 2 || p.x > f.cols - hw - 3 || p.y > f.rows - hw - 3) break;
      cv::getRectSubPix(f, cv::Size(n, n), p, P, CV_32F);
      cv::getRectSubPix(gx, cv::Size(n, n), p, X, CV_32F);
      cv::getRectSubPix(gy, cv::Size(n, n), p, Y, CV_32F);
      // Unknowns (dp_x, dp_y, r_x, r_y); the patch turned by 180 degrees is the
      // patch read backwards.
      cv::Matx44d H = cv::Matx44d::zeros();
      cv::Vec4d g;
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k) {
          const int jm = n - 1 - j, km = n - 1 - k;
          const double d = P.at<float>(j, k) - P.at<float>(jm, km);
          const cv::Vec4d J(X.at<float>(j, k) - X.at<float>(jm, km), Y.at<float>(j, k) - Y.at<float>(jm, km),
                            -2.0 * (k - hw), -2.0 * (j - hw));
          H += w[j * n + k] * (J * J.t());
          g += w[j * n + k] * d * J;
        }
      cv::Vec4d x;
      if (!cv::solve(H, -g, x, cv::DECOMP_CHOLESKY)) break;
      cv::Point2f step(static_cast<float>(x[0]), static_cast<float>(x[1]));
      const double len = cv::norm(step);
      if (len > o.max_step) step *= static_cast<float>(o.max_step / len);
      p += step;
      if (cv::norm(p - corner) > o.max_shift) break;
      ok = len < o.tolerance;
    }
    if (ok) corner = p, ++converged;
  }
  return converged;
}

}  // namespace noctua::calib
