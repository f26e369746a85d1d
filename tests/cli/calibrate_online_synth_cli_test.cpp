// noctua-calibrate --online.input raw on noctua-synth raw rigs (issue 5): a drive
// over a textured field seen by a distorted raw rig, whose right camera turns by
// 0.2 degrees on its mount between frames 2 and 3. The first frames of the manifest
// come from the rig as calibrated, the later ones from the same rig with the turned
// right camera; noctua-calibrate watches with the unperturbed rig's exact
// calibration.json, must see the onset at frame 3, detect it at frame 5 (the
// window median of 5 frames needs 3 turned ones) and re-estimate the right camera's
// rotation within 0.02 degrees (angle of R_est R_true^T) of the turned rig's
// calibration.json.
//
// Yaw (right camera y axis) reaches dy only as angle x y / f: on these 480x360
// frames the three-axis fit's yaw 1-sigma is ~0.022 degrees (and its error 0.05
// degrees on the pitch rig, 0.0-0.07 on other 3-frame pools of this drive), above
// online.fit.yaw_sigma_max_deg (0.01), so yaw is held at the calibration's value
// and only pitch and roll are refit; the report must say so.
//
// The synth keeps the right camera centre (T = -R (C + t_err)), so a turned rig's
// calibration is R' = dR R, T' = dR T: exactly the re-fit's model.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>

#include "calib/calibration_json.hpp"
#include "calib/rotation_refit.hpp"
#include "cli_helpers.hpp"
#include "io/json_file.hpp"

namespace noctua::cli_test {
namespace {
using nlohmann::json;

constexpr int kFrames = 6, kOnset = 3;
constexpr int kDetected = 5;  // window 5: its median exceeds the threshold with 3 turned frames

// A uav-pole-like drive: 5 m above a textured field, cameras pitched 25 degrees
// down so that the field fills most of the image (features everywhere, which roll
// needs: its dy grows with x), a sign and a pole ahead. Three raw rigs with the same
// per-camera intrinsics, distortion and right-camera offset, differing only in the
// right camera's rotation error: none, 0.2 degrees about the right camera's x axis
// (pitch), 0.2 degrees about its z axis (roll). No yaw rig: a 0.2-degree yaw (y
// axis) changes the disparity, not the rows (dy ~ angle x y / f), and is not
// detected (measured on this scene at contrast 0.45: window medians 0.20-0.21 px,
// the unperturbed rig's 0.20 px), as decalibration.hpp says.
std::string write_scene(const TempDir& dir) {
  json cam_l = {{"focal_px", {440.0, 439.5}}, {"principal_point", {239.2, 180.6}},
                {"distortion", {-0.12, 0.05, 0.0006, -0.0004, 0.0}}};
  json cam_r = {{"focal_px", {441.2, 441.0}}, {"principal_point", {240.8, 178.9}},
                {"distortion", {-0.10, 0.04, -0.0005, 0.0003, 0.0}}};
  auto rig = [&](const std::string& name, json rotation_error_deg) {
    return json{{"name", name}, {"modality", "visible"}, {"width", 480}, {"height", 360}, {"focal_px", 440},
                {"baseline_m", 0.4}, {"mount_m", {0.5, 0.2, -0.3}}, {"mount_rpy_deg", {0, 25, 0}},
                {"sensor", {{"gain", 1.0}, {"gamma", 2.2}, {"full_well_e", 20000}, {"read_noise_e", 8}}},
                {"raw", {{"left", cam_l}, {"right", cam_r}, {"right_rotation_error_deg", rotation_error_deg},
                         {"right_translation_error_m", {0.002, -0.001, 0.0015}}}}};
  };
  json s = {
      {"version", 1},
      {"name", "decal-field"},
      {"seed", 37},
      {"max_range_m", 400},
      {"materials",
       {{"field", {{"albedo", 0.25}, {"texture", {{"scale_m", 1.5}, {"octaves", 7}, {"contrast", 0.8}}}}},
        {"sign", {{"albedo", 0.8}, {"texture", {{"pattern", "checker"}, {"period_m", 0.254}, {"pattern_weight", 0.9},
                                                {"contrast", 0.7}}}}},
        {"pole", {{"albedo", 0.35}, {"texture", {{"scale_m", 0.2}, {"contrast", 0.3}}}}}}},
      {"terrain", {{"height_m", 0.0}, {"roughness_m", 0.05}, {"roughness_scale_m", 8.0}, {"x_range", {-20, 200}},
                   {"y_range", {-100, 100}}, {"material", "field"}}},
      {"objects", {{{"type", "sign"}, {"name", "sign"}, {"position", {25, 0.5, 0}}, {"panel_m", {1.016, 0.762}},
                    {"elevation_m", 4.6}, {"pole_radius", 0.05}, {"yaw_deg", 180}, {"material", "sign"},
                    {"pole_material", "pole"}},
                   {{"type", "cylinder"}, {"name", "pole"}, {"position", {18, -3.0, 0}}, {"radius", 0.14},
                    {"height", 10.5}, {"material", "pole"}}}},
      {"sky", {{"visible", 0.9}}},
      {"light", {{"direction", {-0.4, 0.3, 0.8}}, {"sun", 0.8}, {"ambient", 0.35}}},
      {"rigs", {rig("ideal", {0, 0, 0}), rig("pitch", {0.2, 0, 0}), rig("roll", {0, 0, 0.2})}},
      {"trajectory", {{"type", "constant_velocity"}, {"start", {0, 0, 5.0}}, {"heading_deg", 0}, {"speed_mps", 4.0}}},
      {"sequence", {{"frames", kFrames}, {"fps", 10}}},
      {"grid", {{"origin", {0, -5}}, {"size_m", {10, 10}}, {"resolution_m", 0.5}, {"samples_per_cell", 1},
                {"obstacle_height_m", 0.15}}}};
  const std::string path = dir / "decal-field.json";
  write_file(path, s.dump(2));
  return path;
}

// Renders the three rigs once for every test of this file.
class cli_test_calibrate_online_synth : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    RunResult r = run_tool("noctua-synth", {write_scene(*dir_), "--out", *dir_ / "run", "--threads", "2"});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
  }
  static void TearDownTestSuite() { delete dir_, dir_ = nullptr; }

  static std::string run_dir(const std::string& f) { return *dir_ / ("run/" + f); }
  static cv::Matx33d rig_R(const std::string& rig) {
    const std::string p = run_dir(rig + "/calibration.json");
    return calib::calibration_from_json(io::read_json_file(p), p).R;
  }

  // A manifest (in run/, paths relative to it) of frames 0..kFrames-1: frames
  // before `onset` from rig `before`, the rest from rig `after`.
  static std::string manifest(const std::string& name, const std::string& before, const std::string& after,
                              int onset) {
    json list = json::array();
    for (int k = 0; k < kFrames; ++k) {
      char id[8];
      std::snprintf(id, sizeof id, "%06d", k);
      const std::string rig = k < onset ? before : after;
      list.push_back({{"id", id}, {"left", rig + "/left/" + id + ".png"}, {"right", rig + "/right/" + id + ".png"}});
    }
    const std::string path = run_dir(name + ".manifest.json");
    write_file(path, json{{"version", 1}, {"frames", list}}.dump(2));
    return path;
  }

  // noctua-calibrate --online.input raw with the unperturbed rig's exact calibration
  // and the default window (5) and pool (3). The threshold is ~1.5x the healthy
  // frames' median |dy| (0.12-0.15 px on this noisy field; 0.31-0.33 px with the
  // roll, whose dy ~ angle x is small near the image centre), not the default 0.5.
  static RunResult watch(const std::string& manifest_path, const std::string& out) {
    return run_tool("noctua-calibrate", {"--online.input", "raw", "--manifest", manifest_path, "--calibration",
                                         run_dir("ideal/calibration.json"), "--out", out, "--online.threshold_px",
                                         "0.22", "--threads", "2"});
  }

  static void expect_detected_and_corrected(const std::string& axis) {
    SCOPED_TRACE(axis);
    const std::string out = *dir_ / (axis + ".online.json");
    RunResult r = watch(manifest(axis, "ideal", axis, kOnset), out);
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    const json s = r.json();
    EXPECT_EQ(s["recalibrations"], 1) << s.dump();
    EXPECT_EQ(s["final_state"], "recalibrated");
    const json j = io::read_json_file(out);
    ASSERT_EQ(j["recalibration"]["events"].size(), 1u) << j["recalibration"].dump();
    const json& e = j["recalibration"]["events"][0];
    EXPECT_EQ(e["onset_frame"], kOnset) << e.dump();
    EXPECT_EQ(e["detected_frame"], kDetected) << e.dump();
    EXPECT_EQ(e["recalibrated_frame"], kDetected) << e.dump();  // the pool of 3 is there at detection
    const auto cal = calib::calibration_from_json(j, out);
    // The residual rotation R_est R_true^T as a rotation vector in the right camera
    // frame (the re-fit's R' = dR R turns about it): x pitch, y yaw, z roll.
    cv::Vec3d v;
    cv::Rodrigues(cv::Mat(cv::Matx33d(cal.R * rig_R(axis).t())), v);
    v *= 180 / CV_PI;
    const double err = calib::rotation_angle_deg(cal.R * rig_R(axis).t());
    const double turn = calib::rotation_angle_deg(rig_R(axis) * rig_R("ideal").t());
    const double free_yaw_std = e["free_fit_std_deg"][1].get<double>();
    std::printf("[ %s ] true turn %.4f deg; R_est R_true^T: %.5f deg, (pitch, yaw, roll) = (%.5f, %.5f, %.5f) deg, "
                "three-axis yaw 1-sigma %.4f deg, refit axes %s; median |dy| before %.3f px, after %.3f px\n",
                axis.c_str(), turn, err, v[0], v[1], v[2], free_yaw_std, e["refit_axes"].dump().c_str(),
                e["residual_before_px"].get<double>(), e["residual_after_px"].get<double>());
    EXPECT_NEAR(turn, 0.2, 1e-6);
    EXPECT_LT(err, 0.02) << "angle of R_est R_true^T (deg); event " << e.dump();
    // Yaw held: its three-axis 1-sigma is above the default bound (0.01 degrees), the
    // report names the refit axes and has no sigma for yaw.
    EXPECT_GT(free_yaw_std, 0.01) << e.dump();
    EXPECT_EQ(e["refit_axes"], json::array({"x", "z"})) << e.dump();
    EXPECT_TRUE(e["rotation_std_deg"][1].is_null()) << e.dump();
  }

  static TempDir* dir_;
};
TempDir* cli_test_calibrate_online_synth::dir_ = nullptr;

TEST_F(cli_test_calibrate_online_synth, PitchTurnIsDetectedAndCorrected) { expect_detected_and_corrected("pitch"); }

TEST_F(cli_test_calibrate_online_synth, RollTurnIsDetectedAndCorrected) { expect_detected_and_corrected("roll"); }

TEST_F(cli_test_calibrate_online_synth, UnperturbedRigIsNotFlagged) {
  const std::string out = *dir_ / "ideal.online.json";
  RunResult r = watch(manifest("ideal", "ideal", "ideal", kFrames), out);
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_EQ(r.json()["recalibrations"], 0);
  EXPECT_EQ(r.json()["final_state"], "ok");
  const json rep = io::read_json_file(*dir_ / "ideal.online.online.json");
  ASSERT_EQ(rep["frames"].size(), size_t(kFrames));
  for (const json& f : rep["frames"]) {
    EXPECT_EQ(f["state"], "ok") << f.dump();
    std::printf("[ ideal ] frame %s: %d matches, median |dy| %.3f px\n", f["id"].get<std::string>().c_str(),
                f["matches"].get<int>(), f["median_px"].get<double>());
  }
}

}  // namespace
}  // namespace noctua::cli_test
