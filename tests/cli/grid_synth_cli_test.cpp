// Issue 7's must-show on noctua-synth lwir-road: false obstacle cells in the
// occupancy costmap drop by at least 90 % with noctua-filter's default chain.
//
// Pipeline as a user runs it: noctua-synth lwir-road (the first kFrames
// frames), noctua-disparity with configs/lwir-jpl.json at full resolution
// (--levels 0 --max_disparity 256, as tests/cli/filter_synth_cli_test.cpp: the
// preset's own level 1 leaves large coherent mismatches on the road that no
// filter of the default chain is meant to remove), noctua-filter (default
// chain fattening,blob), noctua-grid occupancy on the raw and the filtered
// disparities (and, for reference, on the exact ground-truth disparity), over
// the scene's ground-truth grid (x 0..40 m, y -10..10 m, 0.1 m cells).
//
// False obstacle cell: costmap black (occupied, p > occupied_thresh) where the
// scene's ground-truth class grid (map/classes.png) says ground, more than
// kMargin = 1 m from any obstacle cell, and off the pedestrian's path (it
// moves, so the static class grid calls it ground). Why the margin: a planner
// inflates obstacles by at least the vehicle's half-width (1 m for a car), so
// an occupied cell that close to a true obstacle does not change the free
// space it plans in (and the obstacles' own extent in the map grows by the
// range error and the hit region, 2 sigma_z = 0.35 m at 20 m); farther ones
// close corridors that are open. Only cells the map observed can be black, so
// this counts inside the cameras' observed area. Also printed: the count
// without margin and the rate over the observed ground cells. (Measured: 8
// frames, raw 991 -> filtered 38 cells, -96 %; with a 0.5 m margin 1179 ->
// 120, -89.8 %; without margin 1422 -> 321, -77 %.)
// The band is 0.3..2.0 m above the scene's ground plane z = 0.01 x (its
// "gradient"): a band fixed in map z would call the far road an obstacle, and
// 0.3 m keeps the raised verge (a 0.2 m step, ground on top) below it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "cli_helpers.hpp"
#include "io/image_io.hpp"

namespace noctua::cli_test {
namespace {

constexpr int kFrames = 8;
constexpr double kX0 = 0, kY0 = -10, kRes = 0.1;  // lwir-road's "grid": origin [0, -10], 40 x 20 m
constexpr double kMargin = 1.0;                   // m, around ground-truth obstacle cells

struct Score {
  long long ground_observed = 0, false_obstacles = 0, false_obstacles_no_margin = 0, obstacle_cells_hit = 0;
  double rate() const { return ground_observed ? double(false_obstacles) / double(ground_observed) : 0; }
};

// costmap: map_server orientation (row 0 = largest y); classes: row r = y0 + r res.
Score score(const std::string& costmap, const std::string& classes) {
  const cv::Mat c = io::read_image(costmap), k = io::read_image(classes);
  EXPECT_EQ(c.size(), k.size());
  Score s;
  if (c.size() != k.size()) return s;
  // Cells within kMargin of a positive / negative obstacle or vegetation cell.
  cv::Mat obstacle = (k == 2) | (k == 3) | (k == 4), near;
  const int m = int(std::lround(kMargin / kRes));
  cv::dilate(obstacle, near, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * m + 1, 2 * m + 1)));
  for (int r = 0; r < k.rows; ++r)
    for (int col = 0; col < k.cols; ++col) {
      const double x = kX0 + (col + 0.5) * kRes, y = kY0 + (r + 0.5) * kRes;
      // The pedestrian: starts at (24, -6), walks +y at 1.4 m/s; 0.5 m margin.
      if (x > 23.5 && x < 24.5 && y > -6.5 && y < -6 + 1.4 * kFrames / 10.0 + 0.5) continue;
      const int cls = k.at<uint8_t>(r, col), cost = c.at<uint8_t>(c.rows - 1 - r, col);
      if (cls == 2 && cost == 0) ++s.obstacle_cells_hit;
      if (cls != 1 || cost == 205) continue;
      s.false_obstacles_no_margin += cost == 0;
      if (near.at<uint8_t>(r, col)) continue;
      ++s.ground_observed;
      s.false_obstacles += cost == 0;
    }
  return s;
}

class GridOnLwirRoad : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const std::string root = NOCTUA_SOURCE_DIR;
    // Rendering 640x512 frames takes a while on a loaded machine: a longer timeout than run_tool's.
    const RunResult r = run({tool_path("noctua-synth"), root + "/datasets/synth/lwir-road.json", "--out", *dir_ / "synth",
                             "--frames", std::to_string(kFrames), "--progress", "never"},
                            "/dev/null", 900);
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    const std::string manifest = *dir_ / "synth/lwir/manifest.json";
    const RunResult d = run({tool_path("noctua-disparity"), "--config", root + "/configs/lwir-jpl.json", "--levels", "0",
                             "--max_disparity", "256", "--range_source", "option", "--manifest", manifest, "--out",
                             *dir_ / "disp", "--progress", "never"},
                            "/dev/null", 900);
    ASSERT_EQ(d.exit_code, 0) << d.describe();
    const RunResult f = run({tool_path("noctua-filter"), "--input", *dir_ / "disp", "--manifest", manifest, "--out",
                             *dir_ / "filt", "--progress", "never"},
                            "/dev/null", 900);
    ASSERT_EQ(f.exit_code, 0) << f.describe();
  }
  static void TearDownTestSuite() { delete dir_; }

  static Score map(const std::string& input, const std::string& name) {
    const RunResult g = run({tool_path("noctua-grid"), "occupancy", "--manifest", *dir_ / "synth/lwir/manifest.json",
                             "--input", input, "--out", *dir_ / name, "--progress", "never",
                             "--set", "occupancy.x_min=0", "--set", "occupancy.x_max=40",
                             "--set", "occupancy.y_min=-10", "--set", "occupancy.y_max=10",
                             "--set", "occupancy.z_min=-1", "--set", "occupancy.z_max=3",
                             "--set", "projection.ground_slope_x=0.01", "--set", "projection.z_min=0.3"},
                            "/dev/null", 900);
    EXPECT_EQ(g.exit_code, 0) << g.describe();
    const Score s = score(*dir_ / (name + "/costmap.png"), *dir_ / "synth/map/classes.png");
    std::printf("%-10s observed ground cells %6lld  false obstacle cells %5lld (%.2f %%; without margin %lld)  "
                "obstacle cells occupied %4lld\n",
                name.c_str(), s.ground_observed, s.false_obstacles, 100 * s.rate(), s.false_obstacles_no_margin,
                s.obstacle_cells_hit);
    return s;
  }
  static TempDir* dir_;
};
TempDir* GridOnLwirRoad::dir_ = nullptr;

TEST_F(GridOnLwirRoad, FiltersRemoveAtLeast90PercentOfFalseObstacleCells) {
  const Score gt = map(*dir_ / "synth/lwir/gt", "grid-gt");
  const Score raw = map(*dir_ / "disp", "grid-raw");
  const Score filt = map(*dir_ / "filt", "grid-filt");
  // The raw map must show the effect at all, or the drop means nothing.
  ASSERT_GE(raw.false_obstacles, 100);
  const double drop = 1.0 - double(filt.false_obstacles) / double(raw.false_obstacles);
  std::printf("false obstacle cells: raw %lld, filtered %lld: drop %.1f %% (ground truth disparity: %lld)\n",
              raw.false_obstacles, filt.false_obstacles, 100 * drop, gt.false_obstacles);
  EXPECT_GE(drop, 0.90);
  // The filtered map still finds the obstacles, and the exact disparity gives (nearly) none.
  EXPECT_GE(filt.obstacle_cells_hit, raw.obstacle_cells_hit / 2);
  EXPECT_GT(filt.obstacle_cells_hit, 0);
  EXPECT_LE(gt.false_obstacles, 10);
}

}  // namespace
}  // namespace noctua::cli_test
