// Sparse vegetation steps on synthetic inputs with exact answers: the texture
// measure against a brute-force window mean, discontinuity labels on a thin
// stem in front of a wall, the projection of labelled pixels into cells, and
// the classifier's rule on hand-made layers.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/parallel.hpp"
#include "expect_error.hpp"
#include "grid/vegetation_classifier.hpp"
#include "grid/vegetation_counts.hpp"
#include "grid/vegetation_pixels.hpp"

namespace {
using namespace noctua;
using namespace noctua::grid;
const float kNaN = std::numeric_limits<float>::quiet_NaN();

cv::Mat random_image(int w, int h, int depth, uint64_t seed) {
  cv::Mat m(h, w, depth);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, depth == CV_8U ? 256 : 1024);
  return m;
}

double brute_texture(const cv::Mat& img, int x, int y, int ww, int wh) {
  double s = 0;
  int n = 0;
  for (int v = std::max(0, y - wh / 2); v <= std::min(img.rows - 1, y + wh / 2); ++v)
    for (int u = std::max(0, x - ww / 2); u <= std::min(img.cols - 1, x + ww / 2); ++u, ++n)
      if (u + 1 < img.cols) s += std::abs(double(img.at<uint16_t>(v, u + 1)) - double(img.at<uint16_t>(v, u)));
  return s / n;
}

TEST(VegetationTexture, RunningSumsEqualTheWindowMeanEverywhere) {
  const cv::Mat img = random_image(77, 45, CV_16U, 3);  // not a multiple of the 32-row chunks
  cv::Mat t;
  texture_measure(img, 1023, 11, 7, t);
  ASSERT_EQ(t.type(), CV_32F);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      ASSERT_NEAR(t.at<float>(y, x), brute_texture(img, x, y, 11, 7) * 255.0 / 1023, 1e-3) << x << "," << y;
  // 8-bit input at full scale 255 is in its own levels; a flat image has none.
  cv::Mat flat(20, 20, CV_8U, cv::Scalar(90)), tf;
  texture_measure(flat, 255, 5, 5, tf);
  EXPECT_EQ(cv::countNonZero(tf), 0);
}

TEST(VegetationTexture, SameBytesForOneAndTwoThreads) {
  const cv::Mat img = random_image(300, 200, CV_8U, 5);
  cv::Mat a, b;
  run_with_threads(1, [&] { texture_measure(img, 255, 11, 7, a); });
  run_with_threads(2, [&] { texture_measure(img, 255, 11, 7, b); });
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
}

// A wall at disparity 20 (fB = 100 px m: 5 m) with a one-pixel stem at column 30
// at disparity 40 (2.5 m), textured everywhere; no disparity right of column 50.
struct StemScene {
  stereo::StereoGeometry g{100, 100, 31.5, 23.5, 1.0, 0};  // fB = 100 px m
  cv::Mat left = random_image(64, 48, CV_8U, 9), disp;
  StemScene() {
    disp.create(48, 64, CV_32F);
    disp.setTo(20.0f);                   // wall at 5 m
    disp.col(30).setTo(40.0f);           // stem at 2.5 m
    disp(cv::Rect(50, 0, 14, 48)).setTo(kNaN);  // no disparity
  }
};

TEST(VegetationPixels, MarksTheNearSideOfJumpsAmongTexturedPixels) {
  StemScene s;
  VegetationPixelOptions o;
  o.jump_radius_px = 2;
  o.max_range_m = 8;
  cv::Mat tex, labels;
  label_vegetation_pixels(s.left, 255, s.disp, s.g, o, tex, labels);
  const auto at = [&](int x) { return PixelLabel(labels.at<uint8_t>(20, x)); };
  EXPECT_EQ(at(30), PixelLabel::discontinuity);  // the stem
  EXPECT_EQ(at(29), PixelLabel::textured);       // wall beside it: the far side is not marked
  EXPECT_EQ(at(10), PixelLabel::textured);
  EXPECT_EQ(at(55), PixelLabel::none);           // no disparity
  // Range 3 m: the wall is dropped; the stem keeps its jump (a valid neighbour
  // beyond the range is still farther).
  o.max_range_m = 3;
  label_vegetation_pixels(s.left, 255, s.disp, s.g, o, tex, labels);
  EXPECT_EQ(at(10), PixelLabel::none);
  EXPECT_EQ(at(30), PixelLabel::discontinuity);
  // Untextured: a flat image has no textured pixels, so no discontinuities.
  const cv::Mat flat(48, 64, CV_8U, cv::Scalar(100));
  label_vegetation_pixels(flat, 255, s.disp, s.g, VegetationPixelOptions{}, tex, labels);
  EXPECT_EQ(at(30), PixelLabel::point);
  // A jump smaller than min_jump is not one.
  o.max_range_m = 8;
  o.min_jump = 0.6;  // the stem's jump is (40 - 20) / 40 = 0.5
  label_vegetation_pixels(s.left, 255, s.disp, s.g, o, tex, labels);
  EXPECT_EQ(at(30), PixelLabel::textured);
}

TEST(VegetationPixels, TexturedHolesCountAsJumpsUntexturedOnesDoNot) {
  StemScene s;  // column 49 is next to the textured hole (columns 50-63)
  VegetationPixelOptions o;
  cv::Mat tex, labels;
  label_vegetation_pixels(s.left, 255, s.disp, s.g, o, tex, labels);
  EXPECT_EQ(PixelLabel(labels.at<uint8_t>(20, 49)), PixelLabel::discontinuity);
  EXPECT_EQ(PixelLabel(labels.at<uint8_t>(20, 47)), PixelLabel::textured);  // 3 px away: beyond the radius
  o.invalid_min_texture = 1000;  // the hole's texture (about 85 levels) is below this
  label_vegetation_pixels(s.left, 255, s.disp, s.g, o, tex, labels);
  EXPECT_EQ(PixelLabel(labels.at<uint8_t>(20, 49)), PixelLabel::textured);
  o = VegetationPixelOptions{};
  o.invalid_is_jump = false;
  label_vegetation_pixels(s.left, 255, s.disp, s.g, o, tex, labels);
  EXPECT_EQ(PixelLabel(labels.at<uint8_t>(20, 49)), PixelLabel::textured);
}

TEST(VegetationPixels, SameLabelsForOneAndTwoThreads) {
  // Steps and holes everywhere (random disparity 5-60 with 10% NaN), several row chunks.
  const cv::Mat left = random_image(300, 200, CV_8U, 11);
  cv::Mat disp(200, 300, CV_32F);
  cv::RNG rng(4);
  rng.fill(disp, cv::RNG::UNIFORM, 5.0, 60.0);
  for (int i = 0; i < 6000; ++i) disp.at<float>(rng.uniform(0, 200), rng.uniform(0, 300)) = kNaN;
  const stereo::StereoGeometry g{200, 200, 150, 100, 0.2, 0};
  cv::Mat t1, l1, t2, l2;
  run_with_threads(1, [&] { label_vegetation_pixels(left, 255, disp, g, VegetationPixelOptions{}, t1, l1); });
  run_with_threads(2, [&] { label_vegetation_pixels(left, 255, disp, g, VegetationPixelOptions{}, t2, l2); });
  EXPECT_EQ(cv::countNonZero(l1 != l2), 0);
  EXPECT_GT(cv::countNonZero(l1 == uint8_t(PixelLabel::discontinuity)), 1000);
}

TEST(VegetationPixels, RejectsBadInputAndOptions) {
  StemScene s;
  cv::Mat tex, labels;
  VegetationPixelOptions o;
  o.window_width = 10;
  o.min_jump = 0;
  const std::string m = test::error_message(
      [&] { label_vegetation_pixels(s.left, 255, s.disp, s.g, o, tex, labels); }, ExitCode::kUsage);
  EXPECT_TRUE(test::contains(m, "vegetation.window_width = 10"));
  EXPECT_TRUE(test::contains(m, "vegetation.min_jump = 0"));
  const cv::Mat small(10, 10, CV_8U, cv::Scalar(0));
  EXPECT_TRUE(test::contains(test::error_message([&] {
    label_vegetation_pixels(small, 255, s.disp, s.g, VegetationPixelOptions{}, tex, labels);
  }, ExitCode::kUsage), "differs from the disparity"));
}

TEST(VegetationCounts, ProjectsLabelledPixelsIntoTheirCells) {
  // Camera 1 m above the map origin looking straight down (camera z = -map z,
  // camera x = map x, camera y = -map y): pixel (u, v) at depth 1 lands at
  // map ((u - cx) / f, -(v - cy) / f).
  stereo::StereoGeometry g{10, 10, 1.5, 1.5, 1.0, 0};
  Rigid down;
  down.R = cv::Matx33d(1, 0, 0, 0, -1, 0, 0, 0, -1);
  down.t = {0, 0, 1};
  cv::Mat disp(4, 4, CV_32F, cv::Scalar(10.0f));  // Z = 10 * 1 / 10 = 1 m
  cv::Mat labels(4, 4, CV_8U, cv::Scalar(uint8_t(PixelLabel::textured)));
  labels.at<uint8_t>(0, 0) = uint8_t(PixelLabel::discontinuity);  // map (-0.15, 0.15)
  labels.at<uint8_t>(3, 3) = uint8_t(PixelLabel::none);
  VegetationCounts counts;
  counts.reset(CellWindow{-0.2, -0.2, 0.1, 4, 4});
  EXPECT_EQ(accumulate_vegetation(labels, disp, g, down, counts), 15u);
  EXPECT_EQ(counts.points.at<int32_t>(3, 0), 1);  // y = 0.15 -> row 3, x = -0.15 -> col 0
  EXPECT_EQ(counts.discontinuities.at<int32_t>(3, 0), 1);
  EXPECT_EQ(counts.points.at<int32_t>(0, 3), 0);  // the `none` pixel
  EXPECT_EQ(cv::sum(counts.discontinuities)[0], 1.0);
  accumulate_vegetation(labels, disp, g, down, counts);  // a second frame adds
  EXPECT_EQ(cv::sum(counts.points)[0], 30.0);
}

// 20 x 20 cells of 0.1 m, flat ground at 0 with two obstacles: a "bush" block
// (rows 2-5) and a "rock" block (rows 12-15), both 0.5 m tall.
struct Layers {
  TerrainLayers l;
  VegetationCounts counts;
  VegetationScratch scratch;
  Layers() {
    l.window = CellWindow{0, 0, 0.1, 20, 20};
    l.elevation = cv::Mat(20, 20, CV_32F, cv::Scalar(0.0f));
    l.classes = cv::Mat(20, 20, CV_8U, cv::Scalar(uint8_t(TerrainClass::ground)));
    counts.reset(l.window);
    counts.points.setTo(50);  // ground: many points, no jumps
    for (int r0 : {2, 12}) {
      const cv::Rect block(5, r0, 4, 4);
      l.classes(block).setTo(uint8_t(TerrainClass::positive_obstacle));
      l.elevation(block).setTo(0.5f);
      counts.points(block).setTo(20);
      counts.discontinuities(block).setTo(r0 == 2 ? 12 : 2);  // 60% vs 10%
    }
  }
  TerrainClass at(int r, int c) const { return TerrainClass(l.classes.at<uint8_t>(r, c)); }
};

TEST(VegetationCounts, CropCopiesTheOverlapAndZeroesTheRest) {
  VegetationCounts from;
  from.reset({1.0, 2.0, 0.5, 4, 3});  // x 1..3, y 2..3.5
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) from.points.at<int32_t>(r, c) = 10 * r + c, from.discontinuities.at<int32_t>(r, c) = r;
  VegetationCounts out;
  crop_counts(from, {1.5, 1.5, 0.5, 3, 3}, out);  // one column right, one row down
  ASSERT_EQ(out.points.size(), cv::Size(3, 3));
  for (int c = 0; c < 3; ++c) EXPECT_EQ(out.points.at<int32_t>(0, c), 0);  // below `from`
  EXPECT_EQ(out.points.at<int32_t>(1, 0), 1);   // from (0, 1)
  EXPECT_EQ(out.points.at<int32_t>(2, 2), 13);  // from (1, 3)
  EXPECT_EQ(out.discontinuities.at<int32_t>(2, 2), 1);
  VegetationCounts far;
  crop_counts(from, {20.0, 20.0, 0.5, 2, 2}, far);
  EXPECT_EQ(cv::countNonZero(far.points), 0);
  for (const CellWindow& bad : {CellWindow{1.25, 2.0, 0.5, 2, 2}, CellWindow{1.0, 2.0, 0.25, 2, 2}})  // offset, resolution
    EXPECT_TRUE(test::contains(test::error_message([&] { crop_counts(from, bad, out); }, ExitCode::kUsage),
                               "do not line up"));
}

TEST(VegetationClassifier, RelabelsObstaclesWithManyDiscontinuitiesAsVegetation) {
  Layers x;
  const VegetationSummary s = classify_vegetation(x.counts, VegetationClassOptions{}, x.l, x.scratch);
  EXPECT_EQ(s.obstacle_cells, 32u);
  EXPECT_EQ(s.vegetation_cells, 16u);
  EXPECT_EQ(x.at(3, 6), TerrainClass::sparse_vegetation);
  EXPECT_EQ(x.at(13, 6), TerrainClass::positive_obstacle);
  EXPECT_EQ(x.at(9, 9), TerrainClass::ground);  // non-obstacles are left alone
  // Idempotent: vegetation cells are obstacle cells for the next call.
  classify_vegetation(x.counts, VegetationClassOptions{}, x.l, x.scratch);
  EXPECT_EQ(x.at(3, 6), TerrainClass::sparse_vegetation);
}

TEST(VegetationClassifier, TallOrUnseenObstaclesStaySolid) {
  Layers tall;
  tall.l.elevation(cv::Rect(5, 2, 4, 4)).setTo(3.0f);  // 3 m above the ground around it
  classify_vegetation(tall.counts, VegetationClassOptions{}, tall.l, tall.scratch);
  EXPECT_EQ(tall.at(3, 6), TerrainClass::positive_obstacle);
  Layers unseen;
  unseen.counts.points(cv::Rect(5, 2, 4, 4)).setTo(1);
  unseen.counts.discontinuities(cv::Rect(5, 2, 4, 4)).setTo(1);  // 100%, but 16 points < 30
  classify_vegetation(unseen.counts, VegetationClassOptions{}, unseen.l, unseen.scratch);
  EXPECT_EQ(unseen.at(3, 6), TerrainClass::positive_obstacle);
  Layers nan;
  nan.l.elevation.at<float>(3, 6) = kNaN;
  classify_vegetation(nan.counts, VegetationClassOptions{}, nan.l, nan.scratch);
  EXPECT_EQ(nan.at(3, 6), TerrainClass::positive_obstacle);
  EXPECT_EQ(nan.at(3, 7), TerrainClass::sparse_vegetation);
}

TEST(VegetationClassifier, RejectsAMismatchedWindowAndBadOptions) {
  Layers x;
  x.counts.reset(CellWindow{0, 0, 0.1, 21, 20});
  EXPECT_TRUE(test::contains(test::error_message([&] { classify_vegetation(x.counts, {}, x.l, x.scratch); }, ExitCode::kUsage),
                             "differs from the layers' window"));
  Layers y;
  VegetationClassOptions o;
  o.min_ratio = 1.5;
  EXPECT_TRUE(test::contains(test::error_message([&] { classify_vegetation(y.counts, o, y.l, y.scratch); }, ExitCode::kUsage),
                             "vegetation.min_ratio = 1.5"));
}

}  // namespace
