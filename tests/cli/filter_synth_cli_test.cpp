// noctua-filter's mixed-pixel and repeated-texture filters on the bundled
// noctua-synth scene lwir-road (supersampled edges, a corrugated container wall),
// matched with the lwir-jpl preset: what each removes is scored against the
// scene's exact ground truth and surface ids.
//  - streamer: of the estimates on objects (barrels, container, pole,
//    pedestrian) within 3 px of a ground-truth depth edge and placed behind the
//    true surface by more than 2 px (noctua-evaluate's bad threshold), the share
//    it removes; and the share of correct estimates (|err| <= 1 px) it keeps,
//    both on those object-edge pixels and over the whole image.
//    On the preset's own output (level 1, 8 frames; scored at L1 on ground
//    truth reduced as noctua-evaluate does, an L1 pixel being an object's when
//    its 2 x 2 block of L0 pixels holds one) with support_px 6, the issue's
//    must-show is asserted: >= 80 % removed, >= 95 % of all correct pixels kept.
//    At L0 (--levels 0, 2 frames) the defaults' object-edge figures are
//    asserted and the whole-image keep printed (78 %: the raw L0 map's near
//    speckles take their surroundings); with a region minimum for the near side
//    (min_region_px) the whole-image figure is asserted and the removal share
//    printed (about half; see the README).
//  - multires (mask and preserve, defaults: max_diff_px 1.5): the same on the container
//    wall (all its pixels), at L0.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cli_helpers.hpp"
#include "eval/gt_level.hpp"
#include "io/disparity_codec.hpp"
#include "io/image_io.hpp"

#include <opencv2/imgproc.hpp>

namespace noctua::cli_test {
namespace {

struct Share {
  long long behind = 0, behind_removed = 0, right = 0, right_kept = 0, all_right = 0, all_right_kept = 0;
  double removed_percent() const { return behind ? 100.0 * behind_removed / behind : 0; }
  double kept_percent() const { return right ? 100.0 * right_kept / right : 0; }
  double all_kept_percent() const { return all_right ? 100.0 * all_right_kept / all_right : 0; }
};

// Pixels within `reach` of a ground-truth depth edge (neighbours differing by
// more than 2 px, or a surface next to the sky).
cv::Mat near_depth_edges(const cv::Mat& gt, int reach) {
  cv::Mat edge = cv::Mat::zeros(gt.size(), CV_8UC1);
  for (int y = 0; y + 1 < gt.rows; ++y)
    for (int x = 0; x + 1 < gt.cols; ++x) {
      const float g = gt.at<float>(y, x), r = gt.at<float>(y, x + 1), b = gt.at<float>(y + 1, x);
      if (!(std::abs(g - r) <= 2.0f) || !(std::abs(g - b) <= 2.0f)) edge.at<uint8_t>(y, x) = 255;
    }
  cv::Mat near;
  cv::dilate(edge, near, cv::Mat(), cv::Point(-1, -1), reach);
  return near;
}

// Pixels of level `level` whose 2^level x 2^level block of L0 pixels holds one
// of the surface ids in `region`.
cv::Mat region_at_level(const cv::Mat& ids, const std::vector<int>& region, int level) {
  const int b = 1 << level;
  cv::Mat out = cv::Mat::zeros(ids.rows / b, ids.cols / b, CV_8UC1);
  for (int y = 0; y < out.rows * b; ++y)
    for (int x = 0; x < out.cols * b; ++x) {
      const int k = ids.depth() == CV_8U ? ids.at<uint8_t>(y, x) : ids.at<uint16_t>(y, x);
      if (std::find(region.begin(), region.end(), k) != region.end()) out.at<uint8_t>(y / b, x / b) = 255;
    }
  return out;
}

// raw: the chain's input; filtered: its output, both of pyramid level `level`
// (scored on the L0 ground truth reduced to it, strict); region: surface ids
// scored (edge_reach > 0: only pixels that close to a depth edge, in pixels of
// that level).
void score(const std::string& raw, const std::string& filtered, const std::string& gt_path, const std::string& ids,
           const std::vector<int>& region, int edge_reach, int level, Share& s) {
  const cv::Mat d0 = io::read_disparity(raw), d1 = io::read_disparity(filtered);
  const cv::Mat gt = eval::reduce_ground_truth(io::read_disparity(gt_path), level, "strict");
  const cv::Mat in_region = region_at_level(io::read_image(ids), region, level);
  ASSERT_EQ(d0.size(), gt.size()) << raw;
  const cv::Mat edges = edge_reach > 0 ? near_depth_edges(gt, edge_reach) : cv::Mat();
  for (int y = 0; y < gt.rows; ++y)
    for (int x = 0; x < gt.cols; ++x) {
      const float g = gt.at<float>(y, x), a = d0.at<float>(y, x), b = d1.at<float>(y, x);
      if (!std::isfinite(g) || !std::isfinite(a)) continue;
      if (std::abs(a - g) <= 1.0f) ++s.all_right, s.all_right_kept += std::isfinite(b);
      if (!in_region.at<uint8_t>(y, x)) continue;
      if (!edges.empty() && !edges.at<uint8_t>(y, x)) continue;
      if (a < g - 2.0f) ++s.behind, s.behind_removed += !std::isfinite(b);
      if (std::abs(a - g) <= 1.0f) ++s.right, s.right_kept += std::isfinite(b);
    }
}

void print(const std::string& name, const Share& s) {
  std::printf("%-20s behind %6lld removed %5.1f%%   correct %7lld kept %5.1f%%   (whole image: %lld, %5.1f%%)\n",
              name.c_str(), s.behind, s.removed_percent(), s.right, s.kept_percent(), s.all_right,
              s.all_kept_percent());
}

class FilterOnLwirRoad : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const std::string root = NOCTUA_SOURCE_DIR;
    const RunResult r = run_tool("noctua-synth", {root + "/datasets/synth/lwir-road.json", "--out", *dir_ / "synth",
                                                  "--frames", "2", "--progress", "never"});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    const RunResult d = run_tool("noctua-disparity", {"--config", root + "/configs/lwir-jpl.json", "--levels", "0,1",
                                                      "--max_disparity", "256", "--range_source", "option",
                                                      "--manifest", *dir_ / "synth/lwir/manifest.json", "--out",
                                                      *dir_ / "disp", "--progress", "never"});
    ASSERT_EQ(d.exit_code, 0) << d.describe();
  }
  static void TearDownTestSuite() { delete dir_; }

  Share run_chain(const std::string& name, const std::vector<std::string>& extra, const std::vector<int>& region,
                  int edge_reach = 0) {
    std::vector<std::string> args = {"--input", *dir_ / "disp", "--input_suffix", ".L0.exr", "--coarse_suffix",
                                     ".L1.exr", "--out", *dir_ / name, "--progress", "never"};
    args.insert(args.end(), extra.begin(), extra.end());
    const RunResult r = run_tool("noctua-filter", args);
    EXPECT_EQ(r.exit_code, 0) << r.describe();
    Share s;
    for (const char* id : {"000000", "000001"})
      score(*dir_ / ("disp/" + std::string(id) + ".L0.exr"), *dir_ / (name + "/" + id + ".exr"),
            *dir_ / ("synth/lwir/gt/" + std::string(id) + ".exr"), *dir_ / ("synth/lwir/gt/" + std::string(id) + ".ids.png"),
            region, edge_reach, 0, s);
    print(name, s);
    return s;
  }
  static TempDir* dir_;
};
TempDir* FilterOnLwirRoad::dir_ = nullptr;

// Surface ids of lwir-road (its ids sidecar legend): 2-5 barrels, 6 container, 7 pole, 8 pedestrian.
const std::vector<int> kObjects = {2, 3, 4, 5, 6, 7, 8}, kWall = {6};

TEST_F(FilterOnLwirRoad, StreamerRemovesPointsBehindObjectEdges) {
  // "Trailing behind foreground edges": object pixels within 3 px of a depth edge.
  const Share s = run_chain("streamer", {"--chain", "streamer"}, kObjects, 3);
  ASSERT_GT(s.behind, 50);
  EXPECT_GE(s.removed_percent(), 80.0);
  EXPECT_GE(s.kept_percent(), 95.0);
}

TEST_F(FilterOnLwirRoad, StreamerWithARegionMinimumSparesTheSurroundingsOfSpeckles) {
  // The near side must lie in a region of >= 3000 px (steps <= 3 px): the raw
  // map's near speckles no longer take their surroundings, and the whole-image
  // keep figure rises above 95 %; but the objects' near sides are fragmented at
  // L0, so the share of behind-the-surface points removed falls to about half
  // (printed, below the 80 %: no setting of this rule meets both).
  const Share plain = run_chain("streamer-plain", {"--chain", "streamer"}, kObjects, 3);
  const Share s = run_chain("streamer-regions", {"--chain", "streamer", "--streamer.min_region_px", "3000",
                                                 "--streamer.region_diff_px", "3"}, kObjects, 3);
  EXPECT_GE(s.all_kept_percent(), 95.0);
  EXPECT_GE(s.kept_percent(), 95.0);
  EXPECT_GT(s.all_kept_percent(), plain.all_kept_percent() + 10.0);
  EXPECT_GT(s.removed_percent(), 40.0);
}

TEST_F(FilterOnLwirRoad, MultiresRemovesPhantomsBehindTheRepeatedTexture) {
  const Share m = run_chain("multires-mask", {"--chain", "multires", "--multires.mode", "mask"}, kWall);
  const Share p = run_chain("multires-preserve", {"--chain", "multires", "--multires.mode", "preserve"}, kWall);
  ASSERT_GT(m.behind, 100);
  EXPECT_GE(m.removed_percent(), 90.0);
  EXPECT_GE(m.kept_percent(), 80.0);
  EXPECT_GE(p.kept_percent(), m.kept_percent());  // preserve keeps more
  EXPECT_LE(p.removed_percent(), m.removed_percent());
}

TEST_F(FilterOnLwirRoad, EvaluateScoresALevel1EstimateOnReducedGroundTruth) {
  // The L1 estimate's sidecar says level 1; the ground truth is level 0.
  const std::string est = *dir_ / "disp/000000.L1.exr", gt = *dir_ / "synth/lwir/gt/000000.exr";
  const RunResult r = run_tool("noctua-evaluate", {est, gt});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  const auto j = r.json();
  const auto& f = j["frames"][0];
  EXPECT_EQ(f["gt_reduced"]["levels"], 1);
  EXPECT_EQ(f["gt_reduced"]["rule"], "strict");
  std::printf("L1 vs reduced GT: bad-2 %.2f %%, density %.2f %%\n", f["metrics"]["bad_2.0"].get<double>(),
              f["metrics"]["density"].get<double>());
  const RunResult mean = run_tool("noctua-evaluate", {est, gt, "--gt_reduce", "mean"});
  ASSERT_EQ(mean.exit_code, 0) << mean.describe();
  const RunResult off = run_tool("noctua-evaluate", {est, gt, "--gt_reduce", "off"});
  EXPECT_EQ(off.exit_code, 2) << off.describe();
  EXPECT_NE(off.err.find("differs from ground truth"), std::string::npos) << off.err;
}

// The pipeline as the preset runs it: noctua-disparity --config lwir-jpl.json
// alone (level 1, the manifest's disparity range), 8 frames, so that the L1
// map's few mixed pixels (about 30 per frame) are enough to count.
class StreamerOnThePresetsLevel : public ::testing::Test {
 protected:
  static constexpr int kFrames = 8;
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const std::string root = NOCTUA_SOURCE_DIR;
    const RunResult r = run_tool("noctua-synth", {root + "/datasets/synth/lwir-road.json", "--out", *dir_ / "synth",
                                                  "--frames", std::to_string(kFrames), "--progress", "never"});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    const RunResult d = run_tool("noctua-disparity", {"--config", root + "/configs/lwir-jpl.json", "--manifest",
                                                      *dir_ / "synth/lwir/manifest.json", "--out", *dir_ / "disp",
                                                      "--progress", "never"});
    ASSERT_EQ(d.exit_code, 0) << d.describe();
  }
  static void TearDownTestSuite() { delete dir_; }

  Share run_streamer(const std::string& name, const std::vector<std::string>& extra) {
    std::vector<std::string> args = {"--input", *dir_ / "disp", "--chain", "streamer", "--out", *dir_ / name,
                                     "--progress", "never"};
    args.insert(args.end(), extra.begin(), extra.end());
    const RunResult r = run_tool("noctua-filter", args);
    EXPECT_EQ(r.exit_code, 0) << r.describe();
    Share s;
    for (int i = 0; i < kFrames; ++i) {
      char id[16];
      std::snprintf(id, sizeof id, "%06d", i);
      const std::string gt = *dir_ / ("synth/lwir/gt/" + std::string(id));
      score(*dir_ / ("disp/" + std::string(id) + ".exr"), *dir_ / (name + "/" + id + ".exr"), gt + ".exr",
            gt + ".ids.png", kObjects, 3, 1, s);
    }
    print(name, s);
    return s;
  }
  static TempDir* dir_;
};
TempDir* StreamerOnThePresetsLevel::dir_ = nullptr;

TEST_F(StreamerOnThePresetsLevel, RemovesPointsBehindObjectEdgesAndKeepsTheGround) {
  // The defaults take the far side of the ground's staircase too (~88 % of all
  // correct pixels kept); support_px 6 spares it (see streamer.hpp).
  const Share plain = run_streamer("l1-default", {});
  // The pipeline's filter preset (support_px 6) on the preset's own disparity.
  const Share s = run_streamer("l1-preset", {"--config", std::string(NOCTUA_SOURCE_DIR) + "/configs/lwir-jpl-filter.json"});
  ASSERT_GT(s.behind, 150);
  EXPECT_GE(s.removed_percent(), 80.0);
  EXPECT_GE(s.all_kept_percent(), 95.0);
  EXPECT_GE(s.kept_percent(), 95.0);
  EXPECT_GT(s.all_kept_percent(), plain.all_kept_percent() + 5.0);
}

}  // namespace
}  // namespace noctua::cli_test
