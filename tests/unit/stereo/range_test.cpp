#include "stereo/range.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "core/option_set.hpp"
#include "stereo_test_util.hpp"

namespace noctua::stereo {
namespace {

using test::error_message;

const float kNan = std::numeric_limits<float>::quiet_NaN();

StereoGeometry rig() {
  StereoGeometry g;
  g.fx = 700;
  g.fy = 710;
  g.cx = 320.5;
  g.cy = 240.25;
  g.baseline_m = 0.12;
  return g;
}

RangeOptions no_gate() {
  RangeOptions o;
  o.max_range_m = 1e6;
  return o;
}

TEST(Range, ConstantDisparityGivesFBOverDExactly) {
  const StereoGeometry g = rig();
  const cv::Mat disp(6, 9, CV_32FC1, cv::Scalar(12.5));
  const cv::Mat z = depth_from_disparity(disp, g, RangeOptions{});
  ASSERT_EQ(z.type(), CV_32FC1);
  ASSERT_EQ(z.size(), disp.size());
  const float expected = static_cast<float>(700.0 * 0.12 / 12.5);  // 6.72 m
  for (int y = 0; y < z.rows; ++y)
    for (int x = 0; x < z.cols; ++x) ASSERT_EQ(z.at<float>(y, x), expected) << x << "," << y;
}

TEST(Range, DoffsIsAddedToDisparity) {
  StereoGeometry g = rig();
  g.doffs = 8.0;
  const cv::Mat disp(2, 2, CV_32FC1, cv::Scalar(4.0));
  const cv::Mat z = depth_from_disparity(disp, g, no_gate());
  EXPECT_EQ(z.at<float>(0, 0), static_cast<float>(700.0 * 0.12 / 12.0));
  // A negative doffs can make a positive disparity meaningless (d + doffs <= 0).
  g.doffs = -4.0;
  EXPECT_TRUE(std::isnan(depth_from_disparity(disp, g, no_gate()).at<float>(0, 0)));
  g.doffs = -3.0;
  EXPECT_EQ(depth_from_disparity(disp, g, no_gate()).at<float>(0, 0), static_cast<float>(84.0));
}

TEST(Range, InvalidDisparitiesBecomeNaN) {
  const StereoGeometry g = rig();
  cv::Mat disp(1, 6, CV_32FC1);
  disp.at<float>(0, 0) = kNan;
  disp.at<float>(0, 1) = std::numeric_limits<float>::infinity();
  disp.at<float>(0, 2) = -std::numeric_limits<float>::infinity();
  disp.at<float>(0, 3) = 0.0f;   // infinitely far
  disp.at<float>(0, 4) = -1.0f;  // behind the rig
  disp.at<float>(0, 5) = 84.0f;
  const cv::Mat z = depth_from_disparity(disp, g, no_gate());
  for (int x = 0; x < 5; ++x) EXPECT_TRUE(std::isnan(z.at<float>(0, x))) << x << ": " << z.at<float>(0, x);
  EXPECT_EQ(z.at<float>(0, 5), 1.0f);
}

TEST(Range, GatingKeepsBothBoundsAndDropsTheRest) {
  const StereoGeometry g = rig();  // f B = 84 px m
  // Depths 84/84 = 1, 84/42 = 2, 84/21 = 4, 84/10.5 = 8, 84/8.4 = 10 m.
  cv::Mat disp = (cv::Mat_<float>(1, 5) << 84.0f, 42.0f, 21.0f, 10.5f, 8.4f);
  RangeOptions o;
  o.min_range_m = 2.0;
  o.max_range_m = 8.0;
  const cv::Mat z = depth_from_disparity(disp, g, o);
  EXPECT_TRUE(std::isnan(z.at<float>(0, 0)));
  EXPECT_EQ(z.at<float>(0, 1), 2.0f);
  EXPECT_EQ(z.at<float>(0, 2), 4.0f);
  EXPECT_EQ(z.at<float>(0, 3), 8.0f);
  EXPECT_TRUE(std::isnan(z.at<float>(0, 4)));
}

TEST(Range, DefaultMaxRangeCutsTheFarNoiseTail) {
  const RangeOptions o;
  EXPECT_EQ(o.min_range_m, 0.0);
  EXPECT_EQ(o.max_range_m, 100.0);
  EXPECT_EQ(o.sigma_d_px, 0.25);
  cv::Mat disp = (cv::Mat_<float>(1, 3) << 0.84f, 0.8f, 0.01f);  // 100 m, 105 m, 8.4 km
  const cv::Mat z = depth_from_disparity(disp, rig(), o);
  EXPECT_FLOAT_EQ(z.at<float>(0, 0), 100.0f);
  EXPECT_TRUE(std::isnan(z.at<float>(0, 1)));
  EXPECT_TRUE(std::isnan(z.at<float>(0, 2)));
}

TEST(Range, SigmaIsZSquaredSigmaDOverFB) {
  const StereoGeometry g = rig();  // f B = 84
  cv::Mat z = (cv::Mat_<float>(1, 4) << 1.0f, 8.4f, 42.0f, kNan);
  const cv::Mat s = depth_sigma(z, g, 0.25);
  ASSERT_EQ(s.type(), CV_32FC1);
  EXPECT_FLOAT_EQ(s.at<float>(0, 0), 0.25f / 84.0f);
  EXPECT_FLOAT_EQ(s.at<float>(0, 1), 0.21f);  // 8.4^2 * 0.25 / 84
  EXPECT_FLOAT_EQ(s.at<float>(0, 2), 5.25f);  // 42^2 * 0.25 / 84
  EXPECT_TRUE(std::isnan(s.at<float>(0, 3)));
  EXPECT_EQ(depth_sigma(z, g, 0.0).at<float>(0, 1), 0.0f);
}

TEST(Range, SigmaMatchesTheDisparityPerturbationItLinearises) {
  StereoGeometry g = rig();
  g.doffs = 3.0;
  const double d = 20.0, sd = 0.01;
  cv::Mat disp(1, 3, CV_32FC1);
  disp.at<float>(0, 0) = static_cast<float>(d - sd);
  disp.at<float>(0, 1) = static_cast<float>(d);
  disp.at<float>(0, 2) = static_cast<float>(d + sd);
  const cv::Mat z = depth_from_disparity(disp, g, no_gate());
  const double numeric = (z.at<float>(0, 0) - z.at<float>(0, 2)) / 2.0;
  const double analytic = depth_sigma(z, g, sd).at<float>(0, 1);
  EXPECT_NEAR(numeric, analytic, 1e-3 * analytic);
}

TEST(Range, BackProjectsAKnownPixel) {
  const StereoGeometry g = rig();
  cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(kNan));
  depth.at<float>(100, 400) = 5.0f;
  const PointCloud c = points_from_depth(depth, cv::Mat(), g);
  ASSERT_EQ(c.xyz.size(), 1u);
  EXPECT_TRUE(c.intensity.empty());
  EXPECT_FLOAT_EQ(c.xyz[0].x, static_cast<float>((400 - 320.5) * 5.0 / 700.0));   // right of centre: +x
  EXPECT_FLOAT_EQ(c.xyz[0].y, static_cast<float>((100 - 240.25) * 5.0 / 710.0));  // above centre: -y
  EXPECT_EQ(c.xyz[0].z, 5.0f);
}

TEST(Range, PrincipalPointProjectsOntoTheOpticalAxis) {
  StereoGeometry g = rig();
  g.cx = 3;
  g.cy = 2;
  cv::Mat depth(5, 7, CV_32FC1, cv::Scalar(kNan));
  depth.at<float>(2, 3) = 12.0f;
  const PointCloud c = points_from_depth(depth, cv::Mat(), g);
  ASSERT_EQ(c.xyz.size(), 1u);
  EXPECT_EQ(c.xyz[0], cv::Point3f(0, 0, 12.0f));
}

TEST(Range, PointsAreValidPixelsInRowMajorOrderWithIntensity) {
  const StereoGeometry g = rig();
  cv::Mat depth = (cv::Mat_<float>(2, 3) << 1.0f, kNan, 2.0f,  //
                   -1.0f, 3.0f, std::numeric_limits<float>::infinity());
  cv::Mat gray8 = (cv::Mat_<uint8_t>(2, 3) << 10, 20, 30, 40, 50, 60);
  const PointCloud c = points_from_depth(depth, gray8, g);
  ASSERT_EQ(c.xyz.size(), 3u);
  ASSERT_EQ(c.intensity.size(), 3u);
  EXPECT_EQ(c.xyz[0].z, 1.0f);
  EXPECT_EQ(c.xyz[1].z, 2.0f);
  EXPECT_EQ(c.xyz[2].z, 3.0f);
  EXPECT_EQ(c.intensity, (std::vector<float>{10, 30, 50}));

  cv::Mat gray16 = (cv::Mat_<uint16_t>(2, 3) << 0, 0, 16383, 0, 65535, 0);  // unscaled
  EXPECT_EQ(points_from_depth(depth, gray16, g).intensity, (std::vector<float>{0, 16383, 65535}));
  cv::Mat grayf = (cv::Mat_<float>(2, 3) << 0.5f, 0, 0.25f, 0, 0.125f, 0);
  EXPECT_EQ(points_from_depth(depth, grayf, g).intensity, (std::vector<float>{0.5f, 0.25f, 0.125f}));
}

TEST(Range, DisparityToPointsRoundTripsThroughTheProjection) {
  // A fronto-parallel plane at 4 m: every pixel back-projects to Z = 4 and
  // re-projects onto itself.
  const StereoGeometry g = rig();
  const cv::Mat disp(48, 64, CV_32FC1, cv::Scalar(84.0 / 4.0));
  const PointCloud c = points_from_depth(depth_from_disparity(disp, g, RangeOptions{}), cv::Mat(), g);
  ASSERT_EQ(c.xyz.size(), static_cast<size_t>(48 * 64));
  for (size_t i = 0; i < c.xyz.size(); ++i) {
    const cv::Point3f& p = c.xyz[i];
    ASSERT_EQ(p.z, 4.0f);
    EXPECT_NEAR(g.fx * p.x / p.z + g.cx, static_cast<double>(i % 64), 1e-3);
    EXPECT_NEAR(g.fy * p.y / p.z + g.cy, static_cast<double>(i / 64), 1e-3);
  }
}

TEST(Range, InvalidGeometryIsAUsageErrorNamingEveryKey) {
  const cv::Mat disp(2, 2, CV_32FC1, cv::Scalar(10));
  StereoGeometry g = rig();
  g.baseline_m = 0;
  std::string m = error_message([&] { depth_from_disparity(disp, g, RangeOptions{}); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "range: baseline_m = 0: must be > 0");

  g = rig();
  g.fx = -700;
  g.fy = std::numeric_limits<double>::quiet_NaN();
  g.doffs = std::numeric_limits<double>::infinity();
  m = error_message([&] { points_from_depth(disp, cv::Mat(), g); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "fx = -700: must be > 0");
  EXPECT_CONTAINS(m, "fy = nan: must be finite");
  EXPECT_CONTAINS(m, "doffs = inf: must be finite");
  m = error_message([&] { depth_sigma(disp, g, 0.25); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "fx = -700");
  EXPECT_TRUE(rig().violations().empty());
}

TEST(Range, InvalidOptionsAreUsageErrorsWithTheirKeys) {
  const cv::Mat disp(2, 2, CV_32FC1, cv::Scalar(10));
  RangeOptions o;
  o.min_range_m = 5;
  o.max_range_m = 5;
  std::string m = error_message([&] { depth_from_disparity(disp, rig(), o); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "range.max_range_m = 5: must be > range.min_range_m (5)");
  o = RangeOptions{};
  o.min_range_m = -1;
  o.sigma_d_px = -0.5;
  const auto v = o.violations();
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0], "range.min_range_m = -1: must be >= 0");
  EXPECT_EQ(v[1], "range.sigma_d_px = -0.5: must be >= 0");
  m = error_message([&] { depth_sigma(disp, rig(), -1); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "sigma_d = -1");
  EXPECT_TRUE(RangeOptions{}.violations().empty());
}

TEST(Range, WrongInputTypesAreUsageErrors) {
  const StereoGeometry g = rig();
  std::string m = error_message([&] { depth_from_disparity(cv::Mat(2, 2, CV_16SC1, cv::Scalar(160)), g, {}); },
                                ExitCode::kUsage);
  EXPECT_CONTAINS(m, "disparity must be one-channel 32-bit float");
  const cv::Mat depth(2, 2, CV_32FC1, cv::Scalar(1));
  m = error_message([&] { points_from_depth(depth, cv::Mat(3, 2, CV_8UC1), g); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "intensity image is 2x3, depth is 2x2");
  m = error_message([&] { points_from_depth(depth, cv::Mat(2, 2, CV_8UC3), g); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "intensity must be one channel");
}

TEST(Range, OptionsAreDeclaredUnderTheRangePrefix) {
  OptionSet set;
  declare_options(set, "range.", RangeOptions{}, "range");
  ASSERT_NE(set.find("range.min_range_m"), nullptr);
  ASSERT_NE(set.find("range.max_range_m"), nullptr);
  ASSERT_NE(set.find("range.sigma_d_px"), nullptr);
  EXPECT_EQ(set.find("range.max_range_m")->unit, "m");
  EXPECT_EQ(set.find("range.sigma_d_px")->unit, "px");
  set.apply_assignment("range.max_range_m=40", "test");
  const auto o = load_options<RangeOptions>(set, "range.");
  EXPECT_EQ(o.max_range_m, 40.0);
  EXPECT_EQ(o.sigma_d_px, 0.25);
}

}  // namespace
}  // namespace noctua::stereo
