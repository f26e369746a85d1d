// noctua-calibrate as a user runs it: a synthetic rig with known focal length and
// baseline is recovered from rendered chessboard pairs; reports, exports and
// one-line errors for bad inputs.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "calib/calibration_json.hpp"
#include "cli_helpers.hpp"
#include "synthetic_rig.hpp"

namespace noctua::cli_test {
namespace {
using nlohmann::json;
namespace synth = calib::synth;

// Rendered pairs of the synthetic rig: <dir>/left/NN.png, <dir>/right/NN.png.
void write_board_pairs(const std::string& dir) {
  const auto rig = synth::truth_rig();
  int i = 0;
  for (const auto& [r, t] : synth::board_poses()) {
    cv::Matx33d Rl;
    cv::Rodrigues(r, Rl);
    cv::Vec3d rr;
    cv::Rodrigues(rig.R * Rl, rr);
    char id[16];
    std::snprintf(id, sizeof id, "%02d", i++);
    write_file(dir + "/left/.keep", "");
    write_file(dir + "/right/.keep", "");
    cv::imwrite(dir + "/left/" + id + ".png", synth::render_view(synth::board(), rig.left, r, t));
    cv::imwrite(dir + "/right/" + id + ".png", synth::render_view(synth::board(), *rig.right, rr, rig.R * t + rig.T));
  }
}

RunResult calibrate(const std::vector<std::string>& args) { return run_tool("noctua-calibrate", args); }

const std::vector<std::string> kBoard{"--target.cols", "9", "--target.rows", "6", "--target.square_m", "0.04"};

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

TEST(cli_test_calibrate, RecoversTheSyntheticRigAndWritesReports) {
  TempDir dir;
  write_board_pairs(dir.path());
  const std::string out = dir / "rig.json";
  RunResult r = calibrate(with({dir / "left/*.png", dir / "right/*.png", "--out", out, "--export.ros_left",
                                dir / "left.yaml", "--export.ros_right", dir / "right.yaml", "--export.opencv_yaml",
                                dir / "rig.yml"},
                               kBoard));
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  json s = r.json();
  EXPECT_EQ(s["views"], 12);
  auto c = calib::calibration_from_json(read_json(out), out);
  const auto truth = synth::truth_rig();
  EXPECT_NEAR(c.left.fx / truth.left.fx, 1.0, 0.005);
  EXPECT_NEAR(c.right->fx / truth.right->fx, 1.0, 0.005);
  EXPECT_NEAR(c.baseline_m() / truth.baseline_m(), 1.0, 0.01);
  EXPECT_LT(c.rms_px, 0.3);
  EXPECT_LT(c.epipolar_mean_px, 0.2);
  json j = read_json(out);
  EXPECT_EQ(j["target"]["cols"], 9);
  EXPECT_EQ(j["provenance"]["tool"], "noctua-calibrate");
  EXPECT_EQ(j["views"].size(), 12u);
  for (const char* f : {"rig.report.png", "rig.report.png.json", "rig.coverage.png", "rig.coverage.right.png",
                        "left.yaml", "right.yaml", "rig.yml"})
    EXPECT_TRUE(exists(dir / f)) << f;
  cv::Mat report = cv::imread(dir / "rig.report.png");
  EXPECT_EQ(report.cols, 4 * 320);
  // The exports read back as the same rig.
  RunResult back = calibrate({"--import.format", "ros", "--import.from", dir / "left.yaml," + dir / "right.yaml", "--out", dir / "back.json"});
  ASSERT_EQ(back.exit_code, 0) << back.describe();
  auto b = calib::calibration_from_json(read_json(dir / "back.json"), "back.json");
  EXPECT_NEAR(b.baseline_m(), c.baseline_m(), 1e-9);
  EXPECT_NEAR(b.right->fx, c.right->fx, 1e-9);
  // An existing output is never replaced silently.
  RunResult again = calibrate(with({dir / "left/*.png", dir / "right/*.png", "--out", out}, kBoard));
  EXPECT_EQ(again.exit_code, 2);
  expect_one_line_naming(again, {out, "--overwrite"});
}

TEST(cli_test_calibrate, BadInputsFailWithOneLine) {
  TempDir dir;
  write_file(dir / "bad.yaml", "image_width: [640\ncamera_matrix: {\n");
  RunResult r = calibrate({"--import.format", "ros", "--import.from", dir / "bad.yaml", "--out", dir / "x.json"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {dir / "bad.yaml", "cannot parse YAML"});
  EXPECT_FALSE(exists(dir / "x.json"));

  const std::string calib_txt = "cam0=[500 0 320; 0 500 240; 0 0 1]\ncam1=[500 0 320; 0 500 240; 0 0 1]\n"
                                "doffs=0\nbaseline=0\nwidth=640\nheight=480\n";
  write_file(dir / "calib.txt", calib_txt);
  r = calibrate({"--import.format", "middlebury", "--import.from", dir / "calib.txt", "--out", dir / "x.json"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line_naming(r, {dir / "calib.txt", "extrinsics.T", "zero baseline"});

  r = calibrate({dir / "none/*.png", "--out", dir / "x.json", "--target.type", "chessbord"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line_naming(r, {"target.type", "chessbord"});

  TempDir pairs;
  write_board_pairs(pairs.path());
  cv::imwrite(pairs / "right/03.png", cv::Mat(240, 320, CV_8U, cv::Scalar(0)));
  r = calibrate(with({pairs / "left/*.png", pairs / "right/*.png", "--out", dir / "y.json"}, kBoard));
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line_naming(r, {pairs / "right/03.png", "320x240", "differs"});
}

TEST(cli_test_calibrate, PrintConfigRoundTrips) {
  TempDir dir;
  RunResult r = calibrate({"--print-config", "--target.cols", "7", "--calib.model", "rational"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  json cfg = r.json();
  EXPECT_EQ(cfg["target"]["cols"], 7);
  EXPECT_EQ(cfg["calib"]["model"], "rational");
  write_file(dir / "cfg.json", cfg.dump());
  RunResult again = calibrate({"--config", dir / "cfg.json", "--print-config"});
  ASSERT_EQ(again.exit_code, 0) << again.describe();
  EXPECT_EQ(again.json(), cfg);
}

}  // namespace
}  // namespace noctua::cli_test
