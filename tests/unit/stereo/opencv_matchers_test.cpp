#include "stereo/opencv_matchers.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "core/parallel.hpp"
#include "stereo/input_conversion.hpp"
#include "stereo_test_util.hpp"

namespace noctua::stereo {
namespace {

using test::error_message;

struct Score {
  double density = 0;    // valid / interior pixels
  double correct = 0;    // round(disparity) == d among valid interior pixels
  int out_of_range = 0;  // finite values outside [min, max] anywhere (sentinels)
  int infinite = 0;
};

Score score(const cv::Mat& disp, int d, const DisparityRange& range, int margin) {
  Score s;
  EXPECT_EQ(disp.type(), CV_32FC1);
  const int x0 = opencv_num_disparities(range) + margin, x1 = disp.cols - margin;
  const int y0 = margin, y1 = disp.rows - margin;
  size_t total = 0, valid = 0, good = 0;
  for (int y = 0; y < disp.rows; ++y)
    for (int x = 0; x < disp.cols; ++x) {
      const float v = disp.at<float>(y, x);
      if (std::isinf(v)) ++s.infinite;
      if (std::isfinite(v) && (v < range.min || v > range.max)) ++s.out_of_range;
      if (y < y0 || y >= y1 || x < x0 || x >= x1) continue;
      ++total;
      if (std::isnan(v)) continue;
      ++valid;
      if (std::lround(v) == d) ++good;
    }
  s.density = total ? double(valid) / total : 0;
  s.correct = valid ? double(good) / valid : 0;
  return s;
}

class OpenCvMatcher : public ::testing::TestWithParam<std::string> {};

TEST_P(OpenCvMatcher, RecoversAConstantShift) {
  const int d = 7;
  const DisparityRange range{0, 32};
  const auto pair = test::shifted_texture(120, 200, d);
  const OptionSet set = test::all_matcher_options();
  const auto matcher = test::make_matcher(GetParam(), set);
  ASSERT_TRUE(matcher);
  const cv::Mat disp = matcher->match(pair.left, pair.right, range);
  ASSERT_EQ(disp.type(), CV_32FC1);
  ASSERT_EQ(disp.size(), pair.left.size());
  const Score s = score(disp, d, range, 12);
  EXPECT_GT(s.density, 0.80);
  EXPECT_GE(s.correct, 0.95);
  EXPECT_EQ(s.out_of_range, 0) << "OpenCV's invalid sentinel leaked";
  EXPECT_EQ(s.infinite, 0);
  // The border that cannot be matched (x < numDisparities) is NaN, not -1 or -16.
  EXPECT_TRUE(std::isnan(disp.at<float>(60, 2)));
}

TEST_P(OpenCvMatcher, RecoversAShiftWithANonZeroMinimum) {
  const int d = 13;
  const DisparityRange range{8, 40};
  const auto pair = test::shifted_texture(100, 200, d, 777);
  const auto matcher = test::make_matcher(GetParam(), test::all_matcher_options());
  ASSERT_TRUE(matcher);
  const Score s = score(matcher->match(pair.left, pair.right, range), d, range, 12);
  EXPECT_GT(s.density, 0.80);
  EXPECT_GE(s.correct, 0.95);
  EXPECT_EQ(s.out_of_range, 0);
}

TEST_P(OpenCvMatcher, BitIdenticalForOneAndTwoThreads) {
  const auto pair = test::shifted_texture(120, 240, 9, 4242);
  const DisparityRange range{0, 48};
  const auto matcher = test::make_matcher(GetParam(), test::all_matcher_options());
  ASSERT_TRUE(matcher);
  cv::Mat one, two;
  run_with_threads(1, [&] { one = matcher->match(pair.left, pair.right, range); });
  run_with_threads(2, [&] { two = matcher->match(pair.left, pair.right, range); });
  ASSERT_FALSE(one.empty());
  EXPECT_TRUE(test::bit_identical(one, two));
}

TEST_P(OpenCvMatcher, SixteenBitWithEightSignificantBitsEqualsEightBit) {
  const auto pair = test::shifted_texture(100, 200, 5, 99);
  cv::Mat left16, right16;
  pair.left.convertTo(left16, CV_16U);
  pair.right.convertTo(right16, CV_16U);
  InputConversion conv;
  conv.bits = 8;
  const cv::Mat left8 = to_8bit(to_gray(left16, "left"), conv);
  const cv::Mat right8 = to_8bit(to_gray(right16, "right"), conv);
  ASSERT_EQ(left8.type(), CV_8UC1);
  EXPECT_EQ(cv::norm(left8, pair.left, cv::NORM_INF), 0);
  const auto matcher = test::make_matcher(GetParam(), test::all_matcher_options());
  ASSERT_TRUE(matcher);
  const DisparityRange range{0, 16};
  EXPECT_TRUE(test::bit_identical(matcher->match(left8, right8, range),
                                  matcher->match(pair.left, pair.right, range)));
}

TEST_P(OpenCvMatcher, RejectsMismatchedOrUnsupportedInput) {
  const auto matcher = test::make_matcher(GetParam(), test::all_matcher_options());
  ASSERT_TRUE(matcher);
  const auto pair = test::shifted_texture(60, 160, 3);
  const DisparityRange range{0, 16};
  std::string m = error_message([&] { matcher->match(pair.left, pair.right.colRange(0, 150), range); },
                                ExitCode::kUsage);
  EXPECT_CONTAINS(m, GetParam());
  EXPECT_CONTAINS(m, "size");
  cv::Mat l16, r16;
  pair.left.convertTo(l16, CV_16U);
  pair.right.convertTo(r16, CV_16U);
  error_message([&] { matcher->match(l16, r16, range); }, ExitCode::kUsage);  // 8-bit only
  error_message([&] { matcher->match(pair.left, pair.right, DisparityRange{10, 10}); }, ExitCode::kUsage);
  error_message([&] { matcher->match(pair.left, pair.right, DisparityRange{0, 200}); }, ExitCode::kUsage);
}

TEST_P(OpenCvMatcher, RejectsEvenBlockSize) {
  OptionSet set = test::all_matcher_options();
  const std::string key = find_matcher(GetParam())->prefix + "blockSize";
  set.apply_assignment(key + "=8", "--set");
  EXPECT_CONTAINS(error_message([&] { test::make_matcher(GetParam(), set); }, ExitCode::kUsage), key + " = 8");
}

INSTANTIATE_TEST_SUITE_P(BmAndSgbm, OpenCvMatcher, ::testing::Values("opencv-bm", "opencv-sgbm"),
                         [](const auto& info) { return info.param == "opencv-bm" ? std::string("bm") : "sgbm"; });

TEST(OpenCvSgbm, P2MustExceedP1) {
  OptionSet set = test::all_matcher_options();
  set.apply_assignment("sgbm.P1=300", "--set");
  set.apply_assignment("sgbm.P2=300", "--set");
  std::string m = error_message([&] { test::make_matcher("opencv-sgbm", set); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "opencv-sgbm");
  EXPECT_CONTAINS(m, "sgbm.P2 = 300");
  set.apply_assignment("sgbm.P2=100", "--set");
  EXPECT_CONTAINS(error_message([&] { test::make_matcher("opencv-sgbm", set); }, ExitCode::kUsage), "sgbm.P2");
  set.apply_assignment("sgbm.P2=301", "--set");
  EXPECT_NO_THROW(test::make_matcher("opencv-sgbm", set));
}

TEST(OpenCvSgbm, EveryViolationIsListed) {
  OptionSet set = test::all_matcher_options();
  set.apply_assignment("sgbm.blockSize=4", "--set");
  set.apply_assignment("sgbm.P2=10", "--set");
  std::string m = error_message([&] { test::make_matcher("opencv-sgbm", set); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "sgbm.blockSize = 4");
  EXPECT_CONTAINS(m, "sgbm.P2 = 10");
}

TEST(OpenCvBm, EvenPreFilterSizeIsRejected) {
  OptionSet set = test::all_matcher_options();
  set.apply_assignment("bm.preFilterSize=10", "--set");
  EXPECT_CONTAINS(error_message([&] { test::make_matcher("opencv-bm", set); }, ExitCode::kUsage),
                  "bm.preFilterSize = 10");
}

TEST(OpenCvMatchers, NumDisparitiesIsTheSpanRoundedUpTo16) {
  EXPECT_EQ(opencv_num_disparities({0, 85}), 96);
  EXPECT_EQ(opencv_num_disparities({0, 16}), 16);
  EXPECT_EQ(opencv_num_disparities({-8, 24}), 32);
  EXPECT_EQ(opencv_num_disparities({0, 17}), 32);
  EXPECT_EQ(opencv_num_disparities({0, 1}), 16);
  EXPECT_EQ(opencv_num_disparities({10, 74}), 64);
}

TEST(OpenCvMatchers, FixedToFloat) {
  cv::Mat fixed(1, 5, CV_16SC1);
  fixed.at<int16_t>(0, 0) = -16;  // OpenCV's invalid for minDisparity 0
  fixed.at<int16_t>(0, 1) = 0;
  fixed.at<int16_t>(0, 2) = 24;
  fixed.at<int16_t>(0, 3) = 1;
  fixed.at<int16_t>(0, 4) = -1;
  const cv::Mat f = opencv_fixed_to_float(fixed, 0);
  ASSERT_EQ(f.type(), CV_32FC1);
  EXPECT_TRUE(std::isnan(f.at<float>(0, 0)));
  EXPECT_EQ(f.at<float>(0, 1), 0.0f);
  EXPECT_EQ(f.at<float>(0, 2), 1.5f);
  EXPECT_EQ(f.at<float>(0, 3), 0.0625f);
  EXPECT_TRUE(std::isnan(f.at<float>(0, 4)));

  cv::Mat neg(1, 3, CV_16SC1);
  neg.at<int16_t>(0, 0) = -9 * 16;  // invalid for minDisparity -8
  neg.at<int16_t>(0, 1) = -8 * 16;  // the minimum itself is valid
  neg.at<int16_t>(0, 2) = -40;
  const cv::Mat g = opencv_fixed_to_float(neg, -8);
  EXPECT_TRUE(std::isnan(g.at<float>(0, 0)));
  EXPECT_EQ(g.at<float>(0, 1), -8.0f);
  EXPECT_EQ(g.at<float>(0, 2), -2.5f);
}

TEST(OpenCvMatchers, DefaultOptionsAreValid) {
  EXPECT_TRUE(OpenCvBmOptions{}.violations().empty());
  EXPECT_TRUE(OpenCvSgbmOptions{}.violations().empty());
  const OptionSet set = test::all_matcher_options();
  EXPECT_TRUE(set.violations().empty()) << ::testing::PrintToString(set.violations());
  EXPECT_EQ(set.get_int("sgbm.P1"), 200);
  EXPECT_EQ(set.get_int("sgbm.P2"), 800);
  EXPECT_EQ(set.get_string("sgbm.mode"), "3way");
  EXPECT_EQ(set.get_int("bm.blockSize"), 9);
}

}  // namespace
}  // namespace noctua::stereo
