// Negative obstacles from unobserved gaps: a ditch across the view is found with
// its step bound, a narrow hole (< 5 degrees) is not, nor the shadow behind a
// positive obstacle, nor a one-cell sampling gap on flat ground.
#include <gtest/gtest.h>

#include <cmath>

#include "grid/terrain_layers.hpp"
#include "grid/terrain_negative.hpp"

namespace noctua::grid {
namespace {

constexpr double kRes = 0.1;

// A 16 x 12 m window of flat ground at z = 0, observed from x = 1 to 14 m; the
// camera at (0, 6) m, 1.2 m high, looking along +x with a 60-degree field of view.
struct World {
  cv::Mat cell_view;  // empty: nothing seen this frame
  cv::Mat elev = cv::Mat(120, 160, CV_32FC1, cv::Scalar(NAN));
  cv::Mat cls = cv::Mat(120, 160, CV_8UC1, cv::Scalar(uint8_t(TerrainClass::unknown)));
  NegativeView view;
  World() {
    for (int r = 0; r < elev.rows; ++r)
      for (int c = 10; c < 140; ++c) elev.at<float>(r, c) = 0, cls.at<uint8_t>(r, c) = uint8_t(TerrainClass::ground);
    view.origin = {0, 6};
    view.camera_z = 1.2;
    view.az_min = -CV_PI / 6, view.az_max = CV_PI / 6;
    view.max_range_m = 15;
  }
  // What the image showed at cells x in [x0, x1), y in [y0, y1).
  void look(double x0, double x1, double y0, double y1, CellView v) {
    if (cell_view.empty()) cell_view = cv::Mat::zeros(elev.size(), CV_8UC1);
    cell_view(cv::Range(int(y0 / kRes + 0.5), int(y1 / kRes + 0.5)), cv::Range(int(x0 / kRes + 0.5), int(x1 / kRes + 0.5)))
        .setTo(uint8_t(v));
  }
  // Unknown cells x in [x0, x1), y in [y0, y1) (metres in the window).
  void hide(double x0, double x1, double y0, double y1) {
    for (int r = int(y0 / kRes + 0.5); r < int(y1 / kRes + 0.5); ++r)
      for (int c = int(x0 / kRes + 0.5); c < int(x1 / kRes + 0.5); ++c)
        elev.at<float>(r, c) = NAN, cls.at<uint8_t>(r, c) = uint8_t(TerrainClass::unknown);
  }
  cv::Mat run(const NegativeObstacleOptions& o = {}) {
    cv::Mat ev;
    NegativeScratch s;
    negative_obstacles(elev, elev, cls, cell_view, kRes, view, o, ev, s);
    return ev;
  }
};

size_t positive_in(const cv::Mat& ev, double x0, double x1, double y0, double y1, size_t* cells = nullptr) {
  size_t n = 0, all = 0;
  for (int r = int(y0 / kRes + 0.5); r < int(y1 / kRes + 0.5); ++r)
    for (int c = int(x0 / kRes + 0.5); c < int(x1 / kRes + 0.5); ++c) ++all, n += ev.at<float>(r, c) > 0;
  if (cells) *cells = all;
  return n;
}

TEST(terrain_negative, DitchAcrossTheViewIsFound) {
  World w;
  w.hide(8.0, 8.8, 4.0, 8.0);  // 0.8 m wide, 4 m long: 27 degrees wide at 8 m
  const cv::Mat ev = w.run();
  size_t cells = 0;
  const size_t found = positive_in(ev, 8.0, 8.8, 4.0, 8.0, &cells);
  EXPECT_GE(double(found), 0.95 * double(cells)) << found << " of " << cells;
  // Step bound on the ray straight ahead: zB - zs = 0 - 1.2 (1 - 8.8 / 8.0) = 0.12 m.
  EXPECT_NEAR(ev.at<float>(60, 84), 0.12, 0.01);
  // The near lip's row (x 7.9-8.0, where the ground's points stop) belongs to it;
  // nothing else outside the ditch.
  size_t lip = 0;
  EXPECT_GE(double(positive_in(ev, 7.9, 8.0, 4.0, 8.0, &lip)), 0.9 * double(lip));
  EXPECT_EQ(positive_in(ev, 0, 16, 0, 12), positive_in(ev, 7.9, 8.8, 4.0, 8.0));
}

TEST(terrain_negative, AGapTheImageShowsAsAHoleIsNoEvidence) {
  World w;
  w.hide(8.0, 8.8, 4.0, 8.0);
  w.look(8.0, 8.8, 4.0, 8.0, CellView::blind);  // the matcher left these pixels without disparity
  NegativeObstacleOptions o;
  EXPECT_GT(positive_in(w.run(o), 8.0, 8.8, 4.0, 8.0), 0u);  // off by default: every gap is evidence
  o.max_blind_fraction = 0.5;
  cv::Mat ev = w.run(o);
  EXPECT_EQ(positive_in(ev, 0, 16, 0, 12), 0u);
  EXPECT_TRUE(std::isnan(ev.at<float>(60, 84)));  // no evidence, not "no ditch"
  // Seen past (the far wall beyond the hidden cells), or blind in a minority of
  // its cells: a ditch.
  w.look(8.0, 8.8, 4.0, 8.0, CellView::past);
  w.look(8.0, 8.3, 4.0, 8.0, CellView::blind);
  size_t cells = 0;
  EXPECT_GE(double(positive_in(w.run(o), 8.0, 8.8, 4.0, 8.0, &cells)), 0.95 * double(cells));
}

TEST(terrain_negative, NarrowHoleIsBelowTheAngularSpan) {
  World w;
  w.hide(8.0, 8.8, 5.9, 6.3);  // 0.4 m across at 8 m: 2.9 degrees
  const cv::Mat ev = w.run();
  EXPECT_EQ(positive_in(ev, 0, 16, 0, 12), 0u);
  EXPECT_EQ(ev.at<float>(61, 84), 0.f);  // seen by unsuppressed rays: evidence of no obstacle
  NegativeObstacleOptions o;
  o.min_span_deg = 2;
  EXPECT_GT(positive_in(w.run(o), 8.0, 8.8, 5.9, 6.3), 0u);
}

TEST(terrain_negative, ShadowBehindPositiveObstacleIsSuppressed) {
  World w;
  w.hide(8.0, 8.8, 4.0, 8.0);
  // A wall of positive cells just before the gap on the left half of the ditch.
  for (int r = 40; r < 60; ++r)
    for (int c = 76; c < 80; ++c) w.cls.at<uint8_t>(r, c) = uint8_t(TerrainClass::positive_obstacle);
  const cv::Mat ev = w.run();
  // Rays through the wall leave no evidence behind it; the right half is found.
  EXPECT_TRUE(std::isnan(ev.at<float>(50, 84)));
  EXPECT_GT(positive_in(ev, 8.0, 8.8, 6.5, 8.0), 0u);
}

TEST(terrain_negative, OneCellSamplingGapIsNotAnObstacle) {
  World w;
  w.hide(12.0, 12.1, 0, 12);  // a row of missing cells at 12 m (sparse far samples)
  const cv::Mat ev = w.run();
  EXPECT_EQ(positive_in(ev, 0, 16, 0, 12), 0u);
}

}  // namespace
}  // namespace noctua::grid
