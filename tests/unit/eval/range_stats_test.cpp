#include "eval/range_stats.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "rig/depth_accuracy.hpp"

namespace noctua::eval {
namespace {

const RangeCamera kCam{100.0, 0.5, 0.0};  // f B = 50 m px

TEST(RangeHistogram, CountsDepthsPerBinAndSkipsInvalid) {
  RangeHistogram h = make_range_histogram({0, 10, 10});
  cv::Mat d(4, 5, CV_32F, cv::Scalar(10.0f));  // z = 50 / 10 = 5 m -> bin 5
  d.at<float>(0, 0) = NAN;
  d.at<float>(0, 1) = INFINITY;  // no finite depth
  d.at<float>(0, 2) = 0.0f;      // d + doffs = 0: no depth
  d.at<float>(0, 3) = 2.0f;      // z = 25 m: outside
  add_frame(h, d, kCam);
  EXPECT_EQ(h.frames, 1);
  EXPECT_EQ(h.counts[5], 16);
  EXPECT_EQ(h.outside, 1);
  std::int64_t sum = 0;
  for (auto c : h.counts) sum += c;
  EXPECT_EQ(sum, 16);
}

TEST(RangeHistogram, NormalisedByFrameCount) {
  // The same scene seen over 1 and over 3 frames gives the same per-frame histogram.
  cv::Mat d(8, 8, CV_32F);
  for (int r = 0; r < d.rows; ++r)
    for (int c = 0; c < d.cols; ++c) d.at<float>(r, c) = 5.0f + float(r);  // 10 .. 4.17 m
  RangeHistogram one = make_range_histogram({0, 20, 20}), three = make_range_histogram({0, 20, 20});
  add_frame(one, d, kCam);
  for (int k = 0; k < 3; ++k) add_frame(three, d, kCam);
  const auto a = one.per_frame(), b = three.per_frame();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_DOUBLE_EQ(a[i], b[i]) << i;
    EXPECT_EQ(three.counts[i], 3 * one.counts[i]) << i;
  }
  EXPECT_DOUBLE_EQ(a[10], 8.0);  // row 0: d = 5, z = 10 m
}

TEST(RangeHistogram, DoffsShiftsDepth) {
  RangeHistogram h = make_range_histogram({0, 10, 10});
  add_frame(h, cv::Mat(1, 1, CV_32F, cv::Scalar(8.0f)), {100.0, 0.5, 2.0});  // z = 50 / 10
  EXPECT_EQ(h.counts[5], 1);
}

TEST(RangeHistogram, BadInputThrows) {
  EXPECT_THROW(make_range_histogram({10, 10, 5}), Error);
  EXPECT_THROW(make_range_histogram({0, 10, 0}), Error);
  RangeHistogram h = make_range_histogram({0, 10, 10});
  EXPECT_THROW(add_frame(h, cv::Mat(2, 2, CV_8U, cv::Scalar(1)), kCam), Error);
  EXPECT_THROW(add_frame(h, cv::Mat(2, 2, CV_32F, cv::Scalar(1)), RangeCamera{0, 0.5, 0}), Error);
  EXPECT_THROW(add_frame(h, cv::Mat(2, 2, CV_32F, cv::Scalar(1)), RangeCamera{100, -1, 0}), Error);
}

TEST(RangeAccuracy, TheoryIsRigDepthErrorWithMeasuredRms) {
  // The short pair of configs/rig-multifocal.json (f = 949.9 px, B = 0.15 m) with a
  // quarter-pixel disparity error everywhere: dp = 0.25 px.
  const RangeCamera cam{949.9, 0.15, 0.0};
  const double fb = cam.focal_px * cam.baseline_m;
  RangeBins bins{0, 20, 20};
  RangeAccuracy a = make_range_accuracy(bins);
  cv::Mat gt(2, 3, CV_32F), est(2, 3, CV_32F);
  for (int c = 0; c < 3; ++c) {
    gt.at<float>(0, c) = float(fb / 8.5), gt.at<float>(1, c) = float(fb / 2.5);  // bins 8 and 2
  }
  est = gt + 0.25f;
  est.at<float>(1, 2) = NAN;  // not scored
  add_frame(a, est, gt, cam);
  EXPECT_EQ(a.n_total, 5);
  EXPECT_NEAR(a.disparity_rms_px(), 0.25, 1e-6);
  // dz = Z^2 dp / (f B) at the bin centre, through noctua-rig's function and by hand
  // (8.5^2 * 0.25 / 142.485 = 0.126768 m).
  EXPECT_NEAR(a.theoretical_dz(8), rig::depth_error_m(8.5, cam.focal_px, cam.baseline_m, 0.25), 1e-6);
  EXPECT_NEAR(a.theoretical_dz(8), 8.5 * 8.5 * 0.25 / fb, 1e-6);
  EXPECT_NEAR(a.theoretical_dz(8), 0.126768, 1e-6);
  // Measured: Z(d) - Z(d + 0.25) exactly; within 3 % of the first-order dz (d / (d + dp) = 0.985 here).
  const double d8 = double(gt.at<float>(0, 0));
  EXPECT_NEAR(a.empirical_dz(8), fb / d8 - fb / (d8 + 0.25), 1e-4);
  EXPECT_NEAR(a.empirical_dz(8), a.theoretical_dz(8), 0.03 * a.theoretical_dz(8));
  EXPECT_EQ(a.n[8], 3);
  EXPECT_EQ(a.n[2], 2);
  EXPECT_TRUE(std::isnan(a.empirical_dz(5)));  // empty bin
}

TEST(RangeAccuracy, SizeMismatchThrows) {
  RangeAccuracy a = make_range_accuracy({0, 10, 10});
  EXPECT_THROW(add_frame(a, cv::Mat(2, 2, CV_32F, cv::Scalar(1)), cv::Mat(2, 3, CV_32F, cv::Scalar(1)), kCam), Error);
  EXPECT_TRUE(std::isnan(a.disparity_rms_px()));
}

}  // namespace
}  // namespace noctua::eval
