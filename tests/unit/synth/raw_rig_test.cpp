// Raw (unrectified) rigs: the lens model matches OpenCV's and inverts exactly, and
// the calibration written for a raw rig describes its rays exactly: a point seen
// through a left pixel projects (cv::projectPoints with the written K2, D2, R, T)
// to the right pixel whose ray passes through that point.
#include <gtest/gtest.h>

#include <cstring>
#include <opencv2/calib3d.hpp>

#include "calib/calibration_json.hpp"
#include "core/error.hpp"
#include "core/parallel.hpp"
#include "synth/frame.hpp"
#include "synth/camera.hpp"
#include "synth/distortion.hpp"
#include "synth/rig_calibration.hpp"
#include "synth/world.hpp"
#include "synth_test_util.hpp"

namespace noctua::synth {
namespace {

const std::array<double, 5> kLens{-0.28, 0.11, 0.0012, -0.0009, -0.02};

nlohmann::json raw_block() {
  return {{"left", {{"focal_px", {61.0, 60.4}}, {"principal_point", {32.6, 23.1}},
                    {"distortion", {kLens[0], kLens[1], kLens[2], kLens[3], kLens[4]}}}},
          {"right", {{"focal_px", {59.3, 59.8}}, {"principal_point", {30.9, 24.4}},
                     {"distortion", {-0.2, 0.05, -0.001, 0.0007, 0.0}}}},
          {"right_rotation_error_deg", {0.3, -0.5, 0.2}},
          {"right_translation_error_m", {0.004, -0.003, 0.006}}};
}

Scene raw_scene() {
  auto j = test::small_scene_json();
  j["rigs"][0]["raw"] = raw_block();
  return parse_scene(j, "raw.json");
}

TEST(RawLens, MatchesOpenCvAndInvertsExactly) {
  cv::Mat K = cv::Mat::eye(3, 3, CV_64F), D(1, 5, CV_64F, const_cast<double*>(kLens.data()));
  for (double x = -0.6; x <= 0.6; x += 0.15)
    for (double y = -0.45; y <= 0.45; y += 0.15) {
      std::vector<cv::Point3d> p{{x, y, 1.0}};
      std::vector<cv::Point2d> q;
      cv::projectPoints(p, cv::Vec3d(), cv::Vec3d(), K, D, q);
      Vec2 d = distort_normalized(kLens, Vec2(x, y));
      EXPECT_NEAR(d.x(), q[0].x, 1e-12);
      EXPECT_NEAR(d.y(), q[0].y, 1e-12);
      Vec2 back = undistort_normalized(kLens, d);
      EXPECT_NEAR(back.x(), x, 1e-12);
      EXPECT_NEAR(back.y(), y, 1e-12);
    }
}

TEST(RawRig, WrittenCalibrationDescribesTheRays) {
  Scene s = raw_scene();
  const Rig& rig = s.rigs[0];
  ASSERT_TRUE(rig.raw.enabled);
  TerrainModel terrain(s.terrain);
  World world(s, terrain, 0.0);
  StereoCamera cam(rig, pose_at(s.trajectory, 0.0));
  // Through the file format, as noctua-rectify would read it.
  calib::Calibration c = calib::calibration_from_json(calib::calibration_to_json(rig_calibration(rig, nullptr)), "t");
  ASSERT_TRUE(c.stereo());
  EXPECT_NEAR(c.baseline_m(), (Vec3(0.2, 0, 0) + rig.raw.right_translation_error).norm(), 1e-12);
  cv::Mat rvec;
  cv::Rodrigues(cv::Mat(c.R), rvec);
  EXPECT_NEAR(cv::norm(rvec), rig.raw.right_rotation_error.norm(), 1e-12);
  int checked = 0;
  for (int y = 2; y < rig.height; y += 7)
    for (int x = 1; x < rig.width; x += 9) {
      Vec3 d = cam.ray(View::kLeft, x, y);
      auto h = world.intersect(cam.center(View::kLeft), d, 1e-6, 300);
      if (!h) continue;
      Vec3 pl = cam.to_camera(View::kLeft, h->point);
      std::vector<cv::Point3d> obj{{pl.x(), pl.y(), pl.z()}};
      std::vector<cv::Point2d> px;
      cv::Mat R(c.R), T(c.T);
      cv::Rodrigues(R, rvec);
      cv::projectPoints(obj, rvec, T, cv::Mat(c.right->K()), c.right->D(), px);
      // The right camera's ray through that pixel passes through the point.
      Vec3 dr = cam.ray(View::kRight, px[0].x, px[0].y), cr = cam.center(View::kRight);
      Vec3 off = (h->point - cr) - (h->point - cr).dot(dr) * dr;
      EXPECT_LT(off.norm(), 1e-9 * (h->point - cr).norm()) << x << "," << y;
      // And the left pixel reprojects onto itself through the left model.
      std::vector<cv::Point2d> lp;
      cv::projectPoints(obj, cv::Vec3d(), cv::Vec3d(), cv::Mat(c.left.K()), c.left.D(), lp);
      EXPECT_NEAR(lp[0].x, x, 1e-9);
      EXPECT_NEAR(lp[0].y, y, 1e-9);
      ++checked;
    }
  EXPECT_GT(checked, 20);
}

TEST(RawRig, RenderIsByteIdenticalForOneAndTwoThreads) {
  Scene s = raw_scene();
  TerrainModel terrain(s.terrain);
  PlanckBand planck;
  RigFrame f[2];
  for (int t = 0; t < 2; ++t)
    run_with_threads(t + 1, [&] { f[t] = render_frame({s, terrain, planck}, 1, {0}, FrameSettings{}).front(); });
  auto same = [](const cv::Mat& a, const cv::Mat& b) {
    return a.size() == b.size() && a.type() == b.type() && std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
  };
  EXPECT_TRUE(f[0].disparity.empty()) << "a raw rig has no disparity";
  EXPECT_TRUE(same(f[0].left, f[1].left));
  EXPECT_TRUE(same(f[0].right, f[1].right));
  EXPECT_TRUE(same(f[0].depth, f[1].depth));
  EXPECT_TRUE(same(f[0].nonocc_right, f[1].nonocc_right));
  EXPECT_GT(cv::countNonZero(f[0].nonocc_right), f[0].nonocc_right.total() / 4);
}

TEST(RawRig, SchemaErrorsNameTheKey) {
  auto j = test::small_scene_json();
  j["rigs"][0]["raw"] = raw_block();
  j["rigs"][0]["raw"]["left"]["distortion"] = {0.1, 0.2};
  try {
    parse_scene(j, "raw.json");
    FAIL() << "accepted a 2-element distortion";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("rigs[0].raw.left.distortion"), std::string::npos) << e.what();
  }
  j["rigs"][0]["raw"] = raw_block();
  j["rigs"][0]["raw"]["right_rotation_errror_deg"] = {0, 0, 0};
  try {
    parse_scene(j, "raw.json");
    FAIL() << "accepted an unknown key";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean right_rotation_error_deg"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace noctua::synth
