// Point-symmetry corner refinement: an X-junction of two non-perpendicular edges
// (a chessboard corner seen in perspective), blurred, on a strong heating field
// (a ramp plus a hot centre) must be found within 0.02 px from a start 1.1 px off.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "calib/symmetry_refine.hpp"

namespace noctua::calib {
namespace {

const cv::Point2d kCorner(40.37, 38.61);

// 16-bit frame: +-200 counts of print contrast on 8000 counts, a 12 counts/px ramp
// and a quadratic hot spot centred off the corner; 8x8 supersampled, blurred 1 px.
cv::Mat heated_corner() {
  const double a1 = 10 * CV_PI / 180, a2 = 75 * CV_PI / 180;
  const cv::Vec2d n1(-std::sin(a1), std::cos(a1)), n2(-std::sin(a2), std::cos(a2));
  cv::Mat f(80, 80, CV_64F);
  for (int y = 0; y < f.rows; ++y)
    for (int x = 0; x < f.cols; ++x) {
      double acc = 0;
      for (int sy = 0; sy < 8; ++sy)
        for (int sx = 0; sx < 8; ++sx) {
          const cv::Vec2d d(x + (sx + 0.5) / 8 - 0.5 - kCorner.x, y + (sy + 0.5) / 8 - 0.5 - kCorner.y);
          acc += (d.dot(n1) > 0) == (d.dot(n2) > 0) ? 200 : -200;
        }
      const double hx = x - 55.0, hy = y - 30.0;
      f.at<double>(y, x) = 8000 + acc / 64 + 12 * x - 0.15 * (hx * hx + hy * hy);
    }
  cv::GaussianBlur(f, f, cv::Size(0, 0), 1.0);
  cv::Mat out;
  f.convertTo(out, CV_16U);
  return out;
}

TEST(symmetry_refine, FindsABlurredCornerOnAHeatingField) {
  const cv::Mat img = heated_corner();
  std::vector<cv::Point2f> c{cv::Point2f(cv::Point2d(kCorner.x + 0.9, kCorner.y - 0.6))};
  EXPECT_EQ(refine_symmetric_corners(img, c, 20.0, SymmetryOptions{}), 1);
  const double err = cv::norm(cv::Point2d(c[0]) - kCorner);
  std::printf("symmetry: corner error %.4f px\n", err);
  EXPECT_LT(err, 0.02);
}

TEST(symmetry_refine, FlatPatchDoesNotConverge) {
  cv::Mat flat(80, 80, CV_16U, cv::Scalar(8000));
  std::vector<cv::Point2f> c{cv::Point2f(40.2f, 39.7f)};
  EXPECT_EQ(refine_symmetric_corners(flat, c, 20.0, SymmetryOptions{}), 0);
  EXPECT_EQ(c[0], cv::Point2f(40.2f, 39.7f));  // kept
}

}  // namespace
}  // namespace noctua::calib
