// Issue 20, "an output may be an input": every tool refuses, before it writes
// anything, a run whose output (file or directory) is one of its inputs, however
// the path reaches it (the same spelling, a symlink, a hard link, the directory
// that holds the inputs); and --log-json only ever appends to a JSON-lines log.
// Each refusal is exit 2 with one stderr line naming both paths, and every input
// keeps its sha256.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>

#include "calib/calibration_json.hpp"
#include "cli_helpers.hpp"
#include "core/sha256.hpp"
#include "io/disparity_codec.hpp"
#include "io/sidecar.hpp"
#include "synthetic_rig.hpp"

namespace noctua::cli_test {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

// Every regular file under `dir` (recursively) and its sha256.
std::map<std::string, std::string> hashes(const std::string& dir) {
  std::map<std::string, std::string> h;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && !e.is_symlink()) h[e.path().string()] = sha256_file(e.path().string());
  return h;
}

// The run is refused with exit 2 and one line naming `output` and `input`; no file
// under `root` changed, and no file was added.
void expect_refused(const std::string& tool, const std::vector<std::string>& args, const std::string& root,
                    const std::vector<std::string>& needles) {
  const auto before = hashes(root);
  RunResult r = run_tool(tool, args);
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, needles);
  EXPECT_EQ(hashes(root), before) << tool << ": an input changed or an output appeared";
}

void symlink_to(const std::string& target, const std::string& link) { fs::create_symlink(fs::absolute(target), link); }
void hardlink_to(const std::string& target, const std::string& link) {
  fs::create_directories(fs::path(link).parent_path());
  ASSERT_EQ(::link(target.c_str(), link.c_str()), 0) << link;
}

// A float disparity <dir>/<id>.exr with a sidecar that has a camera model.
void write_disparity(const std::string& path) {
  cv::Mat d(48, 64, CV_32F, cv::Scalar(8.0f));
  fs::create_directories(fs::path(path).parent_path());
  io::write_disparity(path, d, io::DisparityEncoding::float_exr());
  io::write_sidecar(path, {{"kind", "disparity"}, {"level", 0}, {"frame", {{"id", fs::path(path).stem().string()}}},
                           {"camera", {{"width", 64}, {"height", 48}, {"fx", 50.0}, {"fy", 50.0}, {"cx", 32.0},
                                       {"cy", 24.0}, {"baseline_m", 0.2}, {"doffs", 0.0}, {"level", 0}}}});
}

const std::string kInput = "an input of this run";

// --- noctua-rectify --------------------------------------------------------------

struct RawRun {
  std::string raw, calibration, manifest;
};

RawRun write_raw(const TempDir& dir) {
  RawRun r{dir / "raw", dir / "raw/rig.json", dir / "raw/manifest.json"};
  const auto rig = calib::synth::truth_rig();
  fs::create_directories(r.raw);
  write_file(r.calibration, calib::calibration_to_json(rig).dump(2));
  write_pair(r.raw, "left/000.png", "right/000.png", rig.left.size.width, rig.left.size.height, 4, 3);
  write_file(r.manifest, json{{"version", 1}, {"frames", {{{"id", "000"}, {"left", "left/000.png"},
                                                          {"right", "right/000.png"}}}}}.dump(2));
  return r;
}

TEST(cli_test_overlap, RectifyOutIsTheRawDirectory) {
  TempDir dir;
  RawRun raw = write_raw(dir);
  const std::vector<std::string> base{"--manifest", raw.manifest, "--calibration", raw.calibration, "--overwrite"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  // --out raw: the rectified images would replace the raw ones.
  expect_refused("noctua-rectify", with({"--out", raw.raw}), dir.path(), {"output " + raw.manifest, kInput});
  expect_refused("noctua-rectify", with({"--out", raw.raw, "--resume"}), dir.path(), {"output " + raw.manifest, kInput});
  // A symlink to it.
  symlink_to(raw.raw, dir / "rect-link");
  expect_refused("noctua-rectify", with({"--out", dir / "rect-link"}), dir.path(),
                 {dir / "rect-link/manifest.json", raw.manifest});
  // A hard link of the calibration where the rectified manifest goes.
  hardlink_to(raw.calibration, dir / "rect/manifest.json");
  expect_refused("noctua-rectify", with({"--out", dir / "rect"}), dir.path(), {dir / "rect/manifest.json", raw.calibration});
  // The output directory holds an input (the calibration) even where no name collides.
  fs::create_directories(dir / "cal");
  fs::copy_file(raw.calibration, dir / "cal/rig.json");
  expect_refused("noctua-rectify", {"--manifest", raw.manifest, "--calibration", dir / "cal/rig.json", "--out", dir / "cal"},
                 dir.path(), {"output directory " + dir / "cal", dir / "cal/rig.json"});
  expect_refused("noctua-rectify", with({"--out", dir / "rect2", "--log-json", raw.manifest}), dir.path(),
                 {raw.manifest, "not a JSON-lines log"});
}

// --- noctua-disparity ------------------------------------------------------------

TEST(cli_test_overlap, DisparityOutIsAnInput) {
  TempDir dir;
  write_pair(dir / "in", "left/000.png", "right/000.png", 64, 48, 4, 5);
  const std::string l = dir / "in/left/000.png", r = dir / "in/right/000.png";
  auto run = [&](const std::string& out) {
    expect_refused("noctua-disparity", {l, r, "--format", "kitti-png", "--out", out, "--overwrite"}, dir.path(), {out, l});
  };
  run(l);  // the same path
  symlink_to(l, dir / "link.png");
  run(dir / "link.png");
  hardlink_to(l, dir / "hard.png");
  run(dir / "hard.png");
  // --out the directory of the inputs.
  expect_refused("noctua-disparity", {l, r, "--out", dir / "in/left"}, dir.path(), {"output directory " + dir / "in/left", l});
  expect_refused("noctua-disparity", {"--left", dir / "in/left/*.png", "--right", dir / "in/right/*.png", "--out",
                                      dir / "in/right"}, dir.path(), {dir / "in/right", r});
}

// --- noctua-filter ---------------------------------------------------------------

TEST(cli_test_overlap, FilterOutIsAnInput) {
  TempDir dir;
  const std::string d = dir / "disp/000.exr";
  write_disparity(d);
  auto run = [&](const std::string& out) {
    expect_refused("noctua-filter", {d, "--chain", "blob", "--out", out, "--overwrite"}, dir.path(), {out, d});
  };
  run(d);
  symlink_to(d, dir / "link.exr");
  run(dir / "link.exr");
  hardlink_to(d, dir / "hard.exr");
  run(dir / "hard.exr");
  expect_refused("noctua-filter", {"--input", dir / "disp", "--chain", "blob", "--out", dir / "disp", "--resume"},
                 dir.path(), {dir / "disp/000.exr", kInput});
  symlink_to(dir / "disp", dir / "disp-link");
  expect_refused("noctua-filter", {"--input", dir / "disp", "--chain", "blob", "--out", dir / "disp-link"}, dir.path(),
                 {dir / "disp-link", kInput});
  // The fattening filter's guide: the left image its sidecar's provenance names.
  write_pair(dir / "rect", "left/000.png", "right/000.png", 64, 48, 8, 2);
  json side = read_json(d + ".json");
  side["provenance"] = {{"inputs", {{{"path", dir / "rect/left/000.png"}}}}};
  write_file(d + ".json", side.dump());
  expect_refused("noctua-filter", {"--input", dir / "disp", "--chain", "fattening", "--out", dir / "rect/left"}, dir.path(),
                 {"output directory " + dir / "rect/left", dir / "rect/left/000.png"});
}

// --- noctua-evaluate -------------------------------------------------------------

TEST(cli_test_overlap, EvaluateOutputsAreInputs) {
  TempDir dir;
  const std::string est = dir / "disp/000.exr", gt = dir / "gt/000.exr";
  write_disparity(est);
  write_disparity(gt);
  const std::string manifest = dir / "gt/manifest.json";
  write_file(manifest, json{{"frames", {{{"id", "000"}, {"left", "000.exr"}, {"right", "000.exr"}, {"gt", "000.exr"}}}}}
                           .dump(2));
  // --output over the manifest, the estimate (symlink) and the ground truth (hard link).
  expect_refused("noctua-evaluate", {"--manifest", manifest, "--estimates", dir / "disp", "--output", manifest},
                 dir.path(), {"output " + manifest, manifest});
  symlink_to(est, dir / "link.json");
  expect_refused("noctua-evaluate", {est, gt, "--output", dir / "link.json"}, dir.path(), {dir / "link.json", est});
  hardlink_to(gt, dir / "hard.json");
  expect_refused("noctua-evaluate", {est, gt, "--output", dir / "hard.json"}, dir.path(), {dir / "hard.json", gt});
  // --error-maps into the estimates (PNG estimates would be replaced).
  expect_refused("noctua-evaluate", {"--manifest", manifest, "--estimates", dir / "disp", "--error-maps", dir / "disp"},
                 dir.path(), {dir / "disp/000.png", kInput});
  // --report over the ground truth.
  expect_refused("noctua-evaluate", {"--run", dir.path(), "--report", gt}, dir.path(), {"output " + gt, kInput});
}

// --- noctua-grid, noctua-detect ----------------------------------------------------

void write_sequence_of_disparities(const TempDir& dir) {
  write_disparity(dir / "disp/000.exr");
  write_file(dir / "seq/manifest.json",
             json{{"frames", {{{"id", "000"}, {"left", "l.png"}, {"right", "r.png"}, {"t", 0.0},
                               {"pose", {{"translation", {0, 0, 0}}, {"rotation", {0, 0, 0, 1}}}}}}}}
                 .dump(2));
}

TEST(cli_test_overlap, GridOutIsAnInput) {
  TempDir dir;
  write_sequence_of_disparities(dir);
  for (const char* sub : {"occupancy", "terrain"}) {
    const std::vector<std::string> base{sub, "--manifest", dir / "seq/manifest.json", "--input", dir / "disp", "--overwrite"};
    auto with = [&](const std::string& out) {
      std::vector<std::string> a = base;
      a.insert(a.end(), {"--out", out});
      return a;
    };
    expect_refused("noctua-grid", with(dir / "disp"), dir.path(), {"output directory " + dir / "disp", kInput});
    expect_refused("noctua-grid", with(dir / "seq"), dir.path(), {dir / "seq/manifest.json", kInput});
  }
  symlink_to(dir / "disp", dir / "grid-link");
  expect_refused("noctua-grid", {"occupancy", "--manifest", dir / "seq/manifest.json", "--input", dir / "disp", "--out",
                                 dir / "grid-link"}, dir.path(), {dir / "grid-link", kInput});
  hardlink_to(dir / "seq/manifest.json", dir / "grid/map.json");
  expect_refused("noctua-grid", {"terrain", "--manifest", dir / "seq/manifest.json", "--input", dir / "disp", "--out",
                                 dir / "grid", "--overwrite"}, dir.path(), {dir / "grid/map.json", dir / "seq/manifest.json"});
  // query --out over its path file.
  write_file(dir / "path.json", json{{"points", {{0, 0}, {1, 0}}}, {"footprint_m", 0.5}}.dump());
  expect_refused("noctua-grid", {"query", "--map", dir / "grid", "--path", dir / "path.json", "--out", dir / "path.json",
                                 "--overwrite"}, dir.path(), {"output " + dir / "path.json", kInput});
  expect_refused("noctua-grid", {"occupancy", "--manifest", dir / "seq/manifest.json", "--input", dir / "disp", "--out",
                                 dir / "grid2", "--log-json", dir / "seq/manifest.json"}, dir.path(),
                 {dir / "seq/manifest.json", "not a JSON-lines log"});
}

TEST(cli_test_overlap, DetectOutIsAnInput) {
  TempDir dir;
  write_sequence_of_disparities(dir);
  expect_refused("noctua-detect", {"--input", dir / "disp", "--out", dir / "disp"}, dir.path(),
                 {"output directory " + dir / "disp", kInput});
  symlink_to(dir / "disp", dir / "det-link");
  expect_refused("noctua-detect", {"--input", dir / "disp", "--out", dir / "det-link"}, dir.path(), {dir / "det-link", kInput});
  // The per-frame JSON over the boxes file (a hard link of it).
  write_file(dir / "boxes.json", json{{"frames", json::object()}}.dump());
  hardlink_to(dir / "boxes.json", dir / "det/000.json");
  expect_refused("noctua-detect", {dir / "disp/000.exr", "--boxes", dir / "boxes.json", "--out", dir / "det", "--overwrite"},
                 dir.path(), {dir / "det/000.json", dir / "boxes.json"});
  expect_refused("noctua-detect", {dir / "disp/000.exr", "--boxes", dir / "boxes.json", "--out", dir / "det2",
                                   "--log-json", dir / "boxes.json"}, dir.path(), {dir / "boxes.json", "not a JSON-lines log"});
}

// --- noctua-calibrate, noctua-synth, noctua-rig, noctua-capture ---------------------

TEST(cli_test_overlap, CalibrateOutIsItsCalibration) {
  TempDir dir;
  const std::string cal = dir / "rig.json";
  write_file(cal, calib::calibration_to_json(calib::synth::truth_rig()).dump(2));
  expect_refused("noctua-calibrate", {"--calibration", cal, "--out", cal, "--overwrite"}, dir.path(), {"output " + cal, cal});
  symlink_to(cal, dir / "link.json");
  expect_refused("noctua-calibrate", {"--calibration", cal, "--export.kalibr", dir / "link.json"}, dir.path(),
                 {dir / "link.json", cal});
  expect_refused("noctua-calibrate", {"--calibration", cal, "--out", dir / "out.json", "--log-json", cal}, dir.path(),
                 {cal, "not a JSON-lines log"});
}

TEST(cli_test_overlap, SynthRigCaptureOutHoldsTheirInput) {
  TempDir dir;
  fs::create_directories(dir / "s");
  fs::copy_file(std::string(NOCTUA_SOURCE_DIR) + "/datasets/synth/lwir-road.json", dir / "s/scene.json");
  expect_refused("noctua-synth", {"--scene", dir / "s/scene.json", "--out", dir / "s", "--frames", "1"}, dir.path(),
                 {"output directory " + dir / "s", dir / "s/scene.json"});
  fs::copy_file(dir / "s/scene.json", dir / "poses.json");
  symlink_to(dir.path(), dir / "synth-link");
  expect_refused("noctua-synth", {"--scene", dir / "poses.json", "--out", dir / "synth-link", "--frames", "1"}, dir.path(),
                 {dir / "synth-link", dir / "poses.json"});
  expect_refused("noctua-synth", {"--scene", dir / "poses.json", "--out", dir / "synth2", "--frames", "1", "--log-json",
                                  dir / "poses.json"}, dir.path(), {dir / "poses.json", "not a JSON-lines log"});

  write_file(dir / "r/rig.json", json{{"pairs", json::array()}}.dump());
  expect_refused("noctua-rig", {"--rig", dir / "r/rig.json", "--out", dir / "r", "--overwrite"}, dir.path(),
                 {dir / "r/rig.json", kInput});
  expect_refused("noctua-rig", {"--rig", dir / "r/rig.json", "--out", dir / "r2", "--log-json", dir / "r/rig.json"},
                 dir.path(), {dir / "r/rig.json", "not a JSON-lines log"});

  write_pair(dir / "rec", "left/000.png", "right/000.png", 64, 48, 4, 9);
  write_file(dir / "rec/manifest.json",
             json{{"version", 1}, {"frames", {{{"id", "000"}, {"left", "left/000.png"}, {"right", "right/000.png"}}}}}.dump());
  json cam = {{"backend", "replay"}, {"sequence", dir / "rec/manifest.json"}, {"speed", 0}, {"frame_rate_hz", 30}};
  json left = cam, right = cam;
  left["name"] = "left", left["role"] = "left", right["name"] = "right", right["role"] = "right";
  write_file(dir / "cap.json", json{{"version", 1}, {"cameras", {left, right}},
                                    {"pairs", {{{"name", "main"}, {"left", "left"}, {"right", "right"}, {"tolerance_ms", 1}}}}}
                                       .dump());
  expect_refused("noctua-capture", {"record", "--rig", dir / "cap.json", "--out", dir / "rec", "--overwrite"}, dir.path(),
                 {"output directory " + dir / "rec", kInput});
  expect_refused("noctua-capture", {"record", "--rig", dir / "cap.json", "--out", dir / "cap2", "--log-json",
                                    dir / "cap.json"}, dir.path(), {dir / "cap.json", "not a JSON-lines log"});
}

// --- --log-json ------------------------------------------------------------------

TEST(cli_test_overlap, LogJsonOnlyAppendsToAJsonLinesLog) {
  TempDir dir;
  write_pair(dir / "in", "left/000.png", "right/000.png", 64, 48, 4, 5);
  const std::string l = dir / "in/left/000.png", r = dir / "in/right/000.png";
  write_file(dir / "pretty.json", json{{"frames", json::array()}, {"version", 1}}.dump(2));
  // A manifest on one line that even looks like a log event: refused as an input, by identity.
  write_file(dir / "in/manifest.json", json{{"frames", {{{"id", "000"}, {"left", "left/000.png"}, {"right", "right/000.png"}}}},
                                            {"tool", "x"}, {"time", "y"}}.dump());
  ::mkfifo((dir / "fifo").c_str(), 0644);
  auto log_case = [&](const std::string& log, const std::vector<std::string>& extra, const std::string& why) {
    std::vector<std::string> a{l, r, "--out", dir / "out/d.exr", "--max_disparity", "16", "--log-json", log};
    a.insert(a.end(), extra.begin(), extra.end());
    expect_refused("noctua-disparity", a, dir.path(), {log, why});
  };
  log_case(l, {}, "not a JSON-lines log");         // an input image
  log_case(dir / "pretty.json", {}, "not a JSON-lines log");  // a manifest
  log_case(dir / "in", {}, "not a regular file");  // a directory
  log_case(dir / "fifo", {}, "not a regular file");
  // An input or output of the run.
  expect_refused("noctua-disparity", {"--manifest", dir / "in/manifest.json", "--out", dir / "out", "--log-json",
                                      dir / "in/manifest.json"}, dir.path(), {"--log-json " + dir / "in/manifest.json", kInput});
  log_case(dir / "out/d.exr", {}, "is an output of this run");
  log_case(dir / "out/d.exr.json", {}, "is an output of this run");

  // A log of an earlier run is appended to; a new one is created.
  const std::string log = dir / "run.log";
  for (int k = 0; k < 2; ++k) {
    RunResult ok = run_tool("noctua-disparity", {l, r, "--out", dir / "out/d.exr", "--max_disparity", "16",
                                                 "--overwrite", "--log-json", log});
    ASSERT_EQ(ok.exit_code, 0) << ok.describe();
  }
  int starts = 0;
  std::stringstream lines(read_file(log));
  for (std::string line; std::getline(lines, line);) starts += json::parse(line).value("event", "") == "start";
  EXPECT_EQ(starts, 2);

  // Every tool refuses an input as its log (before it writes anything).
  write_disparity(dir / "disp/000.exr");
  expect_refused("noctua-filter", {dir / "disp/000.exr", "--chain", "blob", "--out", dir / "f.exr", "--log-json",
                                   dir / "disp/000.exr"}, dir.path(), {dir / "disp/000.exr", "not a JSON-lines log"});
  expect_refused("noctua-evaluate", {dir / "disp/000.exr", dir / "disp/000.exr", "--log-json", dir / "pretty.json"},
                 dir.path(), {dir / "pretty.json", "not a JSON-lines log"});
}

}  // namespace
}  // namespace noctua::cli_test
