#include "eval/kitti_interpolation.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "float_values.hpp"

namespace noctua::eval {
namespace {

using test::kNaN;
using test::kInf;

cv::Mat image(int rows, int cols, std::initializer_list<float> values) {
  cv::Mat m(rows, cols, CV_32FC1);
  auto it = values.begin();
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) m.at<float>(y, x) = *it++;
  return m;
}

// Element-wise comparison in which NaN equals NaN (an unfilled pixel).
void expect_same(const cv::Mat& actual, const cv::Mat& expected) {
  ASSERT_EQ(actual.size(), expected.size());
  ASSERT_EQ(actual.type(), CV_32FC1);
  for (int y = 0; y < expected.rows; ++y) {
    for (int x = 0; x < expected.cols; ++x) {
      const float a = actual.at<float>(y, x);
      const float e = expected.at<float>(y, x);
      if (std::isnan(e)) {
        EXPECT_TRUE(std::isnan(a)) << "(" << x << "," << y << ") = " << a;
      } else {
        EXPECT_EQ(a, e) << "at (" << x << "," << y << ")";
      }
    }
  }
}

TEST(KittiInterpolation, InteriorGapTakesSmallerNeighbour) {
  expect_same(kitti_interpolate_background(image(1, 5, {5, kNaN, kNaN, 3, 7})),
              image(1, 5, {5, 3, 3, 3, 7}));
  expect_same(kitti_interpolate_background(image(1, 3, {1, kNaN, 9})), image(1, 3, {1, 1, 9}));
}

TEST(KittiInterpolation, BorderGapsCopyTheNearestValidPixel) {
  // Border gaps are extrapolated from one side only, not with a min.
  expect_same(kitti_interpolate_background(image(1, 4, {kNaN, kNaN, 2, 8})),
              image(1, 4, {2, 2, 2, 8}));
  expect_same(kitti_interpolate_background(image(1, 4, {8, 2, kNaN, kNaN})),
              image(1, 4, {8, 2, 2, 2}));
  expect_same(kitti_interpolate_background(image(1, 5, {kNaN, 4, kNaN, 6, kNaN})),
              image(1, 5, {4, 4, 4, 6, 6}));
  expect_same(kitti_interpolate_background(image(1, 3, {kNaN, 7, kNaN})), image(1, 3, {7, 7, 7}));
}

TEST(KittiInterpolation, InfinityIsInvalidToo) {
  expect_same(kitti_interpolate_background(image(1, 4, {6, kInf, -kInf, 9})),
              image(1, 4, {6, 6, 6, 9}));
}

TEST(KittiInterpolation, InvalidRowsAtTopAndBottomComeFromColumns) {
  // The row pass first fills the middle row, then columns copy it up and down.
  expect_same(kitti_interpolate_background(image(3, 3, {kNaN, kNaN, kNaN,  //
                                                        kNaN, 5, kNaN,     //
                                                        kNaN, kNaN, kNaN})),
              image(3, 3, {5, 5, 5, 5, 5, 5, 5, 5, 5}));
  expect_same(kitti_interpolate_background(image(3, 2, {kNaN, kNaN, 1, 2, 3, 4})),
              image(3, 2, {1, 2, 1, 2, 3, 4}));
}

TEST(KittiInterpolation, InvalidRowBetweenValidRowsStaysInvalid) {
  // As in the devkit: columns are only extrapolated towards the borders.
  expect_same(kitti_interpolate_background(image(3, 2, {1, 2, kNaN, kNaN, 3, 4})),
              image(3, 2, {1, 2, kNaN, kNaN, 3, 4}));
}

TEST(KittiInterpolation, AllInvalidIsReturnedUnchanged) {
  const cv::Mat in(2, 3, CV_32FC1, cv::Scalar(kNaN));
  const cv::Mat out = kitti_interpolate_background(in);
  expect_same(out, in);
  const cv::Mat inf_in(1, 2, CV_32FC1, cv::Scalar(kInf));
  EXPECT_TRUE(std::isinf(kitti_interpolate_background(inf_in).at<float>(0, 1)));
}

TEST(KittiInterpolation, DoesNotModifyItsInputAndAcceptsViews) {
  cv::Mat big = image(2, 5, {9, 9, 9, 9, 9,  //
                             9, 4, kNaN, 2, 9});
  const cv::Mat view = big(cv::Rect(1, 1, 3, 1));  // {4, NaN, 2}
  expect_same(kitti_interpolate_background(view), image(1, 3, {4, 2, 2}));
  EXPECT_TRUE(std::isnan(big.at<float>(1, 2)));
}

TEST(KittiInterpolation, RejectsWrongType) {
  EXPECT_THROW(kitti_interpolate_background(cv::Mat(2, 2, CV_16UC1, cv::Scalar(0))), Error);
  EXPECT_THROW(kitti_interpolate_background(cv::Mat()), Error);
}

}  // namespace
}  // namespace noctua::eval
