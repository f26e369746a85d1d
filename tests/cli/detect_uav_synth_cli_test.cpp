// Issue 8's VISTA flight-test criterion on noctua-synth uav-pole (640x480, f =
// 620 px, B = 0.4 m, 4 m/s towards a sign on a pole, a telephone pole 3.5 m to
// the side): noctua-disparity with configs/uav-vista.json, then noctua-detect
// with configs/uav-vista-detect.json and the manifest's poses (tracking in the
// world frame).
//  - The sign is detected and tracked by one track from its first detection to
//    the last frame: a detection is an obstacle hypothesis within 2 dz(r) of the
//    sign (panel or pole), dz(r) = r^2 / (f B) (0.25 px disparity resolution is
//    not assumed: this is the criterion's own 1 px).
//  - No collision obstacle is reported away from the sign, before that first
//    detection (no false alarm in the collision volume before it) or after it.
//    "Away" is more than 2 dz(r) from the panel and the pole: a second track
//    on the sign (its pole and panel can be separate regions in some frames)
//    that reports a collision is a true alarm, not a false one.
//  - The track's position error (distance to the nearest point of the panel or
//    the pole) stays within 2 dz(r) over the approach; error vs range with the
//    2 dz curve is written as an SVG (build/figures/uav-pole-track-error.svg).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "cli_helpers.hpp"
#include "io/atomic_file.hpp"
#include "viz/svg_plot.hpp"

namespace noctua::cli_test {
namespace {
using nlohmann::json;

constexpr double kF = 620, kB = 0.4;

double dz(double r) { return r * r / (kF * kB); }

// Distance from p to the axis-aligned box [lo, hi].
double to_box(const cv::Vec3d& p, const cv::Vec3d& lo, const cv::Vec3d& hi) {
  cv::Vec3d d;
  for (int k = 0; k < 3; ++k) d[k] = std::max({lo[k] - p[k], 0.0, p[k] - hi[k]});
  return cv::norm(d);
}

struct Sign {
  // From datasets/synth/uav-pole.json: sign at (45, 0.5), panel 1.016 x 0.762 m
  // from 4.6 m up, 0.02 m thick; pole of radius 0.05 from the ground to the panel.
  cv::Vec3d panel_lo{45 - 0.01, 0.5 - 0.508, 4.6}, panel_hi{45 + 0.01, 0.5 + 0.508, 4.6 + 0.762};
  cv::Vec3d pole_lo{45 - 0.05, 0.5 - 0.05, 0}, pole_hi{45 + 0.05, 0.5 + 0.05, 4.6};
  double error(const cv::Vec3d& p) const { return std::min(to_box(p, panel_lo, panel_hi), to_box(p, pole_lo, pole_hi)); }
  // Range from the camera to the panel's centre.
  double range(const cv::Vec3d& cam) const { return cv::norm((panel_lo + panel_hi) * 0.5 - cam); }
};

cv::Vec3d vec(const json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

TEST(cli_test_detect_uav, SignTrackedWithinTwoDzWithoutFalseAlarm) {
  TempDir dir;
  RunResult s = run_tool("noctua-synth", {std::string(NOCTUA_SOURCE_DIR) + "/datasets/synth/uav-pole.json", "--out",
                                          dir / "synth", "--supersampling", "1"});
  ASSERT_EQ(s.exit_code, 0) << s.describe();
  const std::string manifest = dir / "synth/vista/manifest.json";
  RunResult d = run_tool("noctua-disparity", {"--config", std::string(NOCTUA_SOURCE_DIR) + "/configs/uav-vista.json",
                                              "--manifest", manifest, "--out", dir / "disp", "--progress", "never"});
  ASSERT_EQ(d.exit_code, 0) << d.describe();
  RunResult t = run_tool("noctua-detect", {"--config", std::string(NOCTUA_SOURCE_DIR) + "/configs/uav-vista-detect.json",
                                           "--input", dir / "disp", "--manifest", manifest, "--out", dir / "det",
                                           "--overlay.background", "left", "--progress", "never"});
  ASSERT_EQ(t.exit_code, 0) << t.describe();

  const json m = read_json(manifest);
  const auto& mount = m["rig"]["rig_from_left_camera"]["translation"];
  const Sign sign;
  int first = -1, sign_track = -1;
  size_t false_alarms = 0, frames = 0;
  std::vector<double> ranges, errors, bound;
  for (const auto& f : m["frames"]) {
    const std::string id = f["id"];
    const json det = read_json(dir / ("det/" + id + ".json"));
    ASSERT_EQ(det["tracking_frame"], "world") << id;
    // The mount's rotation is small (3 degrees of pitch); its offset matters for the range.
    const cv::Vec3d cam = vec(f["pose"]["translation"]) + vec(mount);
    const double r = sign.range(cam);
    ++frames;
    // The sign's track: the first hypothesis within 2 dz of it, then the same id.
    if (first < 0)
      for (const auto& k : det["tracks"])
        if (k["is_hypothesis"].get<bool>() && sign.error(vec(k["position_m"])) <= 2 * dz(r)) {
          first = int(frames) - 1, sign_track = k["id"].get<int>();
          break;
        }
    for (const auto& k : det["tracks"])
      if (k["collision"].get<bool>() && sign.error(vec(k["position_m"])) > 2 * dz(r)) ++false_alarms;
    if (first < 0) continue;
    const auto it = std::find_if(det["tracks"].begin(), det["tracks"].end(),
                                 [&](const json& k) { return k["id"].get<int>() == sign_track; });
    ASSERT_NE(it, det["tracks"].end()) << "frame " << id << ": the sign's track " << sign_track << " was lost";
    ranges.push_back(r), errors.push_back(sign.error(vec((*it)["position_m"]))), bound.push_back(2 * dz(r));
  }
  ASSERT_GE(first, 0) << "the sign was never detected";
  double worst = 0;
  size_t within = 0;
  for (size_t i = 0; i < errors.size(); ++i) {
    worst = std::max(worst, errors[i] / bound[i]);
    within += errors[i] <= bound[i];
  }
  std::printf("uav-pole: sign first detected at frame %d (range %.1f m), tracked by track %d over %zu frames; "
              "error within 2 dz in %zu of them (worst error / 2 dz %.2f); collision false alarms %zu\n",
              first, ranges.front(), sign_track, errors.size(), within, worst, false_alarms);
  EXPECT_EQ(within, errors.size());
  EXPECT_EQ(false_alarms, 0u);
  EXPECT_GT(errors.size(), frames / 2) << "detected too late";

  viz::LinePlot plot;
  plot.title = "uav-pole: sign track position error vs range";
  plot.x_label = "range to the sign [m]";
  plot.y_label = "error [m]";
  viz::PlotSeries measured{"track error", {}, false, true}, bound2{"2 dz(r) = 2 r^2 / (f B)", {}, false};
  for (size_t i = 0; i < ranges.size(); ++i) measured.points.emplace_back(ranges[i], errors[i]);
  for (double x = 0; x <= ranges.front() * 1.05; x += 0.5) bound2.points.emplace_back(x, 2 * dz(x));
  plot.series = {measured, bound2};
  const std::string svg = viz::render_svg(plot);
  const std::string figure = std::string(NOCTUA_BINARY_DIR) + "/figures/uav-pole-track-error.svg";
  std::filesystem::create_directories(std::filesystem::path(figure).parent_path());
  io::write_text_atomic(figure, svg);
  std::printf("figure: %s\n", figure.c_str());
}

}  // namespace
}  // namespace noctua::cli_test
