#include "detect/collision_corridor.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "core/option_set.hpp"
#include "expect_error.hpp"

namespace noctua::detect {
namespace {

const cv::Vec3d kNone(0, 0, 0);
const cv::Vec3d kCameraUp(0, -1, 0);

CorridorOptions narrow() {
  CorridorOptions o;
  o.width_m = 2;
  o.height_m = 1;
  o.length_m = 20;
  return o;
}

TEST(CollisionCorridor, CameraAxisCorridorWithoutVelocity) {
  const Corridor c = make_corridor(narrow(), Rigid{}, kNone, kCameraUp);
  EXPECT_FALSE(c.from_velocity);
  EXPECT_NEAR(cv::norm(c.along - cv::Vec3d(0, 0, 1)), 0, 1e-12);
  EXPECT_NEAR(cv::norm(c.vertical - cv::Vec3d(0, -1, 0)), 0, 1e-12);
  EXPECT_NEAR(std::abs(c.lateral[0]), 1, 1e-12);
  const cv::Matx33d I = cv::Matx33d::eye();
  const cv::Vec3d s(0.5, 0.5, 0.5);
  // On the path: near side at 10 - 0.5.
  CorridorHit h = corridor_hit(c, {0, 0, 10}, I, s);
  EXPECT_TRUE(h.intersects);
  EXPECT_NEAR(h.distance_m, 9.5, 1e-12);
  // Beside it: 0.5 m ball at x = 1.6 reaches 1.1 > 1 (half width) -> off; at 1.4 it overlaps.
  EXPECT_FALSE(corridor_hit(c, {1.6, 0, 10}, I, s).intersects);
  EXPECT_TRUE(corridor_hit(c, {1.4, 0, 10}, I, s).intersects);
  // Height is 1 m: y = 1.1 with 0.5 semi-axis is 0.6 off the line, > 0.5.
  EXPECT_FALSE(corridor_hit(c, {0, 1.1, 10}, I, s).intersects);
  EXPECT_TRUE(corridor_hit(c, {0, 0.9, 10}, I, s).intersects);
  // Beyond the length, and behind the camera.
  EXPECT_FALSE(corridor_hit(c, {0, 0, 20.6}, I, s).intersects);
  EXPECT_TRUE(corridor_hit(c, {0, 0, 20.4}, I, s).intersects);
  EXPECT_FALSE(corridor_hit(c, {0, 0, -0.6}, I, s).intersects);
  // Around the camera: distance clamps at 0.
  h = corridor_hit(c, {0, 0, 0.2}, I, s);
  EXPECT_TRUE(h.intersects);
  EXPECT_EQ(h.distance_m, 0);
}

TEST(CollisionCorridor, RotatedEllipsoidReachesInByItsLongAxis) {
  const Corridor c = make_corridor(narrow(), Rigid{}, kNone, kCameraUp);
  // A bar 4 m long (semi-axis 2), thin (0.1), centred at x = 2.5: along x it
  // reaches 0.5 (inside the 1 m half width); turned to lie along z it does not.
  const cv::Vec3d s(2, 0.1, 0.1);
  EXPECT_TRUE(corridor_hit(c, {2.5, 0, 10}, cv::Matx33d::eye(), s).intersects);
  const cv::Matx33d along_z(0, 0, 1,  //
                            0, 1, 0,  //
                            1, 0, 0);
  const CorridorHit h = corridor_hit(c, {2.5, 0, 10}, along_z, s);
  EXPECT_FALSE(h.intersects);
  EXPECT_NEAR(h.distance_m, 8, 1e-12);  // its near end along the path
  // At 45 degrees the extent along x is sqrt(2 + 0.005) = 1.42: 2.5 - 1.42 = 1.08 > 1, off.
  const double r = std::sqrt(0.5);
  const cv::Matx33d diag(r, 0, -r,  //
                         0, 1, 0,   //
                         r, 0, r);
  EXPECT_FALSE(corridor_hit(c, {2.5, 0, 10}, diag, s).intersects);
  EXPECT_TRUE(corridor_hit(c, {2.3, 0, 10}, diag, s).intersects);
}

TEST(CollisionCorridor, PathFollowsVelocityNotTheCameraAxis) {
  // World frame (x forward, z up); the camera looks 30 degrees left of the
  // direction of travel (world +x).
  const double a = 30 * M_PI / 180;
  const cv::Vec3d cam_z(std::cos(a), std::sin(a), 0), cam_x(std::sin(a), -std::cos(a), 0), cam_y(0, 0, -1);
  Rigid wc;
  for (int i = 0; i < 3; ++i) wc.R(i, 0) = cam_x[i], wc.R(i, 1) = cam_y[i], wc.R(i, 2) = cam_z[i];
  wc.t = {100, 50, 3};
  const cv::Vec3d up(0, 0, 1);
  const Corridor c = make_corridor(narrow(), wc, {5, 0, 0}, up);
  EXPECT_TRUE(c.from_velocity);
  EXPECT_NEAR(cv::norm(c.along - cv::Vec3d(1, 0, 0)), 0, 1e-12);
  EXPECT_NEAR(cv::norm(c.vertical - up), 0, 1e-12);
  const cv::Matx33d I = cv::Matx33d::eye();
  const cv::Vec3d s(0.3, 0.3, 0.3);
  const CorridorHit ahead = corridor_hit(c, wc.t + cv::Vec3d(10, 0, 0), I, s);
  EXPECT_TRUE(ahead.intersects);
  EXPECT_NEAR(ahead.distance_m, 9.7, 1e-12);
  // Straight down the camera axis at 10 m is 5 m to the side of the path.
  EXPECT_FALSE(corridor_hit(c, wc.t + 10 * cam_z, I, s).intersects);
  // Slower than min_speed_m_s: the camera axis is the path again.
  const Corridor slow = make_corridor(narrow(), wc, {0.1, 0, 0}, up);
  EXPECT_FALSE(slow.from_velocity);
  EXPECT_TRUE(corridor_hit(slow, wc.t + 10 * cam_z, I, s).intersects);
  // A vertical climb: up is parallel to the path, camera -y (world up here) is
  // too, so the camera axis gives the height direction.
  const Corridor climb = make_corridor(narrow(), wc, {0, 0, 3}, up);
  EXPECT_NEAR(cv::norm(climb.along - up), 0, 1e-12);
  EXPECT_NEAR(std::abs(climb.vertical.dot(cam_z)), 1, 1e-12);
  EXPECT_NEAR(climb.lateral.dot(climb.along), 0, 1e-12);
}

TEST(CollisionCorridor, BadOptionsNameKeyAndValue) {
  EXPECT_TRUE(CorridorOptions{}.violations().empty());
  CorridorOptions o;
  o.width_m = 0;
  auto v = o.violations();
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0], "corridor.width_m = 0: must be in [0.01, 1000]");
  o = CorridorOptions{};
  o.min_speed_m_s = -1;
  o.length_m = NAN;
  v = o.violations();
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0], "corridor.length_m = nan: must be a finite number");
  EXPECT_EQ(v[1], "corridor.min_speed_m_s = -1: must be in [0, 1000]");
  const std::string m = test::error_message([&] { make_corridor(o, Rigid{}, kNone, kCameraUp); }, ExitCode::kUsage);
  EXPECT_CONTAINS(m, "corridor.min_speed_m_s = -1");
  OptionSet set;
  declare_options(set, kCorridorPrefix, CorridorOptions{}, "corridor");
  ASSERT_NE(set.find("corridor.width_m"), nullptr);
  EXPECT_EQ(set.find("corridor.length_m")->unit, "m");
  EXPECT_EQ(load_options<CorridorOptions>(set, kCorridorPrefix).height_m, CorridorOptions{}.height_m);
}

}  // namespace
}  // namespace noctua::detect
