// noctua-grid terrain on noctua-synth's nir-trail, scored against the scene's
// ground-truth grid (rendered at the map's 0.1 m, so cells compare one to one).
// Suite cli_test_terrain_synth: the `half` rig (512x384), ground-truth disparity
// and poses; suite cli_test_terrain_wide: the `wide` rig (1024x768), ground truth
// and then the stereo pipeline (nir-ls3 at L1, the default filter chain); suite
// cli_test_terrain_approach: the wide rig up to the ditch. Scores:
//  - elevation RMSE < 5 cm over the scored cells: ground-truth class ground,
//    "out to 5 m": in the image of some frame at most 5 m from its camera, known
//    in the map, and not within spread_m + 0.4 m of the grass and bush centres
//    (their 4-6 mm stems fall between the ground truth's 3.3 cm samples, which
//    then call the cell ground while the cameras see the stems);
//  - negative-obstacle recall >= 90 % over the ditch's ground-truth cells, and
//    < 1 % of all ground-truth ground cells marked negative;
//  - sparse vegetation vs solid obstacles (the classes the map derives from the
//    manifest's left images): F1 >= 0.8 over the cells both grids call obstacles;
//  - the RMSE with outlier rejection and age weighting off (printed beside);
//  - the same files for 1 and 2 threads (half).
// Both rigs walk the trail from x = 3 m for 30 frames (the scene's last 3 m: the
// same end view of the ditch at 9-10 m as the full 60 frames, half the render).
// Suite cli_test_terrain_approach: the wide rig walks from x = 6.1 m (on the
// step) to 11 m (50 frames at 1 m/s, 10 Hz), so its last views of the ditch's
// near lip are from 4 m: from 9.5 m its far wall shows 3.5 px at the matcher's
// level, which no block matcher resolves.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>

#include "cli_helpers.hpp"
#include "io/image_io.hpp"

namespace noctua::cli_test {
namespace {
using nlohmann::json;

struct Scores {
  double rmse = 0;
  size_t scored = 0, candidates = 0;
  size_t ditch = 0, ditch_found = 0, ground = 0, ground_negative = 0;
  // Obstacle cells both grids call obstacles (positive or vegetation): vegetation
  // as vegetation (tp), solid as vegetation (fp), vegetation as solid (fn).
  size_t veg_tp = 0, veg_fp = 0, veg_fn = 0, veg_tn = 0;
  double f1_vegetation() const { return 2.0 * veg_tp / double(std::max<size_t>(1, 2 * veg_tp + veg_fp + veg_fn)); }
};

struct Trail {
  std::string synth, manifest, gt;
  std::vector<cv::Matx33d> camera_R;  // world_from_left_camera per frame
  std::vector<cv::Vec3d> camera_t;
  double fx = 0, cx = 0, cy = 0;
  int width = 0, height = 0;
};

cv::Matx33d rotation(const json& xyzw) {
  const double x = xyzw[0], y = xyzw[1], z = xyzw[2], w = xyzw[3];
  return {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
          2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
          2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
}
cv::Vec3d vec3(const json& v) { return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()}; }

// Smallest range at which some frame's left camera had map point p in its image.
double closest_view(const Trail& t, const cv::Vec3d& p) {
  double best = 1e9;
  for (size_t i = 0; i < t.camera_R.size(); ++i) {
    const cv::Vec3d q = t.camera_R[i].t() * (p - t.camera_t[i]);
    if (q[2] <= 0) continue;
    const double u = t.fx * q[0] / q[2] + t.cx, v = t.fx * q[1] / q[2] + t.cy;
    if (u >= 0 && v >= 0 && u < t.width && v < t.height) best = std::min(best, cv::norm(q));
  }
  return best;
}

// Rendered once per process and walk (each suite runs in its own process):
// "half" and "wide" are those rigs on the short walk, "approach" the wide rig
// walking up to the ditch.
const Trail& trail(const std::string& walk = "half") {
  static TempDir dir;
  static std::map<std::string, Trail> cache;
  if (auto it = cache.find(walk); it != cache.end()) return it->second;
  Trail& r = cache[walk];
  const std::string rig = walk == "approach" ? "wide" : walk;
  {
    json scene = json::parse(read_file(std::string(NOCTUA_SOURCE_DIR) + "/datasets/synth/nir-trail.json"));
    scene["grid"]["resolution_m"] = 0.1;
    if (walk == "approach") {
      // On the step (0.18 m) and the 3 % grade: the ground under the rig.
      auto at = [](double t, double x, double z) { return json{{"t", t}, {"position", {x, 0.0, z}}, {"yaw_deg", 0}}; };
      scene["trajectory"] = {{"type", "waypoints"}, {"waypoints", {at(0, 6.1, 0.363), at(4.9, 11, 0.51)}}};
      scene["sequence"]["frames"] = 50;
    } else {
      scene["trajectory"]["start"] = {3.0, 0.0, 0.0};
      scene["sequence"]["frames"] = 30;
    }
    write_file(dir / (walk + ".json"), scene.dump());
    r.synth = dir / ("synth-" + walk);
    RunResult s = run({tool_path("noctua-synth"), dir / (walk + ".json"), "--out", r.synth, "--rigs", rig,
                       "--supersampling", "1"}, "/dev/null", 1200);
    EXPECT_EQ(s.exit_code, 0) << s.describe();
    r.manifest = r.synth + "/" + rig + "/manifest.json";
    r.gt = r.synth + "/" + rig + "/gt";
    const json m = read_json(r.manifest);
    const auto& mount = m["rig"]["rig_from_left_camera"];
    const cv::Matx33d Rm = rotation(mount["rotation_xyzw"]);
    const cv::Vec3d tm = vec3(mount["translation"]);
    for (const auto& f : m["frames"]) {
      const cv::Matx33d Rw = rotation(f["pose"]["rotation_xyzw"]);
      r.camera_R.push_back(Rw * Rm), r.camera_t.push_back(Rw * tm + vec3(f["pose"]["translation"]));
    }
    const json cam = read_json(r.gt + "/" + m["frames"][0]["id"].get<std::string>() + ".exr.json")["camera"];
    r.fx = cam["fx"], r.cx = cam["cx"], r.cy = cam["cy"], r.width = cam["width"], r.height = cam["height"];
  }
  return r;
}

std::vector<std::string> terrain_args(const std::string& out, const Trail& t = trail(), std::string input = "") {
  if (input.empty()) input = t.gt;
  return {tool_path("noctua-grid"), "terrain", "--manifest", t.manifest, "--input", input, "--out", out,
          "--set", "window.auto=false", "--set", "window.x_min=0", "--set", "window.x_max=26",
          "--set", "window.y_min=-6", "--set", "window.y_max=6"};
}

Scores score(const std::string& out, const Trail& t = trail()) {
  const cv::Mat ge = io::read_image(t.synth + "/map/elevation.exr"), gc = io::read_image(t.synth + "/map/classes.png");
  const cv::Mat me = io::read_image(out + "/elevation.exr"), mc = io::read_image(out + "/classes.png");
  EXPECT_EQ(ge.size(), me.size());
  Scores s;
  double se = 0;
  for (int r = 0; r < ge.rows; ++r)
    for (int c = 0; c < ge.cols; ++c) {
      const double x = (c + 0.5) * 0.1, y = -6 + (r + 0.5) * 0.1;
      const int k = gc.at<uint8_t>(r, c), mk = mc.at<uint8_t>(r, c);
      if (k == 3) ++s.ditch, s.ditch_found += mk == 3;
      if (k == 1) ++s.ground, s.ground_negative += mk == 3;
      if ((k == 2 || k == 4) && (mk == 2 || mk == 4))
        ++(k == 4 ? (mk == 4 ? s.veg_tp : s.veg_fn) : (mk == 4 ? s.veg_fp : s.veg_tn));
      const float g = ge.at<float>(r, c), e = me.at<float>(r, c);
      if (k != 1 || !std::isfinite(g)) continue;
      if (std::hypot(x - 4.0, y - 2.2) < 0.8 + 0.4 || std::hypot(x - 8.5, y + 3.0) < 0.6 + 0.4) continue;
      if (closest_view(t, {x, y, g}) > 5) continue;
      ++s.candidates;
      if (!std::isfinite(e)) continue;
      ++s.scored, se += (e - g) * (e - g);
    }
  s.rmse = std::sqrt(se / double(std::max<size_t>(1, s.scored)));
  return s;
}

void print(const Scores& s, const char* what) {
  std::printf("terrain on nir-trail (%s): elevation RMSE %.4f m over %zu of %zu candidate ground cells; ditch recall "
              "%zu/%zu = %.3f; ground marked negative %zu/%zu = %.4f\n",
              what, s.rmse, s.scored, s.candidates, s.ditch_found, s.ditch, double(s.ditch_found) / double(s.ditch),
              s.ground_negative, s.ground, double(s.ground_negative) / double(s.ground));
  std::printf("  vegetation vs solid over %zu obstacle cells: tp %zu fp %zu fn %zu tn %zu, F1 vegetation %.3f\n",
              s.veg_tp + s.veg_fp + s.veg_fn + s.veg_tn, s.veg_tp, s.veg_fp, s.veg_fn, s.veg_tn, s.f1_vegetation());
}

// The targets on ground-truth disparity (vegetation: when the walk has some in view).
void expect_ground_truth_targets(const Scores& s, const char* what, bool vegetation = true) {
  print(s, what);
  EXPECT_GT(s.scored, 2000u);
  EXPECT_LT(s.rmse, 0.05);
  EXPECT_GE(double(s.ditch_found), 0.9 * double(s.ditch));
  EXPECT_LT(double(s.ground_negative), 0.01 * double(s.ground));
  if (!vegetation) return;
  EXPECT_GT(s.veg_tp + s.veg_fn, 30u);
  EXPECT_GE(s.f1_vegetation(), 0.8);
}

// On matcher output: elevation and false negatives, and rejection off (`off`) more than twice as bad.
void expect_matcher_targets(const Scores& on, const Scores& off) {
  EXPECT_GT(on.scored, 1000u);
  EXPECT_LT(on.rmse, 0.05);
  EXPECT_LT(double(on.ground_negative), 0.01 * double(on.ground));
  EXPECT_GT(off.rmse, 2 * on.rmse);
}

TEST(cli_test_terrain_synth, ElevationNegativeObstaclesAndDeterminism) {
  TempDir dir;
  auto on = terrain_args(dir / "on");
  on.insert(on.end(), {"--threads", "2"});
  RunResult r = run(on, "/dev/null", 600);
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  for (const char* f : {"elevation.exr", "variance.exr", "slope.exr", "roughness.exr", "step_height.exr",
                        "negative_step.exr", "count.exr", "age.exr", "elevation.png", "classes.png",
                        "classes.preview.png", "classes.png.json", "map.json"})
    EXPECT_TRUE(exists(dir / "on/" + f)) << f;
  expect_ground_truth_targets(score(dir / "on"), "half, GT");

  auto off = terrain_args(dir / "off");
  off.insert(off.end(), {"--set", "terrain.outlier_rejection=false", "--set", "terrain.age_weighting=false"});
  ASSERT_EQ(run(off, "/dev/null", 600).exit_code, 0);
  const Scores o = score(dir / "off");
  print(o, "half, GT, outlier rejection and age weighting off");
  EXPECT_GT(o.scored, 0u);

  auto one = terrain_args(dir / "one");
  one.insert(one.end(), {"--threads", "1"});
  ASSERT_EQ(run(one, "/dev/null", 600).exit_code, 0);
  for (const char* f : {"elevation.exr", "negative_step.exr", "classes.png", "count.exr", "age.exr"})
    EXPECT_TRUE(same_bytes(dir / "on/" + f, dir / "one/" + f)) << f;
  // Resume and no silent overwrite.
  RunResult again = run(one, "/dev/null", 600);
  EXPECT_EQ(again.exit_code, 2);
  expect_one_line_naming(again, {"--overwrite"});
  one.push_back("--resume");
  RunResult resumed = run(one, "/dev/null", 600);
  EXPECT_EQ(resumed.exit_code, 0) << resumed.describe();
  EXPECT_EQ(resumed.json()["skipped"], true);
}

TEST(cli_test_terrain_synth, BadInputIsOneLine) {
  TempDir dir;
  auto args = terrain_args(dir / "t");
  args.insert(args.end(), {"--set", "terrain.voxel_height_m=0.07"});
  RunResult r = run(args, "/dev/null", 120);
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line_naming(r, {"terrain.voxel_height_m", "0.07"});
}

// The wide rig: ground truth meets every target; then the stereo pipeline an
// LS3-style rig runs (nir-ls3 at L1, i.e. 512x384), mapped as it comes and after
// noctua-filter's default chain. Its output meets the elevation, false-negative
// and vegetation targets; the ditch, seen from 9.5 m at the closest on this
// stretch, is not found (printed; the approach suite below comes closer). The
// filter chain lowers the RMSE further but removes the stems the
// vegetation step needs and leaves holes that read as drops.
TEST(cli_test_terrain_wide, GroundTruthTargetsAndMatcherOutput) {
  const Trail& t = trail("wide");
  TempDir dir;
  ASSERT_EQ(run(terrain_args(dir / "gt", t), "/dev/null", 600).exit_code, 0);
  expect_ground_truth_targets(score(dir / "gt", t), "wide, GT");

  RunResult d = run({tool_path("noctua-disparity"), "--config", std::string(NOCTUA_SOURCE_DIR) + "/configs/nir-ls3.json",
                     "--manifest", t.manifest, "--out", dir / "disp", "--progress", "never"}, "/dev/null", 900);
  ASSERT_EQ(d.exit_code, 0) << d.describe();
  RunResult f = run({tool_path("noctua-filter"), "--input", dir / "disp", "--manifest", t.manifest, "--out",
                     dir / "filtered", "--progress", "never"}, "/dev/null", 900);
  ASSERT_EQ(f.exit_code, 0) << f.describe();
  for (const char* in : {"disp", "filtered"}) {
    ASSERT_EQ(run(terrain_args(dir / (std::string("on-") + in), t, dir / in), "/dev/null", 600).exit_code, 0);
    auto off = terrain_args(dir / (std::string("off-") + in), t, dir / in);
    off.insert(off.end(), {"--set", "terrain.outlier_rejection=false", "--set", "terrain.age_weighting=false"});
    ASSERT_EQ(run(off, "/dev/null", 600).exit_code, 0);
  }
  const Scores raw = score(dir / "on-disp", t), raw_off = score(dir / "off-disp", t);
  const Scores s = score(dir / "on-filtered", t), off = score(dir / "off-filtered", t);
  print(raw, "wide, nir-ls3 L1, unfiltered");
  print(raw_off, "wide, nir-ls3 L1, unfiltered, outlier rejection and age weighting off");
  print(s, "wide, nir-ls3 L1, default filter chain");
  print(off, "wide, nir-ls3 L1, default filter chain, outlier rejection and age weighting off");
  expect_matcher_targets(raw, raw_off);
  EXPECT_GT(raw.veg_tp + raw.veg_fn, 15u);
  EXPECT_GE(raw.f1_vegetation(), 0.8);
  EXPECT_GT(s.scored, 1000u);
  EXPECT_LT(s.rmse, raw.rmse);
  EXPECT_GT(off.rmse, s.rmse);
}

// The wide rig walking up to the ditch (to 4 m from its near lip), ground truth
// and nir-ls3 at L1: on the matcher's output too, every elevation and
// negative-obstacle target holds, and the seen-through rejection is part of
// what finds the ditch (docs/noctua-grid.md, "Measured").
TEST(cli_test_terrain_approach, DitchOnMatcherOutput) {
  const Trail& t = trail("approach");
  TempDir dir;
  ASSERT_EQ(run(terrain_args(dir / "gt", t), "/dev/null", 600).exit_code, 0);
  expect_ground_truth_targets(score(dir / "gt", t), "approach, GT", /*vegetation=*/false);

  RunResult d = run({tool_path("noctua-disparity"), "--config", std::string(NOCTUA_SOURCE_DIR) + "/configs/nir-ls3.json",
                     "--manifest", t.manifest, "--out", dir / "disp", "--progress", "never"}, "/dev/null", 900);
  ASSERT_EQ(d.exit_code, 0) << d.describe();
  ASSERT_EQ(run(terrain_args(dir / "on", t, dir / "disp"), "/dev/null", 600).exit_code, 0);
  auto off = terrain_args(dir / "off", t, dir / "disp");
  off.insert(off.end(), {"--set", "terrain.outlier_rejection=false", "--set", "terrain.age_weighting=false"});
  ASSERT_EQ(run(off, "/dev/null", 600).exit_code, 0);
  auto opaque = terrain_args(dir / "opaque", t, dir / "disp");
  opaque.insert(opaque.end(), {"--set", "terrain.see_through_sigmas=1000"});  // never seen through
  ASSERT_EQ(run(opaque, "/dev/null", 600).exit_code, 0);
  const Scores on = score(dir / "on", t), o = score(dir / "off", t), q = score(dir / "opaque", t);
  print(on, "approach, nir-ls3 L1");
  print(o, "approach, nir-ls3 L1, outlier rejection and age weighting off");
  print(q, "approach, nir-ls3 L1, no seen-through rejection");
  expect_matcher_targets(on, o);
  EXPECT_GE(double(on.ditch_found), 0.9 * double(on.ditch));
  // Without the seen-through rejection the smear that older, farther views left
  // in the ditch stays (94 % with it, 76 % without).
  EXPECT_GT(double(on.ditch_found), double(q.ditch_found) + 0.1 * double(on.ditch));
}

}  // namespace
}  // namespace noctua::cli_test
