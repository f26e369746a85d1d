// noctua-detect as a user runs it: a synthetic corridor rendered in the test
// (floor, side walls, a far wall and a box-shaped obstacle on one side, with the
// camera model in the disparity's sidecar) -> every method steers to the free
// side; detector boxes get their depth and path flag; bad input is a one-line
// error naming file, key and value (exit 2); --resume / --overwrite behave as
// in the other tools. Safety: a blind (all-invalid) disparity is turn_around for
// every method, a window with too little disparity is never free, negative and
// huge disparities are invalid, absurd boxes are clipped, and a box file with a
// number no double holds is a one-line error naming it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "cli_helpers.hpp"
#include "core/sha256.hpp"
#include "io/disparity_codec.hpp"
#include "io/image_io.hpp"

namespace noctua::cli_test {
namespace {
using nlohmann::json;

// Camera: 160 x 120, f = 100 px, B = 0.1 m (f B = 10 px m), 0.3 m above the floor.
constexpr int kW = 160, kH = 120;
constexpr double kF = 100, kCx = 79.5, kCy = 59.5, kB = 0.1, kHeight = 0.3;

// Nearest surface along each pixel's ray (camera frame, x right, y down): the
// floor, walls at x = -2.5 / +2.5 m, a far wall at z = 10 m and the obstacle's
// front face at z = 1 m spanning x in [x0, x1] from the floor to 0.6 m above the
// camera (the whole row band). obstacle_left: x in [-2.5, 0.1] (the left window
// and two thirds of the centre one), else mirrored.
cv::Mat corridor(bool obstacle_left) {
  const double x0 = obstacle_left ? -2.5 : -0.1, x1 = obstacle_left ? 0.1 : 2.5;
  cv::Mat d(kH, kW, CV_32FC1);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      const double x = (u - kCx) / kF, y = (v - kCy) / kF;  // ray (x, y, 1): t = depth z
      double z = 10;
      if (y > 0) z = std::min(z, kHeight / y);
      if (x < 0) z = std::min(z, -2.5 / x);
      if (x > 0) z = std::min(z, 2.5 / x);
      if (1.0 < z && x >= x0 && x <= x1 && y >= -0.6 && y <= kHeight) z = 1.0;
      d.at<float>(v, u) = float(kF * kB / z);
    }
  return d;
}

void write_disparity(const std::string& path, const cv::Mat& d, bool with_sidecar = true) {
  io::write_disparity(path, d, io::DisparityEncoding::float_exr());
  if (!with_sidecar) return;
  const json cam{{"width", d.cols}, {"height", d.rows}, {"fx", kF},        {"fy", kF},   {"cx", kCx},
                 {"cy", kCy},       {"baseline_m", kB}, {"doffs", 0.0},    {"level", 0}};
  write_file(path + ".json", json{{"kind", "disparity"}, {"level", 0}, {"disparity_units", "px"}, {"camera", cam}}.dump());
}

class cli_test_detect : public ::testing::Test {
 protected:
  TempDir dir;
  std::string input;
  void SetUp() override {
    input = dir / "disp";
    write_disparity(input + "/obst_left.exr", corridor(true));
    write_disparity(input + "/obst_right.exr", corridor(false));
  }
  // The band stops above the near floor (its disparity reaches 20 px); T = 9 px
  // lies between the walls' largest disparity (3.2 px) and the obstacle's 10.
  // Decisions only: these frames have no left images or times for the VISTA chain.
  std::vector<std::string> args(const std::string& out, const std::string& method) const {
    return {"--input", input, "--out", out, "--avoid.method", method, "--avoid.threshold_px", "9",
            "--avoid.band_bottom", "0.6", "--set", "obstacles=false"};
  }
};

TEST_F(cli_test_detect, CorridorObstacleOnOneSideSteersToTheFreeSide) {
  for (const std::string method : {"mean", "threshold", "multi_threshold"}) {
    const std::string out = dir / ("det-" + method);
    const RunResult r = run_tool("noctua-detect", args(out, method));
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_EQ(r.json()["done"], 2);
    const json left = read_json(out + "/obst_left.json"), right = read_json(out + "/obst_right.json");
    EXPECT_EQ(left["avoidance"]["decision"], "right") << method;
    EXPECT_EQ(right["avoidance"]["decision"], "left") << method;
    EXPECT_EQ(left["avoidance"]["method"], method);
    EXPECT_EQ(left["avoidance"]["window"], 2);
    // Angle of the right window's centre column: atan((133 - 79.5) / 100).
    EXPECT_NEAR(left["avoidance"]["steer_angle_rad"].get<double>(), std::atan((133 - kCx) / kF), 1e-9) << method;
    EXPECT_LT(right["avoidance"]["steer_angle_rad"].get<double>(), 0);
    ASSERT_EQ(left["avoidance"]["windows"].size(), 3u);
    EXPECT_TRUE(left["avoidance"]["windows"][1]["blocked"].get<bool>()) << method;
    EXPECT_EQ(left["avoidance"]["windows"][0]["y1"], 72);
    EXPECT_TRUE(left.contains("provenance"));
    EXPECT_FALSE(left.contains("obstacles"));  // segmentation and tracking are not in the tool yet
    const cv::Mat overlay = io::read_image(out + "/obst_left.overlay.png");
    EXPECT_EQ(overlay.cols, kW);
    EXPECT_GT(overlay.rows, kH);  // the colour bar below
    EXPECT_EQ(read_json(out + "/obst_left.overlay.png.json")["kind"], "detection_overlay");
  }
  // Five windows and a wider centre choose the free side as well.
  std::vector<std::string> five = args(dir / "det5", "threshold");
  five.insert(five.end(), {"--avoid.windows", "5", "--avoid.centre_ratio", "1.5"});
  const RunResult r = run_tool("noctua-detect", five);
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_EQ(read_json(dir / "det5/obst_left.json")["avoidance"]["decision"], "right");
  EXPECT_EQ(read_json(dir / "det5/obst_right.json")["avoidance"]["decision"], "left");
  EXPECT_EQ(read_json(dir / "det5/obst_left.json")["avoidance"]["windows"].size(), 5u);
}

TEST_F(cli_test_detect, SameFilesForOneAndTwoThreads) {
  for (const char* t : {"1", "2"}) {
    std::vector<std::string> a = args(dir / (std::string("t") + t), "multi_threshold");
    a.insert(a.end(), {"--threads", t});
    ASSERT_EQ(run_tool("noctua-detect", a).exit_code, 0);
  }
  for (const std::string id : {"obst_left", "obst_right"}) {
    EXPECT_EQ(without_timing(read_json(dir / ("t1/" + id + ".json"))),
              without_timing(read_json(dir / ("t2/" + id + ".json"))));
    EXPECT_TRUE(same_bytes(dir / ("t1/" + id + ".overlay.png"), dir / ("t2/" + id + ".overlay.png")));
  }
}

TEST_F(cli_test_detect, OverlayOnTheManifestsLeftImage) {
  // A manifest naming the frames' left images (grey ramps); the overlay draws on them at the disparity's size.
  cv::Mat ramp(kH, kW, CV_8UC1);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) ramp.at<uint8_t>(v, u) = uint8_t(u + 40);
  io::write_image(dir / "left/obst_left.png", ramp);
  io::write_image(dir / "left/obst_right.png", ramp);
  write_file(dir / "manifest.json", R"({"version": 1, "frames": [
      {"id": "obst_left", "left": "left/obst_left.png", "right": "left/obst_left.png"},
      {"id": "obst_right", "left": "left/obst_right.png", "right": "left/obst_right.png"}]})");
  std::vector<std::string> a = args(dir / "det", "threshold");
  a.insert(a.end(), {"--manifest", dir / "manifest.json", "--overlay.background", "left"});
  RunResult r = run_tool("noctua-detect", a);
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  const cv::Mat overlay = io::read_image(dir / "det/obst_left.overlay.png");
  ASSERT_EQ(overlay.size(), cv::Size(kW, kH));  // no colour bar on an image background
  // Below the band nothing is drawn: the ramp, stretched to 0..255 (min 40 -> 0, max 199 -> 255).
  EXPECT_EQ(overlay.at<cv::Vec3b>(110, 0), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(overlay.at<cv::Vec3b>(110, kW - 1), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(read_json(dir / "det/obst_left.overlay.png.json")["background"], "left");
  // Without a manifest, nothing names the left image: a one-line error.
  r = run_tool("noctua-detect", {input + "/obst_left.exr", "--out", dir / "det2", "--overlay.background", "left",
                                 "--set", "obstacles=false"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {"obst_left.exr.json", "overlay.background = left"});
}

TEST_F(cli_test_detect, DetectorBoxesGetDepthAndPath) {
  // The obstacle's face (1 m) straight ahead, and a box on the far wall (10 m) right of the corridor.
  write_file(dir / "boxes.json", R"({"frames": {"obst_left": [
      {"label": "crate", "score": 0.9, "box": [60, 45, 85, 70]},
      {"label": "door", "box": [92, 10, 102, 30]}], "elsewhere": []}})");
  std::vector<std::string> a = args(dir / "det", "threshold");
  a.insert(a.end(), {"--boxes", dir / "boxes.json"});
  const RunResult r = run_tool("noctua-detect", a);
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  const json boxes = read_json(dir / "det/obst_left.json")["boxes"];
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_EQ(boxes[0]["label"], "crate");
  EXPECT_EQ(boxes[0]["pixels"], 25 * 25);
  EXPECT_NEAR(boxes[0]["median_depth_m"].get<double>(), 1.0, 1e-6);
  EXPECT_NEAR(boxes[0]["mean_depth_m"].get<double>(), 1.0, 1e-6);
  EXPECT_TRUE(boxes[0]["in_path"].get<bool>());
  EXPECT_NEAR(boxes[1]["median_depth_m"].get<double>(), 10.0, 1e-5);
  EXPECT_FALSE(boxes[1]["in_path"].get<bool>());  // 1.2-2.2 m right: outside the 0.8 m corridor
  EXPECT_TRUE(boxes[1]["score"].is_null());
  EXPECT_TRUE(read_json(dir / "det/obst_right.json")["boxes"].empty());
}

TEST_F(cli_test_detect, BadInputIsAOneLineErrorNamingFileKeyAndValue) {
  // A disparity without its sidecar: no camera model.
  write_disparity(dir / "bare/f.exr", corridor(true), false);
  RunResult r = run_tool("noctua-detect", {dir / "bare/f.exr", "--out", dir / "o1"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {dir / "bare/f.exr.json", "camera = missing"});
  // Bad box JSON: a box whose corners are swapped, and one that is no JSON at all.
  write_file(dir / "bad.json", R"({"frames": {"obst_left": [{"box": [90, 10, 80, 20]}]}})");
  std::vector<std::string> a = args(dir / "o2", "mean");
  a.insert(a.end(), {"--boxes", dir / "bad.json"});
  r = run_tool("noctua-detect", a);
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {dir / "bad.json", "frames.obst_left[0].box = [90,10,80,20]"});
  write_file(dir / "broken.json", "{\"frames\": ");
  a.back() = dir / "broken.json";
  r = run_tool("noctua-detect", a);
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {dir / "broken.json"});
  EXPECT_FALSE(exists(dir / "o2/obst_left.json"));
  // Absurd window sizes: an even count, an empty band, windows narrower than a pixel.
  r = run_tool("noctua-detect", {"--input", input, "--out", dir / "o3", "--avoid.windows", "4", "--set", "obstacles=false"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {"avoid.windows = 4", "3 or 5"});
  r = run_tool("noctua-detect", {"--input", input, "--out", dir / "o3", "--avoid.band_top", "0.7", "--avoid.band_bottom",
                                 "0.6", "--set", "obstacles=false"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {"avoid.band_bottom = 0.6"});
  write_disparity(dir / "narrow/n.exr", cv::Mat(kH, 8, CV_32FC1, cv::Scalar(1.f)));
  write_file(dir / "narrow/n.exr.json",
             json{{"camera", {{"width", 8}, {"height", kH}, {"fx", kF}, {"fy", kF}, {"cx", 3.5}, {"cy", kCy},
                              {"baseline_m", kB}, {"doffs", 0.0}, {"level", 0}}}}.dump());
  r = run_tool("noctua-detect", {dir / "narrow/n.exr", "--out", dir / "o4", "--avoid.windows", "5",
                                 "--avoid.centre_ratio", "8", "--set", "obstacles=false"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {dir / "narrow/n.exr", "avoid.windows = 5", "less than 1 px"});
  EXPECT_FALSE(exists(dir / "o4/n.json"));
}

// The scene of the decision tests: a far wall (1 px) everywhere, with `value` in
// columns [x0, x1) of every row.
cv::Mat wall_with(int x0, int x1, float value) {
  cv::Mat d(kH, kW, CV_32FC1, cv::Scalar(1.f));
  d.colRange(x0, x1).setTo(value);
  return d;
}

TEST_F(cli_test_detect, BlindMeansTurnAroundForEveryMethod) {
  write_disparity(dir / "blind/nan.exr", cv::Mat(kH, kW, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN())));
  write_disparity(dir / "blind/inf.exr", cv::Mat(kH, kW, CV_32FC1, cv::Scalar(std::numeric_limits<float>::infinity())));
  // "" is the default method (threshold); multi_threshold with rate 0.31 is where
  // missing pixels alone (weight 0.3) would block nothing.
  const std::vector<std::vector<std::string>> methods{
      {}, {"--avoid.method", "threshold"}, {"--avoid.method", "mean"}, {"--avoid.method", "multi_threshold"},
      {"--avoid.method", "multi_threshold", "--avoid.rate", "0.31"}, {"--avoid.method", "threshold", "--avoid.rate", "1"}};
  int k = 0;
  for (const auto& m : methods) {
    const std::string out = dir / ("out" + std::to_string(k++));
    std::vector<std::string> a{"--input", dir / "blind", "--out", out, "--set", "obstacles=false"};
    a.insert(a.end(), m.begin(), m.end());
    const RunResult r = run_tool("noctua-detect", a);
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    for (const char* id : {"nan", "inf"}) {
      const json av = read_json(out + "/" + id + ".json")["avoidance"];
      EXPECT_EQ(av["decision"], "turn_around") << id << " " << (m.empty() ? "default" : m[1]);
      EXPECT_EQ(av["window"], -1);
      EXPECT_TRUE(av["steer_angle_deg"].is_null());
      for (const auto& w : av["windows"]) EXPECT_TRUE(w["blind"].get<bool>() && w["blocked"].get<bool>());
    }
  }
}

TEST_F(cli_test_detect, AWindowWithTooLittleDisparityIsNeverFree) {
  // The centre window (columns 53-106) sees the far wall on 40 % of its columns only:
  // nothing there is near, but it is blind, so no method goes forward into it.
  write_disparity(dir / "part/f.exr", wall_with(53, 85, std::numeric_limits<float>::quiet_NaN()));
  for (const char* method : {"threshold", "mean", "multi_threshold"}) {
    const std::string out = dir / (std::string("o_") + method);
    const RunResult r = run_tool("noctua-detect", {"--input", dir / "part", "--out", out, "--avoid.method", method,
                                                   "--avoid.rate", "1", "--set", "obstacles=false"});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    const json av = read_json(out + "/f.json")["avoidance"];
    EXPECT_TRUE(av["windows"][1]["blind"].get<bool>()) << method;
    EXPECT_EQ(av["decision"], "left") << method;  // both sides seen and equal: the tie goes left
  }
  // With half of the columns seen the centre is sighted, and free.
  write_disparity(dir / "half/f.exr", wall_with(53, 80, std::numeric_limits<float>::quiet_NaN()));
  const RunResult r = run_tool("noctua-detect", {"--input", dir / "half", "--out", dir / "oh", "--set", "obstacles=false"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_EQ(read_json(dir / "oh/f.json")["avoidance"]["decision"], "forward");
}

TEST_F(cli_test_detect, NegativeAndHugeDisparitiesAreInvalid) {
  // Centre -5 px (read as valid, it is "farther than the wall": forward), right 1e30
  // (read as valid, the nearest obstacle ever), one column of inf: all invalid.
  cv::Mat d = wall_with(53, 107, -5.f);
  d.colRange(107, kW).setTo(1e30f);
  d.col(0).setTo(std::numeric_limits<float>::infinity());
  d.col(1).setTo(float(kW + 1));  // wider than the image
  write_disparity(dir / "bad/f.exr", d);
  write_file(dir / "boxes.json", R"({"frames": {"f": [{"box": [110, 0, 160, 120]}, {"box": [60, 0, 100, 120]}]}})");
  const RunResult r = run_tool("noctua-detect", {"--input", dir / "bad", "--out", dir / "o", "--boxes", dir / "boxes.json",
                                                 "--set", "obstacles=false"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  const json j = read_json(dir / "o/f.json");
  const json& w = j["avoidance"]["windows"];
  EXPECT_EQ(w[0]["valid"], 51 * kH);  // 53 columns but the inf and the too wide one
  EXPECT_EQ(w[1]["valid"], 0);
  EXPECT_EQ(w[2]["valid"], 0);
  EXPECT_EQ(w[2]["near"], 0);
  EXPECT_TRUE(w[1]["mean_disparity"].is_null());
  EXPECT_EQ(j["avoidance"]["decision"], "left");
  for (const auto& b : j["boxes"]) {
    EXPECT_GT(b["pixels"].get<int>(), 0);
    EXPECT_EQ(b["valid"], 0);
    EXPECT_TRUE(b["median_depth_m"].is_null());
  }
}

TEST_F(cli_test_detect, HugeBoxesAreClippedToTheImage) {
  write_file(dir / "boxes.json", R"({"frames": {"obst_left": [{"box": [0, 0, 3e9, 3e9]},
      {"box": [-1e300, -1e300, 1e300, 1e300]}, {"box": [1e300, 0, 1.5e300, 10]}]}})");
  std::vector<std::string> a = args(dir / "det", "threshold");
  a.insert(a.end(), {"--boxes", dir / "boxes.json"});
  const RunResult r = run_tool("noctua-detect", a);
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  const json boxes = read_json(dir / "det/obst_left.json")["boxes"];
  ASSERT_EQ(boxes.size(), 3u);
  for (int k : {0, 1}) {
    EXPECT_EQ(boxes[k]["pixels"], kW * kH) << k;
    EXPECT_EQ(boxes[k]["valid"], kW * kH) << k;
    EXPECT_TRUE(boxes[k]["in_path"].get<bool>()) << k;
    EXPECT_LT(std::abs(boxes[k]["lateral_min_m"].get<double>()), 100) << k;  // the image's edge, not 1e300's
  }
  EXPECT_EQ(boxes[2]["pixels"], 0);  // entirely right of the image
}

TEST_F(cli_test_detect, ANumberNoDoubleHoldsInABoxFileIsAUsageError) {
  write_file(dir / "huge.json", R"({"frames": {"obst_left": [{"box": [0, 0, 1e999, 10]}]}})");
  const std::string before = sha256_file(dir / "huge.json"), disp = sha256_file(input + "/obst_left.exr");
  std::vector<std::string> a = args(dir / "o", "threshold");
  a.insert(a.end(), {"--boxes", dir / "huge.json"});
  const RunResult r = run_tool("noctua-detect", a);
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {dir / "huge.json", "invalid JSON"});
  EXPECT_FALSE(exists(dir / "o/obst_left.json"));
  EXPECT_EQ(sha256_file(dir / "huge.json"), before);
  EXPECT_EQ(sha256_file(input + "/obst_left.exr"), disp);
}

TEST_F(cli_test_detect, ResumeAndOverwriteLikeTheOtherTools) {
  const std::string out = dir / "det";
  ASSERT_EQ(run_tool("noctua-detect", args(out, "threshold")).exit_code, 0);
  // Without --resume or --overwrite an existing output is an error.
  RunResult r = run_tool("noctua-detect", args(out, "threshold"));
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {"output exists", "--overwrite"});
  std::vector<std::string> a = args(out, "threshold");
  a.push_back("--resume");
  r = run_tool("noctua-detect", a);
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_EQ(r.json()["skipped"], 2);
  // Other options: --resume redoes the frames.
  a = args(out, "mean");
  a.push_back("--resume");
  r = run_tool("noctua-detect", a);
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_EQ(r.json()["done"], 2);
  EXPECT_EQ(read_json(out + "/obst_left.json")["avoidance"]["method"], "mean");
  // A frame without its overlay sidecar is unfinished: resumed.
  std::remove((out + "/obst_right.overlay.png.json").c_str());
  r = run_tool("noctua-detect", a);
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_EQ(r.json()["done"], 1);
  EXPECT_EQ(r.json()["skipped"], 1);
  a = args(out, "mean");
  a.push_back("--overwrite");
  r = run_tool("noctua-detect", a);
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_EQ(r.json()["done"], 2);
  // --shard 1/2 takes the second frame only.
  a = args(dir / "shard", "mean");
  a.insert(a.end(), {"--shard", "1/2"});
  r = run_tool("noctua-detect", a);
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_FALSE(exists(dir / "shard/obst_left.json"));
  EXPECT_TRUE(exists(dir / "shard/obst_right.json"));
}

}  // namespace
}  // namespace noctua::cli_test
