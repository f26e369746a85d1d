#include "eval/gt_level.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"

namespace noctua::eval {
namespace {

const float kNan = std::nanf("");

TEST(GtLevel, StrictBlocksAverageAndHalveAndDropAnyInvalid) {
  // 5 x 4: the odd last column is dropped (floor, as the pyramid).
  cv::Mat gt = (cv::Mat_<float>(4, 5) << 10, 12, 20, 20, 99,  //
                10, 12, kNan, 20, 99,                        //
                8, 8, 0, 4, 99,                              //
                8, 8, 4, 4, 99);
  const cv::Mat r = reduce_ground_truth(gt, 1, "strict");
  ASSERT_EQ(r.size(), cv::Size(2, 2));
  EXPECT_FLOAT_EQ(r.at<float>(0, 0), 5.5f);  // mean 11, halved
  EXPECT_TRUE(std::isnan(r.at<float>(0, 1)));
  EXPECT_FLOAT_EQ(r.at<float>(1, 0), 4.0f);
  EXPECT_TRUE(std::isnan(r.at<float>(1, 1)));  // 0 = no ground truth
  const cv::Mat m = reduce_ground_truth(gt, 1, "mean");
  EXPECT_FLOAT_EQ(m.at<float>(0, 1), 10.0f);  // mean of the three valid 20s, halved
  EXPECT_FLOAT_EQ(m.at<float>(1, 1), 2.0f);
  const cv::Mat two = reduce_ground_truth(gt, 2, "mean");
  ASSERT_EQ(two.size(), cv::Size(1, 1));
  EXPECT_FLOAT_EQ(two.at<float>(0, 0), (5.5f + 10.0f + 4.0f + 2.0f) / 4 / 2);
  EXPECT_THROW(reduce_ground_truth(gt, 1, "median"), Error);
}

TEST(GtLevel, MaskBlocksNeedEveryPixel) {
  cv::Mat m = (cv::Mat_<uint8_t>(2, 4) << 255, 255, 255, 0, 255, 255, 255, 255);
  const cv::Mat r = reduce_mask(m, 1);
  ASSERT_EQ(r.size(), cv::Size(2, 1));
  EXPECT_EQ(r.at<uint8_t>(0, 0), 255);
  EXPECT_EQ(r.at<uint8_t>(0, 1), 0);
}

}  // namespace
}  // namespace noctua::eval
