#include "grid/terrain_cell_view.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "grid/terrain_negative.hpp"

namespace noctua::grid {
namespace {

// A camera 1.5 m above flat ground (z = 0) at the map origin, looking along +x
// pitched 30 degrees down; the disparity of ground at height `z(x, y)`.
struct Scene {
  stereo::StereoGeometry cam{200, 200, 159.5, 119.5, 0.5, 0};
  Rigid wc;
  Scene() {
    const double th = 30 * CV_PI / 180;
    const cv::Vec3d cx(0, -1, 0), cy(-std::sin(th), 0, -std::cos(th)), cz(std::cos(th), 0, -std::sin(th));
    for (int r = 0; r < 3; ++r) wc.R(r, 0) = cx[r], wc.R(r, 1) = cy[r], wc.R(r, 2) = cz[r];
    wc.t = {0, 0, 1.5};
  }
  // Disparity of flat ground at z = 0 with, when `pit`, a box x in [4, 4.8),
  // |y| < 0.5 sunk 0.5 m (its walls and floor); NaN where the ray misses.
  cv::Mat disparity(bool pit) const {
    cv::Mat d(240, 320, CV_32FC1);
    auto in_pit = [](double x, double y) { return x >= 4 && x < 4.8 && std::abs(y) < 0.5; };
    for (int v = 0; v < d.rows; ++v)
      for (int u = 0; u < d.cols; ++u) {
        // ray's camera z is 1, so the ray parameter s is the depth Z.
        const cv::Vec3d ray = wc.R * cv::Vec3d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1);
        double best = INFINITY;
        auto at = [&](double s) { return wc.t + s * ray; };
        auto consider = [&](double s, bool ok) { if (s > 0 && ok) best = std::min(best, s); };
        if (ray[2] < 0) {
          const double s0 = -wc.t[2] / ray[2], s1 = (-0.5 - wc.t[2]) / ray[2];
          consider(s0, !pit || !in_pit(at(s0)[0], at(s0)[1]));
          if (pit) consider(s1, in_pit(at(s1)[0], at(s1)[1]));
        }
        if (pit) {
          const double sw = (4.8 - wc.t[0]) / ray[0];  // the far wall, facing the camera
          consider(sw, at(sw)[2] >= -0.5 && at(sw)[2] <= 0 && std::abs(at(sw)[1]) < 0.5);
          for (double y : {-0.5, 0.5}) {  // the side walls
            const double ss = (y - wc.t[1]) / ray[1];
            consider(ss, at(ss)[2] >= -0.5 && at(ss)[2] <= 0 && at(ss)[0] >= 4 && at(ss)[0] < 4.8);
          }
        }
        d.at<float>(v, u) = std::isfinite(best) ? float(cam.fx * cam.baseline_m / best) : NAN;
      }
    return d;
  }
};

// Cells of a 6 x 4 m window from x = 2, y = -2 (0.1 m); unknown over the patch
// x in [4, 4.8), y in [-0.5, 0.5), ground (0) elsewhere.
cv::Mat window_with_patch() {
  cv::Mat e(40, 60, CV_32FC1, cv::Scalar(0));
  e(cv::Range(15, 25), cv::Range(20, 28)).setTo(NAN);
  return e;
}

size_t count(const cv::Mat& view, CellView v) { return size_t(cv::countNonZero(view == uint8_t(v))); }

TEST(terrain_cell_view, TellsAHoleInTheImageFromTerrainBelowTheGround) {
  const Scene s;
  CellViewOptions o;
  o.corner = {2, -2};
  const cv::Mat elev = window_with_patch();
  cv::Mat view, lowest;
  // The ground is flat but the matcher left the patch without disparity: blind.
  cv::Mat holes = s.disparity(false);
  for (int v = 0; v < holes.rows; ++v)
    for (int u = 0; u < holes.cols; ++u) {
      const cv::Vec3d ray = s.wc.R * cv::Vec3d((u - s.cam.cx) / s.cam.fx, (v - s.cam.cy) / s.cam.fy, 1);
      if (ray[2] >= 0) continue;
      const cv::Vec3d p = s.wc.t + (-s.wc.t[2] / ray[2]) * ray;
      if (p[0] >= 3.8 && p[0] < 5.0 && std::abs(p[1]) < 0.7) holes.at<float>(v, u) = NAN;
    }
  terrain_cell_view(elev, holes, s.cam, s.wc, o, view, lowest);
  EXPECT_EQ(count(view, CellView::blind), 80u);  // every unknown cell
  EXPECT_EQ(count(view, CellView::past), 0u);
  // A pit 0.5 m deep under the patch: the camera sees beyond the ground there.
  const cv::Mat pit = s.disparity(true);
  terrain_cell_view(elev, pit, s.cam, s.wc, o, view, lowest);
  // Its middle cells at least: those within a sample's reach (2 px, about 0.1 m
  // here) of the near lip or of a wall also see nearer surfaces.
  EXPECT_GE(count(view, CellView::past), 30u);
  EXPECT_EQ(view.at<uint8_t>(20, 24), uint8_t(CellView::past));  // x 4.4, y 0
  EXPECT_EQ(count(view, CellView::blind), 0u);
  // Known cells and cells beyond the range are never judged.
  o.max_range_m = 3.5;
  terrain_cell_view(elev, pit, s.cam, s.wc, o, view, lowest);
  EXPECT_EQ(cv::countNonZero(view), 0);
}

}  // namespace
}  // namespace noctua::grid
