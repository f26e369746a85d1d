// noctua-grid as a user runs it: a small noctua-synth road (three barrels) with
// its ground-truth disparity and poses into `noctua-grid occupancy`; the barrels
// must be occupied and the road in front free in the costmap; identical maps for
// 1 and 2 threads; bad input as one line; no silent overwrite. Safety: for any
// accepted thresholds map_server reads no unknown cell as free (the YAML's
// thresholds belong to the PNG's codes), and absurd map extents are a usage
// error before any frame, in bytes against the documented memory budget.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <sstream>

#include "cli_helpers.hpp"
#include "core/sha256.hpp"
#include "io/image_io.hpp"
#include "io/point_cloud.hpp"
#include "io/pose_json.hpp"
#include "io/tum_poses.hpp"

namespace noctua::cli_test {
namespace {
using nlohmann::json;

const char* kScene = R"({
  "version": 1, "seed": 5,
  "materials": {"dirt": {"albedo": 0.3, "texture": {"scale_m": 0.5, "contrast": 0.5}},
                "barrel": {"albedo": 0.5, "texture": {"scale_m": 0.2, "contrast": 0.5}}},
  "terrain": {"material": "dirt", "roughness_m": 0.01, "x_range": [-5, 60], "y_range": [-20, 20]},
  "objects": [
    {"type": "cylinder", "name": "barrel-8m", "position": [8, 1.2, 0], "radius": 0.29, "height": 0.88, "material": "barrel"},
    {"type": "cylinder", "name": "barrel-11m", "position": [11, -1.5, 0], "radius": 0.29, "height": 0.88, "material": "barrel"},
    {"type": "cylinder", "name": "barrel-14m", "position": [14, 0.5, 0], "radius": 0.29, "height": 0.88, "material": "barrel"}],
  "rigs": [{"name": "cam", "modality": "visible", "width": 240, "height": 180, "focal_px": 220,
            "baseline_m": 0.5, "mount_m": [0, 0.25, 1.55], "mount_rpy_deg": [0, 4, 0]}],
  "trajectory": {"type": "constant_velocity", "speed_mps": 1.0},
  "sequence": {"frames": 2, "fps": 10},
  "grid": {"origin": [0, -5], "size_m": [20, 10], "resolution_m": 0.2}
})";

struct Rendered {
  std::string manifest, gt;
};

Rendered render(const TempDir& dir) {
  write_file(dir / "scene.json", kScene);
  RunResult r = run_tool("noctua-synth", {dir / "scene.json", "--out", dir / "synth", "--supersampling", "1"});
  EXPECT_EQ(r.exit_code, 0) << r.describe();
  return {dir / "synth/cam/manifest.json", dir / "synth/cam/gt"};
}

std::vector<std::string> grid_args(const Rendered& in, const std::string& out) {
  return {"occupancy", "--manifest", in.manifest, "--input", in.gt, "--out", out,
          "--set", "occupancy.x_min=-2", "--set", "occupancy.x_max=22",
          "--set", "occupancy.y_min=-8", "--set", "occupancy.y_max=8",
          "--set", "occupancy.z_min=-1", "--set", "occupancy.z_max=3"};
}

TEST(cli_test_grid, BarrelsOccupiedRoadFree) {
  TempDir dir;
  const Rendered in = render(dir);
  const std::string out = dir / "grid";
  // Two frames give at most two misses (p = 0.31), and the topmost voxels a frame
  // sees are seen by one frame only (p = 0.4): above map_server's free_thresh
  // 0.196, so "free" here is "seen free, never hit".
  auto args = grid_args(in, out);
  args.insert(args.end(), {"--set", "occupancy.free_thresh=0.45"});
  RunResult r = run_tool("noctua-grid", args);
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_EQ(r.json()["frames"], 2);
  for (const char* f : {"occupancy.exr", "occupancy.exr.json", "costmap.png", "costmap.png.json", "costmap.yaml",
                        "occupied.ply", "occupied.ply.json", "map.json"})
    EXPECT_TRUE(exists(out + "/" + f)) << f;
  const std::string yaml = read_file(out + "/costmap.yaml");
  EXPECT_TRUE(contains(yaml, "image: costmap.png")) << yaml;
  EXPECT_TRUE(contains(yaml, "resolution: 0.1")) << yaml;
  EXPECT_TRUE(contains(yaml, "origin: [-2, -8, 0.0]")) << yaml;
  EXPECT_TRUE(contains(yaml, "negate: 0")) << yaml;
  EXPECT_TRUE(contains(yaml, "free_thresh: 0.196")) << yaml;  // the PNG's coding, not occupancy.free_thresh
  const json map = read_json(out + "/map.json");
  EXPECT_EQ(map["grid"]["voxels"], json({240, 160, 40}));
  EXPECT_GT(map["stats"]["occupied_voxels"].get<int>(), 0);

  const cv::Mat cost = io::read_image(out + "/costmap.png");
  ASSERT_EQ(cost.type(), CV_8UC1);
  ASSERT_EQ(cost.cols, 240);
  ASSERT_EQ(cost.rows, 160);
  auto px = [&](double x, double y) { return int(cost.at<uint8_t>(int((8 - y) / 0.1), int((x + 2) / 0.1))); };
  // Each barrel: some cell within its radius is black (occupied).
  for (auto [bx, by] : {std::pair{8.0, 1.2}, std::pair{11.0, -1.5}, std::pair{14.0, 0.5}}) {
    int darkest = 255;
    for (double dx = -0.3; dx <= 0.31; dx += 0.1)
      for (double dy = -0.3; dy <= 0.31; dy += 0.1) darkest = std::min(darkest, px(bx + dx, by + dy));
    EXPECT_EQ(darkest, 0) << "barrel at " << bx << ", " << by;
  }
  // The road ahead of the camera and between the barrels: white (free).
  for (double x : {4.5, 5.5, 6.5, 7.5, 9.5}) EXPECT_EQ(px(x, -0.3), 254) << x;
  EXPECT_EQ(px(-1.5, 0), 205);  // behind the camera: unknown
  // Occupied voxel centres include the first barrel's front.
  const io::CloudFile ply = io::read_ply(out + "/occupied.ply");
  ASSERT_FALSE(ply.xyz.empty());
  bool near_barrel = false;
  for (const auto& p : ply.xyz) near_barrel = near_barrel || std::hypot(p.x - 8.0, p.y - 1.2) < 0.45;
  EXPECT_TRUE(near_barrel);
}

// The YAML's "key: value" lines.
std::map<std::string, std::string> yaml_fields(const std::string& text) {
  std::map<std::string, std::string> f;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (auto c = line.find(": "); c != std::string::npos) f[line.substr(0, c)] = line.substr(c + 2);
  return f;
}

TEST(cli_test_grid, MapServerNeverReadsUnknownAsFree) {
  TempDir dir;
  const Rendered in = render(dir);
  const std::vector<std::vector<std::string>> settings{
      {}, {"occupancy.free_thresh=0.25"}, {"occupancy.free_thresh=0.45"},
      {"occupancy.free_thresh=0.4999", "occupancy.occupied_thresh=0.5001"},
      {"occupancy.free_thresh=0", "occupancy.occupied_thresh=1"}, {"occupancy.occupied_thresh=0.01", "occupancy.free_thresh=0.001"}};
  int k = 0;
  for (const auto& set : settings) {
    const std::string out = dir / ("g" + std::to_string(k++));
    auto args = grid_args(in, out);
    for (const auto& s : set) args.insert(args.end(), {"--set", s});
    const RunResult r = run_tool("noctua-grid", args);
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    // map_server (nav_msgs map_server, trinary): p = (255 - v) / 255 unless negate;
    // occupied when p > occupied_thresh, free when p < free_thresh, else unknown.
    const auto y = yaml_fields(read_file(out + "/costmap.yaml"));
    ASSERT_EQ(y.at("mode"), "trinary");
    ASSERT_EQ(y.at("negate"), "0");
    const double occ = std::stod(y.at("occupied_thresh")), fr = std::stod(y.at("free_thresh"));
    const cv::Mat cost = io::read_image(out + "/costmap.png"), p = io::read_image(out + "/occupancy.exr");
    ASSERT_EQ(cost.size(), p.size());
    size_t unknown = 0, unknown_as_free = 0, free = 0, free_without_evidence = 0;
    for (int j = 0; j < cost.rows; ++j)
      for (int i = 0; i < cost.cols; ++i) {
        const double q = (255.0 - cost.at<uint8_t>(j, i)) / 255.0;
        const bool reads_free = !(q > occ) && q < fr;
        const float prob = p.at<float>(j, i);
        if (std::isnan(prob)) ++unknown, unknown_as_free += reads_free;
        if (reads_free) ++free, free_without_evidence += !(prob < 0.5f);
      }
    const std::string what = set.empty() ? "defaults" : set[0];
    EXPECT_GT(unknown, 1000u) << what;  // behind the camera and beyond its view
    EXPECT_EQ(unknown_as_free, 0u) << what;
    EXPECT_EQ(free_without_evidence, 0u) << what;
    if (k == 3) {
      EXPECT_GT(free, 100u);  // free_thresh 0.45: the road is free (two frames: p >= 0.31)
    }
  }
  // A threshold that would call a voxel at the prior (p = 0.5) free is refused.
  auto args = grid_args(in, dir / "bad");
  args.insert(args.end(), {"--set", "occupancy.free_thresh=0.5", "--set", "occupancy.occupied_thresh=0.9"});
  const RunResult r = run_tool("noctua-grid", args);
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  expect_one_line_naming(r, {"occupancy.free_thresh = 0.5", "0.5"});
}

// The sha256 of every file under `dir`, by name.
std::map<std::string, std::string> hashes(const std::string& dir) {
  std::map<std::string, std::string> h;
  for (const auto& f : list_dir(dir)) h[f] = sha256_file(dir + "/" + f);
  return h;
}

TEST(cli_test_grid, AbsurdExtentsAreUsageErrorsBeforeAnyFrame) {
  TempDir dir;
  const Rendered in = render(dir);
  const auto manifest = sha256_file(in.manifest);
  const auto gt = hashes(in.gt);
  ASSERT_FALSE(gt.empty());
  auto fails = [&](std::vector<std::string> args, const std::vector<std::string>& needles) {
    args.insert(args.end(), {"--log-level", "info"});  // a frame processed would log a line
    const RunResult r = run_tool("noctua-grid", args);
    EXPECT_EQ(r.exit_code, 2) << r.describe();
    expect_one_line_naming(r, needles);
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_FALSE(exists(dir / "out/map.json"));
  };
  // Occupancy: exactly 2^31 voxels passes the voxel count, not the bytes.
  auto occ = grid_args(in, dir / "out");
  occ.insert(occ.end(), {"--set", "occupancy.resolution_m=1", "--set", "occupancy.x_min=0", "--set", "occupancy.x_max=2048",
                         "--set", "occupancy.y_min=0", "--set", "occupancy.y_max=1024", "--set", "occupancy.z_min=0",
                         "--set", "occupancy.z_max=1024"});
  fails(occ, {"occupancy.max_memory_mb = 4096", "bytes"});
  // Within the budget for one thread, not for 64 (each inserting thread has its own marks).
  occ.insert(occ.end(), {"--set", "occupancy.max_memory_mb=11000", "--threads", "64"});
  fails(occ, {"occupancy.max_memory_mb = 11000", "bytes", "64 inserting threads"});
  // Terrain: an explicit window of +-1e6 m, and of +-1e300 m (no int conversion may overflow).
  for (const char* e : {"1e6", "1e300"}) {
    const std::string lo = std::string("-") + e;
    fails({"terrain", "--manifest", in.manifest, "--input", in.gt, "--out", dir / "out", "--set", "vegetation.enable=false",
           "--set", "window.auto=false", "--set", "window.x_min=" + lo, "--set", std::string("window.x_max=") + e,
           "--set", "window.y_min=" + lo, "--set", std::string("window.y_max=") + e},
          {"window.x_max = ", "bytes", "terrain.max_memory_mb = 4096"});
  }
  // A tile pool beyond the budget.
  fails({"terrain", "--manifest", in.manifest, "--input", in.gt, "--out", dir / "out", "--set", "vegetation.enable=false",
         "--set", "terrain.pool_tiles=100000"},
        {"terrain.max_memory_mb = 4096", "tile pool", "bytes"});
  EXPECT_EQ(sha256_file(in.manifest), manifest);
  EXPECT_EQ(hashes(in.gt), gt);
  // A sensible explicit window still maps.
  const RunResult ok = run_tool("noctua-grid", {"terrain", "--manifest", in.manifest, "--input", in.gt, "--out", dir / "t",
                                                "--set", "vegetation.enable=false", "--set", "window.auto=false",
                                                "--set", "window.x_min=0", "--set", "window.x_max=20", "--set",
                                                "window.y_min=-8", "--set", "window.y_max=8"});
  ASSERT_EQ(ok.exit_code, 0) << ok.describe();
  EXPECT_EQ(read_json(dir / "t/map.json")["window"]["cols"], 200);
}

TEST(cli_test_grid, SameMapForOneAndTwoThreadsAndNoSilentOverwrite) {
  TempDir dir;
  const Rendered in = render(dir);
  auto a = grid_args(in, dir / "a"), b = grid_args(in, dir / "b");
  a.insert(a.end(), {"--threads", "1"});
  b.insert(b.end(), {"--threads", "2"});
  ASSERT_EQ(run_tool("noctua-grid", a).exit_code, 0);
  ASSERT_EQ(run_tool("noctua-grid", b).exit_code, 0);
  for (const char* f : {"costmap.png", "occupancy.exr", "occupied.ply"}) EXPECT_TRUE(same_bytes(dir / "a/" + f, dir / "b/" + f)) << f;
  RunResult again = run_tool("noctua-grid", a);
  EXPECT_EQ(again.exit_code, 2);
  expect_one_line_naming(again, {"--overwrite"});
  a.push_back("--resume");
  RunResult resumed = run_tool("noctua-grid", a);
  EXPECT_EQ(resumed.exit_code, 0) << resumed.describe();
  EXPECT_EQ(resumed.json()["skipped"], true);
  // A file replaced after map.json was written (a run with other options killed before
  // its map.json) no longer matches map.json's "files": the map is not taken for current.
  write_file(dir / "a/costmap.yaml", read_file(dir / "a/costmap.yaml") + "# another run\n");
  RunResult stale = run_tool("noctua-grid", a);
  EXPECT_EQ(stale.exit_code, 2) << stale.describe();
  expect_one_line_naming(stale, {"--overwrite"});
}

// --poses: the manifest's camera poses written as TUM text give the same map,
// matched by time stamp or by order; a frame without a pose that close fails.
TEST(cli_test_grid, TumPosesGiveTheManifestsMap) {
  TempDir dir;
  const Rendered in = render(dir);
  const json m = read_json(in.manifest);
  const Rigid rig_from_cam = io::pose_from_json(m["rig"]["rig_from_left_camera"], in.manifest, "rig");
  std::vector<io::StampedPose> poses;
  for (const auto& f : m["frames"])
    poses.push_back({f["t"].get<double>(), io::pose_from_json(f["pose"], in.manifest, "pose") * rig_from_cam, 0});
  write_file(dir / "poses.tum", io::tum_text(poses, "test"));
  ASSERT_EQ(run_tool("noctua-grid", grid_args(in, dir / "manifest")).exit_code, 0);
  for (const char* match : {"time", "order"}) {
    auto args = grid_args(in, dir / match);
    args.insert(args.end(), {"--poses", dir / "poses.tum", "--poses_match", match});
    RunResult r = run_tool("noctua-grid", args);
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    // TUM text rounds positions to 1 um and quaternions to 1e-9: the same voxels.
    EXPECT_TRUE(same_bytes(dir / "manifest/costmap.png", dir / (std::string(match) + "/costmap.png"))) << match;
  }
  poses[1].t += 0.05;  // 50 ms off: beyond the default 5 ms tolerance
  write_file(dir / "late.tum", io::tum_text(poses, "test"));
  auto args = grid_args(in, dir / "late");
  args.insert(args.end(), {"--poses", dir / "late.tum"});
  RunResult late = run_tool("noctua-grid", args);
  EXPECT_EQ(late.exit_code, 2);
  expect_one_line_naming(late, {"frames[1].t", "late.tum"});
  // ins-to-tum: a short line is one line naming the file and line.
  write_file(dir / "ins.txt", "1268139860554795776 49.0 8.3 115.8 -4913.8 -1208.8 115.8 -0.04 2.07\n");
  RunResult bad = run_tool("noctua-grid", {"ins-to-tum", dir / "ins.txt", "--out", dir / "ins.tum"});
  EXPECT_EQ(bad.exit_code, 2);
  expect_one_line_naming(bad, {"ins.txt", "line 1", "10 numbers"});
}

TEST(cli_test_grid, BadInputIsOneLine) {
  TempDir dir;
  const Rendered in = render(dir);
  auto args = grid_args(in, dir / "g");
  args.insert(args.end(), {"--set", "occupancy.prob_hit=0.3"});
  RunResult r = run_tool("noctua-grid", args);
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line_naming(r, {"occupancy.prob_hit", "0.3"});
  RunResult missing = run_tool("noctua-grid", {"occupancy", "--manifest", in.manifest, "--input", dir / "nowhere",
                                               "--out", dir / "g2"});
  EXPECT_EQ(missing.exit_code, 2);
  expect_one_line_naming(missing, {"nowhere", "not found"});
  RunResult sub = run_tool("noctua-grid", {"terrian"});
  EXPECT_EQ(sub.exit_code, 2);
  expect_one_line_naming(sub, {"terrian", "occupancy"});
}

}  // namespace
}  // namespace noctua::cli_test
