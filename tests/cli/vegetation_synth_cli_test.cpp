// Sparse vegetation vs solid obstacles on noctua-synth nir-trail (issue 7 "must
// show": F1 >= 0.8). Renders every third of the first 60 frames of a rig (0 to
// 5.7 m along the trail), labels each frame's pixels (texture, depth jumps),
// accumulates them in the scene's ground-truth grid and relabels its obstacle
// cells with classify_vegetation. Until the terrain map is merged, the layers the
// classifier reads are the ground truth's own: elevation.exr and classes.png with
// every sparse_vegetation cell turned into positive_obstacle, so the classifier
// has to find the vegetation again from the counts.
//
// Scored over the cells the ground truth calls positive_obstacle or
// sparse_vegetation and that got labelled points from some frame (cells no frame
// saw within vegetation.max_range_m cannot be told apart by any map; the share
// of them is printed). F1 of the vegetation class (vegetation = positive) and of
// the solid class. Slow: it renders 20 frames of a rig.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "cli_helpers.hpp"
#include "core/parallel.hpp"
#include "grid/vegetation_classifier.hpp"
#include "grid/vegetation_counts.hpp"
#include "grid/vegetation_pixels.hpp"
#include "io/disparity_codec.hpp"
#include "io/image_io.hpp"
#include "io/json_file.hpp"
#include "io/manifest.hpp"
#include "io/pose_json.hpp"
#include "io/sidecar.hpp"

namespace noctua::cli_test {
namespace {
using nlohmann::json;
using grid::TerrainClass;
constexpr size_t kStride = 3;  // every third frame: 0.3 m apart at the trail's 1 m/s

struct Score {
  long tp = 0, fp = 0, fn = 0, tn = 0;  // vegetation is the positive class
  long gt_cells = 0, observed = 0;
  double f1_vegetation() const { return 2.0 * tp / double(2 * tp + fp + fn); }
  double f1_solid() const { return 2.0 * tn / double(2 * tn + fn + fp); }
};

grid::CellWindow gt_window(const std::string& classes_png) {
  const json g = io::read_sidecar(classes_png).value()["grid"];
  grid::CellWindow w;
  w.x0 = g["origin"][0], w.y0 = g["origin"][1], w.resolution = g["resolution_m"];
  w.cols = g["cols"], w.rows = g["rows"];
  return w;
}

// Counts of every frame of `manifest`; disparities from the ground truth or,
// when estimates is given, from <estimates>/<id><suffix>.
grid::VegetationCounts accumulate(const std::string& manifest, const std::string& estimates, const std::string& suffix,
                                  const grid::CellWindow& window, const grid::VegetationPixelOptions& opt, int threads) {
  const io::Sequence seq = io::read_manifest(manifest);
  const Rigid rig_from_cam = io::pose_from_json(seq.rig["rig_from_left_camera"], manifest, "rig");
  grid::VegetationCounts counts;
  counts.reset(window);
  cv::Mat texture, labels;
  for (size_t i = 0; i < seq.frames.size(); i += kStride) {  // the frames shard 0/kStride rendered
    const io::Frame& f = seq.frames[i];
    const std::string disp_path = estimates.empty() ? f.gt : estimates + "/" + f.id + suffix;
    const cv::Mat left = io::read_image(f.left), disp = io::read_disparity(disp_path);
    const json side = io::read_sidecar(f.left).value();
    const double full_scale = std::ldexp(1.0, side["encoding"].value("bits", 8)) - 1;
    const auto c = io::CameraModel::from_json(side["camera"], f.left);
    const stereo::StereoGeometry g{c.fx, c.fy, c.cx, c.cy, c.baseline_m, c.doffs};
    const Rigid world_from_cam = io::pose_from_json(f.pose, manifest, "pose") * rig_from_cam;
    run_with_threads(threads, [&] { grid::label_vegetation_pixels(left, full_scale, disp, g, opt, texture, labels); });
    grid::accumulate_vegetation(labels, disp, g, world_from_cam, counts);
  }
  return counts;
}

Score score(const std::string& map_dir, const grid::VegetationCounts& counts, const grid::VegetationClassOptions& opt) {
  const std::string classes_png = map_dir + "/classes.png";
  grid::TerrainLayers layers;
  layers.window = gt_window(classes_png);
  layers.elevation = io::read_image(map_dir + "/elevation.exr");
  const cv::Mat gt = io::read_image(classes_png);
  layers.classes = gt.clone();
  layers.classes.setTo(uint8_t(TerrainClass::positive_obstacle), gt == uint8_t(TerrainClass::sparse_vegetation));
  grid::VegetationScratch scratch;
  grid::classify_vegetation(counts, opt, layers, scratch);
  Score s;
  for (int r = 0; r < gt.rows; ++r)
    for (int c = 0; c < gt.cols; ++c) {
      const auto t = TerrainClass(gt.at<uint8_t>(r, c));
      if (t != TerrainClass::positive_obstacle && t != TerrainClass::sparse_vegetation) continue;
      ++s.gt_cells;
      if (counts.points.at<int32_t>(r, c) == 0) continue;
      ++s.observed;
      const bool truth = t == TerrainClass::sparse_vegetation;
      const bool said = TerrainClass(layers.classes.at<uint8_t>(r, c)) == TerrainClass::sparse_vegetation;
      (truth ? (said ? s.tp : s.fn) : (said ? s.fp : s.tn))++;
    }
  return s;
}

void print(const char* what, const Score& s) {
  std::printf("%-28s observed %ld of %ld obstacle cells; vegetation tp %ld fp %ld fn %ld, solid %ld: "
              "F1 vegetation %.3f, solid %.3f\n",
              what, s.observed, s.gt_cells, s.tp, s.fp, s.fn, s.tn, s.f1_vegetation(), s.f1_solid());
}

class VegetationOnNirTrail : public ::testing::TestWithParam<const char*> {
 protected:
  static void SetUpTestSuite() { dir_ = new TempDir; }
  static void TearDownTestSuite() { delete dir_; }
  // Every third of frames 0-59 of `rig` (once per rig).
  static std::string render(const std::string& rig) {
    const std::string out = *dir_ / rig;
    if (exists(out + "/" + rig + "/manifest.json")) return out;
    const RunResult r =
        run(std::vector<std::string>{tool_path("noctua-synth"), std::string(NOCTUA_SOURCE_DIR) + "/datasets/synth/nir-trail.json",
                                     "--out", out, "--rigs", rig, "--frames", "60", "--shard", "0/" + std::to_string(kStride), "--progress", "never"},
            "/dev/null", 900);
    EXPECT_EQ(r.exit_code, 0) << r.describe();
    return out;
  }
  static TempDir* dir_;
};
TempDir* VegetationOnNirTrail::dir_ = nullptr;

TEST_P(VegetationOnNirTrail, GroundTruthDisparitySeparatesVegetationFromSolidObstacles) {
  const std::string rig = GetParam(), out = render(rig);
  const grid::CellWindow w = gt_window(out + "/map/classes.png");
  const grid::VegetationPixelOptions px;
  const auto counts = accumulate(out + "/" + rig + "/manifest.json", "", "", w, px, 2);
  const Score s = score(out + "/map", counts, grid::VegetationClassOptions{});
  print(rig.c_str(), s);
  ASSERT_GT(s.tp + s.fn, 50) << "too few vegetation cells observed to score";
  ASSERT_GT(s.tn + s.fp, 50) << "too few solid cells observed to score";
  EXPECT_GE(s.f1_vegetation(), 0.8);
  EXPECT_GE(s.f1_solid(), 0.8);
  // Same counts whatever the thread count (fixed row chunks, integer sums).
  const auto one = accumulate(out + "/" + rig + "/manifest.json", "", "", w, px, 1);
  EXPECT_EQ(cv::countNonZero(one.points != counts.points), 0);
  EXPECT_EQ(cv::countNonZero(one.discontinuities != counts.discontinuities), 0);
}

// The same with noctua-disparity's NIR preset (configs/nir-ls3.json, matched at
// full size so that disparity and left image line up). Thin stems mostly come
// out without disparity here; vegetation.invalid_is_jump is what finds them.
TEST_P(VegetationOnNirTrail, EstimatedDisparitySeparatesVegetationFromSolidObstacles) {
  const std::string rig = GetParam(), out = render(rig), disp = out + "/disp";
  const std::string manifest = out + "/" + rig + "/manifest.json";
  const RunResult r = run(std::vector<std::string>{tool_path("noctua-disparity"), "--config",
                                                   std::string(NOCTUA_SOURCE_DIR) + "/configs/nir-ls3.json", "--levels", "0",
                                                   "--manifest", manifest, "--out", disp, "--shard",
                                                   "0/" + std::to_string(kStride), "--progress", "never", "--overwrite"},
                          "/dev/null", 600);
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  const grid::CellWindow w = gt_window(out + "/map/classes.png");
  const auto counts = accumulate(manifest, disp, ".exr", w, grid::VegetationPixelOptions{}, 2);
  const Score s = score(out + "/map", counts, grid::VegetationClassOptions{});
  print((rig + " nir-ls3").c_str(), s);
  ASSERT_GT(s.tp + s.fn, 50) << "too few vegetation cells observed to score";
  ASSERT_GT(s.tn + s.fp, 50) << "too few solid cells observed to score";
  EXPECT_GE(s.f1_vegetation(), 0.8);
  EXPECT_GE(s.f1_solid(), 0.8);
}

INSTANTIATE_TEST_SUITE_P(Rigs, VegetationOnNirTrail, ::testing::Values("half", "wide"));

}  // namespace
}  // namespace noctua::cli_test
