// noctua-grid terrain on noctua-synth's nir-trail (the `half` rig, 512x384,
// ground-truth disparity and poses), scored against the scene's ground-truth grid
// (rendered at the map's 0.1 m, so cells compare one to one):
//  - elevation RMSE < 5 cm over the scored cells: ground-truth class ground,
//    within 5 m (horizontally) of a camera position of the run, known in the map,
//    and not within spread_m + 0.4 m of the grass and bush centres (their 4-6 mm
//    stems fall between the ground truth's 3.3 cm samples, which then call the
//    cell ground while the cameras see the stems);
//  - negative-obstacle recall >= 90 % over the ditch's ground-truth cells, and
//    < 1 % of all ground-truth ground cells marked negative;
//  - sparse vegetation vs solid obstacles (the classes the map derives from the
//    manifest's left images): F1 >= 0.8 over the cells both grids call obstacles;
//  - the RMSE with outlier rejection and age weighting off (printed beside);
//  - the same files for 1 and 2 threads.
// The trail is walked from x = 3 m for 30 frames (the scene's last 3 m: the
// same end view of the ditch at 9-10 m as the full 60 frames, half the render).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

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
  std::vector<cv::Point2d> cameras;
};

const Trail& trail() {
  static TempDir dir;
  static Trail t = [] {
    Trail r;
    json scene = json::parse(read_file(std::string(NOCTUA_SOURCE_DIR) + "/datasets/synth/nir-trail.json"));
    scene["grid"]["resolution_m"] = 0.1;
    scene["trajectory"]["start"] = {3.0, 0.0, 0.0};
    scene["sequence"]["frames"] = 30;
    write_file(dir / "trail.json", scene.dump());
    r.synth = dir / "synth";
    RunResult s = run({tool_path("noctua-synth"), dir / "trail.json", "--out", r.synth, "--rigs", "half",
                       "--supersampling", "1"}, "/dev/null", 1200);
    EXPECT_EQ(s.exit_code, 0) << s.describe();
    r.manifest = r.synth + "/half/manifest.json";
    r.gt = r.synth + "/half/gt";
    const json m = read_json(r.manifest);
    const auto& mount = m["rig"]["rig_from_left_camera"]["translation"];
    for (const auto& f : m["frames"])
      r.cameras.push_back({f["pose"]["translation"][0].get<double>() + mount[0].get<double>(),
                           f["pose"]["translation"][1].get<double>() + mount[1].get<double>()});
    return r;
  }();
  return t;
}

std::vector<std::string> terrain_args(const std::string& out) {
  return {tool_path("noctua-grid"), "terrain", "--manifest", trail().manifest, "--input", trail().gt, "--out", out,
          "--set", "window.auto=false", "--set", "window.x_min=0", "--set", "window.x_max=26",
          "--set", "window.y_min=-6", "--set", "window.y_max=6"};
}

Scores score(const std::string& out) {
  const cv::Mat ge = io::read_image(trail().synth + "/map/elevation.exr"), gc = io::read_image(trail().synth + "/map/classes.png");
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
      double d = 1e9;
      for (const auto& p : trail().cameras) d = std::min(d, std::hypot(x - p.x, y - p.y));
      const float g = ge.at<float>(r, c), e = me.at<float>(r, c);
      if (k != 1 || d > 5 || !std::isfinite(g)) continue;
      if (std::hypot(x - 4.0, y - 2.2) < 0.8 + 0.4 || std::hypot(x - 8.5, y + 3.0) < 0.6 + 0.4) continue;
      ++s.candidates;
      if (!std::isfinite(e)) continue;
      ++s.scored, se += (e - g) * (e - g);
    }
  s.rmse = std::sqrt(se / double(std::max<size_t>(1, s.scored)));
  return s;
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
  const Scores s = score(dir / "on");
  std::printf("terrain on nir-trail GT: elevation RMSE %.4f m over %zu of %zu candidate ground cells; ditch recall "
              "%zu/%zu = %.3f; ground marked negative %zu/%zu = %.4f\n",
              s.rmse, s.scored, s.candidates, s.ditch_found, s.ditch, double(s.ditch_found) / double(s.ditch),
              s.ground_negative, s.ground, double(s.ground_negative) / double(s.ground));
  std::printf("vegetation vs solid over %zu obstacle cells: tp %zu fp %zu fn %zu tn %zu, F1 vegetation %.3f\n",
              s.veg_tp + s.veg_fp + s.veg_fn + s.veg_tn, s.veg_tp, s.veg_fp, s.veg_fn, s.veg_tn, s.f1_vegetation());
  // Candidates include cells behind the start and beside the view that no frame saw.
  EXPECT_GT(s.scored, 2000u);
  EXPECT_LT(s.rmse, 0.05);
  EXPECT_GE(double(s.ditch_found), 0.9 * double(s.ditch));
  EXPECT_LT(double(s.ground_negative), 0.01 * double(s.ground));
  EXPECT_GT(s.veg_tp + s.veg_fn, 30u);
  EXPECT_GE(s.f1_vegetation(), 0.8);

  auto off = terrain_args(dir / "off");
  off.insert(off.end(), {"--set", "terrain.outlier_rejection=false", "--set", "terrain.age_weighting=false"});
  ASSERT_EQ(run(off, "/dev/null", 600).exit_code, 0);
  const Scores o = score(dir / "off");
  std::printf("terrain on nir-trail GT, outlier rejection and age weighting off: elevation RMSE %.4f m over %zu cells\n",
              o.rmse, o.scored);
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

}  // namespace
}  // namespace noctua::cli_test
