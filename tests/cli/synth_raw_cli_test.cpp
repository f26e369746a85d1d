// noctua-synth's raw mode against the calibration tools: the raw rig and board
// poses of the bundled datasets/synth/calib-lwir.json, as a visible camera at half
// resolution (fast, and the standard detector: the heated board's thermal
// detection is the calibrate tool's own concern), are rendered with noise;
// noctua-calibrate recovers the exact calibration the synth wrote, and
// noctua-rectify with that exact calibration gives row-aligned pairs whose
// triangulated board has the printed square size.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "calib/detect.hpp"
#include "cli_helpers.hpp"
#include "io/image_io.hpp"

namespace noctua::cli_test {
namespace {
using nlohmann::json;

constexpr double kSquare = 0.08;

// calib-lwir at half size, visible: every pixel quantity halves (pixel centres at
// integers: c' = (c + 0.5) / 2 - 0.5).
std::string half_size_scene(const TempDir& dir) {
  json s = read_json(std::string(NOCTUA_SOURCE_DIR) + "/datasets/synth/calib-lwir.json");
  s["light"] = {{"direction", {-1, 0, 0.3}}, {"sun", 0.8}, {"ambient", 0.2}};
  s["sky"] = {{"visible", 0.1}};
  json& rig = s["rigs"][0];
  rig["modality"] = "visible";
  rig["sensor"] = {{"full_well_e", 20000}, {"read_noise_e", 10}};
  rig["width"] = rig["width"].get<int>() / 2, rig["height"] = rig["height"].get<int>() / 2;
  rig["focal_px"] = rig["lens_mm"].get<double>() * 1000 / rig["pixel_pitch_um"].get<double>() / 2;
  rig.erase("lens_mm"), rig.erase("pixel_pitch_um");
  for (const char* side : {"left", "right"}) {
    json& c = rig["raw"][side];
    for (auto& f : c["focal_px"]) f = f.get<double>() / 2;
    for (auto& p : c["principal_point"]) p = (p.get<double>() + 0.5) / 2 - 0.5;
  }
  std::string path = dir / "calib-lwir-half.json";
  write_file(path, s.dump(2));
  return path;
}

// Renders the scene once for every test of this file.
class cli_test_synth_raw : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    RunResult r = run_tool("noctua-synth", {half_size_scene(*dir_), "--out", *dir_ / "run", "--threads", "2"});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
  }
  static void TearDownTestSuite() { delete dir_, dir_ = nullptr; }
  static std::string rig(const std::string& f) { return *dir_ / ("run/thermal/" + f); }
  static TempDir* dir_;
};
TempDir* cli_test_synth_raw::dir_ = nullptr;

TEST_F(cli_test_synth_raw, WritesRawOutputsAndTheExactCalibration) {
  for (const char* f : {"calibration.json", "manifest.json", "left/000017.png", "right/000017.png",
                        "gt/000017.depth.exr", "gt/000017.nonocc.png", "gt/000017.nonocc.right.png"})
    EXPECT_TRUE(exists(rig(f))) << f;
  EXPECT_FALSE(exists(rig("gt/000000.exr"))) << "raw images have no disparity ground truth";
  json cal = read_json(rig("calibration.json"));
  EXPECT_EQ(cal["kind"], "noctua-calibration");
  EXPECT_NEAR(cal["cameras"]["left"]["fx"].get<double>(), 766.1 / 2, 1e-9);
  EXPECT_NEAR(cal["cameras"]["left"]["distortion"][0].get<double>(), -0.21, 1e-12);
  json side = read_json(rig("left/000000.png.json"));
  EXPECT_EQ(side["raw"], true);
  EXPECT_EQ(side["calibration"], "calibration.json");
}

TEST_F(cli_test_synth_raw, CalibrateRecoversFocalAndBaseline) {
  const std::string out = *dir_ / "cal.json";
  RunResult r = run_tool("noctua-calibrate", {rig("left/*.png"), rig("right/*.png"), "--target.cols", "9",
                                              "--target.rows", "6", "--target.square_m", "0.08", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  json truth = read_json(rig("calibration.json")), got = read_json(out);
  EXPECT_GE(got["quality"]["views_used"].get<int>(), 12) << got["quality"].dump();
  for (const char* cam : {"left", "right"})
    for (const char* f : {"fx", "fy"}) {
      double t = truth["cameras"][cam][f].get<double>(), g = got["cameras"][cam][f].get<double>();
      EXPECT_NEAR(g / t, 1.0, 0.005) << cam << "." << f << ": " << g << " vs " << t;
    }
  double tb = truth["extrinsics"]["baseline_m"].get<double>(), gb = got["extrinsics"]["baseline_m"].get<double>();
  EXPECT_NEAR(gb / tb, 1.0, 0.01) << gb << " vs " << tb;
}

TEST_F(cli_test_synth_raw, ExactCalibrationRectifiesTheRawPairs) {
  const std::string rect = *dir_ / "rect";
  RunResult r = run_tool("noctua-rectify", {"--manifest", rig("manifest.json"), "--calibration", rig("calibration.json"),
                                            "--out", rect});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  calib::TargetSpec target;
  target.cols = 9, target.rows = 6, target.square_m = kSquare;
  std::vector<double> dy, square;
  // The boards at 2.5-2.6 m: farther ones (half size, 9-px squares) have noisy disparities.
  for (const char* id : {"000000", "000003", "000011", "000012"}) {
    json side = read_json(rect + "/left/" + id + ".png.json");
    const double f = side["camera"]["fx"].get<double>(), cx = side["camera"]["cx"].get<double>();
    const double cy = side["camera"]["cy"].get<double>(), b = side["camera"]["baseline_m"].get<double>();
    calib::Detection dl = calib::detect_target(io::read_image(rect + "/left/" + id + ".png"), target, {});
    calib::Detection dr = calib::detect_target(io::read_image(rect + "/right/" + id + ".png"), target, {});
    ASSERT_TRUE(dl.found && dr.found) << id;
    ASSERT_EQ(dl.points.size(), dr.points.size());
    // The detectors may list the grid from either end: pair by the order that keeps rows level.
    if (std::abs(dl.points.front().y - dr.points.front().y) > std::abs(dl.points.front().y - dr.points.back().y))
      std::reverse(dr.points.begin(), dr.points.end());
    std::vector<cv::Point3d> p;
    for (size_t k = 0; k < dl.points.size(); ++k) {
      dy.push_back(std::abs(dl.points[k].y - dr.points[k].y));
      double z = f * b / (dl.points[k].x - dr.points[k].x);
      p.emplace_back((dl.points[k].x - cx) * z / f, (dl.points[k].y - cy) * z / f, z);
    }
    // Whole rows and columns (8 and 5 squares): the length of a short noisy vector is
    // biased up by its noise, which a far board's disparity has plenty of.
    for (int row = 0; row < 6; ++row) square.push_back(cv::norm(p[row * 9 + 8] - p[row * 9]) / 8);
    for (int col = 0; col < 9; ++col) square.push_back(cv::norm(p[45 + col] - p[col]) / 5);
  }
  std::sort(dy.begin(), dy.end());
  EXPECT_LT(dy[dy.size() / 2], 0.1) << "median |dy| of the board corners";
  EXPECT_LT(dy[dy.size() * 95 / 100], 0.3) << "95th percentile |dy|";
  double mean = 0;
  for (double s : square) mean += s / square.size();
  EXPECT_NEAR(mean / kSquare, 1.0, 0.003) << "triangulated square " << mean << " m";
}

}  // namespace
}  // namespace noctua::cli_test
