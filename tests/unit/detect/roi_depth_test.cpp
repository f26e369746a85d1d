// ROI depth: median and mean depth of a box on known planes (fronto-parallel
// and with a step), the box's pixels at a pyramid level, the path tests, and
// the box-file errors that name the entry.
#include "detect/roi_depth.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "expect_error.hpp"

namespace {
using namespace noctua;
using namespace noctua::detect;
using nlohmann::json;
const float kNaN = std::numeric_limits<float>::quiet_NaN();

// fx B = 64 px m: d = 16 px is 4 m.
const stereo::StereoGeometry kCam{80, 80, 39.5, 29.5, 0.8, 0};

DetectorBox box(double x0, double y0, double x1, double y1) {
  DetectorBox b;
  b.x0 = x0, b.y0 = y0, b.x1 = x1, b.y1 = y1;
  return b;
}

TEST(RoiDepth, FrontoParallelPlaneAtFourMetres) {
  cv::Mat d(60, 80, CV_32F, cv::Scalar(16.f));
  d(cv::Rect(30, 20, 4, 4)).setTo(kNaN);  // invalid pixels do not count
  const auto r = roi_depth(d, 0, kCam, box(30, 20, 50, 40), RoiDepthOptions{}, {});
  EXPECT_EQ(r.pixels_rect, cv::Rect(30, 20, 20, 20));
  EXPECT_EQ(r.pixels, 400u);
  EXPECT_EQ(r.valid, 384u);
  EXPECT_DOUBLE_EQ(*r.median_depth_m, 4.0);
  EXPECT_DOUBLE_EQ(*r.mean_depth_m, 4.0);
  // Left edge at column 29.5 (pixel-centre coordinates), 10 px left of cx: X = -10 * 4 / 80.
  EXPECT_DOUBLE_EQ(*r.lateral_min_m, -0.5);
  EXPECT_DOUBLE_EQ(*r.lateral_max_m, 10.0 * 4 / 80);
}

TEST(RoiDepth, MedianAndMeanDifferOnAStep) {
  // 3/4 of the box at 4 m (16 px), 1/4 at 2 m (32 px): median 4 m, mean of d = 20 px -> 3.2 m.
  cv::Mat d(60, 80, CV_32F, cv::Scalar(16.f));
  d(cv::Rect(0, 0, 80, 10)).setTo(32.f);
  const auto r = roi_depth(d, 0, kCam, box(0, 0, 80, 40), RoiDepthOptions{}, {});
  EXPECT_DOUBLE_EQ(*r.median_disparity, 16.0);
  EXPECT_DOUBLE_EQ(*r.mean_disparity, 20.0);
  EXPECT_DOUBLE_EQ(*r.median_depth_m, 4.0);
  EXPECT_DOUBLE_EQ(*r.mean_depth_m, 3.2);
  // An even count takes the mean of the two middle values.
  cv::Mat e(1, 80, CV_32F, cv::Scalar(1.f));  // 80 px wide: 64 px is a valid disparity
  e.at<float>(0, 0) = 8, e.at<float>(0, 1) = 16, e.at<float>(0, 2) = 32, e.at<float>(0, 3) = 64;
  EXPECT_DOUBLE_EQ(*roi_depth(e, 0, kCam, box(0, 0, 4, 1), RoiDepthOptions{}, {}).median_disparity, 24.0);
}

TEST(RoiDepth, LevelOneBoxCoversHalfThePixelsAndDoffsShiftsDepth) {
  cv::Mat d(30, 40, CV_32F, cv::Scalar(6.f));
  stereo::StereoGeometry g = kCam;
  g.fx = 40, g.doffs = 2;  // level 1: fx B = 32 px m, Z = 32 / (6 + 2) = 4 m
  const auto r = roi_depth(d, 1, g, box(30, 20, 50, 40), RoiDepthOptions{}, {});
  EXPECT_EQ(r.pixels_rect, cv::Rect(15, 10, 10, 10));
  EXPECT_DOUBLE_EQ(*r.median_depth_m, 4.0);
  // A box outside the image has no pixels and no depth; in_path unknown on a corridor.
  const auto out = roi_depth(d, 1, g, box(100, 100, 120, 120), RoiDepthOptions{}, {});
  EXPECT_EQ(out.pixels, 0u);
  EXPECT_FALSE(out.median_depth_m.has_value());
  EXPECT_FALSE(out.in_path.has_value());
}

TEST(RoiDepth, CorridorAndCentreWindowPaths) {
  cv::Mat d(60, 80, CV_32F, cv::Scalar(16.f));  // 4 m
  RoiDepthOptions o;
  o.corridor_width_m = 1.0;  // |X| <= 0.5 m: 10 px either side of cx at 4 m
  // Right edge of the box at column 29.5 - 0.5 ... X_max = (box.x1 - 0.5 - cx) * 4 / 80.
  EXPECT_TRUE(*roi_depth(d, 0, kCam, box(10, 20, 30, 40), o, {}).in_path);   // X_max = -0.5: touches
  EXPECT_FALSE(*roi_depth(d, 0, kCam, box(10, 20, 29, 40), o, {}).in_path);  // X_max = -0.55
  EXPECT_TRUE(*roi_depth(d, 0, kCam, box(35, 0, 45, 10), o, {}).in_path);
  // At 8 m the same 0.5 m is only 5 px: a box 8 px off the axis is outside.
  d.setTo(8.f);
  EXPECT_FALSE(*roi_depth(d, 0, kCam, box(48, 20, 60, 40), o, {}).in_path);
  o.path = "centre_window";
  const cv::Rect centre(27, 0, 26, 60);
  EXPECT_TRUE(*roi_depth(d, 0, kCam, box(48, 20, 60, 40), o, centre).in_path);
  EXPECT_FALSE(*roi_depth(d, 0, kCam, box(60, 20, 70, 40), o, centre).in_path);
}

TEST(RoiDepth, HugeBoxesAreClippedNotOverflowed) {
  // Corners beyond any int: clipped in double, so the box is the whole image (or nothing).
  cv::Mat d(60, 80, CV_32F, cv::Scalar(16.f));
  for (const DetectorBox& b : {box(0, 0, 3e9, 3e9), box(-1e300, -1e300, 1e300, 1e300)}) {
    const auto r = roi_depth(d, 0, kCam, b, RoiDepthOptions{}, {});
    EXPECT_EQ(r.pixels_rect, cv::Rect(0, 0, 80, 60)) << b.x1;
    EXPECT_EQ(r.valid, 4800u);
    EXPECT_DOUBLE_EQ(*r.median_depth_m, 4.0);
    EXPECT_DOUBLE_EQ(*r.lateral_min_m, (-0.5 - 39.5) * 4 / 80);  // the image's edge, not 1e300's
    EXPECT_TRUE(*r.in_path);
  }
  for (const DetectorBox& b : {box(1e300, 0, 2e300, 10), box(-2e300, 0, -1e300, 10), box(0, 3e9, 10, 4e9)}) {
    const auto r = roi_depth(d, 0, kCam, b, RoiDepthOptions{}, {});
    EXPECT_EQ(r.pixels, 0u);
    EXPECT_FALSE(r.in_path.has_value());
  }
}

TEST(RoiDepth, NegativeAndHugeDisparitiesAreInvalid) {
  cv::Mat d(60, 80, CV_32F, cv::Scalar(16.f));
  const float inf = std::numeric_limits<float>::infinity();
  d(cv::Rect(0, 0, 80, 10)).setTo(1e30f), d(cv::Rect(0, 10, 80, 10)).setTo(-5.f);
  d(cv::Rect(0, 20, 80, 10)).setTo(inf), d(cv::Rect(0, 30, 80, 10)).setTo(81.f);  // wider than the image
  d.at<float>(45, 0) = 80.f;  // the widest valid value
  const auto r = roi_depth(d, 0, kCam, box(0, 0, 80, 60), RoiDepthOptions{}, {});
  EXPECT_EQ(r.valid, 1600u);
  EXPECT_DOUBLE_EQ(*r.median_disparity, 16.0);
  EXPECT_GT(*r.mean_disparity, 16.0);
}

TEST(RoiDepth, BoxFileFormatAndErrors) {
  const json ok = json::parse(R"({"frames": {"000": [{"label": "person", "score": 0.9, "box": [1, 2, 3, 4]}],
                                             "001": []}})");
  const auto boxes = boxes_from_json(ok, "b.json");
  ASSERT_EQ(boxes.at("000").size(), 1u);
  EXPECT_EQ(boxes.at("000")[0].label, "person");
  EXPECT_DOUBLE_EQ(*boxes.at("000")[0].score, 0.9);
  EXPECT_DOUBLE_EQ(boxes.at("000")[0].y1, 4.0);
  EXPECT_TRUE(boxes.at("001").empty());
  auto err = [](const std::string& text) {
    return test::error_message([&] { boxes_from_json(json::parse(text), "b.json"); }, ExitCode::kUsage);
  };
  EXPECT_CONTAINS(err(R"({"frames": {"000": [{"box": [5, 2, 3, 4]}]}})"), "b.json: frames.000[0].box = [5,2,3,4]");
  EXPECT_CONTAINS(err(R"({"frames": {"000": [{"box": [1, 2, 3]}]}})"), "frames.000[0].box = [1,2,3]");
  EXPECT_CONTAINS(err(R"({"frames": {"000": [{"box": [1, 2, 3, 4], "scor": 1}]}})"), "frames.000[0].scor = 1");
  EXPECT_CONTAINS(err(R"({"frames": {"000": {"box": [1, 2, 3, 4]}}})"), "frames.000 = ");
  EXPECT_CONTAINS(err(R"({"frame": {}})"), "frame = {}");
  EXPECT_CONTAINS(err(R"({"frames": [1]})"), "frames = [1]");
  EXPECT_CONTAINS(err(R"({})"), "frames = missing");
}

}  // namespace
