// Target detection on rendered boards with exact corner positions: 8- and 16-bit,
// the classic and SB detectors, circle grids and partial ChArUco views.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "calib/charuco.hpp"
#include "calib/detect.hpp"
#include "expect_error.hpp"
#include "synthetic_rig.hpp"

namespace noctua::calib {
namespace {

double max_error(const std::vector<cv::Point2f>& a, const std::vector<cv::Point2f>& b) {
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, static_cast<double>(cv::norm(a[i] - b[i])));
  return m;
}

// Detections may list a full grid in reverse; compare in the orientation that fits.
double max_error_any_order(std::vector<cv::Point2f> found, const std::vector<cv::Point2f>& truth) {
  double e = max_error(found, truth);
  std::reverse(found.begin(), found.end());
  return std::min(e, max_error(found, truth));
}

class DetectChessboard : public ::testing::TestWithParam<std::string> {};

TEST_P(DetectChessboard, FindsRenderedCornersToSubPixel) {
  auto rig = synth::truth_rig();
  auto pose = synth::board_poses()[5];
  std::vector<cv::Point2f> truth;
  cv::Mat img = synth::render_view(synth::board(), rig.left, pose.first, pose.second, &truth);
  DetectOptions o;
  o.detector = GetParam();
  Detection d = detect_target(img, synth::board(), o);
  ASSERT_TRUE(d.found);
  EXPECT_EQ(d.method, GetParam() == "sb" ? "sb" : "classic");
  ASSERT_EQ(d.points.size(), 54u);
  // Bounded by the rendered truth's own resampling error (~0.1 px) and SB's accuracy.
  EXPECT_LT(max_error_any_order(d.points, truth), 0.25);
}

INSTANTIATE_TEST_SUITE_P(Detectors, DetectChessboard, ::testing::Values("classic", "sb", "auto"));

TEST(Detect, SixteenBitLowContrastIsStretchedNotTruncated) {
  auto rig = synth::truth_rig();
  auto pose = synth::board_poses()[2];
  std::vector<cv::Point2f> truth;
  cv::Mat img8 = synth::render_view(synth::board(), rig.left, pose.first, pose.second, &truth), img16;
  // 8000..8400 DN: a faint 16-bit signal that a plain >> 8 would flatten to 31..32.
  img8.convertTo(img16, CV_16U, 400.0 / 255, 8000);
  Detection d = detect_target(img16, synth::board(), DetectOptions{});
  ASSERT_TRUE(d.found);
  EXPECT_LT(max_error_any_order(d.points, truth), 0.2);
  cv::Mat s = to_8bit(img16, 0.5, 99.5);
  double lo, hi;
  cv::minMaxLoc(s, &lo, &hi);
  EXPECT_LT(lo, 10);
  EXPECT_GT(hi, 245);
}

TEST(Detect, EmptyViewIsNotFound) {
  cv::Mat flat(480, 640, CV_8U, cv::Scalar(100));
  EXPECT_FALSE(detect_target(flat, synth::board(), DetectOptions{}).found);
}

TEST(Detect, RejectsColourImages) {
  cv::Mat rgb(48, 64, CV_8UC3, cv::Scalar::all(0));
  auto m = test::error_message([&] { detect_target(rgb, synth::board(), DetectOptions{}); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "one-channel");
}

TEST(Detect, SymmetricCircleGrid) {
  TargetSpec t;
  t.type = "circles", t.cols = 7, t.rows = 5, t.square_m = 0.03;
  cv::Mat img(480, 640, CV_8U, cv::Scalar(255));
  std::vector<cv::Point2f> truth;
  for (int r = 0; r < t.rows; ++r)
    for (int c = 0; c < t.cols; ++c) {
      truth.emplace_back(150.f + 55 * c, 110.f + 55 * r);
      cv::circle(img, cv::Point(150 + 55 * c, 110 + 55 * r) * 16, 16 * 14, cv::Scalar(0), cv::FILLED, cv::LINE_AA, 4);
    }
  Detection d = detect_target(img, t, DetectOptions{});
  ASSERT_TRUE(d.found);
  EXPECT_EQ(d.method, "circles");
  EXPECT_LT(max_error_any_order(d.points, truth), 0.3);
}

TEST(Detect, ChArUcoPartialViewReportsIdsOfVisibleCorners) {
  TargetSpec t;
  t.type = "charuco", t.cols = 7, t.rows = 5, t.square_m = 0.04, t.marker_m = 0.03;
  cv::Mat board = draw_charuco_board(t, 60);
  // Soften the binary edges: on a hard step a sub-pixel corner is ambiguous by 0.5 px.
  cv::GaussianBlur(board, board, cv::Size(0, 0), 1.5);
  // Hide the right third of the board: only the corners left of it can be found.
  cv::Mat partial = board.clone();
  partial(cv::Rect(partial.cols * 2 / 3, 0, partial.cols - partial.cols * 2 / 3, partial.rows)).setTo(255);
  Detection full = detect_target(board, t, DetectOptions{});
  Detection part = detect_target(partial, t, DetectOptions{});
  ASSERT_TRUE(full.found);
  ASSERT_TRUE(part.found);
  EXPECT_EQ(full.points.size(), 24u);
  EXPECT_LT(part.points.size(), full.points.size());
  // Corner id i sits at texture ((i % 6 + 2) * 60 - 0.5, (i / 6 + 2) * 60 - 0.5).
  auto expect = [](int i) { return cv::Point2f((i % 6 + 2) * 60 - 0.5f, (i / 6 + 2) * 60 - 0.5f); };
  for (size_t k = 0; k < full.ids.size(); ++k)
    EXPECT_LT(cv::norm(full.points[k] - expect(full.ids[k])), 0.2) << "corner id " << full.ids[k];
  // In the partial view, corners a square or more from the cut are where they belong;
  // the ones at the cut lost half their pattern and may be biased.
  for (size_t k = 0; k < part.ids.size(); ++k) {
    EXPECT_LT(expect(part.ids[k]).x, partial.cols * 2 / 3) << "a hidden corner was reported";
    if (expect(part.ids[k]).x < partial.cols * 2 / 3 - 60) {
      EXPECT_LT(cv::norm(part.points[k] - expect(part.ids[k])), 0.2) << "corner id " << part.ids[k];
    }
  }
}

}  // namespace
}  // namespace noctua::calib
