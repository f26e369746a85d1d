// TUM pose text (read, write, matching to frames) and the KITTI/Karlsruhe INS
// converter: column checks against the direction of travel, the camera mount,
// and the real drive_0023 file (NOCTUA_DATA) whose yaw column breaks at frame 97.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "io/kit_ins.hpp"
#include "io/tum_poses.hpp"
#include "io_test_util.hpp"

namespace noctua::io {
namespace {
namespace fs = std::filesystem;
using test::contains;
using test::error_message;

constexpr double kPi = 3.14159265358979323846;

struct Scratch {
  fs::path dir = fs::temp_directory_path() / ("noctua-pose-text-" + std::to_string(::getpid()));
  Scratch() { fs::create_directories(dir); }
  ~Scratch() { fs::remove_all(dir); }
  std::string write(const std::string& name, const std::string& text) const {
    const std::string p = (dir / name).string();
    test::write_bytes(p, text);
    return p;
  }
};

TEST(tum_poses, RoundTripSkipsCommentsAndNormalisesRoundedQuaternions) {
  Scratch s;
  // A 4-decimal quaternion as in TUM's own files (norm 1 - 5e-5).
  const std::string p = s.write("a.tum", "# header\n\n1.5 1 2 3 0 0 0.7071 0.7071\n  # indented comment\n2.0 4 5 6 0 0 0 1\n");
  const auto poses = read_tum_poses(p);
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_EQ(poses[0].line, 3);
  EXPECT_DOUBLE_EQ(poses[0].t, 1.5);
  // 90 degrees about z: camera x goes to world y.
  EXPECT_NEAR(poses[0].pose.R(1, 0), 1.0, 1e-9);
  EXPECT_NEAR(poses[0].pose.R(0, 0), 0.0, 1e-9);
  EXPECT_EQ(poses[0].pose.t, cv::Vec3d(1, 2, 3));
  const auto again = read_tum_poses(s.write("b.tum", tum_text(poses, "test")));
  ASSERT_EQ(again.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR(again[i].t, poses[i].t, 1e-9);
    EXPECT_LT(cv::norm(again[i].pose.t - poses[i].pose.t), 1e-6);
    EXPECT_LT(cv::norm(cv::Mat(again[i].pose.R), cv::Mat(poses[i].pose.R)), 1e-8);
  }
}

TEST(tum_poses, BadLinesNameFileLineAndWhy) {
  Scratch s;
  auto msg = [&](const std::string& text) {
    const std::string p = s.write("bad.tum", text);
    return error_message([&] { read_tum_poses(p); }, ExitCode::kUsage);
  };
  EXPECT_TRUE(contains(msg("1 2 3 4 5 6 7\n"), "line 1"));
  EXPECT_TRUE(contains(msg("1 2 3 4 5 6 7\n"), "8 numbers"));
  EXPECT_TRUE(contains(msg("# c\n1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0.5 0.5\n"), "line 3"));
  EXPECT_TRUE(contains(msg("1 0 0 0 0 0 0.5 0.5\n"), "unit length"));
  EXPECT_TRUE(contains(msg("2 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n"), "must not decrease"));
  EXPECT_TRUE(contains(msg("1 0 x 0 0 0 0 1\n"), "'x'"));
  EXPECT_TRUE(contains(msg("# only a comment\n"), "no pose"));
}

TEST(tum_poses, MatchByTimeTakesTheNearestWithinToleranceOrFails) {
  std::vector<StampedPose> poses;
  for (int i = 0; i < 5; ++i) poses.push_back({0.1 * i, Rigid{cv::Matx33d::eye(), cv::Vec3d(i, 0, 0)}, i + 1});
  const std::vector<std::string> ids{"a", "b"};
  const auto m = match_poses(poses, "p.tum", ids, {0.2004, 0.0996}, "m.json", "time", 0.001);
  EXPECT_EQ(m[0].t[0], 2);
  EXPECT_EQ(m[1].t[0], 1);
  const std::string far = error_message(
      [&] { match_poses(poses, "p.tum", ids, {0.2, 0.25}, "m.json", "time", 0.001); }, ExitCode::kUsage);
  EXPECT_TRUE(contains(far, "frames[1].t")) << far;
  EXPECT_TRUE(contains(far, "frame b")) << far;
  const std::string none = error_message(
      [&] { match_poses(poses, "p.tum", ids, {0.2, std::nullopt}, "m.json", "time", 0.001); }, ExitCode::kUsage);
  EXPECT_TRUE(contains(none, "frames[1].t")) << none;
  const auto o = match_poses(poses, "p.tum", {"a", "b", "c", "d", "e"}, std::vector<std::optional<double>>(5),
                             "m.json", "order", 0);
  EXPECT_EQ(o[3].t[0], 3);
  const std::string count =
      error_message([&] { match_poses(poses, "p.tum", ids, {0.0, 0.1}, "m.json", "order", 0); }, ExitCode::kUsage);
  EXPECT_TRUE(contains(count, "5 poses for 2 frames")) << count;
}

// A car on a quarter circle (radius 20 m, turning left from heading east),
// 1 m apart, roll 0.02, pitch -0.01; angle columns written in `order`.
std::string quarter_circle_ins(const std::string& order, bool break_yaw_after = false) {
  std::string s;
  char buf[256];
  for (int i = 0; i <= 31; ++i) {
    const double a = i / 20.0, yaw = a;  // tangent heading of the circle x = 20 sin a, y = 20 (1 - cos a)
    double roll = 0.02, pitch = -0.01, y = yaw + (break_yaw_after && i > 20 ? 2.0 : 0.0);
    double v[3];
    for (int k = 0; k < 3; ++k) v[k] = order[k] == 'r' ? roll : order[k] == 'p' ? pitch : y;
    std::snprintf(buf, sizeof buf, "%lld 49.0 8.4 100.0 %.6f %.6f %.6f %.9f %.9f %.9f\n",
                  1000000000000LL + i * 100000000LL, 20 * std::sin(a) + 500, 20 * (1 - std::cos(a)) - 300,
                  100.0 + 0.01 * i, v[0], v[1], v[2]);
    s += buf;
  }
  return s;
}

TEST(kit_ins, CameraLooksAlongTheTravelDirectionAndMountIsApplied) {
  Scratch s;
  const auto rec = read_kit_ins(s.write("ins.txt", quarter_circle_ins("rpy")), "ns");
  ASSERT_EQ(rec.size(), 32u);
  EXPECT_NEAR(rec[1].t, 1000.1, 1e-9);
  InsOptions o;
  o.mount_z_m = 1.5;
  o.mount_x_m = 1.0;
  const auto c = ins_to_camera_poses(rec, o, "ins.txt");
  ASSERT_EQ(c.poses.size(), 32u);
  EXPECT_EQ(c.moving_frames, 32);
  EXPECT_EQ(c.yaw_disagreeing, 0);
  EXPECT_LT(c.yaw_error_max_deg, 2.0);
  for (int i : {0, 10, 31}) {
    const double a = i / 20.0;
    const cv::Vec3d fwd(c.poses[i].pose.R(0, 2), c.poses[i].pose.R(1, 2), c.poses[i].pose.R(2, 2));
    EXPECT_NEAR(std::atan2(fwd[1], fwd[0]), a, 1e-6) << i;  // camera z = vehicle forward
    EXPECT_NEAR(c.poses[i].pose.R(2, 1), -std::cos(0.02) * std::cos(-0.01), 1e-6);  // camera y down
    // origin "first": relative to the first INS position; the mount (1 m ahead, 1.5 m up)
    // turns with the vehicle: world_from_vehicle = world_from_camera * camera axes^T.
    const cv::Vec3d ins(20 * std::sin(a), 20 * (1 - std::cos(a)), 0.01 * i);
    const cv::Matx33d axes(0, 0, 1, -1, 0, 0, 0, -1, 0);
    const cv::Vec3d expect = ins + c.poses[i].pose.R * axes.t() * cv::Vec3d(1.0, 0, 1.5);
    EXPECT_LT(cv::norm(c.poses[i].pose.t - expect), 1e-5) << i;
    EXPECT_GT(expect[2] - ins[2], 1.49);  // about 1.5 m up: the vehicle is nearly level
  }
  // A 5 degree downward camera pitch: forward gets a negative z.
  o.mount_pitch_deg = 5;
  const auto d = ins_to_camera_poses(rec, o, "ins.txt");
  EXPECT_NEAR(d.poses[0].pose.R(2, 2), -std::sin(5 * kPi / 180 - 0.01), 1e-3);
}

TEST(kit_ins, WrongAngleOrderOrBrokenYawIsCaughtByTheMotion) {
  Scratch s;
  const auto rec = read_kit_ins(s.write("ins.txt", quarter_circle_ins("ypr")), "ns");
  InsOptions o;  // rpy: takes the pitch column (-0.01) as yaw
  std::string m = error_message([&] { ins_to_camera_poses(rec, o, "ins.txt"); }, ExitCode::kUsage);
  EXPECT_TRUE(contains(m, "ins.txt: line ")) << m;
  EXPECT_TRUE(contains(m, "direction of travel")) << m;
  o.angle_order = "ypr";
  EXPECT_EQ(ins_to_camera_poses(rec, o, "ins.txt").yaw_disagreeing, 0);

  const auto broken = read_kit_ins(s.write("b.txt", quarter_circle_ins("rpy", true)), "ns");
  InsOptions b;
  m = error_message([&] { ins_to_camera_poses(broken, b, "b.txt"); }, ExitCode::kUsage);
  EXPECT_TRUE(contains(m, "b.txt: line 22")) << m;
  b.attitude = "travel";
  const auto c = ins_to_camera_poses(broken, b, "b.txt");
  EXPECT_EQ(c.yaw_disagreeing, 11);
  EXPECT_EQ(c.first_disagreeing_line, 22);
  const cv::Vec3d fwd(c.poses[25].pose.R(0, 2), c.poses[25].pose.R(1, 2), c.poses[25].pose.R(2, 2));
  EXPECT_NEAR(std::atan2(fwd[1], fwd[0]), 25 / 20.0, 0.01);  // the central difference of a circle: its tangent
}

TEST(kit_ins, BadLinesAndImpossibleTilt) {
  Scratch s;
  std::string m = error_message([&] { read_kit_ins(s.write("a.txt", "1 2 3\n"), "ns"); }, ExitCode::kUsage);
  EXPECT_TRUE(contains(m, "a.txt: line 1")) << m;
  m = error_message([&] { read_kit_ins(s.write("a.txt", "1.5 2 3 4 5 6 7 8 9 10\n"), "ns"); }, ExitCode::kUsage);
  EXPECT_TRUE(contains(m, "not an integer")) << m;
  EXPECT_DOUBLE_EQ(read_kit_ins(s.write("a.txt", "1.5 2 3 4 5 6 7 8 9 10\n"), "s")[0].t, 1.5);
  const auto rec = read_kit_ins(s.write("i.txt", quarter_circle_ins("rpy")), "ns");
  InsOptions o;
  o.angle_order = "pyr";  // the pitch column (-0.01) read as yaw: the travel check fails
  EXPECT_TRUE(contains(error_message([&] { ins_to_camera_poses(rec, o, "i.txt"); }, ExitCode::kUsage), "i.txt"));
  o.angle_order = "ryp";  // yaw read as pitch: travel-checked yaw is the -0.01 column
  o.attitude = "travel";
  o.max_tilt_deg = 0.5;  // the 0.02 rad roll is 1.1 degrees
  m = error_message([&] { ins_to_camera_poses(rec, o, "i.txt"); }, ExitCode::kUsage);
  EXPECT_TRUE(contains(m, "roll")) << m;
}

// The real sequence: the third angle column is the heading up to frame 96
// (line 97) and jumps by about +118 degrees from frame 97 (line 98) on.
TEST(kit_ins, Drive0023YawColumnAgreesWithTravelUntilFrame97) {
  const char* env = std::getenv("NOCTUA_DATA");
  const std::string data = env && *env ? env : std::string(NOCTUA_SOURCE_DIR) + "/../shared/datasets";
  const std::string path = data + "/sequences/kit-2010_03_09_drive_0023/2010_03_09_drive_0023_Images/insdata.txt";
  if (!fs::exists(path)) GTEST_SKIP() << "SKIPPED: " << path << " not found; set NOCTUA_DATA to ../shared/datasets";
  const auto rec = read_kit_ins(path, "ns");
  ASSERT_EQ(rec.size(), 112u);
  InsOptions o;
  const std::string m = error_message([&] { ins_to_camera_poses(rec, o, path); }, ExitCode::kUsage);
  EXPECT_TRUE(contains(m, "line 98")) << m;
  o.attitude = "travel";
  const auto c = ins_to_camera_poses(rec, o, path);
  EXPECT_EQ(c.moving_frames, 112);
  EXPECT_EQ(c.first_disagreeing_line, 98);
  EXPECT_EQ(c.yaw_disagreeing, 15);  // frames 97..111
  EXPECT_LT(c.yaw_error_median_deg, 3.0);
  // With the second column as yaw (119 degrees; 0 on frames 44-46) nearly no frame agrees.
  InsOptions w = o;
  w.angle_order = "ryp";
  EXPECT_GE(ins_to_camera_poses(rec, w, path).yaw_disagreeing, 100);
}

}  // namespace
}  // namespace noctua::io
