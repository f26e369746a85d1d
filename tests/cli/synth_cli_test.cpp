// noctua-synth as a user runs it: a tiny scene rendered to a sequence that
// noctua-disparity and noctua-evaluate read directly; byte-identical output for 1
// and 2 threads; scene errors as one line; no silent overwrite.
#include <gtest/gtest.h>

#include <cmath>

#include "cli_helpers.hpp"
#include "io/disparity_codec.hpp"
#include "io/image_io.hpp"

namespace noctua::cli_test {
namespace {
using nlohmann::json;

json tiny_scene() {
  return json::parse(R"({
    "version": 1, "seed": 3,
    "materials": {"ground": {"albedo": 0.4, "texture": {"scale_m": 0.4, "contrast": 0.6}},
                  "wall": {"albedo": 0.6, "texture": {"scale_m": 0.3, "contrast": 0.6}}},
    "terrain": {"material": "ground", "roughness_m": 0.02},
    "objects": [{"type": "box", "position": [5, 0, 0], "size": [0.2, 8, 3], "material": "wall"},
                {"type": "cylinder", "name": "pole", "position": [3, 0.3, 0], "radius": 0.1, "height": 2}],
    "rigs": [{"name": "cam", "modality": "visible", "width": 48, "height": 32, "focal_px": 40,
              "baseline_m": 0.3, "mount_m": [0, 0.15, 1.0]}],
    "trajectory": {"type": "constant_velocity", "speed_mps": 1.0},
    "sequence": {"frames": 2, "fps": 10},
    "grid": {"origin": [0, -2], "size_m": [6, 4], "resolution_m": 0.2}
  })");
}

std::string write_scene(const TempDir& dir, const json& scene, const std::string& name = "scene.json") {
  std::string p = dir / name;
  write_file(p, scene.dump(2));
  return p;
}

RunResult run_synth(const std::vector<std::string>& args) { return run_tool("noctua-synth", args); }

TEST(cli_test_synth, RendersASequenceThatDisparityAndEvaluateRead) {
  TempDir dir;
  std::string scene = write_scene(dir, tiny_scene()), out = dir / "run";
  RunResult r = run_synth({scene, "--out", out, "--threads", "2", "--preview"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_EQ(r.json()["done"], 2);
  for (const char* f : {"poses.json", "map/elevation.exr", "map/classes.png", "map/classes.png.json", "cam/manifest.json",
                        "cam/left/000001.png", "cam/right/000001.png", "cam/gt/000001.exr", "cam/gt/000001.right.exr",
                        "cam/gt/000001.depth.exr", "cam/gt/000001.nonocc.png", "cam/gt/000001.ids.png",
                        "cam/preview/000001.png", "cam/left/000001.png.json", "cam/gt/000001.exr.json"})
    EXPECT_TRUE(exists(out + "/" + f)) << f;
  json side = read_json(out + "/cam/left/000000.png.json");
  EXPECT_EQ(side["camera"]["fx"], 40.0);
  EXPECT_EQ(side["camera"]["baseline_m"], 0.3);
  EXPECT_EQ(side["provenance"]["tool"], "noctua-synth");
  EXPECT_EQ(side["modality"], "visible");
  EXPECT_TRUE(side["sensor"].contains("full_well_e"));
  json poses = read_json(out + "/poses.json");
  EXPECT_NEAR(poses["frames"][1]["world_from_rig"]["translation"][0].get<double>(), 0.1, 1e-12);  // 1 m/s, 10 fps
  // The wall 5 m ahead (front face at 4.9 m) is in the centre of the image.
  cv::Mat gt = io::read_disparity(out + "/cam/gt/000000.exr");
  EXPECT_NEAR(gt.at<float>(6, 24), 40.0 * 0.3 / 4.9, 1e-4);

  std::string manifest = out + "/cam/manifest.json", disp = dir / "disp";
  RunResult d = run_tool("noctua-disparity", {"--manifest", manifest, "--out", disp, "--matcher", "opencv-sgbm",
                                              "--max_disparity", "16", "--depth", "--threads", "1"});
  ASSERT_EQ(d.exit_code, 0) << d.describe();
  EXPECT_TRUE(exists(disp + "/000001.depth.exr"));  // the camera model came from the image sidecar
  RunResult e = run_tool("noctua-evaluate", {"--manifest", manifest, "--estimates", disp});
  ASSERT_EQ(e.exit_code, 0) << e.describe();
  json report = e.json();
  ASSERT_EQ(report["frames"].size(), 2u);
  EXPECT_EQ(report["frames"][0]["region"], "nonocc");
  EXPECT_GT(report["frames"][0]["metrics"]["n_evaluated"].get<int>(), 48 * 32 / 3);
}

TEST(cli_test_synth, OneAndTwoThreadsGiveTheSameBytes) {
  TempDir dir;
  std::string scene = write_scene(dir, tiny_scene());
  ASSERT_EQ(run_synth({scene, "--out", dir / "a", "--threads", "1", "--frames", "1"}).exit_code, 0);
  ASSERT_EQ(run_synth({scene, "--out", dir / "b", "--threads", "2", "--frames", "1"}).exit_code, 0);
  for (const char* f : {"cam/left/000000.png", "cam/right/000000.png", "cam/gt/000000.exr", "cam/gt/000000.depth.exr",
                        "cam/gt/000000.nonocc.png", "cam/gt/000000.ids.png", "map/elevation.exr", "map/classes.png"})
    EXPECT_TRUE(same_bytes(dir / (std::string("a/") + f), dir / (std::string("b/") + f))) << f;
  EXPECT_EQ(without_timing(read_json(dir / "a/cam/gt/000000.exr.json"))["provenance"]["options_hash"],
            without_timing(read_json(dir / "b/cam/gt/000000.exr.json"))["provenance"]["options_hash"]);
}

TEST(cli_test_synth, BadSceneIsAOneLineUsageErrorNamingFileKeyAndValue) {
  TempDir dir;
  json scene = tiny_scene();
  scene["objects"][1]["radus"] = 0.2;
  std::string path = write_scene(dir, scene);
  RunResult r = run_synth({path, "--out", dir / "run"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {path, "objects[1].radus = 0.2", "did you mean radius?"});
  scene = tiny_scene();
  scene["rigs"][0]["baseline_m"] = 0;
  r = run_synth({write_scene(dir, scene, "zero-baseline.json"), "--out", dir / "run"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line_naming(r, {"rigs[0].baseline_m = 0", "must be > 0"});
  r = run_synth({dir / "missing.json", "--out", dir / "run"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {"missing.json"});
  r = run_synth({write_scene(dir, tiny_scene(), "good.json"), "--out", dir / "run", "--rigs", "cam,nope"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line_naming(r, {"rigs = nope", "the scene has no rig of that name"});
}

TEST(cli_test_synth, RigsSelectsTheRigsToRender) {
  TempDir dir;
  json scene = tiny_scene();
  json second = scene["rigs"][0];
  second["name"] = "far";
  scene["rigs"].push_back(second);
  std::string path = write_scene(dir, scene);
  RunResult r = run_synth({path, "--out", dir / "run", "--frames", "1", "--rigs", "cam"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_TRUE(exists(dir / "run/cam/manifest.json"));
  EXPECT_FALSE(exists(dir / "run/far"));
}

TEST(cli_test_synth, ExistingOutputsNeedOverwriteOrResume) {
  TempDir dir;
  std::string scene = write_scene(dir, tiny_scene()), out = dir / "run";
  ASSERT_EQ(run_synth({scene, "--out", out, "--frames", "1"}).exit_code, 0);
  RunResult again = run_synth({scene, "--out", out, "--frames", "1"});
  EXPECT_EQ(again.exit_code, 2);
  expect_one_line_naming(again, {"output exists", "--overwrite"});
  RunResult resumed = run_synth({scene, "--out", out, "--frames", "1", "--resume"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.describe();
  EXPECT_EQ(resumed.json()["skipped"], 1);
  // A changed scene changes the options hash: resume redoes the frame.
  json changed = tiny_scene();
  changed["seed"] = 4;
  write_scene(dir, changed);
  RunResult redone = run_synth({scene, "--out", out, "--frames", "1", "--resume"});
  ASSERT_EQ(redone.exit_code, 0) << redone.describe();
  EXPECT_EQ(redone.json()["done"], 1);
}

TEST(cli_test_synth, PrintConfigListsTheOptions) {
  RunResult r = run_synth({"--print-config"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  json c = r.json();
  for (const char* k : {"seed", "frames", "supersampling", "noise_free", "rigs", "preview", "threads"})
    EXPECT_TRUE(c.contains(k)) << k;
}

}  // namespace
}  // namespace noctua::cli_test
