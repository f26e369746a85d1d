// noctua-calibrate --online.input as a user runs it: a short sequence of raw pairs
// of the ideal rig whose right camera is turned by 0.2 degrees (pitch) from frame
// 002 on; the tool must report the detection, write the re-estimated calibration
// (loadable, rotation within 0.02 degrees of the truth) and a per-frame report, and
// refuse bad inputs with one line.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "calib/calibration_json.hpp"
#include "calib/rotation_refit.hpp"
#include "cli_helpers.hpp"
#include "io/json_file.hpp"
#include "textured_scene.hpp"

namespace noctua::cli_test {
namespace {
using nlohmann::json;
namespace scene = calib::scene;

struct Drive {
  std::string manifest, calibration;
  cv::Matx33d turn;
};

Drive write_drive(const TempDir& dir, int frames, int onset) {
  Drive d{dir / "raw/manifest.json", dir / "rig.json", scene::rotation_deg({1, 0, 0}, 0.2)};
  write_file(d.calibration, calib::calibration_to_json(scene::ideal_rig()).dump(2));
  json list = json::array();
  for (int k = 0; k < frames; ++k) {
    auto [l, r] = scene::stereo_pair(k, k >= onset ? d.turn : cv::Matx33d::eye());
    char id[8];
    std::snprintf(id, sizeof id, "%03d", k);
    write_file(dir / ("raw/left/" + std::string(id) + ".png"), "");
    write_file(dir / ("raw/right/" + std::string(id) + ".png"), "");
    cv::imwrite(dir / ("raw/left/" + std::string(id) + ".png"), l);
    cv::imwrite(dir / ("raw/right/" + std::string(id) + ".png"), r);
    list.push_back({{"id", id}, {"left", "left/" + std::string(id) + ".png"}, {"right", "right/" + std::string(id) + ".png"}});
  }
  write_file(d.manifest, json{{"version", 1}, {"frames", list}}.dump(2));
  return d;
}

RunResult calibrate(const std::vector<std::string>& args) { return run_tool("noctua-calibrate", args); }

TEST(cli_test_calibrate_online, DetectsAndCorrectsATurnedCamera) {
  TempDir dir;
  Drive d = write_drive(dir, 5, 2);
  const std::string out = dir / "rig.online.json";
  RunResult r = calibrate({"--online.input", "raw", "--manifest", d.manifest, "--calibration", d.calibration, "--out", out,
                           "--online.window", "3", "--online.pool_frames", "2", "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  json s = r.json();
  EXPECT_EQ(s["recalibrations"], 1);
  EXPECT_EQ(s["final_state"], "recalibrated");

  const auto cal = calib::calibration_from_json(io::read_json_file(out), out);
  const auto truth = scene::ideal_rig();
  EXPECT_LT(calib::rotation_angle_deg(cal.R * (d.turn * truth.R).t()), 0.02);
  EXPECT_NEAR(cal.baseline_m(), truth.baseline_m(), 1e-9);  // the right camera centre is kept
  const json j = io::read_json_file(out);
  ASSERT_EQ(j["recalibration"]["events"].size(), 1u);
  const json& e = j["recalibration"]["events"][0];
  EXPECT_EQ(e["onset_frame"], 2);
  EXPECT_EQ(e["detected_id"], "003");
  EXPECT_NEAR(e["rotation_change_deg"].get<double>(), 0.2, 0.02);
  EXPECT_LT(e["residual_after_px"].get<double>(), 0.2);
  EXPECT_GT(e["residual_before_px"].get<double>(), 0.8);  // f tan(0.2 deg) = 1.1 px
  EXPECT_TRUE(j.contains("provenance"));

  const json rep = io::read_json_file(dir / "rig.online.online.json");  // <stem>.online.json beside --out
  ASSERT_EQ(rep["frames"].size(), 5u);
  const char* states[] = {"ok", "ok", "ok", "recalibrated", "recalibrated"};
  for (int k = 0; k < 5; ++k) EXPECT_EQ(rep["frames"][k]["state"], states[k]) << k;
  EXPECT_LT(rep["frames"][4]["median_px"].get<double>(), 0.2);

  // The same run again refuses to overwrite its outputs.
  r = calibrate({"--online.input", "raw", "--manifest", d.manifest, "--calibration", d.calibration, "--out", out});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line_naming(r, {"--overwrite"});
}

// Rectified input (as noctua-rectify writes it): the rectification the images were
// made with comes from the left image's sidecar.
TEST(cli_test_calibrate_online, RectifiedInputUsesTheSidecarRectification) {
  TempDir dir;
  Drive d = write_drive(dir, 5, 2);
  const calib::Rectification rect = scene::identity_rectification();
  auto mat = [](const auto& m) { return calib::matrix_json(cv::Mat(m)); };
  auto sidecar = [&](int level) {
    return json{{"kind", "rectified"},
                {"camera", {{"level", level}}},
                {"rectification", {{"level0", {{"P1", mat(rect.P1)}, {"P2", mat(rect.P2)}, {"R1", mat(rect.R1)},
                                                {"R2", mat(rect.R2)}, {"width", rect.size.width},
                                                {"height", rect.size.height}}}}}};
  };
  for (int k = 0; k < 5; ++k) write_file(dir / ("raw/left/00" + std::to_string(k) + ".png.json"), sidecar(0).dump());
  const std::string out = dir / "rect.json";
  RunResult r = calibrate({"--online.input", "rectified", "--manifest", d.manifest, "--calibration", d.calibration,
                           "--out", out, "--online.window", "3", "--online.pool_frames", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_EQ(r.json()["recalibrations"], 1);
  const auto cal = calib::calibration_from_json(io::read_json_file(out), out);
  EXPECT_LT(calib::rotation_angle_deg(cal.R * (d.turn * scene::ideal_rig().R).t()), 0.02);

  write_file(dir / "raw/left/000.png.json", sidecar(1).dump());
  r = calibrate({"--online.input", "rectified", "--manifest", d.manifest, "--calibration", d.calibration, "--out",
                 dir / "x.json"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line_naming(r, {"000.png.json", "camera.level", "level-0"});

  // Values no int holds are refused before narrowing (issue 20).
  json bad = sidecar(0);
  bad["camera"]["level"] = 4294967296.0;
  write_file(dir / "raw/left/000.png.json", bad.dump());
  r = calibrate({"--online.input", "rectified", "--manifest", d.manifest, "--calibration", d.calibration, "--out",
                 dir / "x.json"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line_naming(r, {"000.png.json", "camera.level", "4294967296"});
  bad = sidecar(0);
  bad["rectification"]["level0"]["width"] = 1e12;
  write_file(dir / "raw/left/000.png.json", bad.dump());
  r = calibrate({"--online.input", "rectified", "--manifest", d.manifest, "--calibration", d.calibration, "--out",
                 dir / "x.json"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line_naming(r, {"000.png.json", "rectification.level0.width", "[1, 32768]"});
}

TEST(cli_test_calibrate_online, CalibratedRigIsLeftAlone) {
  TempDir dir;
  Drive d = write_drive(dir, 3, 3);
  const std::string out = dir / "same.json";
  RunResult r = calibrate({"--online.input", "raw", "--manifest", d.manifest, "--calibration", d.calibration, "--out", out,
                           "--online.window", "3", "--online.pool_frames", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_EQ(r.json()["final_state"], "ok");
  const auto cal = calib::calibration_from_json(io::read_json_file(out), out);
  EXPECT_LT(calib::rotation_angle_deg(cal.R * scene::ideal_rig().R.t()), 1e-9);
}

TEST(cli_test_calibrate_online, BadInputsFailWithOneLine) {
  TempDir dir;
  Drive d = write_drive(dir, 1, 1);
  RunResult r = calibrate({"--online.input", "raw", "--manifest", d.manifest, "--out", dir / "x.json"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line_naming(r, {"calibration", "--online.input"});

  r = calibrate({"--online.input", "raw", "--manifest", d.manifest, "--calibration", d.calibration, "--out",
                 dir / "x.json", "--online.window", "0"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line_naming(r, {"online.window", "0"});

  r = calibrate({"--online.input", "sideways", "--manifest", d.manifest, "--calibration", d.calibration, "--out",
                 dir / "x.json"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line_naming(r, {"online.input", "sideways"});

  cv::imwrite(dir / "raw/right/000.png", cv::Mat(100, 120, CV_8U, cv::Scalar(0)));
  r = calibrate({"--online.input", "raw", "--manifest", d.manifest, "--calibration", d.calibration, "--out", dir / "x.json"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line_naming(r, {"raw/right/000.png", "120x100", "480x360"});
  EXPECT_FALSE(exists(dir / "x.json"));
}

}  // namespace
}  // namespace noctua::cli_test
