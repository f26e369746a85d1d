#include "eval/error_map.hpp"

#include <limits>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "float_values.hpp"

namespace noctua::eval {
namespace {

using test::kNaN;

// Row 0: err 0, err 1 (half of T = 2), err 2 (= T), err 3 (bad).
// Row 1: invalid estimate, no gt, masked-out good pixel, masked-out invalid.
struct Case {
  cv::Mat gt = (cv::Mat_<float>(2, 4) << 10, 10, 10, 10,  //
                10, kNaN, 10, 10);
  cv::Mat est = (cv::Mat_<float>(2, 4) << 10, 11, 12, 13,  //
                 kNaN, 10, 10, kNaN);
  cv::Mat mask = (cv::Mat_<unsigned char>(2, 4) << 1, 1, 1, 1,  //
                  1, 1, 0, 0);
};

TEST(ErrorMap, SizeAndType) {
  Case c;
  const cv::Mat m = render_error_map(c.est, c.gt, c.mask, 2.0);
  EXPECT_EQ(m.type(), CV_8UC3);
  EXPECT_EQ(m.cols, 4);
  EXPECT_EQ(m.rows, 2 + error_map_legend_height(4, 2.0));
  EXPECT_GT(error_map_legend_height(4, 2.0), 0);
  // A narrow image wraps the legend onto more lines than a wide one.
  EXPECT_GT(error_map_legend_height(40, 2.0), error_map_legend_height(2000, 2.0));
}

TEST(ErrorMap, PixelColours) {
  Case c;
  const cv::Mat m = render_error_map(c.est, c.gt, c.mask, 2.0);
  EXPECT_EQ(m.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 255, 0));
  EXPECT_EQ(m.at<cv::Vec3b>(0, 1), cv::Vec3b(0, 178, 0));  // round(255 - 77.5)
  EXPECT_EQ(m.at<cv::Vec3b>(0, 2), cv::Vec3b(0, 100, 0));  // err == T is good
  EXPECT_EQ(m.at<cv::Vec3b>(0, 3), kErrorMapBad);
  EXPECT_EQ(m.at<cv::Vec3b>(1, 0), kErrorMapInvalid);
  EXPECT_EQ(m.at<cv::Vec3b>(1, 1), kErrorMapNotEvaluated);
  EXPECT_EQ(m.at<cv::Vec3b>(1, 2), kErrorMapNotEvaluated);
  EXPECT_EQ(m.at<cv::Vec3b>(1, 3), kErrorMapNotEvaluated);

  // Without a mask the two right pixels of row 1 are evaluated.
  const cv::Mat u = render_error_map(c.est, c.gt, cv::Mat(), 2.0);
  EXPECT_EQ(u.at<cv::Vec3b>(1, 2), cv::Vec3b(0, 255, 0));
  EXPECT_EQ(u.at<cv::Vec3b>(1, 3), kErrorMapInvalid);
}

TEST(ErrorMap, LegendIsDrawn) {
  const cv::Mat gt(50, 400, CV_32FC1, cv::Scalar(10));
  const cv::Mat est(50, 400, CV_32FC1, cv::Scalar(10));
  const cv::Mat m = render_error_map(est, gt, cv::Mat(), 2.0);
  const cv::Mat legend = m.rowRange(50, m.rows);
  int text = 0, red = 0, background = 0;
  for (int y = 0; y < legend.rows; ++y) {
    for (int x = 0; x < legend.cols; ++x) {
      const cv::Vec3b p = legend.at<cv::Vec3b>(y, x);
      text += p[0] > 200 && p[1] > 200 && p[2] > 200;
      red += p == kErrorMapBad;
      background += p == kErrorMapLegendBackground;
    }
  }
  EXPECT_GT(text, 50);        // white text
  EXPECT_GT(red, 20);         // the "bad" swatch
  EXPECT_GT(background, 100);
  // A different threshold changes the text, hence the pixels.
  const cv::Mat other = render_error_map(est, gt, cv::Mat(), 4.0);
  EXPECT_GT(cv::norm(m.rowRange(50, m.rows), other.rowRange(50, other.rows), cv::NORM_L1), 0.0);
}

TEST(ErrorMap, RejectsBadInput) {
  Case c;
  EXPECT_THROW(render_error_map(c.est, c.gt, c.mask, 0.0), Error);
  EXPECT_THROW(render_error_map(c.est, c.gt, c.mask, -1.0), Error);
  EXPECT_THROW(render_error_map(c.est, c.gt.colRange(0, 3), cv::Mat(), 2.0), Error);
  EXPECT_THROW(render_error_map(c.est, c.gt, cv::Mat(3, 4, CV_8UC1), 2.0), Error);
}

}  // namespace
}  // namespace noctua::eval
