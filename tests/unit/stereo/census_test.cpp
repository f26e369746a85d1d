#include "stereo/census.hpp"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

namespace noctua::stereo {
namespace {

TEST(Census, ThreeByThreeBitOrder) {
  // Centre 50; neighbours row by row: 10 90 50 / 60 . 20 / 50 40 70.
  cv::Mat img = (cv::Mat_<uint8_t>(3, 3) << 10, 90, 50, 60, 50, 20, 50, 40, 70);
  const CensusImage c = census_transform(img, 3, 3);
  ASSERT_EQ(c.rows, 3);
  ASSERT_EQ(c.cols, 3);
  // Bits (first neighbour most significant): 1 0 0 0 1 0 1 0 = 0b10001010.
  EXPECT_EQ(c.at(1, 1), 0b10001010u);
}

TEST(Census, ReplicatedBorderAndFlatImage) {
  cv::Mat flat(5, 7, CV_8UC1, cv::Scalar(100));
  for (uint64_t code : census_transform(flat, 9, 7).codes) EXPECT_EQ(code, 0u);
  // Top-left corner of a 1x3 window: left neighbour replicated = centre -> 0; right darker -> 1.
  cv::Mat row = (cv::Mat_<uint8_t>(1, 3) << 5, 3, 9);
  const CensusImage c = census_transform(row, 3, 1);
  EXPECT_EQ(c.at(0, 0), 0b01u);  // left (replicated 5) not darker, right 3 darker
  EXPECT_EQ(c.at(0, 1), 0b00u);  // 5 and 9 both brighter than 3
  EXPECT_EQ(c.at(0, 2), 0b10u);  // left 3 darker, right (replicated 9) equal
}

TEST(Census, NineBySevenUsesSixtyTwoBits) {
  cv::Mat img(9, 11, CV_8UC1, cv::Scalar(200));
  img.at<uint8_t>(4, 5) = 255;  // brighter centre: every neighbour darker
  const CensusImage c = census_transform(img, 9, 7);
  EXPECT_EQ(__builtin_popcountll(c.at(4, 5)), 62);
  EXPECT_EQ(c.at(4, 5), (uint64_t{1} << 62) - 1);
  EXPECT_EQ(hamming_cost(c.at(4, 5), 0), 62);
}

TEST(Census, DepthDoesNotMatterForTheSameValues) {
  cv::Mat img8(20, 30, CV_8UC1);
  cv::theRNG().state = 99;
  cv::randu(img8, 0, 256);
  cv::Mat img16, img32;
  img8.convertTo(img16, CV_16U);
  img8.convertTo(img32, CV_32F);
  const auto a = census_transform(img8, 7, 5), b = census_transform(img16, 7, 5),
             c = census_transform(img32, 7, 5);
  EXPECT_EQ(a.codes, b.codes);
  EXPECT_EQ(a.codes, c.codes);
}

TEST(Census, RejectsBadWindows) {
  cv::Mat img(4, 4, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(census_transform(img, 4, 3), std::invalid_argument);
  EXPECT_THROW(census_transform(img, 11, 3), std::invalid_argument);
  EXPECT_THROW(census_transform(img, 3, 9), std::invalid_argument);
}

}  // namespace
}  // namespace noctua::stereo
