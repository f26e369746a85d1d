// Avoidance windows: the geometry (3/5 windows, a wider centre, the row band),
// each method's thresholds at, just below and just above T and r, the 30 %
// weighting of missing disparity, turn-around when every window is blocked,
// and the steering angle from the camera model.
#include "detect/avoidance_windows.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "expect_error.hpp"

namespace {
using namespace noctua;
using namespace noctua::detect;
const float kNaN = std::numeric_limits<float>::quiet_NaN();

// 100 x 10 image, 3 equal-ish windows of 33/34/33 columns unless the options say otherwise.
const stereo::StereoGeometry kCam{50, 50, 49.5, 4.5, 0.1, 0};

AvoidanceOptions opts(const std::string& method, double t = 20, double rate = 0.1) {
  AvoidanceOptions o;
  o.method = method, o.threshold_px = t, o.rate = rate;
  return o;
}

// Sets the first `n` pixels (row-major) of window rect `w` of `d` to `value`.
void fill_first(cv::Mat& d, const cv::Rect& w, int n, float value) {
  for (int k = 0; k < n; ++k) d.at<float>(w.y + k / w.width, w.x + k % w.width) = value;
}

TEST(AvoidanceWindows, ThreeAndFiveWindowsTileTheImage) {
  AvoidanceOptions o;
  auto r3 = window_layout({100, 10}, o, "d.exr");
  ASSERT_EQ(r3.size(), 3u);
  EXPECT_EQ(r3[0], cv::Rect(0, 0, 33, 10));
  EXPECT_EQ(r3[1], cv::Rect(33, 0, 34, 10));
  EXPECT_EQ(r3[2], cv::Rect(67, 0, 33, 10));
  o.windows = 5;
  auto r5 = window_layout({100, 10}, o, "d.exr");
  ASSERT_EQ(r5.size(), 5u);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(r5[size_t(k)], cv::Rect(20 * k, 0, 20, 10));
}

TEST(AvoidanceWindows, WiderCentreAndRowBand) {
  AvoidanceOptions o;
  o.centre_ratio = 2;  // 1 : 2 : 1 of 100 columns
  o.band_top = 0.2, o.band_bottom = 0.7;
  auto r = window_layout({100, 10}, o, "d.exr");
  EXPECT_EQ(r[0], cv::Rect(0, 2, 25, 5));
  EXPECT_EQ(r[1], cv::Rect(25, 2, 50, 5));
  EXPECT_EQ(r[2], cv::Rect(75, 2, 25, 5));
  o.windows = 5, o.centre_ratio = 3;  // 1 1 3 1 1 of 70 columns
  auto r5 = window_layout({70, 10}, o, "d.exr");
  EXPECT_EQ(r5[1], cv::Rect(10, 2, 10, 5));
  EXPECT_EQ(r5[2], cv::Rect(20, 2, 30, 5));
  EXPECT_EQ(r5[4], cv::Rect(60, 2, 10, 5));
}

TEST(AvoidanceWindows, AbsurdSizesAreNamedErrors) {
  AvoidanceOptions o;
  o.windows = 4;
  EXPECT_CONTAINS(test::error_message([&] { window_layout({100, 10}, o, "d.exr"); }, ExitCode::kUsage),
                  "avoid.windows = 4");
  o.windows = 5, o.centre_ratio = 0.25;  // side windows 1/4.25 of 4 px: less than 1 px
  const std::string m = test::error_message([&] { window_layout({4, 10}, o, "d.exr"); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "d.exr");
  EXPECT_CONTAINS(m, "avoid.");
  o = AvoidanceOptions{};
  o.band_top = 0.5, o.band_bottom = 0.52;  // 0.2 rows of 10
  EXPECT_CONTAINS(test::error_message([&] { window_layout({100, 10}, o, "d.exr"); }, ExitCode::kUsage),
                  "avoid.band_bottom");
  o.band_top = 0.6, o.band_bottom = 0.4;
  EXPECT_CONTAINS(test::error_message([&] { window_layout({100, 10}, o, "d.exr"); }, ExitCode::kUsage),
                  "avoid.band_bottom = 0.4");
}

TEST(AvoidanceWindows, NearMeansStrictlyAboveT) {
  cv::Mat d(10, 100, CV_32F, cv::Scalar(5.f));
  const auto w = window_layout(d.size(), AvoidanceOptions{}, "")[1];
  fill_first(d, w, 3, 20.f);           // at T: not near
  fill_first(d, w, 2, 20.001f);        // just above
  d.at<float>(w.y + 5, w.x) = 19.999f;  // just below
  const auto r = decide_avoidance(d, kCam, opts("threshold"), "");
  EXPECT_EQ(r.windows[1].near, 2u);
  EXPECT_EQ(r.windows[1].valid, 340u);
}

TEST(AvoidanceWindows, ThresholdRateAtJustBelowAndAbove) {
  // Centre window: 34 x 10 = 340 pixels; r = 0.1 -> 34 near pixels block it.
  for (const auto& [near, want] : std::vector<std::pair<int, Decision>>{
           {33, Decision::forward}, {34, Decision::right}, {35, Decision::right}}) {
    cv::Mat d(10, 100, CV_32F, cv::Scalar(5.f));
    const auto rects = window_layout(d.size(), AvoidanceOptions{}, "");
    fill_first(d, rects[1], near, 30.f);
    d(rects[0]).setTo(8.f);  // left nearer than right (5): steer right
    const auto r = decide_avoidance(d, kCam, opts("threshold"), "");
    EXPECT_EQ(r.decision, want) << near << " near pixels";
    EXPECT_EQ(r.windows[1].blocked, near >= 34);
  }
  // The side with the lower mean wins; here left.
  cv::Mat d(10, 100, CV_32F, cv::Scalar(30.f));
  const auto rects = window_layout(d.size(), AvoidanceOptions{}, "");
  d(rects[0]).setTo(4.f);
  d(rects[2]).setTo(6.f);
  const auto r = decide_avoidance(d, kCam, opts("threshold"), "");
  EXPECT_EQ(r.decision, Decision::left);
  EXPECT_EQ(r.window, 0);
}

TEST(AvoidanceWindows, ThresholdPoolsSidesOfFiveWindows) {
  AvoidanceOptions o = opts("threshold");
  o.windows = 5;
  cv::Mat d(10, 100, CV_32F, cv::Scalar(30.f));
  const auto rects = window_layout(d.size(), o, "");
  // Left side: 2 and 12 (pooled 7); right side: 1 (the farthest window) and 15 (pooled 8).
  d(rects[0]).setTo(2.f), d(rects[1]).setTo(12.f), d(rects[3]).setTo(15.f), d(rects[4]).setTo(1.f);
  const auto r = decide_avoidance(d, kCam, o, "");
  EXPECT_EQ(r.decision, Decision::left);
  EXPECT_EQ(r.window, 0);  // the side's farthest window
}

TEST(AvoidanceWindows, MeanSteersToTheSmallestMean) {
  cv::Mat d(10, 100, CV_32F, cv::Scalar(10.f));
  const auto rects = window_layout(d.size(), AvoidanceOptions{}, "");
  d(rects[2]).setTo(9.5f);
  auto r = decide_avoidance(d, kCam, opts("mean"), "");
  EXPECT_EQ(r.decision, Decision::right);
  d(rects[1]).setTo(9.0f);
  r = decide_avoidance(d, kCam, opts("mean"), "");
  EXPECT_EQ(r.decision, Decision::forward);
  // Missing disparity is no evidence of free space: a window without any is never chosen.
  d(rects[0]).setTo(kNaN);
  r = decide_avoidance(d, kCam, opts("mean"), "");
  EXPECT_EQ(r.decision, Decision::forward);
  EXPECT_FALSE(r.windows[0].mean.has_value());
  d.setTo(kNaN);
  r = decide_avoidance(d, kCam, opts("mean"), "");
  EXPECT_EQ(r.decision, Decision::turn_around);
  EXPECT_FALSE(r.steer_angle_rad.has_value());
}

TEST(AvoidanceWindows, MissingDisparityWeighsThirtyPercentOfANearPixel) {
  // Centre: 340 pixels, r = 0.1 -> score 34 blocks. 10 missing = 3 near.
  auto centre_score = [](int near, int missing) {
    cv::Mat d(10, 100, CV_32F, cv::Scalar(5.f));
    const auto rects = window_layout(d.size(), AvoidanceOptions{}, "");
    fill_first(d, rects[1], near + missing, kNaN);
    fill_first(d, rects[1], near, 30.f);
    return decide_avoidance(d, kCam, opts("multi_threshold"), "");
  };
  EXPECT_DOUBLE_EQ(centre_score(3, 0).windows[1].blocked_score, centre_score(0, 10).windows[1].blocked_score);
  EXPECT_TRUE(centre_score(31, 10).windows[1].blocked);  // 31 + 3 = 34: at r
  EXPECT_EQ(centre_score(31, 9).decision, Decision::forward);
  EXPECT_EQ(centre_score(31, 9).windows[1].blocked, false);     // 33.7: just below
  EXPECT_EQ(centre_score(0, 113).windows[1].blocked, false);    // 33.9
  EXPECT_EQ(centre_score(0, 114).windows[1].blocked, true);     // 34.2: just above
  EXPECT_EQ(centre_score(0, 114).decision, Decision::left);     // both sides free and equal: left
  // As the threshold method would see it: missing pixels are not near.
  EXPECT_EQ(centre_score(0, 340).windows[1].near_rate, 0.0);
}

TEST(AvoidanceWindows, MultiThresholdPicksTheFreestWindowOrTurnsAround) {
  cv::Mat d(10, 100, CV_32F, cv::Scalar(30.f));  // everything near: all blocked
  const auto rects = window_layout(d.size(), AvoidanceOptions{}, "");
  auto r = decide_avoidance(d, kCam, opts("multi_threshold"), "");
  EXPECT_EQ(r.decision, Decision::turn_around);
  EXPECT_EQ(r.window, -1);
  // Every window missing: 0.3 >= r = 0.1 blocks all as well.
  d.setTo(kNaN);
  EXPECT_EQ(decide_avoidance(d, kCam, opts("multi_threshold"), "").decision, Decision::turn_around);
  // ... and with r = 0.31, where missing pixels alone would block nothing, every window is blind.
  EXPECT_EQ(decide_avoidance(d, kCam, opts("multi_threshold", 20, 0.31), "").decision, Decision::turn_around);
  // The right window free: steer right.
  d.setTo(30.f);
  d(rects[2]).setTo(3.f);
  r = decide_avoidance(d, kCam, opts("multi_threshold"), "");
  EXPECT_EQ(r.decision, Decision::right);
  EXPECT_FALSE(r.windows[2].blocked);
}

TEST(AvoidanceWindows, BlindMeansTurnAroundForEveryMethod) {
  const float inf = std::numeric_limits<float>::infinity();
  for (const char* method : {"mean", "threshold", "multi_threshold"})
    for (double rate : {0.1, 0.31, 1.0})
      for (float blind : {kNaN, inf, -inf}) {
        cv::Mat d(10, 100, CV_32F, cv::Scalar(blind));
        const auto r = decide_avoidance(d, kCam, opts(method, 20, rate), "");
        EXPECT_EQ(r.decision, Decision::turn_around) << method << " rate " << rate << " value " << blind;
        EXPECT_FALSE(r.steer_angle_rad.has_value());
        for (const auto& w : r.windows) EXPECT_TRUE(w.blind && w.blocked) << method;
      }
}

TEST(AvoidanceWindows, AWindowWithTooLittleDisparityIsNeverFree) {
  // Every window far (2 px) but the centre sees only 49 % of its 340 pixels: below
  // min_valid_fraction 0.5 it is blind, so no method goes forward into it.
  cv::Mat d(10, 100, CV_32F, cv::Scalar(2.f));
  const auto rects = window_layout(d.size(), AvoidanceOptions{}, "");
  fill_first(d, rects[1], 340 - 166, kNaN);  // 166 of 340 valid: 48.8 %
  d(rects[0]).setTo(3.f);                    // left nearer than right: steer right
  fill_first(d, rects[0], 10, kNaN);         // (and a higher multi_threshold score)
  for (const char* method : {"mean", "threshold", "multi_threshold"}) {
    AvoidanceOptions o = opts(method, 20, 1.0);  // rate 1: nothing but blindness blocks
    auto r = decide_avoidance(d, kCam, o, "");
    EXPECT_TRUE(r.windows[1].blind) << method;
    EXPECT_EQ(r.decision, Decision::right) << method;
    // At exactly the share (170 of 340) the centre is sighted again.
    cv::Mat e = d.clone();
    e(rects[1]).setTo(2.f);
    fill_first(e, rects[1], 170, kNaN);
    r = decide_avoidance(e, kCam, o, "");
    EXPECT_FALSE(r.windows[1].blind) << method;
    EXPECT_EQ(r.decision, Decision::forward) << method;
    // One sighted pixel per window is blind whatever min_valid_fraction allows (0.01 of 330 > 1).
    cv::Mat one(10, 100, CV_32F, cv::Scalar(kNaN));
    for (const auto& w : rects) one.at<float>(w.y, w.x) = 2.f;
    o.min_valid_fraction = 0.01;
    EXPECT_EQ(decide_avoidance(one, kCam, o, "").decision, Decision::turn_around) << method;
  }
  AvoidanceOptions bad;
  bad.min_valid_fraction = 0;
  EXPECT_CONTAINS(test::error_message([&] { window_layout({100, 10}, bad, "d.exr"); }, ExitCode::kUsage),
                  "avoid.min_valid_fraction = 0");
}

TEST(AvoidanceWindows, NegativeAndHugeDisparitiesAreMissingNotNear) {
  // A centre full of 1e30 would be "near" if trusted, -5 "far": both are missing.
  cv::Mat d(10, 100, CV_32F, cv::Scalar(5.f));
  const auto rects = window_layout(d.size(), AvoidanceOptions{}, "");
  d(rects[1]).setTo(1e30f);
  fill_first(d, rects[1], 170, -5.f);
  d.at<float>(rects[1].y + 9, rects[1].x + 33) = 101.f;  // wider than the 100 px image
  const auto r = decide_avoidance(d, kCam, opts("threshold"), "");
  EXPECT_EQ(r.windows[1].valid, 0u);
  EXPECT_EQ(r.windows[1].near, 0u);
  EXPECT_TRUE(r.windows[1].blind);
  EXPECT_EQ(r.decision, Decision::left);  // both sides 5 px: the tie goes left
}

TEST(AvoidanceWindows, SteeringAngleFromTheChosenColumn) {
  cv::Mat d(10, 100, CV_32F, cv::Scalar(30.f));
  const auto rects = window_layout(d.size(), AvoidanceOptions{}, "");
  d(rects[0]).setTo(2.f);
  const auto r = decide_avoidance(d, kCam, opts("mean"), "");
  ASSERT_EQ(r.decision, Decision::left);
  EXPECT_DOUBLE_EQ(r.windows[0].centre_u, 16.0);
  EXPECT_DOUBLE_EQ(*r.steer_angle_rad, std::atan((16.0 - 49.5) / 50.0));
  EXPECT_LT(*r.steer_angle_rad, 0);  // left is negative (camera x right)
}

TEST(AvoidanceWindows, OverlayMarksTheChosenWindow) {
  cv::Mat d(60, 120, CV_32F, cv::Scalar(30.f));
  const auto rects = window_layout(d.size(), AvoidanceOptions{}, "");
  d(rects[2]).setTo(2.f);
  const auto r = decide_avoidance(d, kCam, opts("threshold"), "");
  cv::Mat rgb(70, 120, CV_8UC3, cv::Scalar(0, 0, 0));
  draw_avoidance(rgb, r);
  EXPECT_EQ(rgb.at<cv::Vec3b>(0, 100), cv::Vec3b(40, 210, 60));  // free (green) top edge of the right window
  EXPECT_EQ(rgb.at<cv::Vec3b>(0, 60), cv::Vec3b(230, 40, 40));   // blocked centre (red)
  EXPECT_EQ(rgb.at<cv::Vec3b>(65, 60), cv::Vec3b(0, 0, 0));      // the legend rows stay untouched
}

}  // namespace
