#include "stereo/pyramid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include <gtest/gtest.h>

#include "stereo_test_util.hpp"

namespace noctua::stereo {
namespace {

using test::bit_identical;
using test::error_message;

TEST(Pyramid, LwirSizesHalveToL3) {
  const cv::Mat l0(512, 640, CV_16UC1, cv::Scalar(1234));
  const cv::Size expected[] = {{640, 512}, {320, 256}, {160, 128}, {80, 64}};
  for (int level = 0; level <= kMaxPyramidLevel; ++level) {
    const cv::Mat l = pyramid_level(l0, level);
    EXPECT_EQ(l.size(), expected[level]) << "level " << level;
    EXPECT_EQ(l.type(), CV_16UC1);
    EXPECT_EQ(cv::norm(l, cv::NORM_INF), 1234) << "a constant stays constant";
  }
  EXPECT_EQ(pyramid_level(l0, 0).data, l0.data) << "level 0 is the input itself";
}

TEST(Pyramid, ExactRoundedMeans8And16Bit) {
  // 2x4 -> 1x2: block sums 10 (mean 2.5 -> 3, half up) and 9 (2.25 -> 2).
  const cv::Mat a8 = (cv::Mat_<uint8_t>(2, 4) << 1, 2, 0, 3, 3, 4, 2, 4);
  const cv::Mat l8 = pyramid_level(a8, 1);
  ASSERT_EQ(l8.size(), cv::Size(2, 1));
  EXPECT_EQ(l8.at<uint8_t>(0, 0), 3);
  EXPECT_EQ(l8.at<uint8_t>(0, 1), 2);
  // No overflow at the top of the range.
  EXPECT_EQ(pyramid_level(cv::Mat(2, 2, CV_8UC1, cv::Scalar(255)), 1).at<uint8_t>(0, 0), 255);

  // 16-bit values > 255: 1000+1001+1001+1001 = 4003 -> 1000.75 -> 1001;
  // 65535*3+65534 = 262139 -> 65534.75 -> 65535; 300+301+300+301 = 1202 -> 300.5 -> 301.
  const cv::Mat a16 = (cv::Mat_<uint16_t>(2, 6) << 1000, 1001, 65535, 65535, 300, 301,  //
                       1001, 1001, 65535, 65534, 300, 301);
  const cv::Mat l16 = pyramid_level(a16, 1);
  ASSERT_EQ(l16.size(), cv::Size(3, 1));
  EXPECT_EQ(l16.at<uint16_t>(0, 0), 1001);
  EXPECT_EQ(l16.at<uint16_t>(0, 1), 65535);
  EXPECT_EQ(l16.at<uint16_t>(0, 2), 301);
}

TEST(Pyramid, FloatAndMultiChannel) {
  const cv::Mat f = (cv::Mat_<float>(2, 2) << 0.5f, 1.5f, 2.0f, -1.0f);
  EXPECT_FLOAT_EQ(pyramid_level(f, 1).at<float>(0, 0), 0.75f);
  cv::Mat rgb(2, 2, CV_8UC3);
  rgb.at<cv::Vec3b>(0, 0) = {0, 10, 200};
  rgb.at<cv::Vec3b>(0, 1) = {1, 10, 201};
  rgb.at<cv::Vec3b>(1, 0) = {2, 10, 202};
  rgb.at<cv::Vec3b>(1, 1) = {3, 10, 203};
  const cv::Vec3b p = pyramid_level(rgb, 1).at<cv::Vec3b>(0, 0);
  EXPECT_EQ(p, cv::Vec3b(2, 10, 202));  // 1.5 -> 2, 10, 201.5 -> 202
}

TEST(Pyramid, OddSizesDropTheLastColumnAndRow) {
  cv::Mat a(5, 7, CV_16UC1, cv::Scalar(10));
  a.col(6).setTo(60000);  // dropped at L1
  a.row(4).setTo(60000);  // dropped at L1
  const cv::Mat l1 = pyramid_level(a, 1);
  EXPECT_EQ(l1.size(), cv::Size(3, 2));
  EXPECT_EQ(cv::norm(l1, cv::NORM_INF), 10);
  EXPECT_EQ(pyramid_level(a, 2).size(), cv::Size(1, 1));
  EXPECT_EQ(pyramid_level(cv::Mat(512, 641, CV_8UC1, cv::Scalar(0)), 3).size(), cv::Size(80, 64));
}

TEST(Pyramid, LevelsComposeAndStayWithinOneDnOfTheBlockMean) {
  cv::Mat a(64, 64, CV_16UC1);
  cv::RNG rng(7);
  rng.fill(a, cv::RNG::UNIFORM, 0, 65536);
  const cv::Mat l3 = pyramid_level(a, 3);
  EXPECT_TRUE(bit_identical(l3, pyramid_level(pyramid_level(pyramid_level(a, 1), 1), 1)));
  EXPECT_TRUE(bit_identical(l3, pyramid_level(pyramid_level(a, 2), 1)));
  int worst = 0;
  for (int y = 0; y < l3.rows; ++y)
    for (int x = 0; x < l3.cols; ++x) {
      const double mean = cv::mean(a(cv::Rect(8 * x, 8 * y, 8, 8)))[0];
      worst = std::max(worst, std::abs(l3.at<uint16_t>(y, x) - static_cast<int>(std::floor(mean + 0.5))));
    }
  EXPECT_LE(worst, 1);
}

TEST(Pyramid, TinyImages) {
  const cv::Mat one(1, 1, CV_8UC1, cv::Scalar(9));
  EXPECT_EQ(pyramid_level(one, 0).at<uint8_t>(0, 0), 9);
  const cv::Mat two_by_three = (cv::Mat_<uint16_t>(3, 2) << 1, 2, 3, 4, 500, 600);  // 2 wide, 3 high
  const cv::Mat l1 = pyramid_level(two_by_three, 1);
  ASSERT_EQ(l1.size(), cv::Size(1, 1));
  EXPECT_EQ(l1.at<uint16_t>(0, 0), 3);  // (1+2+3+4+2)>>2; the third row is dropped
  EXPECT_CONTAINS(error_message([&] { pyramid_level(one, 1); }, ExitCode::kUsage), "1x1");
  EXPECT_CONTAINS(error_message([&] { pyramid_level(two_by_three, 2); }, ExitCode::kUsage), "level = 2");
}

TEST(Pyramid, BadLevelOrDepth) {
  const cv::Mat a(16, 16, CV_8UC1, cv::Scalar(0));
  EXPECT_CONTAINS(error_message([&] { pyramid_level(a, 4); }, ExitCode::kUsage), "level = 4");
  EXPECT_CONTAINS(error_message([&] { pyramid_level(a, -1); }, ExitCode::kUsage), "level = -1");
  error_message([] { pyramid_level(cv::Mat(4, 4, CV_64FC1, cv::Scalar(0)), 1); }, ExitCode::kUsage);
}

TEST(Pyramid, PixelCentreConvention) {
  // L1 pixel 0 covers L0 pixels 0 and 1: its centre is L0 0.5.
  EXPECT_DOUBLE_EQ(level_coordinate(0.5, 1), 0.0);
  EXPECT_DOUBLE_EQ(level_coordinate(-0.5, 1), -0.5);  // left image edge stays the edge
  EXPECT_DOUBLE_EQ(level_coordinate(639.5, 2), 159.5);  // right edge of 640 px -> of 160 px
  EXPECT_DOUBLE_EQ(level_coordinate(3.5, 3), 0.0);      // centre of the first 8 px block
  EXPECT_DOUBLE_EQ(level_coordinate(320.0, 0), 320.0);
  for (int level = 0; level <= kMaxPyramidLevel; ++level)
    for (double x : {-0.5, 0.0, 1.25, 319.5, 637.0})
      EXPECT_DOUBLE_EQ(l0_coordinate(level_coordinate(x, level), level), x);
  // cx of a 640 px camera at its centre (319.5) stays at the centre of each level.
  EXPECT_DOUBLE_EQ(level_coordinate(319.5, 1), 159.5);
  EXPECT_DOUBLE_EQ(level_coordinate(319.5, 3), 39.5);
  EXPECT_EQ(level_scale(0), 1);
  EXPECT_EQ(level_scale(3), 8);
  error_message([] { level_scale(4); }, ExitCode::kUsage);
}

}  // namespace
}  // namespace noctua::stereo
