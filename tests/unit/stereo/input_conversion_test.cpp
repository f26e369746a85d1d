#include "stereo/input_conversion.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "stereo_test_util.hpp"

namespace noctua::stereo {
namespace {

using test::error_message;

cv::Mat row16(std::initializer_list<int> values) {
  cv::Mat m(1, static_cast<int>(values.size()), CV_16UC1);
  int i = 0;
  for (int v : values) m.at<uint16_t>(0, i++) = static_cast<uint16_t>(v);
  return m;
}

TEST(ToGray, RgbGivesRec601Luma) {
  cv::Mat rgb(16, 16, CV_8UC3);
  cv::RNG rng(3);
  rng.fill(rgb, cv::RNG::UNIFORM, 0, 256);
  rgb.at<cv::Vec3b>(0, 0) = cv::Vec3b(255, 0, 0);  // pure red (RGB order)
  rgb.at<cv::Vec3b>(0, 1) = cv::Vec3b(0, 0, 255);  // pure blue
  const cv::Mat g = to_gray(rgb, "left.png");
  ASSERT_EQ(g.type(), CV_8UC1);
  ASSERT_EQ(g.size(), rgb.size());
  int worst = 0;
  for (int y = 0; y < rgb.rows; ++y)
    for (int x = 0; x < rgb.cols; ++x) {
      const cv::Vec3b p = rgb.at<cv::Vec3b>(y, x);
      const double luma = 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2];
      worst = std::max(worst, static_cast<int>(std::ceil(std::abs(g.at<uint8_t>(y, x) - luma))));
    }
  EXPECT_LE(worst, 1);
  EXPECT_NEAR(g.at<uint8_t>(0, 0), 76, 1);  // 0.299 * 255: red weighs more than blue
  EXPECT_NEAR(g.at<uint8_t>(0, 1), 29, 1);  // 0.114 * 255
}

TEST(ToGray, RgbaAnd16BitAndGray) {
  cv::Mat rgba(2, 2, CV_8UC4, cv::Scalar(0, 255, 0, 7));
  const cv::Mat g = to_gray(rgba, "x");
  ASSERT_EQ(g.type(), CV_8UC1);
  EXPECT_NEAR(g.at<uint8_t>(0, 0), 150, 1);  // 0.587 * 255

  cv::Mat rgb16(2, 2, CV_16UC3, cv::Scalar(10000, 10000, 10000));
  const cv::Mat g16 = to_gray(rgb16, "x");
  ASSERT_EQ(g16.type(), CV_16UC1);
  EXPECT_NEAR(g16.at<uint16_t>(0, 0), 10000, 1);

  const cv::Mat gray = row16({1, 2, 3});
  EXPECT_EQ(cv::norm(to_gray(gray, "x"), gray, cv::NORM_INF), 0);
}

TEST(ToGray, FloatOrOddChannelCountsAreErrors) {
  EXPECT_CONTAINS(error_message([] { to_gray(cv::Mat(2, 2, CV_32FC1, cv::Scalar(1)), "disp.exr"); }, ExitCode::kUsage),
                  "disp.exr");
  error_message([] { to_gray(cv::Mat(2, 2, CV_32FC3, cv::Scalar(1, 1, 1)), "x"); }, ExitCode::kUsage);
  error_message([] { to_gray(cv::Mat(2, 2, CV_8UC2, cv::Scalar(1, 1)), "x"); }, ExitCode::kUsage);
}

TEST(To8Bit, ShiftWith14Bits) {
  InputConversion c;
  c.to8bit = "shift";
  c.bits = 14;
  const cv::Mat out = to_8bit(row16({16383, 0, 8192, 64, 4096, 65535}), c);
  ASSERT_EQ(out.type(), CV_8UC1);
  EXPECT_EQ(out.at<uint8_t>(0, 0), 255);
  EXPECT_EQ(out.at<uint8_t>(0, 1), 0);
  EXPECT_EQ(out.at<uint8_t>(0, 2), 128);
  EXPECT_EQ(out.at<uint8_t>(0, 3), 1);   // 64 / 2^6
  EXPECT_EQ(out.at<uint8_t>(0, 4), 64);
  EXPECT_EQ(out.at<uint8_t>(0, 5), 255);  // saturated, not wrapped
}

TEST(To8Bit, ShiftWith16BitsAndDefaults) {
  InputConversion c;  // shift, 16 bits
  const cv::Mat out = to_8bit(row16({65535, 256, 0, 32768}), c);
  EXPECT_EQ(out.at<uint8_t>(0, 0), 255);
  EXPECT_EQ(out.at<uint8_t>(0, 1), 1);
  EXPECT_EQ(out.at<uint8_t>(0, 2), 0);
  EXPECT_EQ(out.at<uint8_t>(0, 3), 128);
}

TEST(To8Bit, ShiftWith8BitsIsIdentityOnDataThatFits) {
  InputConversion c;
  c.bits = 8;
  cv::Mat v(1, 256, CV_16UC1);
  for (int i = 0; i < 256; ++i) v.at<uint16_t>(0, i) = static_cast<uint16_t>(i);
  const cv::Mat out = to_8bit(v, c);
  ASSERT_EQ(out.type(), CV_8UC1);
  for (int i = 0; i < 256; ++i) ASSERT_EQ(out.at<uint8_t>(0, i), i) << i;
}

TEST(To8Bit, EightBitPassesThrough) {
  InputConversion c;
  c.to8bit = "range";
  c.low = 100;
  c.high = 200;
  cv::Mat g(1, 3, CV_8UC1, cv::Scalar(42));
  EXPECT_EQ(cv::norm(to_8bit(g, c), g, cv::NORM_INF), 0);
}

TEST(To8Bit, RangeMapsLowAndHighWithSaturation) {
  InputConversion c;
  c.to8bit = "range";
  c.low = 1000;
  c.high = 2000;
  const cv::Mat out = to_8bit(row16({1000, 2000, 1400, 500, 3000}), c);
  EXPECT_EQ(out.at<uint8_t>(0, 0), 0);
  EXPECT_EQ(out.at<uint8_t>(0, 1), 255);
  EXPECT_EQ(out.at<uint8_t>(0, 2), 102);  // 0.4 * 255
  EXPECT_EQ(out.at<uint8_t>(0, 3), 0);
  EXPECT_EQ(out.at<uint8_t>(0, 4), 255);
}

TEST(To8Bit, MinmaxStretchesEachFrame) {
  InputConversion c;
  c.to8bit = "minmax";
  const cv::Mat out = to_8bit(row16({3000, 5000, 4000}), c);
  EXPECT_EQ(out.at<uint8_t>(0, 0), 0);
  EXPECT_EQ(out.at<uint8_t>(0, 1), 255);
  EXPECT_NEAR(out.at<uint8_t>(0, 2), 128, 1);
}

TEST(To8Bit, PercentileIgnoresOutliers) {
  InputConversion c;
  c.to8bit = "percentile";
  c.percentile_low = 1;
  c.percentile_high = 99;
  cv::Mat v(10, 100, CV_16UC1);
  for (int i = 0; i < 1000; ++i) v.at<uint16_t>(i / 100, i % 100) = static_cast<uint16_t>(10000 + i);
  v.at<uint16_t>(0, 0) = 0;        // cold outlier
  v.at<uint16_t>(9, 99) = 65535;   // hot outlier
  const cv::Mat out = to_8bit(v, c);
  // Without outlier rejection the interior would be squeezed into ~4 grey levels.
  EXPECT_EQ(out.at<uint8_t>(0, 0), 0);
  EXPECT_EQ(out.at<uint8_t>(9, 99), 255);
  EXPECT_LE(out.at<uint8_t>(0, 10), 1);                 // 10010 is at the 1st percentile
  EXPECT_GE(out.at<uint8_t>(9, 89), 254);                // 10989 is at the 99th
  EXPECT_NEAR(out.at<uint8_t>(5, 0), 128, 2);            // the median is mid-grey
}

TEST(InputConversion, ViolationsWhenHighDoesNotExceedLow) {
  InputConversion c;
  EXPECT_TRUE(c.violations("input.").empty());
  c.to8bit = "range";
  c.low = 5000;
  c.high = 5000;
  auto v = c.violations("input.");
  ASSERT_EQ(v.size(), 1u);
  EXPECT_CONTAINS(v[0], "input.high");
  EXPECT_CONTAINS(v[0], "input.low");
  c.high = 100;
  EXPECT_EQ(c.violations("input.").size(), 1u);
  c.high = 6000;
  EXPECT_TRUE(c.violations("input.").empty());

  c.to8bit = "percentile";
  c.percentile_low = 60;
  c.percentile_high = 40;
  v = c.violations("input.");
  ASSERT_EQ(v.size(), 1u);
  EXPECT_CONTAINS(v[0], "input.percentile_high");
  c.to8bit = "shift";  // the other mapping's fields do not matter
  EXPECT_TRUE(c.violations("input.").empty());
}

TEST(InputConversion, OptionsDeclareAndLoad) {
  OptionSet set;
  declare_options(set, "input.", InputConversion{});
  EXPECT_EQ(set.get_string("input.to8bit"), "shift");
  EXPECT_EQ(set.get_int("input.bits"), 16);
  set.apply_assignment("input.bits=14", "--set");
  set.apply_assignment("input.to8bit=range", "--set");
  const auto c = load_options<InputConversion>(set, "input.");
  EXPECT_EQ(c.bits, 14);
  EXPECT_EQ(c.to8bit, "range");
  set.apply_assignment("input.bits=7", "--set");
  set.apply_assignment("input.to8bit=log", "--set");
  EXPECT_EQ(set.violations().size(), 2u);
}

}  // namespace
}  // namespace noctua::stereo
