#include "synth/ground_truth.hpp"

#include <cmath>
#include <limits>

#include "core/parallel.hpp"

namespace noctua::synth {

cv::Mat disparity_from_depth(const cv::Mat& depth, const Rig& rig) {
  cv::Mat d(depth.size(), CV_32F);
  const double fb = rig.fx * rig.baseline_m;
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x) {
      float z = depth.at<float>(y, x);
      d.at<float>(y, x) = std::isfinite(z) ? static_cast<float>(fb / z - rig.doffs) : std::numeric_limits<float>::quiet_NaN();
    }
  return d;
}

cv::Mat visible_in_other_view(const World& world, const StereoCamera& cam, View view, const ViewImage& img) {
  const View other = view == View::kLeft ? View::kRight : View::kLeft;
  const Vec3 c = cam.center(view), co = cam.center(other);
  cv::Mat mask = cv::Mat::zeros(img.range.size(), CV_8U);
  parallel_for_each_index(static_cast<size_t>(mask.rows), [&](size_t row) {
    int y = static_cast<int>(row);
    for (int x = 0; x < mask.cols; ++x) {
      double t = img.range.at<double>(y, x);
      if (!std::isfinite(t)) continue;
      Vec3 p = c + t * cam.ray(view, x, y);
      double u, v;
      if (!cam.project(other, p, u, v)) continue;
      if (u < -0.5 || u > mask.cols - 0.5 || v < -0.5 || v > mask.rows - 0.5) continue;
      Vec3 to_p = p - co;
      double dist = to_p.norm();
      // Stop short of the point itself: the surface it lies on must not count as a blocker.
      if (!world.blocked(co, to_p / dist, 1e-6, dist * (1 - 1e-5) - 1e-3)) mask.at<uint8_t>(y, x) = 255;
    }
  });
  return mask;
}

}  // namespace noctua::synth
