// noctua-calibrate --detect.frontend thermal on the bundled datasets/synth/calib-lwir
// scene (issue 5): 18 raw 640x512 LWIR pairs of a heated 9x6 board (hot centre, warm
// print, 0.9 px blur, fixed-pattern and temporal noise) at 2.2-3.8 m. The calibration
// must recover the synth's exact calibration.json: fx and fy within 0.5 %, baseline
// within 1 %, every view used. Before the point-symmetry refinement on the raw frame
// (lib/calib/symmetry_refine.hpp) the detectors' corners on the band-pass normalised
// image gave fx 1.6 % and the baseline 0.35 % short.
#include <gtest/gtest.h>

#include <cstdio>

#include "cli_helpers.hpp"

namespace noctua::cli_test {
namespace {
using nlohmann::json;

TEST(cli_test_calibrate_thermal_synth, HeatedBoardGivesTheExactFocalAndBaseline) {
  TempDir dir;
  RunResult r = run_tool("noctua-synth", {std::string(NOCTUA_SOURCE_DIR) + "/datasets/synth/calib-lwir.json", "--out",
                                          dir / "run", "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  const std::string rig = dir / "run/thermal", out = dir / "estimated.json";
  r = run_tool("noctua-calibrate", {rig + "/left/*.png", rig + "/right/*.png", "--target.cols", "9", "--target.rows", "6",
                                    "--target.square_m", "0.08", "--detect.frontend", "thermal", "--calib.fix_k3",
                                    "--out", out, "--threads", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  const json truth = read_json(rig + "/calibration.json"), got = read_json(out);
  EXPECT_EQ(got["quality"]["views_used"], 18) << got["quality"].dump();
  for (const char* cam : {"left", "right"})
    for (const char* f : {"fx", "fy"}) {
      const double t = truth["cameras"][cam][f].get<double>(), g = got["cameras"][cam][f].get<double>();
      std::printf("%s.%s %.2f vs %.2f (%+.3f %%)\n", cam, f, g, t, 100 * (g / t - 1));
      EXPECT_NEAR(g / t, 1.0, 0.005) << cam << "." << f << ": " << g << " vs " << t;
    }
  const double tb = truth["extrinsics"]["baseline_m"].get<double>(), gb = got["extrinsics"]["baseline_m"].get<double>();
  std::printf("baseline %.5f vs %.5f m (%+.3f %%), stereo rms %.3f px\n", gb, tb, 100 * (gb / tb - 1),
              got["quality"]["rms_px"].get<double>());
  EXPECT_NEAR(gb / tb, 1.0, 0.01) << gb << " vs " << tb;
}

}  // namespace
}  // namespace noctua::cli_test
